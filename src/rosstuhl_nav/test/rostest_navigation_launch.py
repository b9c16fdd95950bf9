#!/usr/bin/env python3
"""rostest: navigation.launch brings every node up with the default pipeline."""
import unittest

import actionlib
import rospy
import rostest
from actionlib_msgs.msg import GoalStatus

from rosstuhl_nav.msg import FollowRouteAction, FollowRouteGoal
from rosstuhl_nav.srv import Index, Plan

SERVICES = ["visual_navigation/index", "visual_navigation/plan", "visual_navigation/aligner/load",
            "visual_navigation/aligner/window", "visual_navigation/recorder/start",
            "visual_navigation/recorder/stop", "visual_navigation/recorder/mark_place"]


class NavigationLaunch(unittest.TestCase):
    def test_every_node_is_up_and_an_empty_storage_is_reported_clearly(self):
        for name in SERVICES:
            rospy.wait_for_service(name, 30)
        pipeline = rospy.get_param("visual_navigation/pipeline")
        self.assertEqual(list(pipeline[-1]), ["LBP"])
        self.assertEqual(rospy.get_param("visual_navigation/idf"), "pld")
        self.assertEqual(list(rospy.ServiceProxy("visual_navigation/index", Index)(True).memories), [])
        answer = rospy.ServiceProxy("visual_navigation/plan", Plan)(["A", "B"])
        self.assertFalse(answer.success)
        self.assertEqual(answer.message, "unknown place(s): 'A', 'B' (known: none)")
        client = actionlib.SimpleActionClient("visual_navigation/follow_route", FollowRouteAction)
        self.assertTrue(client.wait_for_server(rospy.Duration(30)))
        client.send_goal(FollowRouteGoal(itinerary=["A", "B"]))
        self.assertTrue(client.wait_for_result(rospy.Duration(10)))
        self.assertEqual(client.get_state(), GoalStatus.ABORTED)
        self.assertTrue(client.get_result().reason.startswith("planner error: unknown place(s)"))


if __name__ == "__main__":
    rospy.init_node("navigation_launch_test")
    rostest.rosrun("rosstuhl_nav", "navigation_launch", NavigationLaunch)
