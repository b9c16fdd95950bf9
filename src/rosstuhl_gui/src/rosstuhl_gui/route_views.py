"""Route views core: the planned route's snapshot poses, the matched snapshot, the driven path.

No rospy here.  :func:`snapshot_poses` lists the odometry pose of every
snapshot of a plan's synthetic visual memory, in the same order as the
image aligner concatenates them (it uses the aligner's own
:func:`rosstuhl_nav.image_aligner.load_synthetic_memory`), so the localizer's
hypothesis index picks the matched snapshot's pose.  Poses are in the
odometry frame of the demonstration each snapshot was recorded in.
"""
import math

import numpy as np

from rosstuhl_nav.image_aligner import load_synthetic_memory

__all__ = ["snapshot_poses", "DrivenPath", "place_positions"]


def _no_pipeline(image, info):
    return np.zeros((1, 1), np.uint8)       # only the order and the poses are needed, not the pictures


def snapshot_poses(storage, segments, places=()):
    """(N, 7) odometry poses of a plan's synthetic memory, one per snapshot in aligner order,
    and the index of each place's snapshot (as the aligner computes them).

    Parameters
    ----------
    storage : rosstuhl_nav.storage.Storage
    segments : objects with ``memory``, ``start``, ``end`` (ns) and ``reverse``
    places : list of str, the plan's places (``len(segments) + 1``) or empty

    Snapshots without odometry get NaN rows.  Raises
    rosstuhl_nav.image_aligner.PlanLoadError like the aligner does.
    """
    memory = load_synthetic_memory(storage, segments, list(places), _no_pipeline)
    return memory.poses, list(memory.place_indexes)


def place_positions(poses, place_indexes):
    """(x, y) of each place's snapshot (None where the pose is unknown)."""
    out = []
    for i in place_indexes:
        if 0 <= i < len(poses) and np.isfinite(poses[i, 0]):
            out.append((float(poses[i, 0]), float(poses[i, 1])))
        else:
            out.append(None)
    return out


class DrivenPath:
    """The odometry poses driven, thinned to one per ``spacing`` metres and at most ``limit`` poses."""

    def __init__(self, spacing=0.05, limit=20000):
        self.spacing, self.limit = spacing, limit
        self.poses = []

    def add(self, pose):
        """``pose`` = (x, y, z, qx, qy, qz, qw); returns True when it was kept."""
        if not all(math.isfinite(v) for v in pose):
            return False
        if self.poses:
            last = self.poses[-1]
            if math.hypot(pose[0] - last[0], pose[1] - last[1]) < self.spacing:
                return False
        self.poses.append(tuple(pose))
        if len(self.poses) > self.limit:
            del self.poses[: len(self.poses) - self.limit]
        return True

    def clear(self):
        self.poses = []
