"""The simulated chair's motion: joystick -> wheel speeds -> pose and encoder ticks.

A model of what the power module does with the 0x081 joystick reading:
the deflection (int8 -100..100 per axis, angular + = left) is scaled by the
current gear's top speeds, turned into left/right wheel speeds and reached
under an acceleration limit.  The wheels roll a little differently from the
nominal (a fixed per-wheel radius error and per-step noise, seeded), and the
ground takes a little less than the wheels turn (slip, more when
accelerating), so odometry drifts from the ground truth as on a real chair.

A chair other than the one the shipped gains were tuned on (base tuning,
docs/base.md) is made with ``motor_gain`` (wheel speed per commanded speed),
``motor_time_constant`` (a first-order lag of each wheel speeding up towards
its target, on top of the acceleration limit; braking stays at
``wheel_decel``, as the power module brakes actively) and ``asymmetry`` (the left wheel's gain
``1 + asymmetry``, the right's ``1 - asymmetry`` times ``motor_gain``); their
defaults (1, 0, 0) are the chair as before, step for step.
"""
import math
import random
from dataclasses import dataclass, field
from typing import Optional, Sequence, Tuple

from rosstuhl_base.diff_drive import WheelGeometry, body_from_wheels, integrate_pose, wheels_from_body

# Top speed at full deflection per gear 1..5: 10 km/h (2.78 m/s) in gear 5.
GEAR_LINEAR = (0.56, 1.11, 1.67, 2.22, 2.78)     # [m/s]
GEAR_ANGULAR = (0.8, 1.2, 1.6, 2.0, 2.4)         # [rad/s]


@dataclass
class ChairDynamics:
    """Limits and imperfections of the simulated chair."""

    gear_linear: Sequence[float] = GEAR_LINEAR
    gear_angular: Sequence[float] = GEAR_ANGULAR
    wheel_accel: float = 1.2        # [m/s^2] per wheel when speeding up
    wheel_decel: float = 2.5        # [m/s^2] per wheel when braking
    deadband: int = 3               # joystick units around zero that mean zero
    radius_error: float = 0.01      # std of each wheel's fixed radius error (fraction)
    speed_noise: float = 0.01       # std of per-step wheel speed noise (fraction)
    slip: float = 0.01              # fraction of wheel travel lost on the ground
    accel_slip: float = 0.02        # extra slip fraction at full acceleration
    motor_gain: float = 1.0         # wheel speed reached per commanded wheel speed
    motor_time_constant: float = 0.0  # [s] first-order lag of a wheel speeding up (0: none, the accel limit only)
    asymmetry: float = 0.0          # left wheel gain x (1 + a), right x (1 - a); + = pulls to the right
    geometry: WheelGeometry = field(default_factory=WheelGeometry)

    def __post_init__(self):
        for name, low, high in (("motor_gain", 0.05, 5.0), ("motor_time_constant", 0.0, 10.0),
                                ("asymmetry", -0.5, 0.5)):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and low <= value <= high):
                raise ValueError(f"sim chair dynamics: {name} must be in [{low}, {high}], got {value!r}")

    def wheel_gains(self):
        """(left, right) wheel speed per commanded wheel speed."""
        return self.motor_gain * (1.0 + self.asymmetry), self.motor_gain * (1.0 - self.asymmetry)

    def lag_fraction(self, dt):
        """The fraction of the way to its target a wheel goes in ``dt`` before the accel limit (1: no lag)."""
        tau = self.motor_time_constant
        return 1.0 if tau == 0.0 else 1.0 - math.exp(-dt / tau)


def joystick_to_body(angular, linear, gear, dynamics):
    """Desired (linear [m/s], angular [rad/s]) for a joystick reading in gear 1..5."""
    if not 1 <= gear <= len(dynamics.gear_linear):
        return 0.0, 0.0

    def axis(value):
        value = max(-100, min(100, int(value)))
        return 0.0 if abs(value) < dynamics.deadband else value / 100.0
    return (axis(linear) * dynamics.gear_linear[gear - 1],
            axis(angular) * dynamics.gear_angular[gear - 1])


class ChairModel:
    """Integrates the chair; call :meth:`step` at a fixed small dt (e.g. 10 ms)."""

    def __init__(self, dynamics=None, seed=0):
        self.dynamics = dynamics or ChairDynamics()
        self.rng = random.Random(seed)
        d = self.dynamics
        self.radius_scale = (1.0 + self.rng.gauss(0.0, d.radius_error),
                             1.0 + self.rng.gauss(0.0, d.radius_error))
        self.wheel_speed = [0.0, 0.0]     # [m/s] nominal-radius surface speed of each wheel
        self.ticks = [0.0, 0.0]           # encoder ticks not yet reported (fractional)
        self.x = self.y = self.theta = 0.0
        self.linear = self.angular = 0.0  # ground-truth body velocity

    def step(self, dt, joystick: Optional[Tuple[int, int]], gear):
        """Advance ``dt`` s with the power module obeying ``joystick`` (angular, linear).

        ``None`` means no valid drive command: the power module brakes to a stop.
        """
        d = self.dynamics
        g = d.geometry
        linear, angular = (0.0, 0.0) if joystick is None else joystick_to_body(*joystick, gear, d)
        # x 1.0 and x 1.0 (the defaults) change no bit: the default chair drives exactly as before.
        targets = [t * k for t, k in zip(wheels_from_body(linear, angular, g.wheel_separation), d.wheel_gains())]
        lag = d.lag_fraction(dt)
        travel = [0.0, 0.0]
        accel_fraction = 0.0
        for i, target in enumerate(targets):
            speed = self.wheel_speed[i]
            speeding_up = abs(target) > abs(speed) and target * speed >= 0.0
            limit = (d.wheel_accel if speeding_up else d.wheel_decel) * dt
            # The lag is the drive's answer to more speed; braking stays the power module's own
            # (at wheel_decel), so every stop path keeps its standstill time.
            change = max(-limit, min(limit, (target - speed) * (lag if speeding_up else 1.0)))
            self.wheel_speed[i] = speed + change
            accel_fraction = max(accel_fraction, abs(change) / (d.wheel_accel * dt))
            noisy = self.wheel_speed[i] * (1.0 + self.rng.gauss(0.0, d.speed_noise))
            if self.wheel_speed[i] == 0.0:
                noisy = 0.0
            # The encoder counts wheel rotation: a wheel with a bigger radius turns
            # fewer times for the same surface travel.
            travel[i] = noisy * dt
            self.ticks[i] += travel[i] / (g.metres_per_tick * self.radius_scale[i])
        slip = d.slip + d.accel_slip * min(1.0, accel_fraction)
        ground = [t * (1.0 - slip) for t in travel]
        distance, turn = body_from_wheels(ground[0], ground[1], g.wheel_separation)
        self.x, self.y, self.theta = integrate_pose(self.x, self.y, self.theta, distance, turn)
        self.linear, self.angular = distance / dt, turn / dt

    def place(self, x, y, theta):
        """Put the chair down at a pose [m, m, rad], at rest (as if lifted there: no encoder ticks)."""
        if not all(math.isfinite(v) for v in (x, y, theta)):
            raise ValueError(f"sim chair pose must be finite, got ({x}, {y}, {theta})")
        self.x, self.y, self.theta = float(x), float(y), float(theta)
        self.wheel_speed = [0.0, 0.0]
        self.linear = self.angular = 0.0

    def take_ticks(self):
        """Whole ticks counted since the last call, (left, right), clamped to int8."""
        out = []
        for i in range(2):
            whole = int(math.floor(self.ticks[i])) if self.ticks[i] >= 0 else -int(math.floor(-self.ticks[i]))
            whole = max(-128, min(127, whole))
            self.ticks[i] -= whole
            out.append(whole)
        return tuple(out)
