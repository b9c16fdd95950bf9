#!/usr/bin/env python3
"""Workspace smoke test (rostest): a node of ours publishes XenoStatus on a real topic."""
import math
import unittest

import rospy
import rostest
from rosstuhl_base.msg import XenoStatus


class SmokeTest(unittest.TestCase):
    def test_status_arrives(self):
        msg = rospy.wait_for_message("xeno/status", XenoStatus, timeout=15.0)
        self.assertEqual(msg._type, "rosstuhl_base/XenoStatus")
        self.assertEqual(msg.gear, 3)  # from the launch file's param, not the node's default
        self.assertEqual(msg.battery_percentage, 87)
        self.assertTrue(math.isclose(msg.battery_voltage, 25.4, rel_tol=1e-6))
        self.assertTrue(msg.can_connected)
        self.assertGreater(msg.header.stamp.to_sec(), 0.0)


if __name__ == "__main__":
    rospy.init_node("smoke_test")
    rostest.rosrun("rosstuhl_base", "smoke", SmokeTest)
