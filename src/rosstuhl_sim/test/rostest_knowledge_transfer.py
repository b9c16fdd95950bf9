#!/usr/bin/env python3
"""rostest: a memory taught with one camera, repeated with another (knowledge transfer while driving, 4.5.2).

sim_demo.launch on lockstep simulated time: the scenario ``~scenario`` is
taught with the launch's camera (the SP360-like sim_fisheye, elevations
[-15.8, 90] deg), then sim_camera switches to ``~repeat_calibration`` (the
LoReNav's shipped calibration, a downward camera seeing [-90, 14.8] deg)
and the route is repeated.  Without knowledge transfer no view of the
LoReNav can be compared with the SP360's snapshots (panoramas of other
heights: test_camera_transfer.py); with it the image aligner says so once
and the chair follows the route.  Outcomes from sim/ground_truth.
"""
import os

import rospy
import rostest
from rosgraph_msgs.msg import Log

from rosstuhl_sim.sim_chair_client import repeat
from rosstuhl_sim.sim_demo import calibration_path
from rostest_closed_loop import CI_TARGETS, TaughtScenario, alive


class KnowledgeTransferTest(TaughtScenario):
    lines = []

    @classmethod
    def setUpClass(cls):
        # The nodes' own log messages (each publishes them on /rosout); the aligner's start with its name.
        rospy.Subscriber("/rosout", Log, lambda m: cls.lines.append(m.msg) if m.msg.startswith("image_aligner:")
                         else None, queue_size=100)
        super().setUpClass()

    def test_1_taught_with_the_launch_camera(self):
        self.assertEqual(self.chair.info.model, "ROSStuhl simulated SP360")
        self.assertGreaterEqual(self.teaching.snapshots, int(1.2 * self.scenario.route.length))

    def test_2_repeated_with_the_lorenav(self):
        path = calibration_path(rospy.get_param("~repeat_calibration"), "~repeat_calibration", load=True)
        self.scenario.repeat_calibration = path
        state, result, track, hyps, ended = repeat(self.chair, self.scenario, self.teaching, self.progress, alive)
        self.assertEqual(self.chair.info.model, "LoReNav (VS-C450MR-TK)")
        notes = [t for t in self.lines if "knowledge transfer" in t]
        self.assertEqual(len(notes), 1, self.lines)
        self.assertIn("comparing elevations [-15.8, 14.8] deg", notes[0])
        r = self.measured(state, result, track, ended)
        rospy.loginfo("knowledge transfer: taught with sim_fisheye.yaml, repeated with %s: %s",
                      os.path.basename(path), r.summary())
        self.assertTrue(r.completed, r.summary())
        self.assertEqual(r.places_reached, list(self.scenario.itinerary))
        self.assertLessEqual(r.cross_track_max_m, CI_TARGETS.cross_track_max_m, r.summary())
        self.assertLessEqual(r.cross_track_mean_m, CI_TARGETS.cross_track_mean_m, r.summary())
        self.assertLessEqual(r.final_distance_m, CI_TARGETS.final_distance_m, r.summary())
        self.assertTrue(hyps and max(h[1] for h in hyps) > 20)


if __name__ == "__main__":
    rospy.init_node("knowledge_transfer_test")
    rostest.rosrun("rosstuhl_sim", "knowledge_transfer", KnowledgeTransferTest)
