"""Route-following controller core: relative heading -> (linear, angular) velocity (3.2.3).

The heuristic of the dissertation: beyond ``rotate_threshold`` the chair
turns on the spot; below it, the linear velocity is inversely
proportional to the heading's magnitude (bounded by ``max_linear``) and
the angular velocity proportional to the heading.  Limits on
acceleration are the velocity controller's business.
"""
import math
from dataclasses import dataclass


@dataclass
class ControllerParams:
    rotate_threshold: float = math.radians(30.0)  # [rad] turn on the spot beyond this
    max_linear: float = 0.5                       # [m/s]
    full_speed_heading: float = math.radians(5.0) # [rad] below this |heading|, max_linear
    angular_gain: float = 1.0                     # [1/s] angular = gain * heading
    max_angular: float = 0.6                      # [rad/s]
    rotate_speed: float = 0.4                     # [rad/s] on the spot
    timeout: float = 0.5                          # [s] a hypothesis older than this stops the chair

    def check(self):
        for name in ("rotate_threshold", "max_linear", "full_speed_heading", "max_angular", "rotate_speed",
                     "timeout"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ValueError(f"controller parameter {name} must be a positive number, got {value!r}")
        if self.full_speed_heading > self.rotate_threshold:
            raise ValueError("full_speed_heading must not exceed rotate_threshold")
        return self


def wrap_angle(a):
    """Angle in (-pi, pi]."""
    a = math.fmod(a + math.pi, 2 * math.pi)
    if a <= 0:
        a += 2 * math.pi
    return a - math.pi


def steering_heading(heading, reverse):
    """The heading to steer by: on a reversed segment the snapshot looks backwards, so add pi."""
    return wrap_angle(heading + math.pi) if reverse else wrap_angle(heading)


def velocity(heading, reverse=False, params=ControllerParams()):
    """(linear [m/s], angular [rad/s]) for a relative heading [rad, + = left].

    Examples
    --------
    >>> velocity(0.0)
    (0.5, 0.0)
    """
    h = steering_heading(heading, reverse)
    if abs(h) > params.rotate_threshold:
        return 0.0, math.copysign(params.rotate_speed, h)
    linear = params.max_linear * min(1.0, params.full_speed_heading / max(abs(h), 1e-9))
    angular = max(-params.max_angular, min(params.max_angular, params.angular_gain * h))
    return linear, angular


class Controller:
    """Keeps the last hypothesis and says what to command at a given time.

    The node calls :meth:`on_hypothesis` per hypothesis and :meth:`command`
    at its control rate; stale, missing or failed hypotheses give (0, 0).
    """

    def __init__(self, params=None):
        self.params = (params or ControllerParams()).check()
        self._last = None   # (time, heading, reverse, localized)

    def on_hypothesis(self, now, heading, reverse, localized=True, index=0):
        if index < 0 or not math.isfinite(heading):
            self._last = None
            return
        self._last = (now, heading, reverse, localized)

    def reset(self):
        self._last = None

    def command(self, now):
        if self._last is None:
            return 0.0, 0.0
        t, heading, reverse, localized = self._last
        if not localized or now - t > self.params.timeout:
            return 0.0, 0.0
        return velocity(heading, reverse, self.params)
