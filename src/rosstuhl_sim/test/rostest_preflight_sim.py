#!/usr/bin/env python3
"""rostest: preflight on chair.launch chair:=sim reports all ok, and injected failures give their fail lines.

The CLI runs as a user runs it (``rosrun rosstuhl_bringup preflight``, a
process of its own, its lines and exit status read back); preflight_node's
/diagnostics must say the same.  Failures injected (preflight_sim.test):
storage under a file (not writable), 30 min of bags asked for 10^9 min, the
dissertation's 1024 x 1024 calibration against the sim's 640 x 640 frames,
a GPS + IMU port that is not there, the camera node killed, and last the
CAN bus gone silent: the simulated chair (the other end of the UDP CAN
link, required by the launch, so not killed) stopped with SIGSTOP for the
check and continued after it.
"""
import os
import signal
import subprocess
import time
import unittest
import xmlrpc.client

import rosgraph
import rosnode
import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus

from rosstuhl_base.topic_probe import Latest

UP_S = 90.0          # the whole stack up from a cold start on a busy machine


def preflight(*args, timeout=60.0):
    """Run the CLI: (exit status, its stdout lines)."""
    run = subprocess.run(["rosrun", "rosstuhl_bringup", "preflight", "window_s:=3", *args],
                         capture_output=True, text=True, timeout=timeout)
    return run.returncode, run.stdout.splitlines() + run.stderr.splitlines()


def lines_of(lines, level):
    return [line for line in lines if line.startswith(level + " ")]


class PreflightSimTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.diagnostics = Latest("/diagnostics", DiagnosticArray)
        cls.serial = rospy.get_param("~serial_overrides")
        start, cls.first = time.monotonic(), None
        while time.monotonic() - start < UP_S:
            # The node's room for raw bags (5 min, preflight_sim.test), not 30: the CI host's free disk must not
            # decide "all ok" (27 GiB free, 48 min of raw bags, warned "free space soon": 2026-12-24).
            rc, lines = preflight(f"record_minutes:={rospy.get_param('/preflight/record_minutes')}")
            cls.first = (rc, lines)
            if rc == 0 and not lines_of(lines, "warn"):
                break
            time.sleep(1.0)
        rospy.loginfo("preflight_sim: up after %.1f s: %s", time.monotonic() - start, cls.first)

    def test_1_all_ok(self):
        rc, lines = self.first
        self.assertEqual(rc, 0, "\n".join(lines))
        checks = [line for line in lines if not line.startswith("preflight:")]
        self.assertEqual(len(checks), 9, lines)
        self.assertEqual(lines_of(lines, "ok"), checks, "\n".join(lines))
        self.assertEqual(lines[-1], "preflight: safe to drive")

    def test_2_the_node_publishes_the_same_on_diagnostics(self):
        def all_ok(msg):
            return len(msg.status) == 10 and all(s.level == DiagnosticStatus.OK for s in msg.status)
        self.diagnostics.wait(all_ok, 30.0, "/diagnostics all ok")
        names = [s.name for s in self.diagnostics.msg.status]
        self.assertEqual(names[0], "preflight: can")
        self.assertEqual(names[-1], "preflight: safe_to_drive")

    def test_3_storage_not_writable(self):
        blocker = os.path.join(rospy.get_param("~scratch"), f"preflight_sim_blocker_{os.getpid()}")
        with open(blocker, "w") as f:
            f.write("a file where the storage folder should be")
        rc, lines = preflight("chair:=sim", f"overrides:={self.serial} storage.root={blocker}/bags")
        os.remove(blocker)
        self.assertEqual(rc, 1, lines)
        self.assertEqual(lines_of(lines, "fail"), [f"fail storage: {blocker}/bags not writable: Not a directory -> "
                                                   "set storage.root to a writable folder on a disk with room"])
        self.assertEqual(lines[-1], "preflight: NOT safe to drive: 1 failed")

    def test_4_storage_too_small(self):
        rc, lines = preflight("record_minutes:=1e9")
        self.assertEqual(rc, 1, lines)
        fails = lines_of(lines, "fail")
        self.assertEqual(len(fails), 1, lines)
        self.assertTrue(fails[0].startswith("fail storage: ") and "(need 1e+09) -> free space" in fails[0], fails)

    def test_5_calibration_of_another_size(self):
        rc, lines = preflight("chair:=sim", f"overrides:={self.serial} camera.size=[1024,1024] "
                              "camera.calibration=sp360_wifi_1024")
        self.assertEqual(rc, 1, lines)
        self.assertEqual(lines_of(lines, "fail"), [
            "fail camera: frames are 640 x 640, the profile says 1024 x 1024 -> set camera.size, camera.preset "
            "and camera.calibration for this camera"])

    def test_6_a_serial_port_missing(self):
        missing = os.path.join(rospy.get_param("~scratch"), "preflight_sim_no_such_gps_imu")
        encoders = self.serial.split()[0]
        rc, lines = preflight("chair:=sim", f"overrides:={encoders} serial.gps_imu={missing}")
        self.assertEqual(rc, 1, lines)
        self.assertEqual(lines_of(lines, "fail"), [
            f"fail gps: {missing} missing -> check the GPS + IMU board's cable and serial.gps_imu ({missing})"])

    def test_7_camera_stopped(self):
        self.assertEqual(rosnode.kill_nodes(["/sim_camera"])[1], [])
        time.sleep(1.0)
        rc, lines = preflight()
        self.assertEqual(rc, 1, lines)
        self.assertEqual(lines_of(lines, "fail"), [
            "fail camera: nothing on sensors/omnicamera/image_raw in 3 s (no frames) -> start the node that "
            "publishes sensors/omnicamera/image_raw"])

        def camera_fails(msg):
            return any(s.name == "preflight: camera" and s.level == DiagnosticStatus.ERROR for s in msg.status)
        self.diagnostics.wait(camera_fails, 30.0, "/diagnostics camera ERROR")

    def test_8_can_down(self):
        pid = node_pid("/sim_chair")
        os.kill(pid, signal.SIGSTOP)
        try:
            time.sleep(1.0)
            rc, lines = preflight()
        finally:
            os.kill(pid, signal.SIGCONT)
        rospy.loginfo("preflight_sim: with the chair's CAN side stopped: %s", lines)
        self.assertEqual(rc, 1, lines)
        # xeno_interface says either that no frame came (the socket is up) or that the link is down
        # (its own keep-alive watchdog), depending on how long the chair has been silent.
        can = [line for line in lines_of(lines, "fail") if line.startswith("fail can: ")]
        self.assertEqual(len(can), 1, lines)
        self.assertRegex(can[0], r"^fail can: (no frames from the chair during the window \(keep-alive not seen\)"
                                 r"|CAN link down .*) -> check the CAN adapter")


def node_pid(name):
    """The process id of ROS node ``name`` (its XML-RPC getPid)."""
    uri = rosgraph.Master("/preflight_sim_test").lookupNode(name)
    code, message, pid = xmlrpc.client.ServerProxy(uri).getPid("/preflight_sim_test")
    if code != 1:
        raise AssertionError(f"getPid of {name}: {message}")
    return int(pid)


if __name__ == "__main__":
    rospy.init_node("preflight_sim_test")
    rostest.rosrun("rosstuhl_sim", "preflight_sim", PreflightSimTest)
