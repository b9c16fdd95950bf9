#!/usr/bin/env python3
"""rostest: `camera` with ~source video on an MJPEG HTTP stream: frames with arrival-time stamps,
a camera that drops the connection is reopened, a bad URL stops the node with the reason."""
import os
import socket
import subprocess
import sys
import time
import unittest

import rospy
import rostest
from sensor_msgs.msg import Image

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from mjpeg_server import HEIGHT, WIDTH, MjpegServer  # noqa: E402
from omnicam.image_msg import from_image_msg  # noqa: E402


def camera(url, ns, **params):
    args = ["rosrun", "omnicam", "camera_node", f"__ns:={ns}", "_source:=video", f"_path:={url}"]
    args += [f"_{k}:={v}" for k, v in params.items()]
    return subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


class StreamCameraTest(unittest.TestCase):
    def test_frames_stamps_and_reconnect(self):
        received = []
        rospy.Subscriber("netcam/image_raw", Image, lambda m: received.append((rospy.Time.now(), m)), queue_size=50)
        # 10 frames per connection, 24 in all: grey level 10 k identifies frame k.
        with MjpegServer(frames_per_connection=10, period=0.05, clock=rospy.Time.now) as server:
            proc = camera(server.url, "netcam", reconnect_s=0.2)
            try:
                end = time.monotonic() + 30.0
                while len(received) < 24 and time.monotonic() < end and proc.poll() is None:
                    time.sleep(0.05)
            finally:
                proc.terminate()
                out = proc.communicate(timeout=10)[0]
        self.assertGreaterEqual(len(received), 24, out)
        self.assertGreaterEqual(server.connections, 3, "the camera reopened the stream twice")
        stamps = []
        for arrived, msg in received[:24]:
            img = from_image_msg(msg)
            self.assertEqual(img.shape[:2], (HEIGHT, WIDTH))
            k = int(round(float(img[:30].mean()) / 10.0))
            # Stamped on arrival: after the frame left the server, before it reached us.
            self.assertGreaterEqual(msg.header.stamp, server.sent[k], f"frame {k}")
            self.assertLessEqual(msg.header.stamp, arrived, f"frame {k}")
            self.assertEqual(msg.header.frame_id, "omnicamera")
            stamps.append(msg.header.stamp)
        self.assertEqual(stamps, sorted(stamps))
        self.assertIn("reconnected", out)

    def test_bad_url_stops_the_node_with_the_reason(self):
        with socket.socket() as s:
            s.bind(("127.0.0.1", 0))
            port = s.getsockname()[1]
        proc = camera(f"http://127.0.0.1:{port}/stream.mjpg", "badcam")
        out = proc.communicate(timeout=20)[0]
        self.assertEqual(proc.returncode, 1, out)
        self.assertIn(f"cannot connect to 127.0.0.1:{port} (Connection refused)", out)


if __name__ == "__main__":
    rospy.init_node("stream_camera_test")
    rostest.rosrun("omnicam", "stream_camera", StreamCameraTest)
