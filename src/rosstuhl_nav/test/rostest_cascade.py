#!/usr/bin/env python3
"""rostest: the runtime cascade (run by the image aligner) localizes a darker re-drive that its stage 0 cannot.

Ground truth is the snapshot nearest to each view's pose (the snapshots
bag's odometry is the synthetic route's true pose), never the localizer's
own claims; the aligner's raw results show that stage 0 alone rejects
every view.
"""
import math
import os
import signal
import subprocess

import numpy as np
import rospy
import rostest
import yaml

from replay_world import FOREIGN_SEED, PLACES, LocalizerCase, repeat_poses
from rosstuhl_nav import bag_io, bag_memory, synthetic
from rosstuhl_nav import storage as st

GAIN = 0.6   # a darker day: the raw SAD rises to 50-60, LBP textons stay


class Darker:
    """A world seen with less light."""

    def __init__(self, world):
        self.world = world

    def omni_image(self, x, y, yaw):
        return (self.world.omni_image(x, y, yaw).astype(np.float32) * GAIN).astype(np.uint8)


class CascadeReplay(LocalizerCase):
    @classmethod
    def prepare(cls):
        from omnicam import cli
        from rosstuhl_nav.msg import AlignerResult
        bag = cls.storage.bag_path(st.SNAPSHOTS, "taught")
        cls.cascade_file = os.path.join(cls.storage.root, "cascade.yaml")
        os.environ["ROSSTUHL_CACHE"] = os.path.join(cls.storage.root, "cache")
        # omnicam's toolbox reads folders: the bag unpacked as `memory unpack` does it.
        rc = cli.main(["evaluate", "cascade", "--memory", bag_memory.unpack_bag(bag),
                       "--stage", rospy.get_param("~stage0"), "--stage", rospy.get_param("~stage"),
                       "--margin", "1.1", "--threads", "1", "-o", cls.cascade_file])
        assert rc == 0, "omnicam evaluate cascade failed"
        cls.stages = yaml.safe_load(open(cls.cascade_file))["stages"]
        odom = sorted((m.header.stamp.to_nsec(), m.pose.pose.position.x, m.pose.pose.position.y)
                      for _, m, _ in bag_io.read_all(bag, topics=[st.ODOM_TOPIC]))
        cls.snapshot_xy = np.array([[x, y] for _, x, y in odom])
        cls.raw = {}
        cls.stage_names = set()

        def on_result(m):
            cls.raw[m.header.stamp] = min(m.idfs)
            cls.stage_names.update(m.stage_names)
        rospy.Subscriber("visual_navigation/aligner/result", AlignerResult, on_result)
        # Both nodes read ~cascade_file at start-up: the aligner runs the deeper stages, the localizer
        # takes stage 0's tau from it.
        cls.nodes = [subprocess.Popen(["rosrun", "rosstuhl_nav", f"{name}_node", f"__name:={name}", "_half_window:=3",
                                       f"_cascade_file:={cls.cascade_file}", f"_storage_root:={cls.storage.root}"]
                                      + extra, start_new_session=True)
                     for name, extra in (("image_aligner", []), ("localizer", ["_failure_time:=1.0"]))]

    @classmethod
    def tearDownClass(cls):
        for node in cls.nodes:
            os.killpg(node.pid, signal.SIGINT)
        for node in cls.nodes:
            node.wait(10)

    def test_1_the_cascade_localizes_a_darker_redrive(self):
        self.assertEqual([s["name"] for s in self.stages], ["pipeline_synthetic", "cascade_lbp_stage"])
        reply = self.load_route()
        poses = repeat_poses()
        hyps = self.drive(Darker(self.world), poses)
        truth = [int(np.argmin(np.hypot(*(self.snapshot_xy - p[:2]).T))) for p in poses]
        idx = [h.index for h in hyps]
        rospy.loginfo("hypotheses %s, ground truth %s", idx, truth)
        tau0 = self.stages[0]["tau"]
        stage0 = [self.raw[h.header.stamp] for h in hyps if h.header.stamp in self.raw]
        self.assertGreater(len(stage0), len(hyps) // 2)
        self.assertGreater(min(stage0), tau0, "stage 0 alone accepted a darker view: the test proves nothing")
        self.assertEqual(self.stage_names, {"cascade_lbp_stage"})   # the aligner compared each view in stage 1
        self.assertTrue(all(h.localized for h in hyps), [(round(h.idf, 1), h.localized) for h in hyps])
        self.assertLessEqual(max(abs(i - t) for i, t in zip(idx, truth)), 1, (idx, truth))
        self.assertEqual(idx[-1], reply.size - 1)
        self.assertTrue(all(abs(h.heading - math.radians(6)) < math.radians(25) for h in hyps),
                        [round(math.degrees(h.heading)) for h in hyps])
        rospy.sleep(0.3)
        with self.lock:
            self.assertEqual([p for s, p in self.places if s == reply.stamp][-1], list(PLACES))
            self.assertEqual(self.failures, [])

    def test_2_another_world_still_trips_the_failure_detector(self):
        reply = self.load_route()
        foreign = Darker(synthetic.World(FOREIGN_SEED))
        _, msg = self.drive_until_failure(foreign, repeat_poses()[:40])
        self.assertEqual(msg.header.stamp, reply.stamp)
        self.assertTrue(msg.reason.startswith("localization failure: "), msg.reason)


if __name__ == "__main__":
    rospy.init_node("cascade_test")
    rostest.rosrun("rosstuhl_nav", "cascade", CascadeReplay)
