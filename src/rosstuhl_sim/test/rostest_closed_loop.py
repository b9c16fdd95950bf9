#!/usr/bin/env python3
"""rostest: teach and repeat in closed loop on the simulated chair, outcomes from ground truth.

Everything runs for real (sim_demo.launch: simulated chair on UDP CAN and a
pty, xeno_interface, wheel_odometry, stop_multiplexer, velocity_controller,
the whole navigation system, the GL-rendered camera).  This node teaches
the short scenario with the scripted driver through the recorder services,
follows it through actionlib, and measures on ``sim/ground_truth``.  Its times
are the client's clock (simulated under ``/use_sim_time``: closed_loop_sim_time.test).
"""
import math
import unittest

import numpy as np
import rospy
import rostest
from actionlib_msgs.msg import GoalStatus
from std_msgs.msg import Bool

from rosstuhl_nav.msg import FollowRouteGoal
from rosstuhl_sim.route_geometry import Polyline
from rosstuhl_sim.sim_chair_client import SimChairClient, repeat, teach
from rosstuhl_sim.sim_demo import DemoProgress
from rosstuhl_sim.sim_report import Targets, Track, measure
from rosstuhl_sim.sim_scenario import load_scenario


# This test's own bounds (the asserts below): completed = every place reached in order within 0.5 m (ground
# truth), the server's success and these; the demo's stricter targets are sim_report.TARGETS.
CI_TARGETS = Targets(reach_m=0.5, cross_track_mean_m=0.25, cross_track_p95_m=0.6, cross_track_max_m=0.6,
                     final_distance_m=0.5)


def alive():
    return not rospy.is_shutdown()


class ClosedLoopTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.scenario = load_scenario(rospy.get_param("~scenario"))
        cls.chair = SimChairClient()
        cls.progress = DemoProgress(out=lambda text: rospy.loginfo(text), period=5.0)
        c = cls.chair
        c.wait_for("ground truth", lambda: c.truth is not None, 60, alive)
        c.wait_for("autonomous mode", lambda: c.status is not None and c.status.autonomous_mode_enabled, 60, alive)
        c.wait_for("camera images", lambda: c.images > 3, 60, alive)
        cls.teaching = teach(c, cls.scenario, cls.progress, alive)
        cls.taught = Polyline(np.asarray(cls.teaching.taught_xy))

    def test_1_teaching_recorded_snapshots_and_every_place(self):
        t = self.teaching
        self.assertEqual(sorted(t.places_xy), ["A", "B", "C"])
        # 14.3 m at one snapshot per 0.5 m (the 45 deg curve adds turn snapshots only where they come
        # first); fewer when the camera's frames come late on a loaded machine.
        self.assertGreaterEqual(t.snapshots, 26, t)
        self.assertGreater(Polyline(np.asarray(t.taught_xy)).length, 13.0)

    def test_2_repeat_completes_close_to_the_taught_path(self):
        state, result, track, hyps, ended = repeat(self.chair, self.scenario, self.teaching, self.progress, alive)
        self.assertEqual(state, GoalStatus.SUCCEEDED, result.reason if result else state)
        r = measure(self.taught, {k: tuple(v) for k, v in self.teaching.places_xy.items()}, Track.from_rows(track),
                    self.scenario.itinerary, result.success, result.reason, list(result.places_reached),
                    end_time=ended, targets=CI_TARGETS)
        rospy.loginfo("closed loop: %s", r.summary())
        self.assertTrue(r.completed, r.summary())
        self.assertEqual(r.places_reached, ["A", "B", "C"])
        self.assertLess(r.cross_track_max_m, 0.6, r.summary())
        self.assertLess(r.cross_track_mean_m, 0.25, r.summary())
        self.assertLess(r.final_distance_m, 0.5, r.summary())
        self.assertTrue(hyps and max(h[1] for h in hyps) > 10)

    def start_driving(self):
        """A goal from the start; returns once the chair drives at >= 0.2 m/s (ground truth)."""
        c = self.chair
        x, y, yaw = self.scenario.start_pose()
        c.put_down(x, y, yaw)
        c.wait_for("the chair at the start", lambda: math.hypot(c.truth[1] - x, c.truth[2] - y) < 0.05, 10, alive)
        c.sleep(1.5)
        c.client.send_goal(FollowRouteGoal(itinerary=list(self.scenario.itinerary)))
        c.wait_for("the chair driving", lambda: c.truth[4] > 0.2, 30, alive)

    def time_to_standstill(self, t0):
        self.chair.wait_for("a standstill", self.chair.standstill, 5, alive)
        return self.chair.truth[0] - t0

    def test_3_cancel_stops_the_chair_within_half_a_second(self):
        self.start_driving()
        t0 = self.chair.clock()
        self.chair.client.cancel_goal()
        dt = self.time_to_standstill(t0)
        rospy.loginfo("closed loop: cancel -> standstill %.0f ms", 1000 * dt)
        self.assertLess(dt, 0.5)
        self.assertTrue(self.chair.client.wait_for_result(rospy.Duration(5)))
        self.assertEqual(self.chair.client.get_state(), GoalStatus.PREEMPTED)

    def test_4_a_stop_source_stops_the_chair_within_half_a_second(self):
        self.start_driving()
        stop = rospy.Publisher("stop/user_stop", Bool, queue_size=1)
        t0 = self.chair.clock()
        rate = rospy.Rate(20)
        while not self.chair.standstill() and self.chair.clock() - t0 < 5:
            stop.publish(Bool(True))
            rate.sleep()
        dt = self.chair.truth[0] - t0
        rospy.loginfo("closed loop: stop/user_stop -> standstill %.0f ms", 1000 * dt)
        self.assertLess(dt, 0.5)
        self.chair.client.cancel_goal()
        for _ in range(10):
            stop.publish(Bool(False))
            rate.sleep()


if __name__ == "__main__":
    rospy.init_node("closed_loop_test")
    rostest.rosrun("rosstuhl_sim", "closed_loop", ClosedLoopTest)
