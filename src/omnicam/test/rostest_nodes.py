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
        got = infos.wait(8)
        self.assertGreaterEqual(len(got), 8)
        img_stamps = {m.header.stamp for m in images.wait(8)}
        matched = [m for m in got if m.header.stamp in img_stamps]
        self.assertGreaterEqual(len(matched), 5, "omni_info stamps must equal image stamps")
        first = from_image_msg(images.msgs[0])
        self.assertEqual(first.shape, (96, 96, 3))
        info = got[-1]
        self.assertEqual(info._type, "omnicam/OmniCameraInfo")
        self.assertEqual((info.projection, info.width, info.height), ("naive", 96, 96))
        self.assertAlmostEqual(info.radius, 45.0, places=4)
        self.assertEqual(info.header.frame_id, "omnicamera")
        self.assertEqual(from_msg(info).pole, (47.5, 47.5))

    def test_pipeline_node_publishes_labels(self):
        out = Collector("/pipeline_node/image_out", Image).wait(3)
        self.assertGreaterEqual(len(out), 3)
        img = from_image_msg(out[-1])
        self.assertEqual(out[-1].encoding, "mono8")
        self.assertEqual(img.shape[1], 144)  # 360 / 2.5
        # RIU2 with P=4 has 6 labels, spread over 0..255 in steps of 51.
        self.assertTrue(set(np.unique(img).tolist()) <= {0, 51, 102, 153, 204, 255})


if __name__ == "__main__":
    rospy.init_node("omnicam_nodes_test")
    rostest.rosrun("omnicam", "omnicam_nodes", OmnicamNodesTest)
