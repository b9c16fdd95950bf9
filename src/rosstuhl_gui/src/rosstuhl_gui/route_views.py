"""Route views core: the loaded route's snapshot poses, the matched snapshot, the driven path.

No rospy here.  The image aligner publishes the odometry pose of every
snapshot of the loaded plan in its latched layout (MemoryLayout ``poses``,
in the order of the synthetic memory), so the localizer's hypothesis index
picks the matched snapshot's pose; :func:`layout_poses` turns them into an
array.  Nothing is planned again and no bag is read.  Poses are in the
odometry frame of the demonstration each snapshot was recorded in.
"""
import math
from dataclasses import dataclass

import numpy as np

from rosstuhl_base.node_params import check_text

__all__ = ["layout_poses", "DrivenPath", "place_positions"]


def layout_poses(poses):
    """geometry_msgs/Pose list (MemoryLayout ``poses``) -> (N, 7) float array x y z qx qy qz qw (NaN rows kept)."""
    out = np.full((len(poses), 7), np.nan)
    for k, p in enumerate(poses):
        out[k] = (p.position.x, p.position.y, p.position.z,
                  p.orientation.x, p.orientation.y, p.orientation.z, p.orientation.w)
    return out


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


@dataclass(frozen=True)
class RouteViewsNodeParams:
    """The route_views node's parameters (``~<field>``)."""
    frame_id: str = "odom"             # the frame of the paths and markers (the localizer's map frame)

    def check(self):
        """Raise ParamError (one line naming the parameter) on a bad value; returns self."""
        check_text("frame_id", self.frame_id)
        return self
