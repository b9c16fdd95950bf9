"""Route-following controller core: relative heading -> (linear, angular) velocity (3.2.3).

The heuristic of the dissertation: beyond ``rotate_threshold`` the chair
turns on the spot; below it, the linear velocity is inversely
proportional to the heading's magnitude (bounded by ``max_linear``) and
the angular velocity proportional to the heading.  Limits on
acceleration are the velocity controller's business.

That law (``law="heading"``) only keeps the chair parallel to the taught
route: a lateral offset stays, and curves push the chair outwards.  The
default ``law="converging"`` adds a steering correction towards the
route from the off-route direction Tx of the hypothesis' snapshot
(:mod:`omnicam.off_route`, dissertation 4.4; Tx > 0 = right of the
route): ``max_correction * tanh(Tx / offset_scale)`` radians are added to
the heading the chair steers by (with the sign flipped on reversed
segments, where the snapshot looks backwards).  Without a Tx (NaN) the
converging law is the heading law.

The localizer's lost detector scales the speed down while it doubts
(:meth:`RouteFollowingController.on_speed_scale`, topic
``visual_navigation/localizer/speed_scale``): linear and angular velocity
are both multiplied by the scale, so the chair keeps its curvature.
"""
import math
from dataclasses import dataclass

from omnicam.text_files import short
from rosstuhl_base.cmd_vel_gate import CommandGate

LAWS = ("converging", "heading")


@dataclass
class RouteFollowingControllerParams:
    """The controller's parameters, also the node's (``~<field>``, section ``route_following_controller``)."""

    rotate_threshold_deg: float = 30.0            # [deg] turn on the spot beyond this
    max_linear: float = 0.5                       # [m/s]
    # [deg] below this |heading|, max_linear.  10 deg, not 5: the VCA heading of rendered views
    # jitters by about +-10 deg on straights, and at 5 deg the chair crawled at 60 % of max_linear.
    full_speed_heading_deg: float = 10.0
    angular_gain: float = 1.0                     # [1/s] angular = gain * heading
    max_angular: float = 0.6                      # [rad/s]
    rotate_speed: float = 0.4                     # [rad/s] on the spot
    timeout: float = 0.5                          # [s] a hypothesis older than this stops the chair
    law: str = "converging"                       # "converging" or "heading" (the dissertation's)
    max_correction_deg: float = 20.0              # [deg] largest steering correction towards the route
    offset_scale: float = 1.0                     # Tx giving tanh(1) = 76 % of max_correction
    rate: float = 20.0                            # [Hz] of cmd_vel (velocity_controller stops after 0.2 s without)

    @property
    def rotate_threshold(self):
        return math.radians(self.rotate_threshold_deg)

    @property
    def full_speed_heading(self):
        return math.radians(self.full_speed_heading_deg)

    @property
    def max_correction(self):
        return math.radians(self.max_correction_deg)

    def check(self):
        if self.law not in LAWS:
            raise ValueError(f"controller parameter law must be one of {', '.join(LAWS)}, got {short(self.law)}")
        for name in ("rotate_threshold_deg", "max_linear", "full_speed_heading_deg", "angular_gain", "max_angular",
                     "rotate_speed", "timeout", "max_correction_deg", "offset_scale", "rate"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ValueError(f"controller parameter {name} must be a positive number, got {value!r}")
        if self.full_speed_heading_deg > self.rotate_threshold_deg:
            raise ValueError("full_speed_heading_deg must not exceed rotate_threshold_deg")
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


def correction(offset, reverse, params):
    """Steering correction [rad, + = left] towards the route for an off-route direction Tx.

    Tx > 0 means the chair is right of the route as the snapshot was taken;
    on a reversed segment the chair travels the other way, so that is its left.
    """
    if params.law != "converging" or not math.isfinite(offset):
        return 0.0
    towards = -offset if reverse else offset
    return params.max_correction * math.tanh(towards / params.offset_scale)


def velocity(heading, reverse=False, params=RouteFollowingControllerParams(), offset=math.nan):
    """(linear [m/s], angular [rad/s]) for a relative heading [rad, + = left].

    ``offset`` is the off-route direction Tx of the same snapshot (NaN: none).

    Examples
    --------
    >>> velocity(0.0)
    (0.5, 0.0)
    """
    h = steering_heading(heading, reverse)
    if abs(h) > params.rotate_threshold:
        return 0.0, math.copysign(params.rotate_speed, h)
    # The speed follows the heading error only: a correction towards the route is no reason to slow down.
    linear = params.max_linear * min(1.0, params.full_speed_heading / max(abs(h), 1e-9))
    steer = h + correction(offset, reverse, params)
    angular = max(-params.max_angular, min(params.max_angular, params.angular_gain * steer))
    return linear, angular


class RouteFollowingController:
    """Keeps the last hypothesis and says what to command at a given time.

    The node calls :meth:`on_hypothesis` per hypothesis and :meth:`command`
    at its control rate; stale, missing or failed hypotheses give (0, 0).
    """

    def __init__(self, params=None):
        self.params = (params or RouteFollowingControllerParams()).check()
        self._last = None   # (time, heading, reverse, localized, offset)
        self._scale = 1.0   # the localizer's speed scale 0..1
        self._gate = CommandGate()

    def on_speed_scale(self, scale):
        """The localizer's speed scale (0..1; anything else, NaN included, counts as 0: stop)."""
        self._scale = float(scale) if 0.0 <= scale <= 1.0 else 0.0

    def on_hypothesis(self, now, heading, reverse, localized=True, index=0, offset=math.nan):
        if index < 0 or not math.isfinite(heading):
            self._last = None
            return
        self._last = (now, heading, reverse, localized, offset)

    def reset(self):
        self._last = None
        self._scale = 1.0

    def output(self, now):
        """What to publish on ``cmd_vel`` now, or None (:class:`rosstuhl_base.cmd_vel_gate.CommandGate`:
        drive commands always, one zero when they end, then silence, so that teleop or a
        teaching driver can use ``cmd_vel`` while no route is followed)."""
        return self._gate(self.command(now))

    def command(self, now):
        if self._last is None:
            return 0.0, 0.0
        t, heading, reverse, localized, offset = self._last
        if not localized or now - t > self.params.timeout:
            return 0.0, 0.0
        linear, angular = velocity(heading, reverse, self.params, offset)
        return linear * self._scale, angular * self._scale
