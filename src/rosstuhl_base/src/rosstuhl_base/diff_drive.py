"""Differential-drive kinematics: wheel odometry from tick deltas, and the inverse.

Conventions (REP 103): x forward, y left, heading theta counter-clockwise,
angular velocity positive to the left.
"""
import math
from collections import deque
from dataclasses import dataclass


@dataclass
class WheelGeometry:
    """The real chair's rear wheels (docs/base.md): radius, separation, encoder resolution."""

    wheel_radius: float = 0.175      # [m]
    wheel_separation: float = 0.564  # [m]
    ticks_per_revolution: int = 496

    def __post_init__(self):
        if not (self.wheel_radius > 0.0 and self.wheel_separation > 0.0
                and self.ticks_per_revolution > 0):
            raise ValueError(f"wheel geometry must be positive: {self}")

    @property
    def metres_per_tick(self):
        return 2.0 * math.pi * self.wheel_radius / self.ticks_per_revolution


def body_from_wheels(left, right, separation):
    """(linear, angular) from left and right wheel velocities (or distances)."""
    return 0.5 * (left + right), (right - left) / separation


def wheels_from_body(linear, angular, separation):
    """(left, right) wheel velocities from the body's (linear, angular) velocity."""
    half = 0.5 * separation * angular
    return linear - half, linear + half


def integrate_pose(x, y, theta, distance, turn):
    """Move a pose by ``distance`` along an arc that turns by ``turn`` [rad] (exact for arcs)."""
    if abs(turn) < 1e-9:
        heading = theta
        dx, dy = distance * math.cos(heading), distance * math.sin(heading)
    else:
        radius = distance / turn
        dx = radius * (math.sin(theta + turn) - math.sin(theta))
        dy = -radius * (math.cos(theta + turn) - math.cos(theta))
    return x + dx, y + dy, math.atan2(math.sin(theta + turn), math.cos(theta + turn))


class TickOdometry:
    """Pose and velocity from encoder tick deltas.

    The velocity is the distance over the last ``velocity_window`` seconds of
    packets divided by their time span: one packet's few ticks (2.2 mm each)
    are too coarse a velocity on their own.

    Parameters
    ----------
    geometry : WheelGeometry
    velocity_window : float
        [s] span of packets the velocity is averaged over.
    """

    def __init__(self, geometry=None, velocity_window=0.2):
        self.geometry = geometry or WheelGeometry()
        self.velocity_window = velocity_window
        self.x = self.y = self.theta = 0.0
        self.linear = self.angular = 0.0
        self.distance = 0.0   # total path length [m], signed
        self.history = deque()  # (time, distance, turn) per packet

    def update(self, left_ticks, right_ticks, now):
        """Apply one packet's tick deltas received at ``now`` [s]."""
        g = self.geometry
        left, right = left_ticks * g.metres_per_tick, right_ticks * g.metres_per_tick
        distance, turn = body_from_wheels(left, right, g.wheel_separation)
        self.x, self.y, self.theta = integrate_pose(self.x, self.y, self.theta, distance, turn)
        self.distance += distance
        self.history.append((now, distance, turn))
        while len(self.history) > 2 and now - self.history[1][0] >= self.velocity_window:
            self.history.popleft()
        span = now - self.history[0][0]
        if span > 0.0:
            # The oldest packet's motion happened before the span began.
            moved = sum(d for _, d, _ in list(self.history)[1:])
            turned = sum(t for _, _, t in list(self.history)[1:])
            self.linear, self.angular = moved / span, turned / span
        return self.x, self.y, self.theta

    def velocity(self, now, stale_after=0.5):
        """(linear, angular) velocity; zero once no packet came for ``stale_after`` s."""
        if not self.history or now - self.history[-1][0] > stale_after:
            return 0.0, 0.0
        return self.linear, self.angular
