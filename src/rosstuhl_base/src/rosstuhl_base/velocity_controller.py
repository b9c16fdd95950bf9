"""The velocity controller (dissertation 3.1.2): Twist + wheel odometry -> virtual joystick.

A joystick deflection means different accelerations on different ground and
payloads, so the chair is driven in velocity: the desired (linear, angular)
velocity is limited (speed, no reverse, acceleration ramp), then one PID per
axis with a feedforward term turns the error against the measured velocity
into a joystick deflection in [-1, 1].

Safety rules, all in :meth:`VelocityController.step`:

* a command older than ``command_timeout`` is replaced by zero velocity;
* without a measurement younger than ``odom_timeout`` the output is zero
  (the loop cannot be closed blind);
* while ``blocked`` (global stop, user mode) the output is zero and the
  integrators are reset, so motion resumes without a wound-up jerk;
* a zero command gives a zero joystick at once and resets the integrators,
  so the chair's own brake takes over instead of a PID tail;
* whatever odometry says, the joystick never exceeds the feedforward of the
  ramped reference plus ``output_margin`` (a fraction of the limit), and
  never the feedforward of the limit itself: noisy, lagging or wrong
  odometry can make the chair slower, never faster than the limit (the PID's
  push at the end of a ramp, against a measurement 0.1 s late, took the sim
  to 0.57 m/s at the 0.5 m/s limit when the margin reached above it);
* when odometry and the reference disagree by more than
  ``disagreement_linear`` / ``disagreement_angular`` for longer than
  ``disagreement_time``, the controller stops (zero output) with a
  :attr:`fault` naming the numbers, until the command goes to zero.

:class:`StatusGate` is the node's other gate: the chair obeys commands only
while ``xeno/status`` says autonomous mode and not stopped, heard within
``timeout``; otherwise the controller steps ``blocked``.

No ROS in here: times are floats in seconds.
"""
import math
from dataclasses import dataclass, fields

from rosstuhl_base.node_params import check_range
from rosstuhl_base.pid import Pid


@dataclass
class ControllerParams:
    """Limits and gains (the ROS params and dynamic_reconfigure fields of the same names)."""

    max_linear: float = 0.5          # [m/s] autonomous speed limit of the real chair
    max_angular: float = 0.5         # [rad/s]
    allow_reverse: bool = False      # the real chair was never reversed under autonomous control
    max_linear_accel: float = 1.0    # [m/s^2] ramp of the desired linear velocity
    max_angular_accel: float = 1.5   # [rad/s^2]
    command_timeout: float = 0.15    # [s] a Twist older than this counts as zero (3 periods at 20 Hz, 1.5 at 10 Hz)
    odom_timeout: float = 0.5        # [s] without odometry this young the output is zero
    # Feedforward: joystick deflection per unit of desired velocity.  The
    # defaults fit gear 2 of sim_chair (full deflection = 1.11 m/s, 1.2 rad/s).
    ff_linear: float = 0.9           # [1 / (m/s)]
    ff_angular: float = 0.83         # [1 / (rad/s)]
    kp_linear: float = 0.6
    ki_linear: float = 0.8
    kd_linear: float = 0.0
    kp_angular: float = 0.5
    ki_angular: float = 0.6
    kd_angular: float = 0.0
    integral_limit: float = 0.3      # bound of each integral term, in joystick units
    # The joystick never exceeds ff * min(|reference| + output_margin * limit, limit), whatever
    # odometry says.
    output_margin: float = 0.2       # [fraction of max_linear / max_angular]
    disagreement_linear: float = 0.25   # [m/s] |reference - measured| beyond this ...
    disagreement_angular: float = 0.3   # [rad/s]
    disagreement_time: float = 1.0      # [s] ... for this long: stop with a fault

    @classmethod
    def from_mapping(cls, mapping):
        """Take the known fields from ``mapping`` (unknown keys are ignored), checked."""
        values = {}
        for f in fields(cls):
            if f.name in mapping:
                value = mapping[f.name]
                if isinstance(value, bool) != isinstance(f.default, bool):
                    raise ValueError(f"{f.name} must be a {type(f.default).__name__}, got {value!r}")
                values[f.name] = type(f.default)(value)
        params = cls(**values)
        params.check()
        return params

    def check(self):
        """Raise ValueError on limits that make no sense."""
        for name in ("max_linear", "max_angular", "max_linear_accel", "max_angular_accel",
                     "command_timeout", "odom_timeout", "integral_limit", "disagreement_linear",
                     "disagreement_angular", "disagreement_time"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f"{name} must be finite and > 0, got {value}")
        for name in ("ff_linear", "ff_angular", "kp_linear", "ki_linear", "kd_linear",
                     "kp_angular", "ki_angular", "kd_angular", "output_margin"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"{name} must be finite and >= 0, got {value}")


class StatusGate:
    """Whether the chair obeys velocity commands, from its ``xeno/status`` (monotonic times in s).

    Open while the last status said autonomous mode enabled and not stopped
    and came at most ``timeout`` seconds ago: a silent interface (killed,
    bus down) or a chair in user mode blocks the controller, so its
    integrators do not wind up against a chair that is not listening.
    ``enabled=False`` (``~gate_on_status`` false) never blocks.
    """

    def __init__(self, timeout=1.0, enabled=True):
        if not (math.isfinite(timeout) and timeout > 0):
            raise ValueError(f"status_timeout must be > 0 s, got {timeout}")
        self.timeout, self.enabled = float(timeout), bool(enabled)
        self._open_until = -math.inf

    def on_status(self, autonomous, stopped, now):
        self._open_until = now + self.timeout if (autonomous and not stopped) else -math.inf

    def blocked(self, now):
        return self.enabled and now > self._open_until


def clamp(value, lower, upper):
    return min(max(value, lower), upper)


def ramp(current, target, max_step):
    """Move ``current`` towards ``target`` by at most ``max_step``."""
    return current + clamp(target - current, -max_step, max_step)


class VelocityController:
    """Turn desired and measured velocities into joystick deflections.

    Call :meth:`set_command` for each Twist, :meth:`set_measurement` for each
    odometry message and :meth:`step` at the output rate.
    """

    def __init__(self, params=None):
        self.params = params or ControllerParams()
        self.linear_pid = Pid()
        self.angular_pid = Pid()
        self.apply_gains()
        self.command = (0.0, 0.0)
        self.command_time = None
        self.measured = (0.0, 0.0)
        self.measured_time = None
        self.reference = (0.0, 0.0)   # the ramped, limited desired velocity
        self.last_step = None
        self.fault = ""               # why the controller stopped on its own ("": no fault)
        self.disagree_since = None    # when odometry and reference began to disagree

    def apply_gains(self):
        p = self.params
        for pid, kp, ki, kd in ((self.linear_pid, p.kp_linear, p.ki_linear, p.kd_linear),
                                (self.angular_pid, p.kp_angular, p.ki_angular, p.kd_angular)):
            pid.kp, pid.ki, pid.kd, pid.integral_limit = kp, ki, kd, p.integral_limit

    def set_params(self, params):
        """Replace limits and gains (takes effect at the next step; integrals are kept)."""
        params.check()
        self.params = params
        self.apply_gains()

    def set_command(self, linear, angular, now):
        """Desired velocity [m/s], [rad/s] received at ``now``; non-finite values are refused."""
        if not (math.isfinite(linear) and math.isfinite(angular)):
            raise ValueError(f"non-finite velocity command ({linear}, {angular})")
        self.command = (linear, angular)
        self.command_time = now

    def set_measurement(self, linear, angular, now):
        """Measured velocity [m/s], [rad/s] (wheel odometry's twist) at ``now``."""
        if not (math.isfinite(linear) and math.isfinite(angular)):
            raise ValueError(f"non-finite measured velocity ({linear}, {angular})")
        self.measured = (linear, angular)
        self.measured_time = now

    def limited_command(self, now):
        """The command after timeout and speed limits: (linear, angular)."""
        p = self.params
        if self.command_time is None or now - self.command_time > p.command_timeout:
            return 0.0, 0.0
        linear, angular = self.command
        lower = -p.max_linear if p.allow_reverse else 0.0
        return clamp(linear, lower, p.max_linear), clamp(angular, -p.max_angular, p.max_angular)

    def _zero(self, now):
        self.linear_pid.reset()
        self.angular_pid.reset()
        self.reference = (0.0, 0.0)
        self.last_step = now
        self.disagree_since = None
        return 0.0, 0.0

    def step(self, now, blocked=False):
        """Advance to ``now``; return the joystick deflections (angular, linear) in [-1, 1].

        ``blocked``: the chair will not obey (stopped, or in user mode): output
        zero and keep the integrators from winding up meanwhile.
        """
        p = self.params
        if blocked:
            return self._zero(now)
        dt = 0.0 if self.last_step is None else now - self.last_step
        target = self.limited_command(now)
        if target == (0.0, 0.0):
            self.fault = ""   # a zero command acknowledges a fault
        if self.fault:
            return self._zero(now)
        odom_fresh = self.measured_time is not None and now - self.measured_time <= p.odom_timeout
        if target == (0.0, 0.0) or not odom_fresh or dt <= 0.0:
            if target == (0.0, 0.0) or not odom_fresh:
                return self._zero(now)
            self.last_step = now
            return 0.0, 0.0
        self.last_step = now
        dt = min(dt, 0.2)  # a stalled loop must not make one giant ramp or integral step
        linear = ramp(self.reference[0], target[0], p.max_linear_accel * dt)
        angular = ramp(self.reference[1], target[1], p.max_angular_accel * dt)
        self.reference = (linear, angular)
        lower_linear = -1.0 if p.allow_reverse else 0.0
        self.linear_pid.lower = lower_linear
        if self._disagrees(now):
            return self._zero(now)
        # Bound the output by the reference's feedforward plus the margin, whatever odometry says,
        # and never beyond the limit's own feedforward (the limit is a limit on the chair's speed).
        cap_linear = p.ff_linear * min(abs(linear) + p.output_margin * p.max_linear, p.max_linear)
        cap_angular = p.ff_angular * min(abs(angular) + p.output_margin * p.max_angular, p.max_angular)
        self.linear_pid.lower = max(lower_linear, -cap_linear)
        self.linear_pid.upper = min(1.0, cap_linear)
        self.angular_pid.lower, self.angular_pid.upper = max(-1.0, -cap_angular), min(1.0, cap_angular)
        joy_linear = self.linear_pid.step(linear - self.measured[0], dt, p.ff_linear * linear)
        joy_angular = self.angular_pid.step(angular - self.measured[1], dt, p.ff_angular * angular)
        return joy_angular, joy_linear

    def _disagrees(self, now):
        """Whether odometry has disagreed with the reference for too long (sets :attr:`fault`)."""
        p = self.params
        linear_error = abs(self.reference[0] - self.measured[0])
        angular_error = abs(self.reference[1] - self.measured[1])
        if linear_error <= p.disagreement_linear and angular_error <= p.disagreement_angular:
            self.disagree_since = None
            return False
        if self.disagree_since is None:
            self.disagree_since = now
        if now - self.disagree_since <= p.disagreement_time:
            return False
        self.fault = (f"odometry disagrees with the command for {now - self.disagree_since:.1f} s: "
                      f"reference ({self.reference[0]:.2f} m/s, {self.reference[1]:.2f} rad/s), "
                      f"measured ({self.measured[0]:.2f} m/s, {self.measured[1]:.2f} rad/s); "
                      f"stopped until the command is zero")
        return True


@dataclass(frozen=True)
class VelocityControllerNodeParams:
    """The velocity_controller node's own parameters (``~<field>``); the limits and gains are
    :class:`ControllerParams` (dynamic_reconfigure, cfg/VelocityController.cfg)."""
    status_timeout: float = 1.0         # [s] without xeno/status this young the output is zero
    gate_on_status: bool = True         # false: run without xeno/status (bench tests)
    rate: float = 50.0                  # [Hz] xeno/joy publication and staleness checks

    def check(self):
        """Raise ParamError (one line naming the parameter) on a bad value; returns self."""
        check_range("status_timeout", self.status_timeout, 0.0, 60.0, low_open=True, unit="s")
        check_range("rate", self.rate, 10.0, 1000.0, unit="Hz")
        return self
