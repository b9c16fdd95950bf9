"""Unit tests of the PID and the velocity controller (rosstuhl_base.pid, .velocity_controller)."""
import math

import pytest

from rosstuhl_base.pid import Pid
from rosstuhl_base.velocity_controller import ControllerParams, StatusGate, VelocityController

DT = 0.05


class FirstOrderChair:
    """A plant: velocity follows ``gain * joystick`` with time constant ``tau``, plus a bias."""

    def __init__(self, gain=(1.2, 1.1), tau=0.3, bias=(0.0, 0.0)):
        self.gain, self.tau, self.bias = gain, tau, bias
        self.velocity = [0.0, 0.0]   # angular, linear

    def step(self, joy, dt):
        for i in range(2):
            target = self.gain[i] * joy[i] + self.bias[i]
            self.velocity[i] += (target - self.velocity[i]) * dt / self.tau
        return self.velocity


def run(controller, plant, command, seconds, t0=0.0):
    """Drive ``plant`` with ``controller`` holding ``command`` (linear, angular); return outputs."""
    outputs = []
    t = t0
    for _ in range(int(round(seconds / DT))):
        t += DT
        controller.set_command(command[0], command[1], t)
        controller.set_measurement(plant.velocity[1], plant.velocity[0], t)
        joy = controller.step(t)
        outputs.append(joy)
        plant.step(joy, DT)
    return outputs, t


def test_pid_integral_stops_growing_while_saturated():
    pid = Pid(kp=1.0, ki=1.0, lower=-1.0, upper=1.0, integral_limit=10.0)
    for _ in range(100):
        assert pid.step(5.0, 0.1) == 1.0
    assert pid.integral == 0.0  # saturated from the first step: nothing wound up
    assert pid.step(-0.5, 0.1) < 0.0  # so it reverses at once


def test_pid_integral_is_bounded():
    pid = Pid(kp=0.0, ki=2.0, lower=-10.0, upper=10.0, integral_limit=0.3)
    for _ in range(1000):
        out = pid.step(1.0, 0.1)
    assert out == pytest.approx(0.3)


@pytest.mark.parametrize("error, dt", [(math.nan, 0.1), (1.0, 0.0), (1.0, math.inf)])
def test_pid_refuses_bad_steps(error, dt):
    with pytest.raises(ValueError):
        Pid(kp=1.0).step(error, dt)


def test_tracks_linear_velocity_despite_a_bias():
    plant = FirstOrderChair(bias=(0.0, -0.1))   # e.g. an uphill slope
    controller = VelocityController()
    outputs, _ = run(controller, plant, (0.4, 0.0), 8.0)
    assert plant.velocity[1] == pytest.approx(0.4, abs=0.02)
    assert all(-1.0 <= a <= 1.0 and 0.0 <= l <= 1.0 for a, l in outputs)


def test_tracks_angular_velocity():
    plant = FirstOrderChair()
    controller = VelocityController()
    run(controller, plant, (0.0, -0.3), 6.0)
    assert plant.velocity[0] == pytest.approx(-0.3, abs=0.02)


def test_limits_speed_and_refuses_reverse():
    plant = FirstOrderChair()
    controller = VelocityController()
    outputs, _ = run(controller, plant, (3.0, 2.0), 8.0)
    assert plant.velocity[1] == pytest.approx(0.5, abs=0.02)
    assert plant.velocity[0] == pytest.approx(0.5, abs=0.02)
    outputs, _ = run(controller, FirstOrderChair(), (-0.5, 0.0), 2.0)
    assert all(l == 0.0 for _, l in outputs)


def test_reverse_when_allowed():
    controller = VelocityController(ControllerParams(allow_reverse=True))
    plant = FirstOrderChair()
    run(controller, plant, (-0.3, 0.0), 6.0)
    assert plant.velocity[1] == pytest.approx(-0.3, abs=0.02)


def test_acceleration_ramp():
    controller = VelocityController(ControllerParams(max_linear_accel=0.5))
    plant = FirstOrderChair()
    run(controller, plant, (0.5, 0.0), 0.5)
    # 0.5 m/s^2 for 0.5 s (the first step only starts the clock): at most 0.25 m/s.
    assert 0.2 <= controller.reference[0] <= 0.25 + 1e-9


def test_stale_command_gives_zero_and_resets():
    controller = VelocityController()
    plant = FirstOrderChair()
    _, t = run(controller, plant, (0.5, 0.0), 2.0)
    controller.set_measurement(plant.velocity[1], 0.0, t + 0.25)
    assert controller.step(t + 0.15) != (0.0, 0.0)   # 0.15 s old: still obeyed
    assert controller.step(t + 0.25) == (0.0, 0.0)   # 0.25 s old: stale (the default is 0.15 s)
    assert controller.linear_pid.integral == 0.0


def test_no_odometry_gives_zero():
    controller = VelocityController()
    controller.set_command(0.5, 0.0, 1.0)
    assert controller.step(1.0) == (0.0, 0.0)
    controller.set_measurement(0.0, 0.0, 1.0)
    controller.step(1.05)
    assert controller.step(1.1) != (0.0, 0.0)
    controller.set_command(0.5, 0.0, 1.7)
    assert controller.step(1.7) == (0.0, 0.0)       # odometry 0.6 s old


def test_zero_command_is_zero_output_at_once():
    controller = VelocityController()
    plant = FirstOrderChair()
    _, t = run(controller, plant, (0.5, 0.2), 3.0)
    controller.set_command(0.0, 0.0, t + DT)
    assert controller.step(t + DT) == (0.0, 0.0)


def test_no_windup_after_a_blocked_wheel():
    # Blocked (measured velocity stays 0) for 5 s, then free: the overshoot stays small.
    controller = VelocityController(ControllerParams(disagreement_time=10.0))
    blocked = FirstOrderChair(gain=(0.0, 0.0))
    _, t = run(controller, blocked, (0.5, 0.0), 5.0)
    plant = FirstOrderChair()
    peak = 0.0
    for _ in range(100):
        t += DT
        controller.set_command(0.5, 0.0, t)
        controller.set_measurement(plant.velocity[1], plant.velocity[0], t)
        plant.step(controller.step(t), DT)
        peak = max(peak, plant.velocity[1])
    assert controller.linear_pid.ki * controller.linear_pid.integral <= 0.3 + 1e-9
    assert peak < 0.7   # unbounded, 5 s of integral at ki=0.8 would add 2.0 of deflection
    assert plant.velocity[1] == pytest.approx(0.5, abs=0.02)


def test_non_finite_inputs_are_refused():
    controller = VelocityController()
    with pytest.raises(ValueError):
        controller.set_command(math.nan, 0.0, 0.0)
    with pytest.raises(ValueError):
        controller.set_measurement(0.0, math.inf, 0.0)


def test_params_from_mapping_checks_values():
    params = ControllerParams.from_mapping({"kp_linear": 2, "max_linear": 0.3, "other": 1})
    assert params.kp_linear == 2.0 and params.max_linear == 0.3
    with pytest.raises(ValueError):
        ControllerParams.from_mapping({"max_linear": -1.0})


def test_blocked_gives_zero_and_keeps_integrals_empty():
    controller = VelocityController()
    plant = FirstOrderChair()
    _, t = run(controller, plant, (0.5, 0.0), 2.0)
    for _ in range(40):   # stopped for 2 s while the command stays 0.5 m/s
        t += DT
        controller.set_command(0.5, 0.0, t)
        controller.set_measurement(0.0, 0.0, t)
        assert controller.step(t, blocked=True) == (0.0, 0.0)
    assert controller.linear_pid.integral == 0.0


def test_cfg_defaults_match_the_dataclass():
    from dataclasses import asdict
    from rosstuhl_base.cfg.VelocityControllerConfig import defaults
    assert {k: defaults[k] for k in asdict(ControllerParams())} == asdict(ControllerParams())


class LyingOdometry(FirstOrderChair):
    """A plant whose odometry reads ``scale`` times the true velocity (e.g. packets lost to noise)."""

    def __init__(self, scale, **kwargs):
        super().__init__(**kwargs)
        self.scale = scale


def drive_lying(controller, plant, command, seconds, t=0.0):
    outputs, peak = [], [0.0, 0.0]
    for _ in range(int(round(seconds / DT))):
        t += DT
        controller.set_command(command[0], command[1], t)
        controller.set_measurement(plant.velocity[1] * plant.scale, plant.velocity[0] * plant.scale, t)
        joy = controller.step(t)
        outputs.append(joy)
        plant.step(joy, DT)
        peak = [max(peak[i], abs(plant.velocity[i])) for i in range(2)]
    return outputs, peak, t


@pytest.mark.parametrize("scale", [0.0, 0.3, -1.0])
def test_odometry_that_reads_too_slow_never_drives_past_the_limit(scale):
    # Plant gains match the feedforward (1/0.9 m/s, 1/0.83 rad/s per unit): the true speed
    # is what the joystick asks for.  Before the cap, the PID drove it to full deflection.
    plant = LyingOdometry(scale, gain=(1 / 0.83, 1 / 0.9))
    controller = VelocityController(ControllerParams(disagreement_time=100.0))
    outputs, peak, _ = drive_lying(controller, plant, (0.3, 0.3), 10.0)
    # ff * (0.3 + 0.2 * 0.5) = true 0.4 at most, on both axes.
    assert peak[1] <= 0.4 + 1e-6 and peak[0] <= 0.4 + 1e-6
    assert all(abs(a) <= 0.83 * 0.4 + 1e-9 and l <= 0.9 * 0.4 + 1e-9 for a, l in outputs)


def test_full_command_is_bounded_by_the_limits_feedforward():
    # Odometry that reads zero: the margin never reaches above the limit (it used to allow 1.2 x).
    plant = LyingOdometry(0.0, gain=(1 / 0.83, 1 / 0.9))
    controller = VelocityController(ControllerParams(disagreement_time=100.0))
    outputs, peak, _ = drive_lying(controller, plant, (5.0, 5.0), 10.0)
    assert peak[1] <= 0.5 + 1e-6 and peak[0] <= 0.5 + 1e-6
    assert max(l for _, l in outputs) == pytest.approx(0.9 * 0.5)


def test_persistent_disagreement_stops_with_a_fault_until_a_zero_command():
    plant = LyingOdometry(0.2, gain=(1 / 0.83, 1 / 0.9))
    controller = VelocityController()
    outputs, _, t = drive_lying(controller, plant, (0.4, 0.0), 4.0)
    assert "odometry disagrees" in controller.fault and "stopped until the command is zero" in controller.fault
    assert outputs[-1] == (0.0, 0.0)
    first_zero = next(i for i, o in enumerate(outputs) if i > 10 and o == (0.0, 0.0))
    assert 1.0 <= first_zero * DT <= 2.5      # ramp-up, then 1 s of disagreement
    controller.set_command(0.0, 0.0, t + DT)
    assert controller.step(t + DT) == (0.0, 0.0) and controller.fault == ""
    honest = FirstOrderChair(gain=(1 / 0.83, 1 / 0.9))
    run(controller, honest, (0.4, 0.0), 4.0, t0=t + DT)
    assert controller.fault == "" and honest.velocity[1] == pytest.approx(0.4, abs=0.02)


def test_acceleration_from_rest_is_no_disagreement():
    controller = VelocityController()
    plant = FirstOrderChair()
    run(controller, plant, (0.5, 0.5), 6.0)
    assert controller.fault == ""


@pytest.mark.parametrize("mapping", [{"max_linear": math.nan}, {"ff_linear": -0.1},
                                     {"allow_reverse": 1.0}, {"kp_linear": True},
                                     {"disagreement_time": 0.0}])
def test_params_refuse_nonsense(mapping):
    with pytest.raises(ValueError):
        ControllerParams.from_mapping(mapping)


@pytest.mark.parametrize("events, now, blocked", [
    ([], 0.0, True),                                   # no status yet: blocked
    ([(True, False, 0.0)], 0.5, False),                # autonomous, not stopped, 0.5 s ago: open
    ([(True, False, 0.0)], 1.0, False),                # exactly the timeout: still open
    ([(True, False, 0.0)], 1.01, True),                # silent for longer than 1 s: blocked
    ([(True, False, 0.0), (False, False, 0.2)], 0.3, True),   # user mode: blocked at once
    ([(True, False, 0.0), (True, True, 0.2)], 0.3, True),     # stopped: blocked at once
    ([(True, True, 0.0), (True, False, 0.4)], 1.3, False),    # open again from the next good status
])
def test_status_gate(events, now, blocked):
    gate = StatusGate(timeout=1.0)
    for autonomous, stopped, t in events:
        gate.on_status(autonomous, stopped, t)
    assert gate.blocked(now) is blocked
    assert StatusGate(enabled=False).blocked(now) is False


@pytest.mark.parametrize("timeout", [0.0, -1.0, math.nan, math.inf])
def test_status_gate_refuses_a_bad_timeout(timeout):
    with pytest.raises(ValueError, match="status_timeout"):
        StatusGate(timeout)
