#!/usr/bin/env python3
"""rostest: rosstuhl_bringup's chair.launch chair:=sim brings the whole stack up on the simulated devices,
and the GUI's Remote (rosstuhl_gui.ros_remote.RosRemote) teaches and repeats one piece, closed loop.

The launch path is a real user's: the sim profile goes through the same checks and the same
stack.launch as a chair's profile; only the devices are simulated (bringup_sim.test).  First the
stack's outputs must flow: wheel odometry (/odom from the encoder pty), the camera's images, the
chair's xeno/status in autonomous mode, GPS fixes from the GPS + IMU pty, and the param
bringup/profile holds the checked sim profile.  Then one 4 m piece of the remotes scenario
(cli1-cli3, straight) is taught with the scripted driver while the Remote starts the session and
marks the places, and repeated with the Remote from 0.2 m beside its start, yawed 5 deg.  The
driving, the ground-truth judgement and the bounds are rostest_sim_remotes' (its SimRemotesTest).
"""
import time

import rospy
import rostest
from nav_msgs.msg import Odometry
from rosstuhl_base.msg import XenoStatus
from sensor_msgs.msg import NavSatFix

from rosstuhl_gui.ros_remote import RosRemote
from rostest_sim_remotes import SimRemotesTest, alive
from rosstuhl_sim.sim_chair_client import SimChairClient
from rosstuhl_sim.sim_scenario import load_scenario

PIECE = "cli"            # the scenario's first piece: it starts where the chair is put down


class Rate:
    """How many messages of one topic arrived since it was made."""

    def __init__(self, topic, msg_type):
        self.count = 0
        self.last = None
        self.sub = rospy.Subscriber(topic, msg_type, self.on_msg, queue_size=10)

    def on_msg(self, msg):
        self.count += 1
        self.last = msg


class BringupSimTest(SimRemotesTest):
    # Only this test's own steps: none of SimRemotesTest's tests run here.
    test_1_cli_teaches = test_2_gui_teaches = test_3_udp_teaches = None
    test_4_cli_repeats = test_5_gui_repeats = test_6_udp_repeats = None
    test_7_ctrl_c_in_the_cli_stops_the_chair = None
    taught, times = {}, {}

    @classmethod
    def setUpClass(cls):
        t0 = time.monotonic()
        cls.gui = None
        cls.scenario = load_scenario(rospy.get_param("~scenario"))
        cls.root = rospy.get_param("~storage_root")
        cls.places = {PIECE: [n for n, _ in cls.scenario.route.places if n.startswith(PIECE)]}
        cls.topics = {"odom": Rate("odom", Odometry), "xeno/status": Rate("xeno/status", XenoStatus),
                      "gps/fix": Rate("gps/fix", NavSatFix)}
        cls.chair = c = SimChairClient()
        c.wait_for("ground truth", lambda: c.truth is not None, 60, alive)
        c.wait_autonomous(60, alive)
        c.wait_for("camera images", lambda: c.images > 3, 60, alive)
        c.wait_for("wheel odometry", lambda: cls.topics["odom"].count > 10, 60, alive)
        cls.remote = RosRemote(timeout=30.0)
        cls.times["system up"] = time.monotonic() - t0

    @classmethod
    def tearDownClass(cls):
        cls.remote.close()
        rospy.loginfo("bringup_sim: phase times [s]: %s", {k: round(v, 1) for k, v in cls.times.items()})

    def test_1_the_stack_comes_up_from_the_sim_profile(self):
        profile = rospy.get_param("bringup/profile")
        self.assertTrue(profile["path"].endswith("/sim.yaml"), profile["path"])
        self.assertEqual(profile["storage"]["root"], self.root)
        counts = {name: r.count for name, r in self.topics.items()}
        images = self.chair.images
        time.sleep(3.0)
        rates = {name: (self.topics[name].count - counts[name]) / 3.0 for name in ("odom", "xeno/status")}
        rates["camera"] = (self.chair.images - images) / 3.0
        rospy.loginfo("bringup_sim: rates [Hz] %s", {k: round(v, 1) for k, v in rates.items()})
        self.assertGreater(rates["odom"], 10.0)            # wheel_odometry from the encoder pty (50 Hz)
        self.assertGreater(rates["xeno/status"], 5.0)      # xeno_interface over the sim's UDP CAN
        self.assertGreater(rates["camera"], 1.0)           # the rendered camera, 8 fps when idle
        gps = self.topics["gps/fix"]                      # gps_imu from its pty, 1 Hz
        self.chair.wait_for("a GPS fix", lambda: gps.count > 0, 10, alive)
        status = self.topics["xeno/status"].last
        self.assertTrue(status.can_connected and status.autonomous_mode_enabled, status)
        self.assertTrue(self.remote.status().can_connected)

    def test_2_the_remote_teaches(self):
        r = self.remote
        session = []

        def start():
            session.append(r.start_teach(PIECE))

        def stop():
            result = r.stop_teach()
            self.assertEqual((result.session, list(result.places)), (session[0], self.places[PIECE]))
            return dict(session=result.session, snapshots=result.snapshot_count)

        self.teach_with(PIECE, start, r.mark_place, stop)

    def test_3_the_remote_repeats(self):
        def follow(itinerary):
            result = self.remote.follow(itinerary, timeout=30.0)
            return result.success, result.reason, list(result.places_reached)

        self.repeat_with(PIECE, follow)


if __name__ == "__main__":
    rospy.init_node("bringup_sim_test")
    rostest.rosrun("rosstuhl_sim", "bringup_sim", BringupSimTest)
