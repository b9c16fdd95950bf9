#!/usr/bin/env python3
"""rostest: a recorded bag replayed under /use_sim_time through image_aligner + localizer.

The re-drive of replay_world is written as a raw bag (images, camera info,
odometry at 5 Hz, stamps from t = 5000 s), the taught route is loaded, and
``rosbag play --clock`` plays the bag.  Every hypothesis must carry the
stamp of one of the bag's images, arrive while the ROS clock is bag time,
advance along the route and reach every place; the layout and places
messages must be stamped in bag time too, not 0 and not wall time.
"""
import subprocess
import threading
import time
import unittest

import rosbag
import rospy
import rostest

from replay_world import PLACES, build_storage, plan_segments, repeat_poses
from rosstuhl_nav import storage as st
from rosstuhl_nav import synthetic

T0, RATE = 5000.0, 5.0   # bag time of the first view [s], views per second


def wait_for(predicate, timeout):
    """Wall-clock wait (the ROS clock stands still while no bag plays)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(0.02)
    return predicate()


class SimTimeReplay(unittest.TestCase):
    def test_replayed_bag_gives_outputs_in_bag_time(self):
        from rosstuhl_nav.msg import Hypothesis, MemoryLayout, PlacesReached
        from rosstuhl_nav.srv import LoadMemory
        self.assertTrue(rospy.get_param("/use_sim_time"))
        storage, world = build_storage(rospy.get_param("~storage_root"))
        poses = repeat_poses()
        synthetic.write_session(storage, "redrive", world, poses, {}, t0=T0, rate=RATE)
        bag_path = storage.bag_path(st.RAW, "redrive")
        with rosbag.Bag(bag_path) as bag:
            image_stamps = {m.header.stamp for _, m, _ in bag.read_messages(topics=[st.IMAGE_TOPIC])}
        self.assertEqual(len(image_stamps), len(poses))
        first, last = min(image_stamps), max(image_stamps)

        lock = threading.Lock()
        hyps, places, layouts = [], [], []

        def on_hyp(msg):
            with lock:
                hyps.append((rospy.Time.now(), msg))

        def on_places(msg):
            with lock:
                places.append(msg)

        def on_layout(msg):
            with lock:
                layouts.append(msg)

        rospy.Subscriber("visual_navigation/localizer/hypothesis", Hypothesis, on_hyp, queue_size=100)
        rospy.Subscriber("visual_navigation/localizer/places_reached", PlacesReached, on_places, queue_size=100)
        rospy.Subscriber("visual_navigation/aligner/memory", MemoryLayout, on_layout, queue_size=10)

        # The player starts paused: it publishes the bag's first time on /clock while the
        # memory loads, as a user would start it, then plays at its recorded rate.
        player = subprocess.Popen(["rosbag", "play", "--clock", "--quiet", "--delay", "1", "--pause", bag_path],
                                  stdin=subprocess.PIPE, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        try:
            self.assertTrue(wait_for(lambda: rospy.Time.now() >= first, 20.0), "no /clock from rosbag play")
            rospy.wait_for_service("visual_navigation/aligner/load", 30)
            load = rospy.ServiceProxy("visual_navigation/aligner/load", LoadMemory)
            # Two loads while the clock stands still must still have stamps of their own.
            before = load(*plan_segments(storage, list(PLACES[:2])), [], [])
            self.assertTrue(before.success, before.message)
            reply = load(*plan_segments(storage, list(PLACES)), [], [])
            self.assertTrue(reply.success, reply.message)
            self.assertGreater(reply.stamp, before.stamp, "two loads with one stamp")
            self.assertGreaterEqual(before.stamp, first, "the load is stamped before the bag's clock")
            self.assertLessEqual(reply.stamp, last, "the load is stamped in wall time, not bag time")
            self.assertTrue(wait_for(lambda: any(m.header.stamp == reply.stamp for m in layouts), 10.0))
            time.sleep(0.5)   # the localizer resets on the layout
            player.stdin.write(b" ")   # un-pause
            player.stdin.flush()
            self.assertTrue(wait_for(lambda: player.poll() is not None, 60.0), "rosbag play did not finish")
            self.assertEqual(player.returncode, 0, player.stderr.read().decode(errors="replace"))
        finally:
            if player.poll() is None:
                player.terminate()
                player.wait(10)
        wait_for(lambda: False, 1.0)   # the last views are still being aligned

        with lock:
            got = list(hyps)
            reached = [p for p in places if p.header.stamp == reply.stamp]
        rospy.loginfo("%d hypotheses for %d views: %s", len(got), len(poses), [h.index for _, h in got])
        self.assertGreaterEqual(len(got), len(poses) // 2, "most views must give a hypothesis")
        for heard, h in got:
            self.assertIn(h.header.stamp, image_stamps, "a hypothesis not stamped with a bag image's stamp")
            self.assertTrue(first <= heard <= last + rospy.Duration(2.0),
                            f"heard at ROS time {heard.to_sec():.2f}, outside the bag's {first.to_sec():.2f}.."
                            f"{last.to_sec():.2f}: not bag time")
        stamps = [h.header.stamp for _, h in got]
        self.assertEqual(stamps, sorted(stamps))
        idx = [h.index for _, h in got]
        self.assertEqual(idx, sorted(idx), f"hypothesis went backwards: {idx}")
        self.assertEqual(idx[-1], reply.size - 1)
        self.assertTrue(reached and reached[-1].places == list(PLACES), [p.places for p in reached])


if __name__ == "__main__":
    rospy.init_node("sim_time_replay_test")
    rostest.rosrun("rosstuhl_nav", "sim_time_replay", SimTimeReplay)
