"""Shared by the rostest nodes: a taught route and its re-drives in seeded synthetic worlds."""
import math
import os
import shutil
import threading
import unittest

import numpy as np
import rospy

from rosstuhl_nav import indexer, planner, synthetic
from omnicam.image_msg import to_image_msg
from rosstuhl_nav.storage import Storage

CORNERS = [(0.0, 0.0), (5.0, 0.0), (8.0, 3.0)]   # 5 m straight, then 4.2 m at 45 deg
SEED, FOREIGN_SEED = 11, 12
PLACES = ("A", "B", "C")


def lateral(poses, d):
    """Poses shifted ``d`` metres to the left of their heading."""
    out = poses.copy()
    out[:, 0] -= d * np.sin(poses[:, 2])
    out[:, 1] += d * np.cos(poses[:, 2])
    return out


def build_storage(root):
    """Teach A -> B -> C in world SEED; returns (storage, world)."""
    if os.path.isdir(root):
        shutil.rmtree(root)
    storage = Storage(root)
    poses = synthetic.route(CORNERS, step=0.1)
    world = synthetic.World(SEED, avoid=poses[:, :2])
    synthetic.write_session(storage, "taught", world, poses, {0: PLACES[0], 50: PLACES[1], len(poses) - 1: PLACES[2]})
    return storage, world


def repeat_poses():
    """A re-drive: starts 0.25 m into the route, 0.15 m to the left, yawed 6 deg, ends 0.25 m past the end."""
    corners = CORNERS[:-1] + [(CORNERS[-1][0] + 0.18, CORNERS[-1][1] + 0.18)]
    poses = synthetic.route(corners, step=0.25)[1:]
    poses = lateral(poses, 0.15)
    poses[:, 2] += math.radians(6)
    return poses


def plan_segments(storage, itinerary):
    p = planner.plan(planner.build_graph(indexer.Indexer(storage).scan()[0]), itinerary)
    return planner.segment_msgs(p.segments), p.places


class Camera:
    """Publishes rendered views with their OmniCameraInfo and the odometry of the pose."""

    def __init__(self):
        from nav_msgs.msg import Odometry
        from omnicam.msg import OmniCameraInfo
        from sensor_msgs.msg import Image
        self._classes = (Odometry, OmniCameraInfo, Image)
        self.odom = rospy.Publisher("odom", Odometry, queue_size=10)
        self.info = rospy.Publisher("sensors/omnicamera/omni_info", OmniCameraInfo, queue_size=10)
        self.image = rospy.Publisher("sensors/omnicamera/image_raw", Image, queue_size=10)
        self.model = synthetic.omni_model()

    def wait_for_subscribers(self, timeout=20.0):
        deadline = rospy.get_time() + timeout
        while self.image.get_num_connections() == 0 or self.odom.get_num_connections() == 0:
            if rospy.get_time() > deadline:
                raise AssertionError("nobody subscribed to the camera / odometry topics")
            rospy.sleep(0.05)

    def publish(self, world, pose, odom_xy=None):
        Odometry, OmniCameraInfo, Image = self._classes
        stamp = rospy.Time.now()
        odom = Odometry()
        odom.header.stamp = stamp
        odom.pose.pose.position.x, odom.pose.pose.position.y = odom_xy if odom_xy is not None else pose[:2]
        self.odom.publish(odom)
        info = OmniCameraInfo(**self.model)
        info.header.stamp = stamp
        self.info.publish(info)
        img = to_image_msg(world.omni_image(*pose), msg_class=Image)
        img.header.stamp = stamp
        self.image.publish(img)
        return stamp


class LocalizerCase(unittest.TestCase):
    """image_aligner + localizer under test: a camera, the localizer's outputs, the load service."""

    @classmethod
    def setUpClass(cls):
        from rosstuhl_nav.msg import Hypothesis, LocalizationFailure, PlacesReached
        from rosstuhl_nav.srv import LoadMemory
        cls.storage, cls.world = build_storage(rospy.get_param("~storage_root"))
        cls.prepare()
        cls.cam = Camera()
        cls.lock = threading.Condition()
        cls.hyps, cls.places, cls.failures = {}, [], []
        rospy.Subscriber("visual_navigation/localizer/hypothesis", Hypothesis, cls.on_hyp)
        rospy.Subscriber("visual_navigation/localizer/places_reached", PlacesReached, cls.on_places)
        rospy.Subscriber("visual_navigation/localizer/failure", LocalizationFailure, cls.on_failure)
        rospy.wait_for_service("visual_navigation/aligner/load", 30)
        cls.load = rospy.ServiceProxy("visual_navigation/aligner/load", LoadMemory)
        cls.cam.wait_for_subscribers()

    @classmethod
    def prepare(cls):
        """After the storage is written, before waiting for the nodes (e.g. start a node that needs it)."""

    @classmethod
    def on_hyp(cls, msg):
        with cls.lock:
            cls.hyps[msg.header.stamp] = msg
            cls.lock.notify_all()

    @classmethod
    def on_places(cls, msg):
        with cls.lock:
            cls.places.append((msg.header.stamp, list(msg.places)))

    @classmethod
    def on_failure(cls, msg):
        with cls.lock:
            cls.failures.append((rospy.Time.now(), msg))

    def load_route(self, itinerary=PLACES):
        segments, places = plan_segments(self.storage, list(itinerary))
        reply = self.load(segments=segments, places=places)
        self.assertTrue(reply.success, reply.message)
        rospy.sleep(0.5)   # the localizer resets on the latched layout
        return reply

    def drive_until_failure(self, world, poses, rate_hz=10.0):
        """Publish views of ``poses`` until the localizer reports a failure; returns (time, failure msg)."""
        rate = rospy.Rate(rate_hz)
        for pose in poses:
            self.cam.publish(world, pose)
            with self.lock:
                if self.failures:
                    break
            rate.sleep()
        with self.lock:
            self.assertEqual(len(self.failures), 1, "the failure detector did not fire")
            return self.failures[0]

    def drive(self, world, poses):
        """Publish one view per pose and wait for its hypothesis; returns them in order."""
        out = []
        for pose in poses:
            stamp = self.cam.publish(world, pose)
            with self.lock:
                self.assertTrue(self.lock.wait_for(lambda: stamp in self.hyps, timeout=5.0),
                                "no hypothesis for a view within 5 s")
                out.append(self.hyps[stamp])
        return out
