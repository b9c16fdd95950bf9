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

``law="feedforward"`` is the converging law plus the taught path's own
turn rate: the memory's odometry poses (the aligner's layout) give the
curvature kappa [rad/m, + = left] of the path from the hypothesis'
snapshot ``lookahead_m`` ahead in travel order, less ``curvature_deadband``
in magnitude (odometry drift), times ``linear`` is added to the angular
velocity.  Without it the chair only turns once it
lags the snapshot: on a 2 m arc at 0.5 m/s that lag is 14 deg (the
heading error a gain of 1/s needs for 0.25 rad/s), the chair drifts to the
outside of the curve and the off-route correction pulls it back after the
curve.  The synthetic memory holds a reversed segment's snapshots in
travel order, so the same sum of yaw steps is the chair's turn there too.
Without poses (no layout, NaN rows, a snapshot at a segment's end) the
feedforward law is the converging law.  Two more rules of the feedforward
law, while the chair joins the route after a memory is loaded (until Tx
first changes side, or ``join_snapshots`` on): the correction goes up to
``join_correction_deg``, the angle it joins at (Tx saturates, so the
correction's bound is that angle), and a heading the correction holds on
purpose is no reason to slow down or to turn on the spot: the speed
follows the smaller of the heading and what the chair steers by, the
turn on the spot what it steers by.

The localizer's lost detector scales the speed down while it doubts
(:meth:`RouteFollowingController.on_speed_scale`, topic
``visual_navigation/localizer/speed_scale``): linear and angular velocity
are both multiplied by the scale, so the chair keeps its curvature.
"""
import math
from dataclasses import dataclass

import numpy as np

from omnicam.text_files import short
from rosstuhl_base.cmd_vel_gate import CommandGate

LAWS = ("converging", "heading", "feedforward")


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
    law: str = "feedforward"                      # "feedforward", "converging" or "heading" (the dissertation's)
    max_correction_deg: float = 20.0              # [deg] largest steering correction towards the route
    offset_scale: float = 1.0                     # Tx giving tanh(1) = 76 % of max_correction
    # Feedforward law, joining the route: after a memory is loaded, until Tx first changes side (the chair
    # crossed the route) or join_snapshots snapshots on, the correction goes up to join_correction_deg.
    # Tx is nearly a sign (it saturates), so max_correction is also the angle the chair joins the route
    # at: put down 0.6 m beside it, the chair drove 1.0 - 1.1 m at 20 deg before it was within 0.25 m
    # (0.9 - 1.0 m at 27 deg).
    join_correction_deg: float = 40.0
    join_snapshots: int = 6
    # [m] of taught path ahead of the hypothesis' snapshot whose mean curvature the feedforward law uses.
    # 0.5 m: the next snapshot.  1 m reached up to 1.6 m ahead where the snapshots came 0.5-1 m apart on a
    # loaded machine, and the chair cut into the next curve from the straight before it.
    lookahead_m: float = 0.5
    max_curvature: float = 2.0                    # [rad/m] bound on that curvature (a turn on the spot at teach)
    # [rad/m] taken off |curvature| (soft deadband): the taught odometry's yaw drifts by 0.03-0.08 rad/m on
    # straights and was 15-20 % off in 2 m-radius quarter turns; the VCA heading corrects the rest.
    curvature_deadband: float = 0.1
    # Feedforward law, the route's end: linear <= max(end_speed, end_gain * path left to the memory's last
    # snapshot).  The server stops the chair once settle_count hypotheses name the last snapshot: at 2.5
    # hypotheses/s and full speed the chair ran 0.55 m past the last place.
    end_gain: float = 0.5                         # [1/s]
    end_speed: float = 0.15                       # [m/s]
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

    @property
    def join_correction(self):
        return math.radians(self.join_correction_deg)

    def check(self):
        if self.law not in LAWS:
            raise ValueError(f"controller parameter law must be one of {', '.join(LAWS)}, got {short(self.law)}")
        for name in ("rotate_threshold_deg", "max_linear", "full_speed_heading_deg", "angular_gain", "max_angular",
                     "rotate_speed", "timeout", "max_correction_deg", "offset_scale", "lookahead_m", "max_curvature",
                     "end_gain", "end_speed", "rate", "join_correction_deg"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ValueError(f"controller parameter {name} must be a positive number, got {value!r}")
        d = self.curvature_deadband
        if not (isinstance(d, (int, float)) and math.isfinite(d) and d >= 0):
            raise ValueError(f"controller parameter curvature_deadband must be a number >= 0, got {d!r}")
        if self.full_speed_heading_deg > self.rotate_threshold_deg:
            raise ValueError("full_speed_heading_deg must not exceed rotate_threshold_deg")
        if self.join_correction_deg >= 90.0:
            raise ValueError(f"controller parameter join_correction_deg must be below 90, got "
                             f"{self.join_correction_deg!r} (the chair would drive away from the route)")
        n = self.join_snapshots
        if isinstance(n, bool) or not isinstance(n, int) or n < 0:
            raise ValueError(f"controller parameter join_snapshots must be an integer >= 0, got {n!r}")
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


def correction(offset, reverse, params, joining=False):
    """Steering correction [rad, + = left] towards the route for an off-route direction Tx.

    Tx > 0 means the chair is right of the route as the snapshot was taken;
    on a reversed segment the chair travels the other way, so that is its left.
    ``joining``: the chair is joining the route (:class:`JoinPhase`); the
    feedforward law then corrects by up to ``join_correction``.
    """
    if params.law not in ("converging", "feedforward") or not math.isfinite(offset):
        return 0.0
    towards = -offset if reverse else offset
    limit = params.join_correction if joining and params.law == "feedforward" else params.max_correction
    return limit * math.tanh(towards / params.offset_scale)


class JoinPhase:
    """Whether the chair is still joining the route it was given (ROS-free, no clock).

    From :meth:`start` (a memory loaded) until the off-route direction first
    changes side (the chair crossed the route) or the hypotheses have moved
    ``snapshots`` snapshots from the first one heard; :attr:`joining` says which.
    """

    def __init__(self, snapshots):
        self.snapshots = int(snapshots)
        self.joining = False
        self._first = self._side = None

    def start(self):
        self.joining, self._first, self._side = self.snapshots > 0, None, None

    def stop(self):
        self.joining = False

    def on_hypothesis(self, index, offset, reverse):
        if not self.joining:
            return
        self._first = index if self._first is None else self._first
        side = 0 if not math.isfinite(offset) or offset == 0 else math.copysign(1, -offset if reverse else offset)
        crossed = side != 0 and self._side is not None and side != self._side
        if crossed or abs(index - self._first) >= self.snapshots:
            self.joining = False
        elif side != 0:
            self._side = side


def path_yaws(poses):
    """(N, 7) odometry poses x y z qx qy qz qw -> (N, 3) x [m], y [m], yaw [rad] (NaN rows stay NaN)."""
    p = np.asarray(poses, dtype=float).reshape(-1, 7)
    qx, qy, qz, qw = p[:, 3], p[:, 4], p[:, 5], p[:, 6]
    yaw = np.arctan2(2 * (qw * qz + qx * qy), 1 - 2 * (qy * qy + qz * qz))
    return np.column_stack([p[:, 0], p[:, 1], yaw])


def path_curvature(xy_yaw, segment_starts, index, lookahead_m, max_curvature=math.inf):
    """Mean curvature [rad/m, + = left] of the taught path from snapshot ``index`` ``lookahead_m`` ahead.

    ``xy_yaw`` : (N, 3) x, y [m], yaw [rad] of the synthetic memory's snapshots in
    travel order (:func:`path_yaws`); poses of different segments may come from
    different demonstrations' frames, so the window ends at the segment's end
    (the next entry of ``segment_starts`` above ``index``).  The window ends at
    the first snapshot at least ``lookahead_m`` of path away (or the segment's
    last); the curvature is its summed wrapped yaw steps over its length,
    bounded by ``max_curvature``.  NaN where it is unknown: no snapshot ahead in
    the segment, a NaN pose in the window, an index outside the memory, or a
    window under 5 cm long (a turn on the spot).
    """
    n = len(xy_yaw)
    if not 0 <= index < n - 1:
        return math.nan
    end = min([s for s in segment_starts if s > index] + [n])
    length = turn = 0.0
    j = index
    while j + 1 < end and length < lookahead_m:
        a, b = xy_yaw[j], xy_yaw[j + 1]
        length += math.hypot(b[0] - a[0], b[1] - a[1])
        turn += wrap_angle(b[2] - a[2])
        j += 1
    if not (math.isfinite(length) and math.isfinite(turn)) or length < 0.05:
        return math.nan
    return max(-max_curvature, min(max_curvature, turn / length))


def path_left(xy_yaw, index):
    """Odometry path length [m] from snapshot ``index`` of ``xy_yaw`` ((N, 3) x y yaw, one segment: the
    segments' frames differ) to its last; NaN for an index outside, or a NaN pose on the way."""
    n = len(xy_yaw)
    if not 0 <= index < n:
        return math.nan
    rest = np.asarray(xy_yaw[index:, :2], dtype=float)
    return float(np.hypot(*np.diff(rest, axis=0).T).sum()) if len(rest) > 1 else 0.0


def end_speed_limit(left, params):
    """The feedforward law's bound on linear [m/s] with ``left`` [m] of path to the route's end (NaN or
    another law: none, max_linear)."""
    if params.law != "feedforward" or not math.isfinite(left):
        return params.max_linear
    return min(params.max_linear, max(params.end_speed, params.end_gain * left))


def feedforward_curvature(curvature, params):
    """The curvature [rad/m] the feedforward law turns by: ``curvature_deadband`` taken off its magnitude
    (0 below it); 0 for a NaN curvature or another law."""
    if params.law != "feedforward" or not math.isfinite(curvature):
        return 0.0
    return math.copysign(max(0.0, abs(curvature) - params.curvature_deadband), curvature)


def velocity(heading, reverse=False, params=RouteFollowingControllerParams(), offset=math.nan, curvature=math.nan,
             left=math.nan, joining=False):
    """(linear [m/s], angular [rad/s]) for a relative heading [rad, + = left].

    ``offset`` is the off-route direction Tx of the same snapshot (NaN: none);
    ``curvature`` the taught path's ahead in travel order (:func:`path_curvature`,
    rad/m, + = left; NaN: none) and ``left`` the path [m] to the route's end
    (:func:`path_left`; NaN: unknown), used by the feedforward law only;
    ``joining``: the chair is joining the route (:func:`correction`).

    Examples
    --------
    >>> velocity(0.0)
    (0.5, 0.0)
    """
    h = steering_heading(heading, reverse)
    joining = joining and params.law == "feedforward"
    steer = h + correction(offset, reverse, params, joining)
    # Joining the route, a heading the correction holds on purpose (the chair driving towards the route at
    # an angle) is no reason to turn on the spot or to slow down: what the chair steers by is.
    turn = steer if joining else h
    if abs(turn) > params.rotate_threshold:
        return 0.0, math.copysign(params.rotate_speed, turn)
    # The speed follows the heading error (and the route's end) only: a correction towards the route is no
    # reason to slow down.
    error = min(abs(h), abs(steer)) if joining else abs(h)
    linear = end_speed_limit(left, params) * min(1.0, params.full_speed_heading / max(error, 1e-9))
    feedforward = linear * feedforward_curvature(curvature, params)
    angular = max(-params.max_angular, min(params.max_angular, params.angular_gain * steer + feedforward))
    return linear, angular


class RouteFollowingController:
    """Keeps the last hypothesis and says what to command at a given time.

    The node calls :meth:`on_layout` per loaded memory, :meth:`on_hypothesis`
    per hypothesis and :meth:`command` at its control rate; stale, missing or
    failed hypotheses give (0, 0).
    """

    def __init__(self, params=None):
        self.params = (params or RouteFollowingControllerParams()).check()
        self._last = None   # (time, heading, reverse, localized, offset, index)
        self._scale = 1.0   # the localizer's speed scale 0..1
        self._gate = CommandGate()
        self._path = np.zeros((0, 3))   # (N, 3) x y yaw of the loaded memory's snapshots
        self._starts = []
        self._join = JoinPhase(self.params.join_snapshots)

    def on_layout(self, size, segment_starts, poses):
        """A loaded memory (aligner layout): ``size`` snapshots, (size, 7) odometry ``poses``
        (x y z qx qy qz qw; empty or of another length: no feedforward)."""
        p = np.asarray(poses, dtype=float)
        ok = size > 0 and p.size == 7 * size
        self._path = path_yaws(p) if ok else np.zeros((0, 3))
        self._starts = [int(s) for s in segment_starts]
        if size > 0:
            self._join.start()       # a new route: the chair may have been put down beside it
        else:
            self._join.stop()

    def curvature(self, index):
        """The loaded path's curvature ahead of snapshot ``index`` (:func:`path_curvature`; NaN: none)."""
        return path_curvature(self._path, self._starts, index, self.params.lookahead_m, self.params.max_curvature)

    def left(self, index):
        """Path [m] from snapshot ``index`` to the loaded memory's last, within its last segment (NaN:
        ``index`` in an earlier segment, whose poses are in another frame, or unknown)."""
        last = max([0] + self._starts)
        return path_left(self._path[last:], index - last) if index >= last else math.nan

    def on_speed_scale(self, scale):
        """The localizer's speed scale (0..1; anything else, NaN included, counts as 0: stop)."""
        self._scale = float(scale) if 0.0 <= scale <= 1.0 else 0.0

    def on_hypothesis(self, now, heading, reverse, localized=True, index=0, offset=math.nan):
        if index < 0 or not math.isfinite(heading):
            self._last = None
            return
        self._last = (now, heading, reverse, localized, offset, index)
        if localized:
            self._join.on_hypothesis(index, offset, reverse)

    @property
    def joining(self):
        """Whether the chair is still joining the route (:class:`JoinPhase`)."""
        return self._join.joining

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
        t, heading, reverse, localized, offset, index = self._last
        if not localized or now - t > self.params.timeout:
            return 0.0, 0.0
        linear, angular = velocity(heading, reverse, self.params, offset, self.curvature(index), self.left(index),
                                   self._join.joining)
        return linear * self._scale, angular * self._scale


class RouteFollowingControllerRunner:
    """The node's triggering without ROS: a command on each hypothesis, a timer for keep-alive and stale zero.

    The old node published on a ``rate`` Hz timer only, so a fresh heading
    waited 0 - 1/rate s (25 ms on average at 20 Hz) before it reached
    ``cmd_vel``.  Now :meth:`on_hypothesis` publishes at once, and
    :meth:`on_timer` (called at ``params.rate`` Hz) publishes only when
    nothing went out for a timer period: it repeats a still-fresh command
    (the velocity controller stops the chair after 0.2 s without
    ``cmd_vel``, and hypotheses may come slower than that) and sends the
    stale-command zero once the last hypothesis is older than
    ``params.timeout`` (:meth:`RouteFollowingController.output`: one zero,
    then silence).

    Parameters
    ----------
    core : RouteFollowingController
    publish : callable ((linear [m/s], angular [rad/s])) -> None
    Times ``now`` [s] are the node's clock (``rospy.get_time()``: sim time
    under ``/use_sim_time``).  Thread-safe: the node's subscriber and timer
    run on different threads.
    """

    def __init__(self, core, publish):
        import threading
        self.core, self._publish = core, publish
        self._lock = threading.Lock()
        self._last_sent = -math.inf   # [s] when a command last went out

    def _send(self, now):
        out = self.core.output(now)   # None while idle: cmd_vel is free for other drivers
        if out is not None:
            self._publish(out)
            self._last_sent = now
        return out

    def on_hypothesis(self, now, heading, reverse, localized=True, index=0, offset=math.nan):
        """A new hypothesis (arrival time ``now``): its command goes out now; returns it (or None)."""
        with self._lock:
            self.core.on_hypothesis(now, heading, reverse, localized, index, offset)
            return self._send(now)

    def on_layout(self, size, segment_starts, poses):
        """A loaded memory's layout (:meth:`RouteFollowingController.on_layout`)."""
        with self._lock:
            self.core.on_layout(size, segment_starts, poses)

    def on_speed_scale(self, scale):
        """The localizer's speed scale (:meth:`RouteFollowingController.on_speed_scale`)."""
        with self._lock:
            self.core.on_speed_scale(scale)

    def on_timer(self, now):
        """The ``rate`` Hz tick: keep-alive or the stale zero when nothing went out for a period; returns it."""
        with self._lock:
            # Slack of a tenth of a period: a tick a little early must not skip a repeat it owes.
            if now - self._last_sent < 0.9 / self.core.params.rate:
                return None
            return self._send(now)
