"""A PID controller with output clamping and conditional-integration anti-windup."""
import math


class Pid:
    """Discrete PID on one scalar error, output clamped to [``lower``, ``upper``].

    Anti-windup: the integral only grows while the output is not saturated in
    the direction the error pushes (conditional integration), and its own
    contribution is bounded by ``integral_limit``.

    Parameters
    ----------
    kp, ki, kd : float
        Gains (output units per error unit, per error unit-second, per error
        unit per second).
    lower, upper : float
        Output bounds.
    integral_limit : float
        Bound on the magnitude of ``ki * integral`` (output units).
    """

    def __init__(self, kp=0.0, ki=0.0, kd=0.0, lower=-1.0, upper=1.0, integral_limit=1.0):
        self.kp, self.ki, self.kd = kp, ki, kd
        self.lower, self.upper = lower, upper
        self.integral_limit = integral_limit
        self.reset()

    def reset(self):
        """Forget the integral and the last error (e.g. after a stop)."""
        self.integral = 0.0
        self.last_error = None

    def step(self, error, dt, feedforward=0.0):
        """Advance by ``dt`` seconds with ``error``; return the clamped output.

        ``feedforward`` is added before clamping, so the saturation test of
        the anti-windup sees the whole output.
        """
        if not (math.isfinite(error) and math.isfinite(dt)) or dt <= 0.0:
            raise ValueError(f"error and dt must be finite and dt > 0, got {error}, {dt}")
        derivative = 0.0 if self.last_error is None else (error - self.last_error) / dt
        self.last_error = error
        unclamped = feedforward + self.kp * error + self.ki * self.integral + self.kd * derivative
        pushing_up = error > 0.0 and unclamped >= self.upper
        pushing_down = error < 0.0 and unclamped <= self.lower
        if self.ki != 0.0 and not (pushing_up or pushing_down):
            self.integral += error * dt
            bound = self.integral_limit / abs(self.ki)
            self.integral = min(max(self.integral, -bound), bound)
        output = feedforward + self.kp * error + self.ki * self.integral + self.kd * derivative
        return min(max(output, self.lower), self.upper)
