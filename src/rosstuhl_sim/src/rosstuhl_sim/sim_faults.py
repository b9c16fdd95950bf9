"""Injected failures of the simulation (docs/simulation.md, "Injected failures"), without ROS.

- **Kidnap**: the chair is put down ``distance`` metres off the taught
  route, turned at random (:func:`kidnap_pose`; sent on ``sim/set_pose``,
  which moves the simulated chair but not its wheel encoders, so wheel
  odometry does not see the jump: the kidnapped robot of the literature).
- **Camera faults** (:class:`CameraFault`, topic ``sim/camera_fault`` of
  sim_camera, std_msgs/String): ``cover`` (a lens cap: every pixel black),
  ``uniform`` (a grey sheet in front of the lens), ``freeze`` (the driver
  repeats its last image with new stamps), ``none`` (the camera again).
"""
import math
import threading

import numpy as np

from .errors import SimError

FAULTS = ("none", "cover", "uniform", "freeze")
KINDS = ("kidnap", "cover", "uniform", "freeze")   # the failures a repeat can be given (sim_demo --fault)
FAULT_STOP_S = 2.0    # [s] a failure must bring the chair to a standstill within this (issue 19)


class FaultError(SimError, ValueError):
    """A camera fault that is not one of :data:`FAULTS`."""


def kidnap_pose(route_xy, x, y, distance, rng):
    """(x, y, yaw) ``distance`` metres from the nearest point of ``route_xy`` ((N, 2) [m]), beside (x, y).

    The chair is moved sideways from its nearest route point, to the side
    that stays farther from every other point of the route (tried both
    sides and, if both come closer than ``distance`` to another leg, up to
    twice as far); the yaw is drawn from ``rng`` (numpy Generator).
    Raises ValueError for a route of fewer than 2 points or ``distance`` <= 0.
    """
    route = np.asarray(route_xy, dtype=float).reshape(-1, 2)
    if len(route) < 2 or not distance > 0:
        raise ValueError(f"kidnap needs a route of >= 2 points and a distance > 0 m, got {len(route)} and {distance}")
    k = int(np.argmin(np.hypot(route[:, 0] - x, route[:, 1] - y)))
    a, b = route[max(0, k - 1)], route[min(len(route) - 1, k + 1)]
    t = (b - a) / max(np.hypot(*(b - a)), 1e-9)
    normal = np.array([-t[1], t[0]])
    best = None
    for scale in (1.0, 1.5, 2.0):
        for side in (1.0, -1.0):
            p = route[k] + side * scale * distance * normal
            clearance = float(np.min(np.hypot(route[:, 0] - p[0], route[:, 1] - p[1])))
            if best is None or clearance > best[0]:
                best = (clearance, p)
        if best[0] >= distance - 1e-6:
            break
    yaw = float(rng.uniform(-math.pi, math.pi))
    return float(best[1][0]), float(best[1][1]), yaw


def route_distance(route_xy, x, y):
    """Distance [m] from (x, y) to the nearest point of ``route_xy`` ((N, 2))."""
    route = np.asarray(route_xy, dtype=float).reshape(-1, 2)
    return float(np.min(np.hypot(route[:, 0] - x, route[:, 1] - y)))


class CameraFault:
    """What the simulated camera's driver makes of each rendered image; thread-safe, no clock."""

    def __init__(self):
        self._lock = threading.Lock()
        self.mode = "none"
        self._frozen = None

    def set(self, mode):
        """Switch to ``mode`` (one of :data:`FAULTS`, surrounding blanks ignored); raises FaultError."""
        mode = str(mode).strip()
        if mode not in FAULTS:
            raise FaultError(f"sim/camera_fault: {mode[:40]!r} is not one of {', '.join(FAULTS)}")
        with self._lock:
            self.mode, self._frozen = mode, None

    def apply(self, image):
        """The image the driver publishes for a rendered ``image`` ((H, W, 3) uint8)."""
        with self._lock:
            if self.mode == "cover":
                return np.zeros_like(image)
            if self.mode == "uniform":
                return np.full_like(image, 128)
            if self.mode == "freeze":
                if self._frozen is None:
                    self._frozen = image.copy()
                return self._frozen
            return image
