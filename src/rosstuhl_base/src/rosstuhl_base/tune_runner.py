"""The base tuning's run (docs/base.md, "Tuning"): a plan driven through injected I/O, watched, fitted, compared.

:func:`tune` drives the plan of :mod:`rosstuhl_base.tune` twice through an
``io`` object, once with the running (shipped) gains and once with the gains
fitted from that first pass, and returns both passes' tracking.  It never
drives unless :class:`SafetyWatch` says the chain is sound, and it stops at
once (zero ``cmd_vel``, shipped gains back) when the watch or the speed
envelope says otherwise.  ``io`` provides (the node's ROS I/O, or a
simulation in the tests):

* ``now()`` -> monotonic s; ``sleep_until(t)`` (raises TuneAborted on shutdown);
* ``send(linear, angular)``: publish ``cmd_vel`` [m/s, rad/s];
* ``read()`` -> ((joy linear, joy angular), (measured linear, measured angular)):
  the controller's last joystick output and the last odometry;
* ``apply(gains)``: set these velocity controller params ({name: value}).

No ROS and no clock in here.
"""
import math
from dataclasses import dataclass, field

from .tune import (AXES, GAIN_NAMES, Sample, TuneError, choose_gains, fit_axis, fit_windows, ramp_rms,
                   segment_samples, step_metrics)


class TuneRefused(TuneError):
    """The chain is not fit to drive: the tune did not start."""


class TuneAborted(TuneError):
    """Something stopped the tune while it drove (a stop, a fault, the envelope, a shutdown)."""


@dataclass
class SafetyWatch:
    """Whether the tune may drive, from what the node hears (monotonic times in s passed in).

    It may while: ``global_stop`` was heard within ``stale_s`` and is False; at least one
    ``stop/<source>`` was heard, every source heard (and each of ``required``) within
    ``stale_s`` (a silent stop button is no stop button); odometry is fresh; ``xeno/status``
    says autonomous and not stopped, fresh; the velocity controller reports no fault.
    """

    stale_s: float = 0.5
    required: tuple = ()
    global_stop: tuple = None            # (value, time)
    stopping: str = ""                   # global_stop/sources: who holds the chair
    sources: dict = field(default_factory=dict)   # name -> last time heard
    odom_t: float = None
    status: tuple = None                 # (autonomous, stopped, time)
    fault: str = ""

    def on_global_stop(self, value, now):
        self.global_stop = (bool(value), now)

    def on_source(self, name, now):
        self.sources[name] = now

    def on_odom(self, now):
        self.odom_t = now

    def on_status(self, autonomous, stopped, now):
        self.status = (bool(autonomous), bool(stopped), now)

    def on_controller_status(self, text):
        self.fault = "" if text == "ok" else text

    def why_not(self, now):
        """"" when the tune may drive, else why not (one line)."""
        if self.global_stop is None:
            return "global_stop never heard: is stop_multiplexer running?"
        if now - self.global_stop[1] > self.stale_s:
            return f"global_stop is {now - self.global_stop[1]:.1f} s old: is stop_multiplexer running?"
        if self.global_stop[0]:
            return f"global stop ({self.stopping or 'a stop source'})"
        silent = sorted(s for s in set(self.sources) | set(self.required)
                        if now - self.sources.get(s, -math.inf) > self.stale_s)
        if silent:
            return f"stop source not live: {', '.join('stop/' + s for s in silent)}"
        if not self.sources:
            return "no live stop source (stop/<source>): nothing could stop the chair"
        if self.odom_t is None or now - self.odom_t > self.stale_s:
            return "odometry not fresh: is wheel_odometry running?"
        if self.status is None or now - self.status[2] > self.stale_s:
            return "xeno/status not fresh: is xeno_interface running?"
        if not self.status[0] or self.status[1]:
            return "the chair is not in autonomous mode (press the horn) or is stopped"
        if self.fault:
            return f"velocity_controller: {self.fault}"
        return ""


def envelope_limits(plan, tune_params):
    """{axis: |speed| [m/s, rad/s] beyond which the tune aborts}: envelope x the largest level + 0.05."""
    return {axis: tune_params.envelope * max(abs(s.level) for s in plan if s.axis == axis) + 0.05 for axis in AXES}


def run_plan(io, watch, plan, tune_params, log=lambda line: None):
    """Drive ``plan`` once at ``tune_params.rate``; return the Samples.  TuneAborted (after a zero command)
    as soon as the watch objects or a measured speed leaves the envelope; any other error also ends
    with a zero command."""
    limits = envelope_limits(plan, tune_params)
    samples = []
    try:
        for index, segment in enumerate(plan):
            log(f"tune: {segment.kind} {segment.axis} {segment.level:g} for {segment.duration:g} s")
            _drive_segment(io, watch, index, segment, 1.0 / tune_params.rate, limits, samples)
    finally:
        io.send(0.0, 0.0)
    return samples


def _drive_segment(io, watch, index, segment, period, limits, samples):
    start, k = io.now(), 0
    while True:
        now = io.now()
        if now - start >= segment.length:
            return
        joy, measured = io.read()
        reason = watch.why_not(now) or _outside(measured, limits)
        if reason:
            io.send(0.0, 0.0)
            raise TuneAborted(f"tune aborted: {reason}")
        ref = segment.command(now - start)
        io.send(*ref)
        samples.append(Sample(now, index, ref, tuple(joy), tuple(measured)))
        k += 1
        io.sleep_until(start + k * period)


def _outside(measured, limits):
    for axis, value in zip(AXES, measured):
        if abs(value) > limits[axis]:
            return f"measured {axis} speed {value:.2f} is beyond the envelope {limits[axis]:.2f}"
    return ""


@dataclass(frozen=True)
class Track:
    """How one segment was tracked: a step's StepMetrics, or a ramp's RMS error (``metrics`` None)."""

    segment: object
    metrics: object = None
    rms: float = math.nan


def tracking(samples, plan, tune_params, what="measured"):
    """One Track per segment of ``plan`` from ``samples`` (``what``: the Sample field judged)."""
    out = []
    for index, seg in enumerate(plan):
        part = segment_samples(samples, index)
        if not part:
            raise TuneError(f"tune: segment {index} ({seg.kind} {seg.axis}) has no samples")
        t0 = part[0].t
        times = [s.t - t0 for s in part]
        values = [s.on(seg.axis, what) for s in part]
        if seg.kind == "step":
            out.append(Track(seg, step_metrics(times, values, seg.level, seg.duration, tune_params.ss_window)))
        else:
            inside = [i for i, t in enumerate(times) if t < seg.duration]
            out.append(Track(seg, rms=ramp_rms([part[i].on(seg.axis, "ref") for i in inside],
                                               [values[i] for i in inside])))
    return out


@dataclass(frozen=True)
class TuneResult:
    shipped: dict         # {name: value} of GAIN_NAMES before
    gains: dict           # {name: value} tuned
    models: dict          # {axis: AxisModel}
    predicted: dict       # {axis: StepMetrics} of the tuned gains on the model
    before: list          # [Track] with the shipped gains
    after: list           # [Track] with the tuned gains

    def meets(self, targets):
        """Whether every step of the tuned pass meets ``targets``."""
        return all(t.metrics.meets(targets, t.segment.axis) for t in self.after if t.metrics is not None)


def tune(io, watch, plan, shipped, tune_params, bounds=None, log=lambda line: None):
    """Drive the plan with the ``shipped`` gains (a ControllerParams, the controller's running ones), fit,
    apply the tuned gains, drive the plan again; TuneResult.  TuneRefused before any motion when the
    watch objects; on TuneAborted the shipped gains are set again."""
    reason = watch.why_not(io.now())
    if reason:
        io.send(0.0, 0.0)
        raise TuneRefused(f"tune refused: {reason}")
    old = {name: getattr(shipped, name) for name in GAIN_NAMES}
    log("tune: pass 1, the running gains")
    first = run_plan(io, watch, plan, tune_params, log)
    models = {axis: fit_axis(fit_windows(first, plan, axis)) for axis in AXES}
    for axis, m in models.items():
        log(f"tune: {axis} model: gain {m.gain:.3f} per deflection, tau {m.tau:.2f} s, delay {m.delay:.2f} s, "
            f"rms {m.rms:.3f}")
    gains, predicted = choose_gains(models, shipped, tune_params, bounds)
    io.apply(gains)
    try:
        after = _tuned_passes(io, watch, plan, tune_params, log)
    except TuneError:
        io.send(0.0, 0.0)
        io.apply(old)
        raise
    return TuneResult(old, gains, models, predicted, tracking(first, plan, tune_params), after)


def _tuned_passes(io, watch, plan, tune_params, log):
    """The tuned gains' pass, driven again up to ``tune_params.retries`` times while a step misses (a bump,
    a slipping wheel, a stalled machine spoil one pass); the last pass's Tracks."""
    for attempt in range(int(tune_params.retries) + 1):
        log("tune: pass 2, the tuned gains" + (f" (again, {attempt} of {int(tune_params.retries)})" if attempt else ""))
        after = tracking(run_plan(io, watch, plan, tune_params, log), plan, tune_params)
        targets = tune_params.targets
        missed = [t for t in after if t.metrics is not None and not t.metrics.meets(targets, t.segment.axis)]
        if not missed:
            break
        log("tune: tuned gains missed on " + ", ".join(f"{t.segment.axis} {t.segment.level:g}" for t in missed))
    return after
