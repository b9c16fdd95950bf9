"""Route-following controller heuristic (3.2.3)."""
import math

import pytest

from rosstuhl_nav.route_following_controller import (RouteFollowingController, RouteFollowingControllerParams,
                                                     steering_heading, velocity, wrap_angle)

P = RouteFollowingControllerParams()


def test_straight_ahead_is_full_speed():
    assert velocity(0.0) == (P.max_linear, 0.0)


def test_beyond_30_degrees_rotates_in_place_towards_the_heading():
    assert velocity(math.radians(31)) == (0.0, P.rotate_speed)
    assert velocity(math.radians(-100)) == (0.0, -P.rotate_speed)


def test_below_30_degrees_linear_is_inversely_and_angular_directly_proportional():
    v10, w10 = velocity(math.radians(10))
    v20, w20 = velocity(math.radians(20))
    assert v10 == pytest.approx(2 * v20)
    assert v10 == pytest.approx(P.max_linear * P.full_speed_heading / math.radians(10))
    assert w10 == pytest.approx(math.radians(10) * P.angular_gain) and w20 == pytest.approx(2 * w10)
    vn, wn = velocity(math.radians(-20))
    assert vn == pytest.approx(v20) and wn == pytest.approx(-w20)
    assert velocity(math.radians(29.9))[0] > 0
    assert velocity(math.radians(2))[0] == P.max_linear  # bounded


def test_reversed_segments_add_pi():
    assert steering_heading(math.pi, True) == pytest.approx(0.0)
    assert steering_heading(math.radians(-170), True) == pytest.approx(math.radians(10))
    assert velocity(math.pi - 0.01, reverse=True)[1] == pytest.approx(-0.01 * P.angular_gain)
    assert velocity(0.0, reverse=True) == (0.0, P.rotate_speed)   # snapshot faces us: turn around


def test_wrap_angle():
    assert wrap_angle(3 * math.pi) == pytest.approx(math.pi)
    assert wrap_angle(-math.pi) == pytest.approx(math.pi)
    assert wrap_angle(-0.5) == pytest.approx(-0.5)


def test_stale_missing_or_failed_hypotheses_stop():
    c = RouteFollowingController()
    assert c.command(0.0) == (0.0, 0.0)
    c.on_hypothesis(10.0, 0.0, False)
    assert c.command(10.2) == (P.max_linear, 0.0)
    assert c.command(10.0 + P.timeout + 0.01) == (0.0, 0.0)
    c.on_hypothesis(11.0, 0.0, False, localized=False)
    assert c.command(11.0) == (0.0, 0.0)
    c.on_hypothesis(12.0, float("nan"), False)
    assert c.command(12.0) == (0.0, 0.0)


@pytest.mark.parametrize("field, value", [("max_linear", -1), ("timeout", 0), ("rotate_speed", float("nan")),
                                          ("full_speed_heading_deg", 40.0), ("rate", 0.0)])
def test_bad_parameters_are_refused(field, value):
    with pytest.raises(ValueError, match=field):
        RouteFollowingControllerParams(**{field: value}).check()


@pytest.mark.parametrize("offset, reverse, sign", [
    (2.0, False, +1),    # right of the route: steer left
    (-2.0, False, -1),   # left of it: steer right
    (2.0, True, -1),     # reversed segment: the snapshot's right is the chair's left
    (float("nan"), False, 0),
])
def test_the_converging_law_steers_towards_the_route(offset, reverse, sign):
    heading = math.pi if reverse else 0.0    # aligned with the snapshot
    linear, angular = velocity(heading, reverse, P, offset)
    assert linear == P.max_linear                      # no slowing down for the correction
    expected = P.angular_gain * P.max_correction * math.tanh(abs(offset) / P.offset_scale) if sign else 0.0
    assert angular == pytest.approx(sign * min(expected, P.max_angular))


def test_the_heading_law_ignores_the_offset_and_bad_laws_are_refused():
    heading_only = RouteFollowingControllerParams(law="heading")
    assert velocity(0.1, False, heading_only, 3.0) == velocity(0.1, False, heading_only)
    with pytest.raises(ValueError, match="law must be one of converging, heading"):
        RouteFollowingControllerParams(law="magic").check()


def test_controller_passes_the_offset_of_the_last_hypothesis():
    c = RouteFollowingController()
    c.on_hypothesis(0.0, 0.0, False, True, 3, offset=1.0)
    assert c.command(0.1)[1] == pytest.approx(P.max_correction * math.tanh(1.0))


def test_output_is_silent_while_idle_and_sends_one_zero_when_driving_ends():
    c = RouteFollowingController()
    assert c.output(0.0) is None                       # idle from the start: cmd_vel stays free
    c.on_hypothesis(1.0, 0.0, False)
    assert c.output(1.1) == (P.max_linear, 0.0)
    assert c.output(1.2) == (P.max_linear, 0.0)
    assert c.output(2.0) == (0.0, 0.0)                 # stale: one zero ...
    assert c.output(2.1) is None and c.output(3.0) is None   # ... then silence


@pytest.mark.parametrize("scale, expected", [
    (1.0, 1.0), (0.4, 0.4), (0.0, 0.0),
    (1.5, 0.0), (-0.1, 0.0), (math.nan, 0.0),   # nonsense stops the chair
])
def test_the_localizers_speed_scale_scales_linear_and_angular_alike(scale, expected):
    c = RouteFollowingController()
    c.on_hypothesis(0.0, 0.1, False)
    full = c.command(0.1)
    c.on_speed_scale(scale)
    assert c.command(0.1) == pytest.approx((full[0] * expected, full[1] * expected))
    c.reset()
    assert c.command(0.1) == (0.0, 0.0)
    c.on_hypothesis(0.0, 0.1, False)
    assert c.command(0.1) == pytest.approx(full)   # reset: full speed again
