#!/usr/bin/env python3
"""rostest: FollowRoute end to end without a chair.

indexer, planner, image_aligner, localizer, route_following_controller and
route_following_server run for real; this node plays the camera (a re-drive
of the taught route in the synthetic world), odometry and the chair's
XenoStatus, and is the action client.
"""
import threading
import unittest

import actionlib
import rospy
import rostest
from actionlib_msgs.msg import GoalStatus
from geometry_msgs.msg import Twist
from rosstuhl_base.msg import XenoStatus
from std_msgs.msg import Bool

from replay_world import FOREIGN_SEED, PLACES, Camera, build_storage, repeat_poses
from rosstuhl_nav import synthetic
from rosstuhl_nav.msg import FollowRouteAction, FollowRouteGoal
from rosstuhl_nav.srv import Index


class RouteFollowingTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.storage, cls.world = build_storage(rospy.get_param("~storage_root"))
        rospy.wait_for_service("visual_navigation/index", 30)
        answer = rospy.ServiceProxy("visual_navigation/index", Index)(True)
        assert [m.name for m in answer.memories] == ["taught"], answer
        cls.cam = Camera()
        cls.lock = threading.Lock()
        cls.stops, cls.cmds = [], []
        rospy.Subscriber("stop/route_following", Bool, cls.on_stop)
        rospy.Subscriber("cmd_vel", Twist, cls.on_cmd)
        cls.status = rospy.Publisher("xeno/status", XenoStatus, queue_size=1)
        cls.client = actionlib.SimpleActionClient("visual_navigation/follow_route", FollowRouteAction)
        assert cls.client.wait_for_server(rospy.Duration(30))
        cls.cam.wait_for_subscribers()

    @classmethod
    def on_stop(cls, msg):
        with cls.lock:
            cls.stops.append((rospy.get_time(), msg.data))

    @classmethod
    def on_cmd(cls, msg):
        with cls.lock:
            cls.cmds.append((rospy.get_time(), msg.linear.x, msg.angular.z))

    def drive(self, poses, until, autonomous=True, rate_hz=8.0, world=None, settle=3.0):
        """Play the camera along ``poses`` until ``until()`` is true.

        Then it keeps showing the last view for up to ``settle`` seconds: on a
        loaded machine the aligner drops views, and the end must still be seen.
        """
        rate = rospy.Rate(rate_hz)
        deadline = None
        k = 0
        while True:
            pose = poses[min(k, len(poses) - 1)]
            self.status.publish(XenoStatus(autonomous_mode_enabled=autonomous, can_connected=True))
            self.cam.publish(world or self.world, pose)
            if until():
                return True
            k += 1
            if k >= len(poses):
                deadline = deadline or rospy.get_time() + settle
                if rospy.get_time() > deadline:
                    return until()
            rate.sleep()

    def first_stop_after(self, t0):
        with self.lock:
            return next((t for t, data in self.stops if data and t >= t0), None)

    def test_1_goal_feedback_success(self):
        feedback = []
        self.client.send_goal(FollowRouteGoal(itinerary=list(PLACES)), feedback_cb=feedback.append)
        t0 = rospy.get_time()
        done = self.drive(repeat_poses(),
                          lambda: self.client.get_state() not in (GoalStatus.PENDING, GoalStatus.ACTIVE))
        self.assertTrue(done, "the route was not finished by the end of the re-drive")
        self.assertEqual(self.client.get_state(), GoalStatus.SUCCEEDED, self.client.get_goal_status_text())
        result = self.client.get_result()
        self.assertEqual((result.success, result.reason, list(result.places_reached)),
                         (True, "reached C", list(PLACES)))
        self.assertTrue(feedback)
        indexes = [f.snapshot_index for f in feedback if f.snapshot_index >= 0]
        self.assertEqual(indexes, sorted(indexes))
        # Success waits for the hypothesis to settle on the last snapshot, so the
        # last feedback already has every place.
        self.assertEqual(list(feedback[-1].places_reached), list(PLACES))
        self.assertIsNotNone(self.first_stop_after(t0))
        with self.lock:
            moving = [c for c in self.cmds if c[0] > t0 and c[1] > 0.0]
        self.assertTrue(moving, "the controller never commanded a forward velocity")
        # The aligner is unloaded at the end: no fresh hypotheses, so the controller sends zeros.
        rospy.sleep(1.0)
        with self.lock:
            self.assertEqual(self.cmds[-1][1:], (0.0, 0.0))

    def test_2_cancel_stops_within_half_a_second(self):
        feedback = []
        self.client.send_goal(FollowRouteGoal(itinerary=list(PLACES)), feedback_cb=feedback.append)
        self.drive(repeat_poses()[:20], lambda: len(feedback) >= 3)
        self.assertGreaterEqual(len(feedback), 3)
        t0 = rospy.get_time()
        self.client.cancel_goal()
        deadline = t0 + 2.0
        while self.first_stop_after(t0) is None and rospy.get_time() < deadline:
            rospy.sleep(0.01)
        stop = self.first_stop_after(t0)
        self.assertIsNotNone(stop, "no stop after the cancel")
        rospy.loginfo("cancel -> stop: %.1f ms", 1000 * (stop - t0))
        self.assertLess(stop - t0, 0.5)
        self.assertTrue(self.client.wait_for_result(rospy.Duration(5)))
        self.assertEqual(self.client.get_state(), GoalStatus.PREEMPTED)
        self.assertEqual(self.client.get_result().reason, "cancelled")

    def test_3_unknown_place_aborts_with_the_planner_message(self):
        self.client.send_goal(FollowRouteGoal(itinerary=["A", "Atlantis"]))
        t0 = rospy.get_time()
        self.assertTrue(self.client.wait_for_result(rospy.Duration(10)))
        self.assertEqual(self.client.get_state(), GoalStatus.ABORTED)
        self.assertIn("unknown place(s): 'Atlantis'", self.client.get_result().reason)
        self.assertIsNotNone(self.first_stop_after(t0))

    def abort_midway(self, **trouble):
        """Start the route, drive 3 views well, then drive with ``trouble``; returns the abort reason."""
        self.client.send_goal(FollowRouteGoal(itinerary=list(PLACES)))
        poses = repeat_poses()
        self.drive(poses[:3], lambda: False, settle=0.0)
        t0 = rospy.get_time()
        self.drive(poses[3:], lambda: self.client.get_state() == GoalStatus.ABORTED, **trouble)
        self.assertEqual(self.client.get_state(), GoalStatus.ABORTED)
        self.assertIsNotNone(self.first_stop_after(t0))
        return self.client.get_result().reason

    def test_4_leaving_autonomous_mode_aborts(self):
        self.assertEqual(self.abort_midway(autonomous=False), "the chair left autonomous mode")

    def test_5_localization_failure_aborts(self):
        reason = self.abort_midway(world=synthetic.World(FOREIGN_SEED))
        self.assertTrue(reason.startswith("localization failure: "), reason)

    def test_6_cancel_while_loading_then_follow_again(self):
        self.client.send_goal(FollowRouteGoal(itinerary=list(PLACES)))
        rospy.sleep(0.05)
        t0 = rospy.get_time()
        self.client.cancel_goal()
        self.assertTrue(self.client.wait_for_result(rospy.Duration(5)))
        stop = self.first_stop_after(t0)
        self.assertIsNotNone(stop)
        self.assertLess(stop - t0, 0.5)
        self.assertEqual(self.client.get_state(), GoalStatus.PREEMPTED)
        self.test_1_goal_feedback_success()   # the late load was cleaned up, not left behind


if __name__ == "__main__":
    rospy.init_node("route_following_test")
    rostest.rosrun("rosstuhl_nav", "route_following", RouteFollowingTest)
