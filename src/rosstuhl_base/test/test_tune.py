"""Unit tests of base tuning's core (rosstuhl_base.tune, .tune_runner, .tune_cli, .profile_gains).

The runner is driven against a simulated chair made of the real VelocityController and a
first-order-plus-delay plant on a virtual clock (the ROS chain is tested in rosstuhl_sim's
tune_sim.test, on the simulated chair).
"""
import math
import os
import random
from dataclasses import replace

import pytest
import yaml

from rosstuhl_base.profile_gains import ProfileGainsError, set_base_gains, write_gains, yaml_float
from rosstuhl_base.tune import (GAIN_NAMES, AxisModel, Segment, StepMetrics, TuneError, TuneParams, build_plan,
                                choose_gains, fit_axis, plan_seconds, predict_step, simc, simulate, step_metrics)
from rosstuhl_base.tune_cli import parse_args, report_lines
from rosstuhl_base.tune_runner import SafetyWatch, TuneAborted, TuneRefused, tune
from rosstuhl_base.velocity_controller import ControllerParams, VelocityController

DT = 0.02


class PlantChair:
    """io for tune_runner: the real VelocityController on a first-order-plus-delay plant per axis.

    ``gain`` [speed per deflection], ``tau`` [s], ``delay`` [s, on the measurement] per axis
    (linear, angular); ``events``: {time: callable(watch, now)} applied once when the clock passes.
    """

    def __init__(self, gain=(0.67, 0.72), tau=(0.4, 0.4), delay=(0.1, 0.1), watch=None, events=None, seed=1):
        self.gain, self.tau = gain, tau
        self.delay_steps = [int(round(d / DT)) for d in delay]
        self.controller = VelocityController(ControllerParams())
        self.watch, self.events = watch, dict(events or {})
        self.t, self.k = 0.0, 0
        self.speed = [0.0, 0.0]
        self.history = [[0.0] * 50, [0.0] * 50]
        self.joy = (0.0, 0.0)
        self.sent, self.applied = [], []
        self.rng = random.Random(seed)

    def measured(self):
        return tuple(self.history[i][-1 - self.delay_steps[i]] for i in range(2))

    def now(self):
        return self.t

    def send(self, linear, angular):
        self.sent.append((self.t, linear, angular))
        self.controller.set_command(linear, angular, self.t)

    def read(self):
        return self.joy, self.measured()

    def apply(self, gains):
        self.applied.append(dict(gains))
        self.controller.set_params(replace(self.controller.params, **gains))

    def sleep_until(self, t):
        while self.t < t - 1e-9:
            self.k += 1
            self.t = self.k * DT
            for when in [w for w in self.events if w <= self.t]:
                self.events.pop(when)(self.watch, self.t)
            if self.watch is not None:
                feed(self.watch, self.t)
            self.controller.set_measurement(*self.measured(), self.t)
            angular, linear = self.controller.step(self.t)
            self.joy = (linear, angular)
            for i, u in enumerate(self.joy):
                a = math.exp(-DT / self.tau[i])
                self.speed[i] = a * self.speed[i] + (1 - a) * self.gain[i] * u
                self.history[i].append(self.speed[i] + self.rng.gauss(0.0, 0.002))


def feed(watch, now, stop=False):
    """Everything a sound chain says, at ``now``."""
    watch.on_global_stop(stop, now)
    watch.on_source("user_stop", now)
    watch.on_odom(now)
    watch.on_status(True, False, now)


SMALL = TuneParams(linear_levels=(0.3,), angular_levels=(0.3,), hold=3.0, rest=1.0, ramp_time=2.0)


# --- plan ---

@pytest.mark.parametrize("segment, t, value", [
    (Segment("linear", "step", 0.3, 4.0, 2.0), 0.0, 0.3), (Segment("linear", "step", 0.3, 4.0, 2.0), 3.99, 0.3),
    (Segment("linear", "step", 0.3, 4.0, 2.0), 4.0, 0.0), (Segment("linear", "step", 0.3, 4.0, 2.0), -0.1, 0.0),
    (Segment("angular", "ramp", -0.4, 2.0, 1.0), 0.5, -0.2), (Segment("angular", "ramp", -0.4, 2.0, 1.0), 1.0, -0.4),
    (Segment("angular", "ramp", -0.4, 2.0, 1.0), 1.5, -0.2), (Segment("angular", "ramp", -0.4, 2.0, 1.0), 2.5, 0.0),
])
def test_segment_values(segment, t, value):
    assert segment.value(t) == pytest.approx(value)
    command = segment.command(t)
    assert command == pytest.approx((value, 0.0) if segment.axis == "linear" else (0.0, value))


def test_the_default_plan_stays_within_limits_and_space():
    plan = build_plan(TuneParams(), 0.5, 0.5)
    assert [(s.axis, s.kind, s.level) for s in plan] == [
        ("linear", "step", 0.2), ("linear", "step", 0.4), ("linear", "ramp", 0.4),
        ("angular", "step", 0.3), ("angular", "step", -0.3), ("angular", "ramp", 0.3)]
    assert plan_seconds(plan) == pytest.approx(4 * 6 + 2 * 5)
    assert 3 * sum(s.travel() for s in plan if s.axis == "linear") == pytest.approx(9.0)   # with a retry


@pytest.mark.parametrize("params, limits, message", [
    (TuneParams(), (0.3, 0.5), r"^tune: linear level 0.4 m/s is above the controller's limit 0.3 m/s$"),
    (TuneParams(), (0.5, 0.2), r"^tune: angular level 0.3 rad/s is above"),
    (TuneParams(space=8.0), (0.5, 0.5), r"^tune: the run drives 9.0 m straight, more than the 8 m of space"),
    (TuneParams(space=5.0, retries=0), (0.5, 0.5), r"^tune: the run drives 6.0 m straight, more than the 5 m"),
    (TuneParams(linear_levels=(-0.2,)), (0.5, 0.5), r"no reverse"),
    (TuneParams(angular_levels=(0.0,)), (0.5, 0.5), r"^tune: angular levels must be non-zero"),
    (TuneParams(hold=0.0), (0.5, 0.5), r"^tune: hold must be > 0"),
    (TuneParams(ss_window=5.0), (0.5, 0.5), r"^tune: ss_window 5.0 s must be shorter than hold"),
    (TuneParams(tau_c=(0.5, 0.0)), (0.5, 0.5), r"^tune: tau_c must be a list of times > 0 s"),
    (TuneParams(retries=0.5), (0.5, 0.5), r"^tune: retries must be a whole number >= 0, got 0.5$"),
])
def test_plans_out_of_bounds_are_refused(params, limits, message):
    with pytest.raises(TuneError, match=message):
        build_plan(params, *limits)


# --- metrics ---

def first_order(level, tau, delay=0.0, final=None, seconds=4.0):
    final = level if final is None else final
    times = [k * DT for k in range(int(seconds / DT) + 1)]
    return times, [0.0 if t < delay else final * (1 - math.exp(-(t - delay) / tau)) for t in times]


def second_order(level, zeta, wn, seconds=4.0):
    times = [k * DT for k in range(int(seconds / DT) + 1)]
    wd = wn * math.sqrt(1 - zeta ** 2)
    phi = math.acos(zeta)
    return times, [level * (1 - math.exp(-zeta * wn * t) * math.sin(wd * t + phi) / math.sqrt(1 - zeta ** 2))
                   for t in times]


@pytest.mark.parametrize("response, level, rise, overshoot, ss", [
    (first_order(0.3, 0.2), 0.3, 2.197 * 0.2, 0.0, 0.0),                     # rise of a first order: tau ln 9
    (first_order(0.3, 0.2, delay=0.3), 0.3, 2.197 * 0.2, 0.0, 0.0),          # a delay moves both ends
    (first_order(-0.3, 0.5), -0.3, 2.197 * 0.5, 0.0, 0.0),                   # negative steps count the same
    (first_order(0.3, 0.2, final=0.25), 0.3, math.inf, 0.0, 0.05),           # never at 90 %: rise is "never"
    # 10 % and 90 % of 0.3 are 1/11 and 9/11 of 0.33: rise tau ln 5
    (first_order(0.3, 0.2, final=0.33), 0.3, 0.2 * math.log(5.0), 10.0, 0.03),
    (second_order(0.4, 0.5, 6.0), 0.4, None, 100 * math.exp(-math.pi * 0.5 / math.sqrt(0.75)), 0.0),
])
def test_step_metrics(response, level, rise, overshoot, ss):
    times, values = response
    m = step_metrics(times, values, level, hold=4.0, ss_window=1.0, smooth=1)
    if rise is not None:
        assert m.rise_s == pytest.approx(rise, abs=DT + 1e-9)
    assert m.overshoot_pct == pytest.approx(overshoot, abs=0.5)
    assert m.ss_error == pytest.approx(ss, abs=1e-3)


def test_a_step_recorded_short_of_its_steady_window_is_refused():
    times, values = first_order(0.3, 0.2, seconds=2.0)
    with pytest.raises(TuneError, match="ends before its steady window"):
        step_metrics(times, values, 0.3, hold=4.0, ss_window=1.0)


@pytest.mark.parametrize("metrics, meets", [
    (StepMetrics(0.9, 9.0, 0.02), True), (StepMetrics(1.1, 0.0, 0.0), False),
    (StepMetrics(math.inf, 0.0, 0.0), False), (StepMetrics(0.5, 10.5, 0.0), False),
    (StepMetrics(0.5, 0.0, 0.031), False),
])
def test_targets(metrics, meets):
    assert metrics.meets(TuneParams().targets, "linear") is meets


# --- fit and rule ---

@pytest.mark.parametrize("gain, tau, delay", [(0.67, 0.4, 0.1), (1.11, 0.08, 0.12), (0.5, 1.2, 0.0), (1.4, 0.25, 0.3)])
def test_fit_recovers_a_first_order_plus_delay_plant_under_noise(gain, tau, delay):
    rng = random.Random(3)
    windows = []
    for level in (0.3, 0.6):
        u = [level * (1 + 0.3 * math.sin(k / 9.0)) if k > 3 else 0.0 for k in range(200)]
        y = [v + rng.gauss(0, 0.005) for v in simulate(u, gain, tau, int(round(delay / DT)), DT)]
        windows.append((u, y))
    m = fit_axis(windows, DT)
    assert m.gain == pytest.approx(gain, rel=0.03)
    assert m.tau == pytest.approx(tau, rel=0.15, abs=0.03)
    assert m.delay == pytest.approx(delay, abs=DT + 1e-9)
    assert m.rms < 0.008


def test_a_chair_stronger_one_way_gets_the_feedforward_of_its_stronger_side():
    u = [0.4 if k > 3 else 0.0 for k in range(200)]
    windows = [(u, simulate(u, 0.6, 0.3, 5, DT)), ([-v for v in u], simulate([-v for v in u], 0.7, 0.3, 5, DT))]
    m = fit_axis(windows, DT)
    assert m.gain == pytest.approx(0.65, rel=0.02) and m.gain_max == pytest.approx(0.7, rel=0.01)
    gains, _ = choose_gains({"linear": m, "angular": m}, ControllerParams(), TuneParams())
    assert gains["ff_angular"] == pytest.approx(0.98 / 0.7, rel=0.01)     # never beyond the reference by itself


def test_fit_refuses_a_chair_that_never_moved_its_joystick_or_does_not_follow():
    with pytest.raises(TuneError, match="the joystick never moved"):
        fit_axis([([0.0] * 50, [0.0] * 50)], DT)
    u = [0.5] * 100
    with pytest.raises(TuneError, match="is not > 0"):
        fit_axis([(u, [-v for v in simulate(u, 1.0, 0.2, 0, DT)])], DT)


def test_simc_rule():
    model = AxisModel(gain=0.5, tau=0.4, delay=0.1, rms=0.0)
    kp, ki = simc(model, 0.2)
    assert kp == pytest.approx(0.4 / (0.5 * 0.3))
    assert ki == pytest.approx(kp / 0.4)                    # Ti = min(tau, 4 (tau_c + delay)) = tau
    kp, ki = simc(AxisModel(gain=0.5, tau=3.0, delay=0.1, rms=0.0), 0.2)
    assert ki == pytest.approx(kp / 1.2)                    # a slow plant: Ti = 4 (tau_c + delay)


@pytest.mark.parametrize("gain, tau, delay", [(0.67, 0.4, 0.1), (1.11, 0.1, 0.1), (1.4, 0.25, 0.15)])
def test_chosen_gains_meet_the_targets_on_the_model_and_stay_in_bounds(gain, tau, delay):
    models = {axis: AxisModel(gain, tau, delay, 0.0) for axis in ("linear", "angular")}
    bounds = {n: (0.0, 5.0 if n.startswith("ff") else 10.0) for n in GAIN_NAMES}
    gains, predicted = choose_gains(models, ControllerParams(), TuneParams(), bounds)
    assert set(gains) == set(GAIN_NAMES)
    assert gains["ff_linear"] == pytest.approx(0.98 / gain)
    assert gains["kd_linear"] == gains["kd_angular"] == 0.0
    assert all(bounds[n][0] <= v <= bounds[n][1] for n, v in gains.items())
    for axis, worst in predicted.items():    # the worst over the levels and the model's neighbours
        assert worst.rise_s <= 1.0 and worst.ss_error <= 0.03 and worst.overshoot_pct < 11.0, (axis, worst)
        for level in TuneParams().levels(axis):  # on the model itself: every target met
            m = predict_step(models[axis], replace(ControllerParams(), **gains), axis, level, TuneParams())
            assert m.meets(TuneParams().targets, axis), (axis, level, m)


def test_gains_are_clamped_to_the_bounds():
    models = {axis: AxisModel(0.3, 1.5, 0.05, 0.0) for axis in ("linear", "angular")}
    bounds = {n: (0.0, 2.0) for n in GAIN_NAMES}
    gains, _ = choose_gains(models, ControllerParams(), TuneParams(), bounds)
    assert max(gains.values()) <= 2.0 and gains["ff_linear"] == 2.0


# --- the runner ---

def test_tune_on_a_weak_slow_chair_meets_the_targets_the_shipped_gains_miss():
    watch = SafetyWatch()
    chair = PlantChair(watch=watch)
    feed(watch, 0.0)
    plan = build_plan(SMALL, 0.5, 0.5)
    result = tune(chair, watch, plan, ControllerParams(), SMALL)
    steps = [(b.metrics, a.metrics, b.segment.axis) for b, a in zip(result.before, result.after) if b.metrics]
    assert len(steps) == 2
    for before, after, axis in steps:
        assert not before.meets(SMALL.targets, axis), before
        assert after.meets(SMALL.targets, axis), after
    assert result.meets(SMALL.targets)
    assert result.models["linear"].gain == pytest.approx(0.67, rel=0.03)
    assert result.models["angular"].tau == pytest.approx(0.4, rel=0.2)
    assert chair.applied == [result.gains]                      # set once, between the passes
    assert chair.sent[-1][1:] == (0.0, 0.0)
    assert max(abs(v) for _, lin, ang in chair.sent for v in (lin, ang)) <= 0.3   # nothing beyond the plan
    table = report_lines(result, SMALL.targets)
    assert any(line.startswith("step linear 0.3") and "shipped" in line and line.endswith("misses") for line in table)
    assert any(line.startswith("step linear 0.3") and "tuned" in line and line.endswith("meets") for line in table)


@pytest.mark.parametrize("retries, meets", [(0, False), (1, True)])
def test_a_spoilt_tuned_pass_is_driven_again(retries, meets):
    # A bump in the first tuned pass: the linear motors give half for 1 s in the middle of its first step.
    watch = SafetyWatch()
    chair = PlantChair(watch=watch)
    params = replace(SMALL, retries=retries)
    plan = build_plan(params, 0.5, 0.5)
    bump = plan_seconds(plan) + 1.5

    def weak(_watch, _now):
        chair.gain = (0.33, 0.72)

    def back(_watch, _now):
        chair.gain = (0.67, 0.72)
    chair.events = {bump: weak, bump + 1.0: back}
    feed(watch, 0.0)
    lines = []
    result = tune(chair, watch, plan, ControllerParams(), params, log=lines.append)
    assert result.meets(params.targets) is meets
    assert sum(line.startswith("tune: pass 2") for line in lines) == 1 + retries
    assert any(line == "tune: tuned gains missed on linear 0.3" for line in lines)


def stop_at(t):
    def event(watch, now):
        watch.on_global_stop(True, now)
        watch.stopping = "user_stop"
        watch.feed_stop = True
    return {t: event}


class StoppedWatch(SafetyWatch):
    """A watch whose chain reports a global stop from the moment an event says so."""

    feed_stop = False

    def on_global_stop(self, value, now):
        super().on_global_stop(value or self.feed_stop, now)


@pytest.mark.parametrize("stop_time, restored", [(3.0, False), (plan_seconds(build_plan(SMALL, 0.5, 0.5)) + 2.0, True)])
def test_a_global_stop_aborts_at_once_and_the_running_gains_come_back(stop_time, restored):
    watch = StoppedWatch()
    chair = PlantChair(watch=watch, events=stop_at(stop_time))
    feed(watch, 0.0)
    with pytest.raises(TuneAborted, match=r"^tune aborted: global stop \(user_stop\)$"):
        tune(chair, watch, build_plan(SMALL, 0.5, 0.5), ControllerParams(), SMALL)
    last_drive = max(t for t, lin, ang in chair.sent if (lin, ang) != (0.0, 0.0))
    assert stop_time - DT <= last_drive < stop_time + DT          # no command after the tick that saw it
    assert chair.sent[-1][1:] == (0.0, 0.0)
    shipped = {n: getattr(ControllerParams(), n) for n in GAIN_NAMES}
    assert chair.applied[-1:] == ([shipped] if restored else [])


@pytest.mark.parametrize("change, reason", [
    (lambda w, now: None, ""),
    (lambda w, now: setattr(w, "global_stop", None), "global_stop never heard"),
    (lambda w, now: w.on_global_stop(False, now - 1.0), "global_stop is 1.0 s old"),
    (lambda w, now: (w.on_global_stop(True, now), setattr(w, "stopping", "emergency_button")),
     "global stop (emergency_button)"),
    (lambda w, now: w.sources.clear(), "no live stop source"),
    (lambda w, now: w.on_source("user_stop", now - 0.6), "stop source not live: stop/user_stop"),
    (lambda w, now: setattr(w, "required", ("emergency_button",)), "stop source not live: stop/emergency_button"),
    (lambda w, now: w.on_odom(now - 0.6), "odometry not fresh"),
    (lambda w, now: w.on_status(False, False, now), "not in autonomous mode"),
    (lambda w, now: w.on_status(True, True, now), "not in autonomous mode"),
    (lambda w, now: w.on_status(True, False, now - 2.0), "xeno/status not fresh"),
    (lambda w, now: w.on_controller_status("odometry disagrees"), "velocity_controller: odometry disagrees"),
])
def test_safety_watch(change, reason):
    watch = SafetyWatch()
    feed(watch, 10.0)
    change(watch, 10.0)
    assert (watch.why_not(10.0) == "") if not reason else (reason in watch.why_not(10.0))


def test_a_chain_without_live_stop_sources_is_refused_before_any_motion():
    watch = SafetyWatch()
    chair = PlantChair()
    watch.on_global_stop(False, 0.0)
    watch.on_odom(0.0)
    watch.on_status(True, False, 0.0)
    with pytest.raises(TuneRefused, match=r"^tune refused: no live stop source"):
        tune(chair, watch, build_plan(SMALL, 0.5, 0.5), ControllerParams(), SMALL)
    assert chair.sent == [(0.0, 0.0, 0.0)] and chair.applied == []


def test_leaving_the_speed_envelope_aborts():
    watch = SafetyWatch()
    chair = PlantChair(gain=(2.5, 0.72), watch=watch)     # a chair far stronger than the gains think
    feed(watch, 0.0)
    with pytest.raises(TuneAborted, match=r"measured linear speed 0\.4\d is beyond the envelope 0\.44"):
        tune(chair, watch, build_plan(SMALL, 0.5, 0.5), ControllerParams(), SMALL)


# --- writing the profile ---

PROFILE = """# a chair
can:
  transport: socketcan://can0
base:
  # gains
  max_linear: 0.5
  kp_linear: 0.6   # shipped
  ki_linear: 0.8

# the route following
navigation:
  max_linear: 0.5
"""


@pytest.mark.parametrize("text, gains, expected_lines", [
    (PROFILE, {"kp_linear": 1.25, "ff_linear": 1.5},
     ["  kp_linear: 1.25   # shipped", "  ki_linear: 0.8", "  ff_linear: 1.5", "", "# the route following"]),
    ("can:\n  transport: x://y\n", {"kp_linear": 2.0}, ["can:", "  transport: x://y", "base:", "  kp_linear: 2.0"]),
    ("base:\n    max_linear: 0.4\ngui:\n  start: true", {"ki_angular": 0.00001},
     ["base:", "    max_linear: 0.4", "    ki_angular: 0.0", "gui:"]),
])
def test_gains_go_into_the_base_section_keeping_the_rest(text, gains, expected_lines):
    new = set_base_gains(text, gains)
    lines = new.splitlines()
    for line in expected_lines:
        assert line in lines
    assert [i for i, ln in enumerate(lines) if ln in expected_lines] == sorted(
        lines.index(ln) for ln in expected_lines)                     # in that order
    old, data = yaml.safe_load(text), yaml.safe_load(new)
    assert {k: v for k, v in data.items() if k != "base"} == {k: v for k, v in old.items() if k != "base"}
    assert data["base"] == dict(old.get("base") or {}, **{k: float(yaml_float(v)) for k, v in gains.items()})


def test_the_note_is_one_comment_line_first_in_the_section():
    once = set_base_gains(PROFILE, {"kp_linear": 1.0}, note="2026-12-23")
    twice = set_base_gains(once, {"kp_linear": 2.0}, note="2026-12-24")
    lines = twice.splitlines()
    assert lines[lines.index("base:") + 1] == "  # gains tuned by rosstuhl_base tune 2026-12-24"
    assert sum("gains tuned by" in ln for ln in lines) == 1 and "  # gains" in lines
    assert yaml.safe_load(twice)["base"]["kp_linear"] == 2.0


@pytest.mark.parametrize("value, text", [(1.0, "1.0"), (0.00001, "0.0"), (1.48456, "1.4846"), (12.0, "12.0")])
def test_yaml_floats(value, text):
    assert yaml_float(value) == text and isinstance(yaml.safe_load(text), float)


def test_writing_in_place_keeps_a_backup_and_a_copy_leaves_the_profile(tmp_path):
    path = tmp_path / "chair.yaml"
    path.write_text(PROFILE)
    written, backup = write_gains(str(path), {"kp_linear": 1.5})
    assert (written, backup) == (str(path), str(path) + ".bak")
    assert open(backup).read() == PROFILE and "kp_linear: 1.5   # shipped" in path.read_text()
    out = tmp_path / "copy.yaml"
    assert write_gains(str(path), {"kp_linear": 2.5}, str(out)) == (str(out), None)
    assert "kp_linear: 1.5" in path.read_text() and "kp_linear: 2.5" in out.read_text()
    assert sorted(os.listdir(tmp_path)) == ["chair.yaml", "chair.yaml.bak", "copy.yaml"]


@pytest.mark.parametrize("text, message", [
    ("base: {kp_linear: 0.6}\n", "could not be edited in place"),
    ("- a list\n", "not a chair profile"),
    ("base: [1, 2]\n", "not a chair profile"),
    ("base:\n  kp: [\n", "not YAML"),
])
def test_profiles_the_gains_cannot_go_into_are_refused_and_left_alone(tmp_path, text, message):
    path = tmp_path / "chair.yaml"
    path.write_text(text)
    with pytest.raises(ProfileGainsError, match=f"^{path}: .*{message}"):
        write_gains(str(path), {"kp_linear": 1.0})
    assert path.read_text() == text and os.listdir(tmp_path) == ["chair.yaml"]


# --- arguments ---

def test_arguments(tmp_path):
    path = tmp_path / "chair.yaml"
    path.write_text(PROFILE)
    args = parse_args(["chair:=x", "space:=7", "linear_levels:=[0.2, 0.3]", "rise_s:=0.8", "require:=a,b",
                       "write:=false"], lambda name: str(path))
    assert (args.profile, args.write, args.require) == (str(path), False, ("a", "b"))
    assert (args.params.space, args.params.linear_levels, args.params.targets.rise_s) == (7.0, (0.2, 0.3), 0.8)
    assert parse_args([], None).profile == ""
    assert parse_args([], None).require == ()
    button = tmp_path / "button.yaml"
    button.write_text("serial:\n  emergency_button: /dev/ttyUSB2\n")
    assert parse_args([f"profile:={button}", "require:=user_stop"], None).require == ("user_stop", "emergency_button")


@pytest.mark.parametrize("argv, message", [
    (["space"], r"^tune: 'space' is not NAME:=VALUE$"),
    (["bogus:=1"], r"^tune: bogus: unknown argument \(known: chair, profile"),
    (["space:=far"], r"^tune: space: 'far' is not a number$"),
    (["space:=-1"], r"^tune: space must be > 0, got -1.0$"),
    (["linear_levels:=0.3"], r"^tune: linear_levels: '0.3' is not a list of numbers"),
    (["write:=maybe"], r"^tune: write: 'maybe' is not true or false$"),
    (["rise_s:=0"], r"^tune: targets must be > 0"),
    (["stale_s:=0"], r"^tune: stale_s: 0.0 is not > 0$"),
    (["neighbours:=[1]"], r"^tune: neighbours: unknown argument"),
    (["profile:=/nonexistent/chair.yaml"], r"^tune: /nonexistent/chair.yaml: cannot read the profile"),
])
def test_argument_mistakes_are_one_line(argv, message):
    with pytest.raises(TuneError, match=message):
        parse_args(argv, None)
