"""Unit tests of the differential-drive kinematics and tick odometry."""
import math

import pytest

from rosstuhl_base.diff_drive import (TickOdometry, WheelGeometry, body_from_wheels, integrate_pose,
                                      wheels_from_body)


def test_metres_per_tick_of_the_real_chair():
    assert WheelGeometry().metres_per_tick == pytest.approx(2 * math.pi * 0.175 / 496)


def test_bad_geometry_is_refused():
    with pytest.raises(ValueError):
        WheelGeometry(wheel_radius=0.0)


def test_wheels_and_body_are_inverse():
    left, right = wheels_from_body(0.4, -0.3, 0.564)
    assert right < left   # turning right: the left wheel is faster
    assert body_from_wheels(left, right, 0.564) == pytest.approx((0.4, -0.3))


def test_integrate_a_quarter_circle():
    x, y, theta = 0.0, 0.0, 0.0
    for _ in range(100):
        x, y, theta = integrate_pose(x, y, theta, math.pi / 2 / 100, math.pi / 2 / 100)
    assert (x, y, theta) == pytest.approx((1.0, 1.0, math.pi / 2), abs=1e-9)


def test_straight_line_of_ticks():
    odo = TickOdometry(velocity_window=0.2)
    g = odo.geometry
    for i in range(1, 101):   # 50 Hz, 5 ticks per packet on both wheels
        odo.update(5, 5, i * 0.02)
    assert odo.x == pytest.approx(500 * g.metres_per_tick)
    assert odo.y == pytest.approx(0.0) and odo.theta == pytest.approx(0.0)
    assert odo.velocity(2.0)[0] == pytest.approx(5 * g.metres_per_tick / 0.02)
    assert odo.velocity(2.0)[1] == pytest.approx(0.0)
    assert odo.velocity(2.6) == (0.0, 0.0)   # stale


def test_turn_in_place():
    odo = TickOdometry()
    g = odo.geometry
    ticks = 496 * g.wheel_separation / (2 * g.wheel_radius) / 2   # half a turn per wheel side
    steps = int(round(ticks / 4))
    for i in range(steps):
        odo.update(-4, 4, i * 0.02)
    assert abs(odo.theta) == pytest.approx(math.pi, abs=0.02)
    assert math.hypot(odo.x, odo.y) < 1e-6
    assert odo.velocity(steps * 0.02)[1] > 0.0
