"""Route-following controller heuristic (3.2.3)."""
import math

import numpy as np
import pytest

from rosstuhl_nav.route_following_controller import (RouteFollowingController, RouteFollowingControllerParams,
                                                     correction, end_speed_limit, path_curvature, path_left, path_yaws,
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
@pytest.mark.parametrize("law", ["converging", "feedforward"])
def test_the_converging_law_steers_towards_the_route(offset, reverse, sign, law):
    heading = math.pi if reverse else 0.0    # aligned with the snapshot
    params = RouteFollowingControllerParams(law=law)   # the feedforward law is the converging law plus
    linear, angular = velocity(heading, reverse, params, offset, 0.0)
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


# -- the feedforward law: the taught path's turn rate from the snapshots' odometry ----------------------
def arc(radius, degrees, step=0.25, start=(0.0, 0.0, 0.0)):
    """(N, 3) x y yaw of snapshots every ``step`` m along an arc (+ degrees = left), starting at ``start``."""
    x0, y0, yaw0 = start
    n = int(round(abs(math.radians(degrees)) * radius / step))
    sign = math.copysign(1.0, degrees)
    rows = []
    for k in range(n + 1):
        a = sign * k * step / radius
        # centre of the arc at radius to the left (sign +) or right of the start pose
        cx, cy = x0 - sign * radius * math.sin(yaw0), y0 + sign * radius * math.cos(yaw0)
        rows.append((cx + sign * radius * math.sin(yaw0 + a), cy - sign * radius * math.cos(yaw0 + a),
                     wrap_angle(yaw0 + a)))
    return np.array(rows)


def line(length, step=0.25, start=(0.0, 0.0, 0.0)):
    x0, y0, yaw = start
    s = np.arange(0.0, length + 1e-9, step)
    return np.column_stack([x0 + s * math.cos(yaw), y0 + s * math.sin(yaw), np.full(len(s), yaw)])


NAN_POSE = np.vstack([line(1.0), [[np.nan, np.nan, np.nan]], line(1.0, start=(1.25, 0.0, 0.0))])


@pytest.mark.parametrize("path, starts, index, lookahead, expected", [
    (line(3.0), [0], 0, 1.0, 0.0),                                  # straight
    (arc(2.0, 90), [0], 2, 1.0, 0.5),                               # 2 m left turn: 1/2 rad/m
    (arc(2.5, -90), [0], 0, 1.0, -0.4),                             # 2.5 m right turn
    (arc(2.0, 90)[::-1], [0], 0, 1.0, -0.5),                        # the left turn driven back: a right turn
    (arc(2.0, 170, start=(0, 0, 2.5)), [0], 4, 1.0, 0.5),           # yaw steps across +-pi are wrapped
    (np.vstack([line(1.0), arc(2.0, 90, start=(1.0, 0, 0))[1:]]), [0], 2, 1.0, 0.30),  # 0.36 rad over 1.22 m
    # (the window ends at the first snapshot 1 m away or more: 0.5 m straight, three 0.24 m arc steps)
    (np.vstack([line(1.0), arc(2.0, 90, start=(1.0, 0, 0))[1:]]), [0], 2, 0.25, 0.0),  # a short look-ahead: not yet
    (arc(2.0, 90), [0, 3], 1, 1.0, 0.5),                            # the window ends at the segment's end
    (arc(2.0, 90), [0, 3], 2, 1.0, math.nan),                       # a segment's last snapshot: nothing ahead
    (arc(2.0, 90), [0], 13, 1.0, math.nan),                         # the memory's last snapshot
    (arc(2.0, 90), [0], -1, 1.0, math.nan),                         # no hypothesis index
    (arc(2.0, 90), [0], 99, 1.0, math.nan),                         # beyond the memory
    (NAN_POSE, [0], 2, 1.0, math.nan),                              # an unknown pose in the window
    (NAN_POSE, [0], 6, 1.0, 0.0),                                   # past it
    (np.array([[0, 0, 0], [0, 0, 0.5], [0, 0, 1.0]]), [0], 0, 1.0, math.nan),   # a turn on the spot at teach
    (np.zeros((0, 3)), [], 0, 1.0, math.nan),                       # no memory
])
def test_path_curvature(path, starts, index, lookahead, expected):
    got = path_curvature(path, starts, index, lookahead)
    if math.isnan(expected):
        assert math.isnan(got)
    else:
        assert got == pytest.approx(expected, abs=0.01)


def test_path_curvature_is_bounded():
    sharp = np.array([[0, 0, 0], [0.1, 0, 1.0], [0.2, 0, 2.0]])
    assert path_curvature(sharp, [0], 0, 1.0) == pytest.approx(10.0)
    assert path_curvature(sharp, [0], 0, 1.0, max_curvature=2.0) == 2.0
    assert path_curvature(-sharp, [0], 0, 1.0, max_curvature=2.0) == -2.0


def test_path_yaws_from_quaternions():
    yaws = np.array([0.0, 1.0, -2.0, math.pi - 0.01])
    poses = np.column_stack([np.arange(4.0), -np.arange(4.0), np.zeros(4), np.zeros(4), np.zeros(4),
                             np.sin(yaws / 2), np.cos(yaws / 2)])
    poses[1, :] = np.nan
    got = path_yaws(poses)
    assert got.shape == (4, 3)
    assert np.allclose(got[[0, 2, 3]], np.column_stack([[0, 2, 3], [0, -2, -3], yaws[[0, 2, 3]]]))
    assert np.isnan(got[1]).all()


FF = RouteFollowingControllerParams(law="feedforward")
D = FF.curvature_deadband


@pytest.mark.parametrize("law, heading, reverse, curvature, expected", [
    ("feedforward", 0.0, False, 0.5, FF.max_linear * (0.5 - D)),    # on the arc, aligned: its turn rate less D
    ("feedforward", 0.0, False, -0.4, -FF.max_linear * (0.4 - D)),
    ("feedforward", math.pi, True, 0.5, FF.max_linear * (0.5 - D)),  # reversed: the curvature is in travel order
    ("feedforward", 0.1, False, 0.5, 0.1 * FF.angular_gain + FF.max_linear * (0.5 - D)),   # plus the heading term
    ("feedforward", 0.0, False, 5.0, FF.max_angular),               # bounded by max_angular
    ("feedforward", 0.0, False, 0.08, 0.0),                         # odometry drift on a straight: below D
    ("feedforward", 0.0, False, -D, 0.0),
    ("feedforward", 0.0, False, math.nan, 0.0),                     # no curvature: the converging law
    ("converging", 0.0, False, 0.5, 0.0),                           # the other laws ignore it
    ("heading", 0.0, False, 0.5, 0.0),
])
def test_the_feedforward_law_adds_the_taught_turn_rate(law, heading, reverse, curvature, expected):
    params = RouteFollowingControllerParams(law=law)
    linear, angular = velocity(heading, reverse, params, math.nan, curvature)
    assert linear == params.max_linear
    assert angular == pytest.approx(expected)


def test_without_a_deadband_the_feedforward_is_the_whole_curvature():
    params = RouteFollowingControllerParams(law="feedforward", curvature_deadband=0.0)
    assert velocity(0.0, False, params, math.nan, 0.08)[1] == pytest.approx(params.max_linear * 0.08)
    for bad in (-0.1, math.nan, "0.1"):
        with pytest.raises(ValueError, match="curvature_deadband"):
            RouteFollowingControllerParams(curvature_deadband=bad).check()


def test_the_feedforward_scales_with_the_commanded_speed_and_stops_on_the_spot():
    linear, angular = velocity(0.25, False, FF, math.nan, 0.5)         # 14 deg: slower, so less feedforward
    assert linear < FF.max_linear
    assert angular == pytest.approx(0.25 * FF.angular_gain + linear * (0.5 - D))
    assert velocity(1.0, False, FF, math.nan, 0.5) == (0.0, FF.rotate_speed)   # turning on the spot: no extra


def quaternion_rows(path):
    return np.column_stack([path[:, 0], path[:, 1], np.zeros(len(path)), np.zeros(len(path)), np.zeros(len(path)),
                            np.sin(path[:, 2] / 2), np.cos(path[:, 2] / 2)])


def test_controller_steers_by_the_loaded_layout():
    c = RouteFollowingController(FF)
    path = np.vstack([line(2.0), arc(2.0, 90, start=(2.0, 0, 0))[1:]])   # 9 straight snapshots, then the arc
    c.on_hypothesis(0.0, 0.0, False, True, 9)
    assert c.command(0.1) == (FF.max_linear, 0.0)                      # no layout yet: the converging law
    c.on_layout(len(path), [0], quaternion_rows(path))
    assert c.command(0.1)[1] == pytest.approx(FF.max_linear * (0.5 - D), abs=0.01)
    c.on_hypothesis(0.2, 0.0, False, True, 0)
    assert c.command(0.3)[1] == pytest.approx(0.0, abs=1e-9)           # still on the straight
    c.on_layout(len(path) + 1, [0], quaternion_rows(path))             # poses of another length: none
    c.on_hypothesis(0.4, 0.0, False, True, 9)
    assert c.command(0.5)[1] == 0.0
    c.on_layout(0, [], [])                                             # nothing loaded
    assert c.command(0.5)[1] == 0.0


@pytest.mark.parametrize("left, law, expected", [
    (5.0, "feedforward", FF.max_linear),            # far from the end
    (1.0, "feedforward", FF.max_linear),            # end_gain 0.5/s * 1 m = max_linear
    (0.5, "feedforward", 0.25),
    (0.1, "feedforward", FF.end_speed),             # on the last snapshot: creep until the server's success
    (0.0, "feedforward", FF.end_speed),
    (math.nan, "feedforward", FF.max_linear),       # unknown (an earlier segment, no layout)
    (0.0, "converging", FF.max_linear),             # the other laws drive on at full speed
])
def test_the_feedforward_law_slows_down_to_the_routes_end(left, law, expected):
    params = RouteFollowingControllerParams(law=law)
    assert end_speed_limit(left, params) == pytest.approx(expected)
    assert velocity(0.0, False, params, math.nan, 0.0, left)[0] == pytest.approx(expected)


def test_path_left_and_the_controller_count_the_last_segment_only():
    path = line(2.0)                                                  # 9 snapshots, 0.25 m apart
    assert path_left(path, 0) == pytest.approx(2.0) and path_left(path, 8) == 0.0
    assert math.isnan(path_left(path, 9)) and math.isnan(path_left(path, -1))
    assert math.isnan(path_left(NAN_POSE, 2))
    c = RouteFollowingController(FF)
    two = np.vstack([line(2.0), line(2.0, start=(50.0, 0.0, 0.0))])   # segment 2 in another frame
    c.on_layout(len(two), [0, 9], quaternion_rows(two))
    assert math.isnan(c.left(8)) and c.left(9) == pytest.approx(2.0) and c.left(17) == 0.0
    c.on_hypothesis(0.0, 0.0, False, True, 16)                        # 0.25 m before the end
    assert c.command(0.1)[0] == pytest.approx(FF.end_speed)
    c.on_hypothesis(0.2, 0.0, False, True, 8)                         # end of segment 1: no slowing down
    assert c.command(0.3)[0] == FF.max_linear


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


# --- joining the route (feedforward law) ---------------------------------------------------------------

@pytest.mark.parametrize("field, value, match", [
    ("join_correction_deg", 90.0, "below 90"), ("join_correction_deg", 0.0, "join_correction"),
    ("join_snapshots", -1, "join_snapshots"), ("join_snapshots", 2.5, "join_snapshots"),
    ("join_snapshots", True, "join_snapshots")])
def test_bad_join_parameters_are_refused(field, value, match):
    with pytest.raises(ValueError, match=match):
        RouteFollowingControllerParams(**{field: value}).check()


@pytest.mark.parametrize("steps, joining", [
    ([], True),                                             # a memory loaded, nothing heard yet
    ([(3, 2.0, False), (4, 1.5, False)], True),             # right of the route all along
    ([(3, 2.0, False), (4, -0.3, False)], False),           # Tx changed side: the chair crossed the route
    ([(3, 2.0, False), (4, math.nan, False), (5, 0.0, False), (6, 1.0, False)], True),   # no side: no crossing
    ([(3, 2.0, True), (4, 2.0, False)], False),             # reversed: the snapshot's right is the chair's left
    ([(3, 2.0, False), (8, 2.0, False)], True),             # 5 snapshots on
    ([(3, 2.0, False), (9, 2.0, False)], False),            # 6 snapshots on: joined, whatever Tx says
    ([(9, 2.0, False), (3, 2.0, False)], False),            # backwards too (a reversed segment's indexes)
])
def test_the_join_phase_ends_at_the_first_crossing_or_after_join_snapshots(steps, joining):
    c = RouteFollowingController()
    assert not c.joining                                    # no memory: nothing to join
    c.on_layout(20, [0], np.zeros((20, 7)))
    for index, offset, reverse in steps:
        c.on_hypothesis(0.0, 0.0, reverse, True, index, offset)
    assert c.joining == joining


def test_a_new_memory_starts_joining_again_and_an_empty_one_ends_it():
    c = RouteFollowingController()
    c.on_layout(20, [0], np.zeros((20, 7)))
    c.on_hypothesis(0.0, 0.0, False, True, 3, 2.0)
    c.on_hypothesis(0.1, 0.0, False, True, 4, -2.0)
    assert not c.joining
    c.on_layout(20, [0], np.zeros((20, 7)))
    assert c.joining
    c.on_layout(0, [], np.zeros((0, 7)))
    assert not c.joining


def test_unlocalized_hypotheses_do_not_end_the_join_phase():
    c = RouteFollowingController()
    c.on_layout(20, [0], np.zeros((20, 7)))
    c.on_hypothesis(0.0, 0.0, False, True, 3, 2.0)
    c.on_hypothesis(0.1, 0.0, False, False, 3, -2.0)       # lost: its Tx says nothing
    assert c.joining


def test_while_joining_the_feedforward_law_corrects_up_to_join_correction():
    ff, conv = RouteFollowingControllerParams(), RouteFollowingControllerParams(law="converging")
    tx = 3.0
    assert correction(tx, False, ff, joining=True) == pytest.approx(ff.join_correction * math.tanh(tx))
    assert correction(tx, False, ff) == pytest.approx(ff.max_correction * math.tanh(tx))
    assert correction(tx, False, conv, joining=True) == correction(tx, False, conv)   # the converging law: never
    # The chair 40 deg towards the route (its heading to the snapshot is +40 deg, the route on its right,
    # Tx < 0): while joining it holds that angle (angular ~0) at full speed, beyond rotate_threshold;
    # joined, that heading turns it on the spot.
    h = ff.join_correction
    assert h > ff.rotate_threshold
    linear, angular = velocity(h, False, ff, -10.0, math.nan, math.nan, joining=True)
    assert angular == pytest.approx(0.0, abs=1e-6) and linear == ff.max_linear
    assert velocity(h, False, ff, -10.0, math.nan, math.nan) == (0.0, ff.rotate_speed)
    assert velocity(h, False, conv, -10.0, math.nan, math.nan, joining=True) == (0.0, conv.rotate_speed)


@pytest.mark.parametrize("heading_deg, tx, expected", [
    (30.0, -10.0, "full"),      # 30 deg towards the route, 10 deg short of the correction's 40: full speed
    (20.0, -10.0, "half"),      # 20 deg short of it: what it steers by slows it
    (20.0, 10.0, "rotate"),     # the correction adds to the heading: 60 deg to steer, beyond 30: on the spot
    (20.0, math.nan, "half"),   # no Tx: the heading alone, as joined
    (-35.0, 10.0, "full"),      # the mirror: 35 deg the other way, route on the left
])
def test_joining_the_speed_and_the_turn_on_the_spot_follow_what_the_chair_steers_by(heading_deg, tx, expected):
    ff = RouteFollowingControllerParams()
    linear, angular = velocity(math.radians(heading_deg), False, ff, tx, math.nan, math.nan, joining=True)
    if expected == "rotate":
        assert linear == 0.0 and angular == ff.rotate_speed
    else:
        assert linear == pytest.approx(ff.max_linear * (1.0 if expected == "full" else 0.5))
    # Joined, the speed follows the heading alone: a correction towards the route does not speed it up.
    if abs(heading_deg) < ff.rotate_threshold_deg:
        assert velocity(math.radians(heading_deg), False, ff, tx)[0] == pytest.approx(ff.max_linear * 0.5)
