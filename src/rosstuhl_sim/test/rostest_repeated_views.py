#!/usr/bin/env python3
"""rostest: the loop scenario's repeated views in closed loop, judged on ``sim/ground_truth``.

The loop (rosstuhl_sim/config/scenarios/loop.yaml) passes the spot of its first place A twice with the
same heading: its last leg C -> D drives over A's spot again, where the views of the first pass look the
same.  This node teaches it with the scripted driver (rostest_closed_loop.TaughtScenario), follows A B C
D through actionlib and checks on ground truth that every place was reached in order at that place
(:class:`rosstuhl_sim.leg_tracking.LegTracker`: cross-track error to the leg being driven, so a chair on
another leg of the loop would show), and that every hypothesis of the localizer named a snapshot of the
leg the chair was on (:func:`rosstuhl_sim.leg_tracking.hypotheses_off_leg`, snapshot ranges from the
aligner's layout): the localizer did not take the first pass for the second.  Failure detection is on,
with the loop memory's own tau (its calibration counts the two passes of A's spot as the same place).
"""
import threading

import numpy as np
import rospy
import rostest

from rostest_closed_loop import TaughtScenario, alive

from rosstuhl_nav.msg import MemoryLayout
from rosstuhl_sim.leg_tracking import hypotheses_off_leg, itinerary_legs, leg_snapshot_ranges, track_legs
from rosstuhl_sim.sim_chair_client import repeat


class RepeatedViewsTest(TaughtScenario):
    @classmethod
    def setUpClass(cls):
        cls.layouts, cls.lock = [], threading.Lock()

        def on_layout(msg):
            if msg.size > 0:
                with cls.lock:
                    cls.layouts.append((tuple(msg.places), tuple(msg.place_indexes)))
        cls.layout_sub = rospy.Subscriber("visual_navigation/aligner/memory", MemoryLayout, on_layout, queue_size=5)
        super().setUpClass()

    def test_loop_repeat_stays_on_the_leg_it_drives(self):
        self.assertEqual(self.scenario.itinerary, ["A", "B", "C", "D"])
        state, result, track, hyps, ended = repeat(self.chair, self.scenario, self.teaching, self.progress, alive)
        r = self.measured(state, result, track, ended)
        self.assertTrue(r.completed, r.summary())
        self.assertEqual(r.places_reached, ["A", "B", "C", "D"])
        with self.lock:
            self.assertTrue(self.layouts, "no memory layout from the aligner")
            places, indexes = self.layouts[-1]
        ranges = leg_snapshot_ranges(self.scenario.itinerary, places, indexes)
        places_xy = {k: tuple(v) for k, v in self.teaching.places_xy.items()}
        rows = np.asarray(track)
        tracker = track_legs(itinerary_legs(self.taught, places_xy, self.scenario.itinerary), places_xy,
                             rows[:, 0], rows[:, 1], rows[:, 2])
        off = hypotheses_off_leg(tracker, [(h[0], int(h[1])) for h in hyps], ranges)
        on_last = [h for h, i in zip(hyps, np.searchsorted(rows[:, 0], [h[0] for h in hyps]) - 1)
                   if i >= 0 and tracker.leg_of[i] == len(ranges) - 1]
        rospy.loginfo("repeated views: %d hypotheses, %d off the leg driven %s; on C -> D (over A's spot) "
                      "snapshots %s..%s of %s", len(hyps), len(off), off[:5],
                      min((h[1] for h in on_last), default=None), max((h[1] for h in on_last), default=None),
                      ranges[-1])
        self.assertTrue(on_last, "no hypothesis while the chair drove C -> D")
        self.assertEqual(off, [], f"hypotheses (t, index, leg) off the leg the chair drove; legs' snapshots {ranges}")


if __name__ == "__main__":
    rospy.init_node("repeated_views_test")
    rostest.rosrun("rosstuhl_sim", "repeated_views", RepeatedViewsTest)
