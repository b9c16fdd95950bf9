"""Unit tests of the simulated chair's kinematics and its encoder pty."""
import math
import os

import pytest

from rosstuhl_base.diff_drive import TickOdometry
from rosstuhl_base.encoder_packets import PacketStream, encode_packet
from rosstuhl_base.pty_port import PtyPort
from rosstuhl_base.serial_link import SerialLink
from rosstuhl_sim.sim_kinematics import ChairDynamics, ChairModel, joystick_to_body

DT = 0.01


def drive(model, joystick, gear, seconds, odometry=None, t0=0.0):
    t = t0
    for i in range(int(round(seconds / DT))):
        model.step(DT, joystick, gear)
        t += DT
        if odometry is not None and i % 2 == 1:   # a packet every 20 ms
            odometry.update(*model.take_ticks(), t)
    return t


def test_gear_map_and_deadband():
    d = ChairDynamics()
    assert joystick_to_body(0, 100, 5, d) == pytest.approx((10 / 3.6, 0.0), abs=0.01)
    assert joystick_to_body(0, 50, 2, d) == pytest.approx((0.555, 0.0))
    assert joystick_to_body(2, 2, 2, d) == (0.0, 0.0)
    assert joystick_to_body(50, 0, 2, d)[1] == pytest.approx(0.6)
    assert joystick_to_body(0, 100, 0, d) == (0.0, 0.0)   # gear unknown: no motion
    assert joystick_to_body(0, 127, 1, d) == joystick_to_body(0, 100, 1, d)


def test_acceleration_limit_and_top_speed():
    model = ChairModel(seed=1)
    drive(model, (0, 100), 5, 0.5)
    assert model.linear < 1.2 * 0.5 + 0.05          # accel-limited
    drive(model, (0, 100), 5, 5.0)
    assert model.linear == pytest.approx(10 / 3.6 * 0.99, rel=0.05)
    assert model.linear <= 10 / 3.6


def test_no_command_brakes():
    model = ChairModel(seed=2)
    drive(model, (0, 60), 2, 3.0)
    drive(model, None, 2, 0.5)
    assert model.linear == 0.0 and model.wheel_speed == [0.0, 0.0]


def test_odometry_from_ticks_drifts_only_a_little_from_ground_truth():
    model = ChairModel(seed=3)
    odo = TickOdometry()
    t = drive(model, (0, 45), 2, 4.0, odo)
    t = drive(model, (30, 30), 2, 3.0, odo, t)
    drive(model, None, 2, 1.0, odo, t)
    travelled = math.hypot(model.x, model.y)
    assert travelled > 2.0
    assert math.hypot(odo.x - model.x, odo.y - model.y) < 0.08 * travelled
    assert odo.theta == pytest.approx(model.theta, abs=0.1)
    assert odo.x != model.x   # noise and slip make them differ at all


def test_same_seed_same_run():
    runs = []
    for _ in range(2):
        model = ChairModel(seed=5)
        drive(model, (20, 50), 3, 2.0)
        runs.append((model.x, model.y, model.theta))
    assert runs[0] == runs[1]


def test_pty_carries_packets_to_a_serial_reader(tmp_path):
    link = str(tmp_path / "encoders")
    port = PtyPort(link=link)
    try:
        assert os.path.realpath(link) == port.path
        reader = SerialLink(link, read_timeout=0.2)
        assert reader.read() == b"" and reader.connected   # opened (pyserial flushes on open)
        stream = PacketStream()
        # CR, LF, ^C, ^D, XON/XOFF, 0xFF: bytes a cooked tty would translate or swallow.
        ticks = [(13, 10), (3, 4), (17, 19), (127, -1), (0, 0), (5, -5)]
        data = b"".join(encode_packet(l, r, i) for i, (l, r) in enumerate(ticks))
        data += bytes([0xA1])   # the next header confirms the last packet
        assert port.write(data) == len(data)
        got = []
        for _ in range(20):
            got += stream.feed(reader.read())
            if len(got) == len(ticks):
                break
        assert got == ticks   # raw: bytes arrive untranslated
        reader.close()
    finally:
        port.close()
    assert not os.path.lexists(link)


def test_unread_pty_drops_instead_of_blocking():
    port = PtyPort()
    try:
        sent = sum(port.write(bytes(1024)) for _ in range(200))
        assert sent < 200 * 1024 and port.dropped_bytes == 200 * 1024 - sent
    finally:
        port.close()


def test_place_puts_the_chair_down_at_rest_and_refuses_non_finite_poses():
    m = ChairModel(seed=1)
    for _ in range(50):
        m.step(0.01, (0, 100), 2)
    assert m.linear > 0
    m.place(3.0, -2.0, 1.5)
    assert (m.x, m.y, m.theta, m.linear, m.angular, m.wheel_speed) == (3.0, -2.0, 1.5, 0.0, 0.0, [0.0, 0.0])
    with pytest.raises(ValueError, match="finite"):
        m.place(float("nan"), 0.0, 0.0)


def _drive_record(dynamics=None):
    model = ChairModel(dynamics, seed=7)
    for i in range(300):
        model.step(DT, (30, 45) if i < 150 else ((-20, 70) if i < 250 else None), 2)
    return model


def test_default_dynamics_drive_exactly_as_before_the_motor_parameters():
    # Pinned from the model before motor_gain, motor_time_constant and asymmetry existed (same seed, same
    # drive): the defaults must not change one bit of what every other test and trial saw.
    for model in (_drive_record(), _drive_record(ChairDynamics(motor_gain=1.0, motor_time_constant=0.0))):
        assert (model.x, model.y, model.theta) == (1.4006146696802972, 0.40117546606445115, 0.21065240482041017)
        assert tuple(model.ticks) == (649.3689869646588, 698.2944488900785)


@pytest.mark.parametrize("gain, asymmetry", [(0.6, 0.0), (1.0, 0.1), (0.6, -0.1)])
def test_motor_gain_and_asymmetry_scale_the_wheels(gain, asymmetry):
    # Half deflection in gear 2 asks 0.555 m/s of both wheels; the left gets gain * (1 + a) of it,
    # the right gain * (1 - a): a > 0 turns right (negative angular) on a straight command.
    dynamics = ChairDynamics(motor_gain=gain, asymmetry=asymmetry)
    model = ChairModel(dynamics, seed=4)
    drive(model, (0, 50), 2, 2.0)
    speeds = []
    for _ in range(100):   # 1 s mean: the per-step wheel noise averages out
        model.step(DT, (0, 50), 2)
        speeds.append((model.linear, model.angular))
    linear, angular = (sum(v) / len(v) for v in zip(*speeds))
    left, right = 0.555 * gain * (1 + asymmetry), 0.555 * gain * (1 - asymmetry)
    assert linear == pytest.approx(0.5 * (left + right) * 0.99, rel=0.02)     # 1 % slip
    assert angular == pytest.approx((right - left) / dynamics.geometry.wheel_separation * 0.99, rel=0.05, abs=0.005)


def test_motor_time_constant_is_a_first_order_lag():
    # A small step (below the acceleration limit's reach) follows 1 - exp(-t / tau): 63 % at tau.
    tau = 0.5
    model = ChairModel(ChairDynamics(motor_time_constant=tau, speed_noise=0.0, slip=0.0, accel_slip=0.0), seed=1)
    drive(model, (0, 20), 2, tau)
    assert model.linear == pytest.approx(0.222 * (1 - math.exp(-1.0)), rel=0.03)
    drive(model, (0, 20), 2, 5 * tau)
    assert model.linear == pytest.approx(0.222, rel=0.03)
    drive(model, None, 2, 0.1)      # braking is the power module's, at wheel_decel: no lag
    assert model.linear == 0.0 and model.wheel_speed == [0.0, 0.0]


@pytest.mark.parametrize("field, value", [("motor_gain", 0.0), ("motor_gain", float("nan")),
                                          ("motor_time_constant", -0.1), ("asymmetry", 0.7)])
def test_dynamics_out_of_range_are_refused(field, value):
    with pytest.raises(ValueError, match=f"^sim chair dynamics: {field} must be in"):
        ChairDynamics(**{field: value})
