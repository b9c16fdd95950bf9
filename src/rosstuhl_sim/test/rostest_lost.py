#!/usr/bin/env python3
"""rostest: a good repeat under another appearance does not abort; a kidnapped chair stops within 2 s.

Everything runs for real (sim_demo.launch, as closed_loop.test).  The short
scenario is taught once, repeated under the night sky (darker, noisier:
the memory's own tau is no use there) and must complete without a
localization failure; then a second repeat is kidnapped 5 m off the route
after 9 m (past place B, late on the 14 m route): ground truth must stand
still within 2 s and the goal must abort with a localization failure.
"""
import dataclasses
import math

import numpy as np
import rospy
import rostest
from actionlib_msgs.msg import GoalStatus

from rostest_closed_loop import TaughtScenario, alive
from rosstuhl_sim.fault_trials import fault_repeat
from rosstuhl_sim.route_geometry import Polyline
from rosstuhl_sim.sim_chair_client import repeat
from rosstuhl_sim.sim_report import Targets, Track, measure

NIGHT = {"sky": "night", "gain": 0.8, "gamma": 1.2, "noise_sigma": 4.0}
BOUNDS = Targets(reach_m=0.5, cross_track_mean_m=0.25, cross_track_p95_m=0.6, cross_track_max_m=0.6,
                 final_distance_m=0.5)


class LostTest(TaughtScenario):
    """The scenario taught once (TaughtScenario), then a good repeat at night and a kidnap."""

    def test_1_a_night_repeat_completes_without_an_abort(self):
        night = dataclasses.replace(self.scenario, appearance=NIGHT)
        state, result, track, _, ended = repeat(self.chair, night, self.teaching, self.progress, alive)
        reason = result.reason if result else str(state)
        self.assertNotIn("localization failure", reason)
        self.assertEqual(state, GoalStatus.SUCCEEDED, reason)
        r = measure(Polyline(np.asarray(self.teaching.taught_xy)),
                    {k: tuple(v) for k, v in self.teaching.places_xy.items()}, Track.from_rows(track),
                    night.itinerary, result.success, result.reason, list(result.places_reached), end_time=ended,
                    targets=BOUNDS)
        rospy.loginfo("lost: night repeat: %s", r.summary())
        self.assertTrue(r.completed, r.summary())

    def test_2_a_kidnap_late_on_the_route_stops_the_chair_within_2_s(self):
        r = fault_repeat(self.chair, self.scenario, "kidnap", 9.0, alive, distance=5.0, seed=1,
                         log=rospy.loginfo)
        rospy.loginfo("lost: %s", r.line())
        self.assertLess(r.standstill_s, 2.0, r.line())
        self.assertTrue(r.aborted, r.line())
        self.assertIn("localization failure", r.reason)
        self.assertTrue(math.isfinite(r.moved_after_m))


if __name__ == "__main__":
    rospy.init_node("lost_test")
    rostest.rosrun("rosstuhl_sim", "lost", LostTest)
