#!/usr/bin/env python3
"""rostest: global relocalization (localizer ~relocalize) after the chair is carried off.

The views jump from the start of the route to 7 m along it: outside the
window every IDF is above tau, the localizer widens the window to the
whole memory and the hypothesis jumps to the right place, with no travel
needed and before the failure detector fires.
"""
import rospy
import rostest

from replay_world import LocalizerCase, repeat_poses


class Relocalization(LocalizerCase):
    def test_kidnapped_chair_is_found_again(self):
        reply = self.load_route()
        poses = repeat_poses()
        start = self.drive(self.world, poses[:4])
        self.assertLessEqual(max(h.index for h in start), 3)
        after = self.drive(self.world, [poses[30]] * 4)      # 7 m further on, without odometry travel
        rospy.loginfo("after the jump: %s", [(h.index, round(h.idf, 1), h.localized) for h in after])
        # The old window no longer holds the place: the first view is matched there (above tau: the
        # lost detector only slows the chair for that) and widens the window to the whole memory.
        self.assertLess(after[0].index, 14)
        self.assertIn(after[-1].index, (14, 15, 16))
        self.assertTrue(after[-1].localized)
        with self.lock:
            self.assertEqual(self.failures, [])
        self.assertGreater(reply.size, 16)


if __name__ == "__main__":
    rospy.init_node("relocalization_test")
    rostest.rosrun("rosstuhl_nav", "relocalization", Relocalization)
