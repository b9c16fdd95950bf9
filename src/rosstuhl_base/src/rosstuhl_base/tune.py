"""Base tuning (docs/base.md, "Tuning"): the plan, the fit and the gains of the velocity controller, no ROS.

The chair is tuned the way it is driven: through ``cmd_vel``, the velocity
controller (whose joystick caps stay in force), xeno_interface and the stop
multiplexer; nothing here talks to the chair (:mod:`rosstuhl_base.tune_runner`
runs a plan through injected I/O).  The pieces:

* **plan** (:func:`build_plan`): per axis, bounded steps (``hold`` s at each
  level, then ``rest`` s of zero command) and one triangular ramp, every level
  within the controller's limits and the straight travel within ``space`` m;
* **fit** (:func:`fit_axis`): a first-order-plus-delay model per axis from
  the recorded joystick deflection ``u`` (the controller's own output,
  ``xeno/joy``) to the measured speed ``y`` (wheel odometry):
  ``tau * dy/dt = gain * u(t - delay) - y``, the gain in m/s (rad/s) per unit
  deflection.  Closed-loop data serve, since ``u`` is measured, not assumed;
* **gains** (:func:`choose_gains`): feedforward ``ff = ff_fraction / gain`` (the
  gain of the strongest step)
  and PI by the SIMC rule (Skogestad 2003) ``kp = tau / (gain * (tau_c + delay))``,
  ``ki = kp / min(tau, 4 * (tau_c + delay))``, ``kd = 0`` (a first-order plant
  needs none); ``tau_c`` is the slowest candidate whose steps, predicted by the
  real :class:`~rosstuhl_base.velocity_controller.VelocityController` on the
  fitted model and on a few neighbours of it, meet the targets with margin;
* **metrics** (:func:`step_metrics`): 10-90 % rise time against the
  commanded level, overshoot in % of it, steady-state error over the last
  ``ss_window`` s of the hold.

Units: m/s and rad/s, joystick deflection in [-1, 1], times in s.
"""
import math
from dataclasses import dataclass, replace

from .errors import RosstuhlBaseError
from .velocity_controller import VelocityController

AXES = ("linear", "angular")
#: The gains a tune writes (velocity_controller params and profile ``base:`` keys).
GAIN_NAMES = tuple(f"{g}_{a}" for a in AXES for g in ("ff", "kp", "ki", "kd"))


class TuneError(RosstuhlBaseError, ValueError):
    """A plan or recording that cannot be used; one line saying what and what to change."""


@dataclass(frozen=True)
class Targets:
    """What a tuned axis must achieve on a step (issue 18.4's figures)."""

    rise_s: float = 1.0              # [s] 10-90 % rise time, at most
    overshoot_pct: float = 10.0      # [%] of the commanded level, at most
    ss_linear: float = 0.03          # [m/s] steady-state error, at most
    ss_angular: float = 0.05         # [rad/s]

    def ss(self, axis):
        return self.ss_linear if axis == "linear" else self.ss_angular


@dataclass(frozen=True)
class TuneParams:
    """The experiment and the rule; ``check()`` raises TuneError."""

    linear_levels: tuple = (0.2, 0.4)    # [m/s] step heights (forward only: the chair never reverses)
    angular_levels: tuple = (0.3, -0.3)  # [rad/s] turning on the spot, left then right
    hold: float = 4.0                    # [s] each step's duration
    rest: float = 2.0                    # [s] zero command after each segment (the chair stops)
    ramp_time: float = 3.0               # [s] each ramp, up to the axis' largest level and down again
    space: float = 10.0                  # [m] straight travel the whole run (2 + retries passes) may use
    rate: float = 50.0                   # [Hz] command and recording rate
    ss_window: float = 1.0               # [s] end of the hold the steady-state error is averaged over
    envelope: float = 1.3                # abort when |measured| > envelope * largest level + 0.05
    retries: float = 1                   # a tuned pass that misses is driven again this often (whole number)
    ff_fraction: float = 0.98            # ff = this / gain: a fit 2 % high cannot lift the speed cap
    tau_c: tuple = (3.0, 2.0, 1.5, 1.0, 0.7, 0.5, 0.4, 0.3, 0.25, 0.2, 0.15, 0.1)   # [s] candidates, slow first
    margin: float = 0.7                  # a candidate's predicted figures must be within this x the targets
    # ... on the fitted model and on these neighbours of it, (gain x, tau x, delay + s): a fit a little off,
    # or a loaded machine's later odometry, must not turn a prediction that meets into a run that misses.
    neighbours: tuple = ((1.0, 1.0, 0.0), (1.0, 1.0, 0.04), (1.04, 0.85, 0.0))
    targets: Targets = Targets()

    def check(self):
        for name in ("hold", "rest", "ramp_time", "space", "rate", "ss_window", "envelope", "ff_fraction",
                     "margin"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and value > 0 and not math.isnan(value)):
                raise TuneError(f"tune: {name} must be > 0, got {value!r}")
        if self.ss_window >= self.hold:
            raise TuneError(f"tune: ss_window {self.ss_window} s must be shorter than hold {self.hold} s")
        if not self.linear_levels or any(not (v > 0) for v in self.linear_levels):
            raise TuneError(f"tune: linear levels must be > 0 m/s (no reverse), got {list(self.linear_levels)}")
        if not self.angular_levels or any(not (v != 0 and math.isfinite(v)) for v in self.angular_levels):
            raise TuneError(f"tune: angular levels must be non-zero rad/s, got {list(self.angular_levels)}")
        if not (isinstance(self.retries, (int, float)) and self.retries >= 0 and float(self.retries).is_integer()):
            raise TuneError(f"tune: retries must be a whole number >= 0, got {self.retries!r}")
        if not self.tau_c or any(not (v > 0 and math.isfinite(v)) for v in self.tau_c):
            raise TuneError(f"tune: tau_c must be a list of times > 0 s, got {list(self.tau_c)}")
        return self

    def levels(self, axis):
        return tuple(self.linear_levels if axis == "linear" else self.angular_levels)


@dataclass(frozen=True)
class Segment:
    """One piece of a plan on one axis: a step held ``duration`` s, or a ramp up and down over it."""

    axis: str        # "linear" or "angular"
    kind: str        # "step" or "ramp"
    level: float     # [m/s] or [rad/s]: the step's height, the ramp's top
    duration: float  # [s] of non-zero command
    rest: float      # [s] of zero command after it

    def value(self, t):
        """The commanded speed on the axis ``t`` s after the segment began."""
        if not 0.0 <= t < self.duration:
            return 0.0
        if self.kind == "step":
            return self.level
        half = 0.5 * self.duration
        return self.level * (t / half if t < half else (self.duration - t) / half)

    def command(self, t):
        """(linear, angular) of ``cmd_vel`` at ``t``."""
        v = self.value(t)
        return (v, 0.0) if self.axis == "linear" else (0.0, v)

    @property
    def length(self):
        return self.duration + self.rest

    def travel(self):
        """Distance [m] (linear) or turn [rad] (angular, signed) while commanded."""
        return self.level * self.duration * (1.0 if self.kind == "step" else 0.5)


def build_plan(params, max_linear, max_angular):
    """The segments of one pass (steps then a ramp, linear then angular); TuneError if out of bounds.

    ``max_linear`` [m/s] and ``max_angular`` [rad/s] are the velocity controller's limits: no
    level may exceed them (the controller would clip it and the fit would see a different step).
    The straight travel of every pass (before, after and its retries) must fit in ``params.space``.
    """
    params.check()
    plan = []
    for axis, limit, unit in (("linear", max_linear, "m/s"), ("angular", max_angular, "rad/s")):
        levels = params.levels(axis)
        top = max(levels, key=abs)
        if abs(top) > limit:
            raise TuneError(f"tune: {axis} level {top} {unit} is above the controller's limit {limit} {unit}")
        plan += [Segment(axis, "step", v, params.hold, params.rest) for v in levels]
        plan.append(Segment(axis, "ramp", top, params.ramp_time, params.rest))
    straight = (2 + int(params.retries)) * sum(s.travel() for s in plan if s.axis == "linear")
    if straight > params.space:
        raise TuneError(f"tune: the run drives {straight:.1f} m straight, more than the {params.space:g} m of "
                        f"space: lower the hold, the ramp time, the linear levels or the retries (or give more space)")
    return plan


def plan_seconds(plan):
    return sum(s.length for s in plan)


@dataclass(frozen=True)
class Sample:
    """One recorded tick: time [s], the segment's index, and per axis the reference, the joystick, the
    measured speed."""

    t: float
    segment: int
    ref: tuple       # (linear, angular) commanded
    joy: tuple       # (linear, angular) deflection the controller sent
    measured: tuple  # (linear, angular) odometry

    def on(self, axis, what):
        return getattr(self, what)[AXES.index(axis)]


def segment_samples(samples, index):
    """The samples of segment ``index``."""
    return [s for s in samples if s.segment == index]


@dataclass(frozen=True)
class StepMetrics:
    """How one step was tracked: rise [s] (inf: never reached 90 %), overshoot [%], steady-state error."""

    rise_s: float
    overshoot_pct: float
    ss_error: float

    def meets(self, targets, axis, scale=1.0):
        return (self.rise_s <= scale * targets.rise_s and self.overshoot_pct <= scale * targets.overshoot_pct
                and self.ss_error <= scale * targets.ss(axis))


def _smoothed(values, n):
    """Centred moving mean over ``n`` values (n odd), shorter at the ends."""
    half = n // 2
    return [sum(values[max(0, i - half):i + half + 1]) / len(values[max(0, i - half):i + half + 1])
            for i in range(len(values))]


def step_metrics(times, values, level, hold, ss_window, smooth=5):
    """Metrics of a step of height ``level`` that began at time 0 and was held ``hold`` s.

    ``times`` [s] since the step, ``values`` the measured speed on its axis (same length).  The
    overshoot is read from a ``smooth``-sample moving mean, so single noisy samples do not count.
    """
    if not times or len(times) != len(values) or level == 0:
        raise TuneError(f"tune: a step needs samples and a non-zero level, got {len(times)} samples, level {level}")
    sign, r = math.copysign(1.0, level), abs(level)
    pairs = [(t, sign * v) for t, v in zip(times, values) if 0.0 <= t <= hold]
    if not pairs or pairs[-1][0] < hold - ss_window:
        raise TuneError(f"tune: the step's record ends before its steady window ({len(pairs)} samples in the hold)")
    t10 = next((t for t, v in pairs if v >= 0.1 * r), math.inf)
    t90 = next((t for t, v in pairs if v >= 0.9 * r), math.inf)
    peak = max(_smoothed([v for _, v in pairs], smooth))
    steady = [v for t, v in pairs if t >= hold - ss_window]
    return StepMetrics(rise_s=t90 - t10 if math.isfinite(t90) else math.inf,
                       overshoot_pct=max(0.0, 100.0 * (peak - r) / r),
                       ss_error=abs(sum(steady) / len(steady) - r))


def ramp_rms(values_ref, values):
    """RMS tracking error [m/s or rad/s] of a ramp."""
    if not values:
        raise TuneError("tune: a ramp without samples")
    return math.sqrt(sum((a - b) ** 2 for a, b in zip(values_ref, values)) / len(values))


@dataclass(frozen=True)
class AxisModel:
    """First order plus delay, joystick deflection -> speed: gain [m/s or rad/s per deflection], tau and delay [s],
    rms [m/s or rad/s] of the fit; ``gain_max`` the largest gain of a single step (a chair can be stronger in
    one direction, or at one speed, than the fit over all steps says)."""

    gain: float
    tau: float
    delay: float
    rms: float
    gain_max: float = 0.0

    @property
    def strongest(self):
        return max(self.gain, self.gain_max)


def resample(times, values, dt):
    """``values`` held from each time until the next (zero-order hold), on a grid of step ``dt`` from times[0]."""
    out, j = [], 0
    n = int(math.floor((times[-1] - times[0]) / dt)) + 1
    for k in range(n):
        t = times[0] + k * dt
        while j + 1 < len(times) and times[j + 1] <= t + 1e-9:
            j += 1
        out.append(values[j])
    return out


def simulate(u, gain, tau, delay_steps, dt):
    """The model's response to ``u`` (one value per ``dt``) from rest."""
    a = math.exp(-dt / tau)
    y, out = 0.0, []
    for k in range(len(u)):
        out.append(y)
        y = a * y + (1.0 - a) * gain * (u[k - delay_steps] if k >= delay_steps else 0.0)
    return out


TAU_GRID = tuple(0.03 * 1.12 ** i for i in range(40))   # 0.03 .. 2.5 s


def fit_axis(windows, dt=0.02, max_delay=0.4):
    """Fit an AxisModel to ``windows``: [(u, y), ...] on a grid of ``dt`` s, each from rest.

    Output error, not equation error: each (tau, delay) of a grid is simulated from ``u`` and the
    gain is the least-squares one of that simulation, so odometry noise does not bias tau.
    """
    best = None
    for steps in range(int(round(max_delay / dt)) + 1):
        for tau in TAU_GRID:
            sims = [simulate(u, 1.0, tau, steps, dt) for u, _ in windows]
            zz = sum(z * z for sim in sims for z in sim)
            if zz <= 0.0:
                raise TuneError("tune: the joystick never moved: nothing to fit (is the chair obeying?)")
            zy = sum(z * v for sim, (_, y) in zip(sims, windows) for z, v in zip(sim, y))
            gain = zy / zz
            sse = sum((v - gain * z) ** 2 for sim, (_, y) in zip(sims, windows) for z, v in zip(sim, y))
            if best is None or sse < best[0]:
                best = (sse, gain, tau, steps * dt)
    sse, gain, tau, delay = best
    n = sum(len(y) for _, y in windows)
    if not gain > 0.0:
        raise TuneError(f"tune: fitted gain {gain:.3f} is not > 0: the chair does not follow the joystick")
    each = []
    for u, y in windows:     # each step's own gain, with the common tau and delay
        z = simulate(u, 1.0, tau, int(round(delay / dt)), dt)
        zz = sum(v * v for v in z)
        if zz > 0.0:
            each.append(sum(a * b for a, b in zip(z, y)) / zz)
    return AxisModel(gain=gain, tau=tau, delay=delay, rms=math.sqrt(sse / n), gain_max=max(each, default=gain))


def fit_windows(samples, plan, axis, dt=0.02):
    """(u, y) windows of every step on ``axis``: from its start to the end of its hold, resampled at ``dt``."""
    windows = []
    for index, seg in enumerate(plan):
        part = segment_samples(samples, index)
        if seg.axis != axis or seg.kind != "step" or len(part) < 2:
            continue
        part = [s for s in part if s.t - part[0].t <= seg.duration]
        times = [s.t for s in part]
        windows.append((resample(times, [s.on(axis, "joy") for s in part], dt),
                        resample(times, [s.on(axis, "measured") for s in part], dt)))
    if not windows:
        raise TuneError(f"tune: no {axis} step recorded")
    return windows


def simc(model, tau_c):
    """SIMC PI gains (kp, ki) in joystick units per (m/s) for ``model`` and closed-loop time ``tau_c``."""
    kp = model.tau / (model.gain * (tau_c + model.delay))
    return kp, kp / min(model.tau, 4.0 * (tau_c + model.delay))


def predict_step(model, params, axis, level, tune, dt=0.02):
    """StepMetrics of a step of ``level`` predicted with the real VelocityController (``params``, a
    ControllerParams) driving ``model`` (measured = the model's output, delayed as fitted)."""
    controller = VelocityController(params)
    a = math.exp(-dt / model.tau)
    steps = int(round(model.delay / dt))
    joys, y, times, values = [0.0] * (steps + 1), 0.0, [], []
    for k in range(int(round(tune.hold / dt)) + 1):
        t = k * dt
        controller.set_command(*((level, 0.0) if axis == "linear" else (0.0, level)), t)
        controller.set_measurement(*((y, 0.0) if axis == "linear" else (0.0, y)), t)
        angular, linear = controller.step(t)
        joys.append(linear if axis == "linear" else angular)
        times.append(t)
        values.append(y)
        y = a * y + (1.0 - a) * model.gain * joys[-1 - steps]
    return step_metrics(times, values, level, tune.hold, tune.ss_window, smooth=1)


def clamp_to(name, value, bounds):
    low, high = bounds.get(name, (-math.inf, math.inf))
    return min(max(value, low), high)


def axis_gains(model, shipped, axis, tune, bounds):
    """{ff_, kp_, ki_, kd_ + axis: value} and the predicted StepMetrics (the worst of the axis' levels on the
    model and its neighbours), for the slowest tau_c that meets the targets with ``tune.margin`` (else the
    candidate predicted best)."""
    scored = []
    for tau_c in tune.tau_c:
        kp, ki = simc(model, tau_c)
        # The feedforward of the strongest step: in no direction does it drive beyond the reference by itself.
        gains = {f"ff_{axis}": tune.ff_fraction / model.strongest, f"kp_{axis}": kp, f"ki_{axis}": ki,
                 f"kd_{axis}": 0.0}
        gains = {k: clamp_to(k, v, bounds) for k, v in gains.items()}
        tuned = replace(shipped, **gains)
        plants = [AxisModel(k * g, model.tau * t, model.delay + d, model.rms)
                  for k in sorted({model.gain, model.strongest}) for g, t, d in tune.neighbours]
        steps = [predict_step(plant, tuned, axis, level, tune) for plant in plants for level in tune.levels(axis)]
        predicted = StepMetrics(max(p.rise_s for p in steps), max(p.overshoot_pct for p in steps),
                                max(p.ss_error for p in steps))
        if predicted.meets(tune.targets, axis, tune.margin):
            return gains, predicted
        scored.append((predicted.meets(tune.targets, axis), -predicted.overshoot_pct, -predicted.rise_s,
                       gains, predicted))
    best = max(scored, key=lambda s: s[:3])
    return best[3], best[4]


def choose_gains(models, shipped, tune, bounds=None):
    """The tuned gains of both axes: ({name: value} over GAIN_NAMES, {axis: predicted StepMetrics}).

    ``models``: {axis: AxisModel}; ``shipped``: the running ControllerParams (limits kept);
    ``bounds``: {name: (low, high)}, the controller's dynamic_reconfigure bounds (values are clamped).
    """
    gains, predicted = {}, {}
    for axis in AXES:
        g, p = axis_gains(models[axis], shipped, axis, tune, bounds or {})
        gains.update(g)
        predicted[axis] = p
    return gains, predicted
