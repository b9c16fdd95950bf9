#!/usr/bin/env python3
"""rostest: camera playback, OmniCameraInfo with the images' stamps, pipeline_node output."""
import threading
import unittest

import numpy as np
import rospy
import rostest
from sensor_msgs.msg import Image

from omnicam.image_msg import from_image_msg
from omnicam.models import from_msg
from omnicam.msg import OmniCameraInfo
from omnicam.pipeline import Pipeline


class Collector:
    def __init__(self, topic, cls):
        self.msgs = []
        self.lock = threading.Lock()
        self.sub = rospy.Subscriber(topic, cls, self.on_msg, queue_size=50)

    def on_msg(self, msg):
        with self.lock:
            self.msgs.append(msg)

    def wait(self, count, timeout=20.0):
        end = rospy.Time.now() + rospy.Duration(timeout)
        while rospy.Time.now() < end and not rospy.is_shutdown():
            with self.lock:
                if len(self.msgs) >= count:
                    return list(self.msgs)
            rospy.sleep(0.05)
        with self.lock:
            return list(self.msgs)


class OmnicamNodesTest(unittest.TestCase):
    def test_info_has_exactly_the_image_stamps(self):
        images = Collector("image_raw", Image)
        infos = Collector("omni_info", OmniCameraInfo)
        images.wait(12)
        rospy.sleep(0.5)   # the infos of the last images collected
        with images.lock, infos.lock:
            img_stamps = [m.header.stamp for m in images.msgs]
            info_stamps = [m.header.stamp for m in infos.msgs]
            got = list(infos.msgs)
        self.assertGreaterEqual(len(img_stamps), 12)
        # One info per image, with exactly its stamp, in the same order; both subscriptions
        # start at slightly different moments, so compare the stretch both saw.
        common_start = max(img_stamps[0], info_stamps[0])
        common_end = min(img_stamps[-1], info_stamps[-1])
        both_i = [t for t in img_stamps if common_start <= t <= common_end]
        both_n = [t for t in info_stamps if common_start <= t <= common_end]
        self.assertGreaterEqual(len(both_i), 8)
        self.assertEqual(both_n, both_i, "omni_info stamps must be exactly the image stamps, one each")
        self.assertEqual(len(set(img_stamps)), len(img_stamps), "two images with one stamp")
        first = from_image_msg(images.msgs[0])
        self.assertEqual(first.shape, (96, 96, 3))
        info = got[-1]
        self.assertEqual(info._type, "omnicam/OmniCameraInfo")
        self.assertEqual((info.projection, info.width, info.height), ("naive", 96, 96))
        self.assertAlmostEqual(info.radius, 45.0, places=4)
        self.assertEqual(info.header.frame_id, "omnicamera")
        self.assertEqual(from_msg(info).pole, (47.5, 47.5))

    def test_pipeline_node_publishes_labels(self):
        """Each output is Pipeline.apply of the image with its stamp, labels spread over 0..255."""
        images = Collector("image_raw", Image)
        infos = Collector("omni_info", OmniCameraInfo)
        out = Collector("/pipeline_node/image_out", Image).wait(5)
        self.assertGreaterEqual(len(out), 5)
        pipeline = Pipeline.from_list(rospy.get_param("/visual_navigation/pipeline"))
        with images.lock, infos.lock:
            by_stamp = {m.header.stamp: m for m in images.msgs}
            info_by_stamp = {m.header.stamp: m for m in infos.msgs}
        compared = 0
        for msg in out:
            if msg.header.stamp not in by_stamp or msg.header.stamp not in info_by_stamp:
                continue   # published before this test subscribed to the inputs
            expected, _ = pipeline.apply(from_image_msg(by_stamp[msg.header.stamp]),
                                         from_msg(info_by_stamp[msg.header.stamp]))
            img = from_image_msg(msg)
            self.assertEqual(msg.encoding, "mono8")
            self.assertEqual(img.shape, expected.shape)
            self.assertEqual(img.shape[1], 144)  # 360 / 2.5
            # RIU2 with P = 4 has the 6 labels 0..5, published as label x 51.
            np.testing.assert_array_equal(img, expected.astype(np.uint16) * 51)
            self.assertGreater(len(np.unique(expected)), 2, "a flat label image proves little")
            compared += 1
        self.assertGreaterEqual(compared, 2, "too few outputs whose input was seen")


if __name__ == "__main__":
    rospy.init_node("omnicam_nodes_test")
    rostest.rosrun("omnicam", "omnicam_nodes", OmnicamNodesTest)
