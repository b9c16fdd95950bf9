#!/usr/bin/env python3
"""rostest: recorder -> indexer -> planner through their ROS interfaces.

A demonstration is recorded through the recorder's services while this
node publishes odometry and images; the indexer must notice the new bag
by itself and the planner must plan on it.  Then the recorder is killed
with SIGKILL mid-session: the respawned recorder must recover that
session and never reuse its name.
"""
import os
import signal
import unittest
import xmlrpc.client

import rosgraph
import rosnode
import rospy
import rostest
from nav_msgs.msg import Odometry
from sensor_msgs.msg import Image

from rosstuhl_nav import bag_io
from rosstuhl_nav import storage as st
from omnicam.image_msg import to_image_msg
from rosstuhl_nav.srv import Index, MarkPlace, Plan, StartRecording, StopRecording
from rosstuhl_nav.synthetic import tiny_image


def proxy(name, srv):
    rospy.wait_for_service(name, 30)
    return rospy.ServiceProxy(name, srv)


class StorageTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.root = rospy.get_param("~storage_root")
        cls.odom = rospy.Publisher("odom", Odometry, queue_size=50)
        cls.image = rospy.Publisher("sensors/omnicamera/image_raw", Image, queue_size=50)
        cls.index = proxy("visual_navigation/index", Index)
        cls.plan = proxy("visual_navigation/plan", Plan)
        cls.connect()

    @classmethod
    def connect(cls):
        cls.start = proxy("visual_navigation/recorder/start", StartRecording)
        cls.stop = proxy("visual_navigation/recorder/stop", StopRecording)
        cls.mark = proxy("visual_navigation/recorder/mark_place", MarkPlace)
        deadline = rospy.get_time() + 20
        while cls.odom.get_num_connections() == 0:
            assert rospy.get_time() < deadline, "the recorder does not subscribe"
            rospy.sleep(0.05)
        rospy.sleep(0.5)
        # Idle, the recorder takes no images (they cost a share of a core for nothing during a repeat).
        assert cls.image.get_num_connections() == 0, "an idle recorder subscribes to the images"

    def start_session(self, prefix):
        """start, then wait for the recorder's image subscription (made before start answers)."""
        started = self.start(prefix)
        self.assertTrue(started.success, started.message)
        deadline = rospy.get_time() + 5
        while self.image.get_num_connections() == 0:
            self.assertLess(rospy.get_time(), deadline, "the recording recorder does not take the images")
            rospy.sleep(0.02)
        return started

    def assert_images_dropped(self):
        deadline = rospy.get_time() + 5
        while self.image.get_num_connections() > 0:
            self.assertLess(rospy.get_time(), deadline, "the stopped recorder still takes the images")
            rospy.sleep(0.05)

    def drive(self, metres, first="A", last="B", x0=0.0):
        """Publish 20 Hz odometry + images at 0.1 m per step; mark places at both ends."""
        rate = rospy.Rate(20)
        steps = int(round(metres * 10))
        for k in range(steps + 1):
            if k == 0 and first:
                self.assertTrue(self.mark(first).success)
            stamp = rospy.Time.now()
            o = Odometry()
            o.header.stamp = stamp
            o.pose.pose.position.x = x0 + 0.1 * k
            self.odom.publish(o)
            img = to_image_msg(tiny_image(x0 + 0.1 * k, 0, 0), msg_class=Image)
            img.header.stamp = stamp
            self.image.publish(img)
            rate.sleep()
        if last:
            rospy.sleep(0.1)
            self.assertTrue(self.mark(last).success)

    def wait_for_memory(self, name, timeout=10.0):
        deadline = rospy.get_time() + timeout
        while rospy.get_time() < deadline:
            memories = {m.name: m for m in self.index(False).memories}   # no rescan asked: it polls
            if name in memories:
                return memories[name]
            rospy.sleep(0.2)
        self.fail(f"the indexer did not list {name} within {timeout} s")

    def test_1_record_index_plan(self):
        self.assertFalse(self.mark("A").success)            # not recording
        started = self.start_session("demo")
        self.assertFalse(self.start("demo").success)        # already recording
        self.drive(3.0)
        stopped = self.stop()
        self.assertTrue(stopped.success, stopped.message)
        self.assert_images_dropped()
        self.assertEqual(stopped.session, started.session)
        self.assertGreaterEqual(stopped.snapshot_count, 6)
        memory = self.wait_for_memory(started.session)
        self.assertEqual(list(memory.places), ["A", "B"])
        self.assertEqual(memory.snapshot_count, stopped.snapshot_count)
        forward = self.plan(["A", "B"])
        self.assertTrue(forward.success, forward.message)
        self.assertEqual([(s.memory, s.reverse) for s in forward.segments], [(started.session, False)])
        self.assertEqual(forward.segments[0].start, memory.place_stamps[0])
        backward = self.plan(["B", "A"])
        self.assertEqual([s.reverse for s in backward.segments], [True])
        bad = self.plan(["A", "Z"])
        self.assertFalse(bad.success)
        self.assertIn("unknown place(s): 'Z'", bad.message)
        self.assertEqual(self.plan([]).message, "empty itinerary: give at least two places")

    def test_2_killed_recorder_recovers_and_never_overwrites(self):
        started = self.start_session("demo")
        self.drive(2.0, first="C", last=None, x0=10.0)
        rospy.sleep(0.5)                                    # > flush_period
        master = rosgraph.Master("/storage_test")
        pid = xmlrpc.client.ServerProxy(rosnode.get_api_uri(master, "/recorder", skip_cache=True)).getPid("/x")[2]
        os.kill(pid, signal.SIGKILL)
        self.assertTrue(os.path.exists(os.path.join(self.root, "raw", started.session + st.ACTIVE_SUFFIX)))
        rospy.sleep(1.0)
        self.connect()                                      # respawned: it recovered at start-up
        raw = os.path.join(self.root, "raw", started.session + st.BAG_SUFFIX)
        msgs = bag_io.read_all(raw)
        xs = [m.pose.pose.position.x for t, m, _ in msgs if t == "odom"]
        self.assertGreaterEqual(len(xs), 15)
        self.assertAlmostEqual(max(xs), 12.0, delta=0.5)
        places = bag_io.read_all(os.path.join(self.root, "places", started.session + st.BAG_SUFFIX))
        self.assertEqual([m.data for _, m, _ in places], ["C"])
        memory = self.wait_for_memory(started.session)
        self.assertGreaterEqual(memory.snapshot_count, 3)
        again = self.start("demo")
        self.assertTrue(again.success, again.message)
        self.assertNotEqual(again.session, started.session)
        self.assertTrue(self.stop().success)


if __name__ == "__main__":
    rospy.init_node("storage_test")
    rostest.rosrun("rosstuhl_nav", "storage", StorageTest)
