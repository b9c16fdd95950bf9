#!/usr/bin/env python3
"""rostest: teach and repeat in closed loop on the simulated chair, outcomes from ground truth.

Everything runs for real (sim_demo.launch: simulated chair on UDP CAN and a
pty, xeno_interface, wheel_odometry, stop_multiplexer, velocity_controller,
the whole navigation system, the GL-rendered camera).  This node teaches
the scenario of ``~scenario`` (closed_loop.test: opposite_turns, two 2 m
quarter turns in opposite directions repeated from C back to A, both legs
against the taught direction) with the scripted driver through the
recorder services, follows it through actionlib, and measures on
``sim/ground_truth`` (cross-track error to the leg being driven).  Its times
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
# truth), the server's success and these; the demo's stricter targets are sim_report.TARGETS.  Measured on
# opposite_turns with the feedforward law at load 19-26 (2026-12-24): mean 0.06, p95 0.20, max 0.23, final
# 0.10 m; the suite's runs of that law at 1.5-2.6 camera frames/s reached mean 0.11, max 0.28 m and (before
# the slow-down to the route's end) final 0.55 m: the bounds are about twice the worst of those.
CI_TARGETS = Targets(reach_m=0.5, cross_track_mean_m=0.15, cross_track_p95_m=0.4, cross_track_max_m=0.45,
                     final_distance_m=0.45)


def alive():
    return not rospy.is_shutdown()


class TaughtScenario(unittest.TestCase):
    """Teaches ``~scenario`` once for the class (rostest_repeated_views.py uses it too)."""

    @classmethod
    def setUpClass(cls):
        cls.scenario = load_scenario(rospy.get_param("~scenario"))
        cls.chair = SimChairClient()
        cls.progress = DemoProgress(out=lambda text: rospy.loginfo(text), period=5.0)
        c = cls.chair
        c.wait_for("ground truth", lambda: c.truth is not None, 60, alive)
        c.wait_autonomous(60, alive)
        c.wait_for("camera images", lambda: c.images > 3, 60, alive)
        cls.teaching = teach(c, cls.scenario, cls.progress, alive)
        cls.taught = Polyline(np.asarray(cls.teaching.taught_xy))

    def measured(self, state, result, track, ended):
        """The repeat's :class:`rosstuhl_sim.sim_report.RepeatResult` on ground truth, held to CI_TARGETS."""
        self.assertEqual(state, GoalStatus.SUCCEEDED, result.reason if result else state)
        r = measure(self.taught, {k: tuple(v) for k, v in self.teaching.places_xy.items()}, Track.from_rows(track),
                    self.scenario.itinerary, result.success, result.reason, list(result.places_reached),
                    end_time=ended, targets=CI_TARGETS)
        rospy.loginfo("%s: %s", self.scenario.name, r.summary())
        return r


class ClosedLoopTest(TaughtScenario):
    def test_1_teaching_recorded_snapshots_and_every_place(self):
        t = self.teaching
        self.assertEqual(sorted(t.places_xy), sorted(self.scenario.itinerary))
        # One snapshot per 0.5 m (2 per metre) and turn snapshots in the curves; fewer when the
        # camera's frames come late on a loaded machine.
        length = self.scenario.route.length
        self.assertGreaterEqual(t.snapshots, int(1.2 * length), t)   # 26 for 17.3 m at load 25
        self.assertGreater(Polyline(np.asarray(t.taught_xy)).length, length - 1.0)

    def test_2_repeat_completes_close_to_the_taught_path(self):
        state, result, track, hyps, ended = repeat(self.chair, self.scenario, self.teaching, self.progress, alive)
        r = self.measured(state, result, track, ended)
        self.assertTrue(r.completed, r.summary())
        self.assertEqual(r.places_reached, list(self.scenario.itinerary))
        self.assertLessEqual(r.cross_track_max_m, CI_TARGETS.cross_track_max_m, r.summary())
        self.assertLessEqual(r.cross_track_p95_m, CI_TARGETS.cross_track_p95_m, r.summary())
        self.assertLessEqual(r.cross_track_mean_m, CI_TARGETS.cross_track_mean_m, r.summary())
        self.assertLessEqual(r.final_distance_m, CI_TARGETS.final_distance_m, r.summary())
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
