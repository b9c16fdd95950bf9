#!/usr/bin/env python3
"""rostest: a re-drive of a taught route through image_aligner + localizer.

The hypothesis must advance monotonically and reach every place; views of
another world must make the failure detector fire.
"""
import math

import numpy as np
import rospy
import rostest

from replay_world import FOREIGN_SEED, PLACES, LocalizerCase, repeat_poses
from rosstuhl_nav import synthetic


class Replay(LocalizerCase):
    def test_1_redrive_advances_monotonically_and_reaches_every_place(self):
        reply = self.load_route()
        hyps = self.drive(self.world, repeat_poses())
        idx = [h.index for h in hyps]
        rospy.loginfo("hypotheses: %s", idx)
        self.assertEqual(idx, sorted(idx), f"hypothesis went backwards: {idx}")
        self.assertEqual(idx[-1], reply.size - 1)
        self.assertTrue(all(h.localized for h in hyps), [round(h.idf, 2) for h in hyps])
        rospy.sleep(0.3)
        with self.lock:
            reached = [p for s, p in self.places if s == reply.stamp]
            self.assertEqual(reached[-1], list(PLACES))
            self.assertEqual(self.failures, [])

    def test_1b_reversed_route_advances_with_headings_near_pi(self):
        reply = self.load_route(PLACES[::-1])
        forward = repeat_poses()
        # ... continued back past A: the first segment runs along +x, 0.15 m to its left.
        past_start = np.array([[0.0, 0.15, forward[0, 2]], [-0.25, 0.15, forward[0, 2]]])
        poses = np.concatenate([forward[::-1], past_start])
        poses[:, 2] += math.pi                      # driving the taught route backwards, facing forwards
        hyps = self.drive(self.world, poses[1:])
        idx = [h.index for h in hyps]
        rospy.loginfo("reversed hypotheses: %s", idx)
        self.assertEqual(idx, sorted(idx), f"hypothesis went backwards: {idx}")
        self.assertEqual(idx[-1], reply.size - 1)
        self.assertTrue(all(h.reverse and h.localized for h in hyps))
        # The snapshots look the other way: the heading is about pi (the controller adds pi),
        # give or take the route's 45 deg corner where a view and its snapshot face differently.
        off = [abs(abs(h.heading) - math.pi) for h in hyps]
        degrees = [round(math.degrees(h.heading)) for h in hyps]
        self.assertTrue(all(o < math.radians(50) for o in off), degrees)
        self.assertLessEqual(sum(o > math.radians(15) for o in off), 2, degrees)
        rospy.sleep(0.3)
        with self.lock:
            self.assertEqual([p for s, p in self.places if s == reply.stamp][-1], list(PLACES[::-1]))

    def test_2_foreign_views_make_the_failure_detector_fire(self):
        reply = self.load_route()
        foreign = synthetic.World(FOREIGN_SEED)
        start = rospy.Time.now()
        when, msg = self.drive_until_failure(foreign, repeat_poses()[:40])
        self.assertEqual(msg.header.stamp, reply.stamp)
        # The lost detector's reason (a flat window: no snapshot stands out), not tau's: docs/navigation.md.
        self.assertTrue(msg.reason.startswith("localization failure: "), msg.reason)
        # failure_time is 1 s: it must fire after it, and soon after.
        self.assertGreater((when - start).to_sec(), 1.0)
        self.assertLess((when - start).to_sec(), 5.0)   # generous: the machine is shared


if __name__ == "__main__":
    rospy.init_node("replay_test")
    rostest.rosrun("rosstuhl_nav", "aligner_localizer", Replay)
