"""Legs of an itinerary on synthetic ground-truth traces: cross-track to the leg driven, places reached
in order, turn-rounds (no ROS)."""
import math

import numpy as np
import pytest

from rosstuhl_sim.leg_tracking import (hypotheses_off_leg, itinerary_legs, leg_snapshot_ranges, place_arc_lengths,
                                       place_visits, track_legs)
from rosstuhl_sim.route_geometry import Polyline
from rosstuhl_sim.sim_report import Track, measure

# A square loop taught anticlockwise from A, back to its start: E is A's spot passed again.
LOOP = Polyline(np.array([[0, 0], [10, 0], [10, 10], [0, 10], [0, 0]], dtype=float))
LOOP_PLACES = {"A": (0.0, 0.0), "B": (10.0, 0.0), "C": (10.0, 10.0), "D": (0.0, 10.0), "E": (0.0, 0.0)}


def drive(corners, step=0.02, speed=0.5, left=0.0, t0=50.0, pause_at=()):
    """A ground-truth Track along ``corners``, ``left`` [m] to the left of the driving direction; at the
    corners in ``pause_at`` the chair stands 2 s (turning on the spot)."""
    rows, t = [], t0
    corners = np.asarray(corners, dtype=float)
    for k, (a, b) in enumerate(zip(corners, corners[1:])):
        yaw = math.atan2(b[1] - a[1], b[0] - a[0])
        n = max(1, int(round(math.hypot(*(b - a)) / step)))
        ox, oy = -left * math.sin(yaw), left * math.cos(yaw)
        for i in range(n):
            p = a + (b - a) * i / n
            rows.append((t, p[0] + ox, p[1] + oy, yaw, speed))
            t += step / speed
        if k + 1 in pause_at:
            for j in range(40):
                rows.append((t, b[0] + ox, b[1] + oy, yaw + math.pi * j / 39, 0.0))
                t += 0.05
    end = corners[-1]
    rows.append((t, end[0] + ox, end[1] + oy, yaw, 0.0))
    return Track.from_rows(rows)


def test_places_are_found_in_the_order_they_were_marked_on_a_path_that_passes_a_spot_twice():
    s = place_arc_lengths(LOOP, LOOP_PLACES)
    assert s == {"A": 0.0, "B": 10.0, "C": 20.0, "D": 30.0, "E": 40.0}   # E at the end, not at A's pass


def test_legs_run_in_the_driving_direction():
    legs = itinerary_legs(LOOP, LOOP_PLACES, ["B", "D", "C"])
    assert [(g.start, g.end, g.along_taught, round(g.length, 6)) for g in legs] == \
        [("B", "D", True, 20.0), ("D", "C", False, 10.0)]
    np.testing.assert_allclose(legs[1].path.points[[0, -1]], [[0, 10], [10, 10]])
    with pytest.raises(KeyError, match="Q"):
        itinerary_legs(LOOP, LOOP_PLACES, ["A", "Q"])


def test_a_good_repeat_reaches_every_place_in_order_at_its_time():
    track = drive([[0, 0], [10, 0], [10, 10]], left=0.1)
    tracker = track_legs(itinerary_legs(LOOP, LOOP_PLACES, ["A", "B", "C"]), LOOP_PLACES, track.t, track.x, track.y)
    events = [(e.kind, e.place, e.order) for e in tracker.events]
    assert events == [("start", "A", 1), ("reached", "B", 2), ("reached", "C", 3)]
    visits = place_visits(tracker, t0=track.t[0])
    assert visits[1]["t_s"] == pytest.approx(20.0, abs=0.5) and visits[1]["distance_m"] == pytest.approx(0.1, abs=0.03)
    assert np.nanmax(np.abs(tracker.lateral)) == pytest.approx(0.1, abs=0.02)
    assert all(v["reached"] for v in visits) and tracker.done


def test_the_wrong_leg_of_a_loop_shows_in_the_cross_track_error():
    # A -> B is the loop's first side; the chair goes round the other way (A D C B) on the taught path.
    track = drive([[0, 0], [0, 10], [10, 10], [10, 0]])
    whole = max(abs(LOOP.project(x, y)[1]) for x, y in zip(track.x, track.y))
    assert whole < 0.01                      # measured to the nearest point of the whole path it looks perfect
    r = measure(LOOP, LOOP_PLACES, track, ["A", "B"], True, "reached B", ["A", "B"])
    assert r.cross_track_max_m > 9.0 and r.cross_track_mean_m > 3.0
    assert not r.completed
    assert [name for name, ok in r.targets.items() if not ok] == \
        ["cross-track mean <= 0.1 m", "cross-track p95 <= 0.25 m", "cross-track max <= 0.40 m"]


def test_a_loop_driven_on_to_the_shared_spot_reaches_its_last_place_there_not_at_the_start():
    track = drive([[0, 0], [10, 0], [10, 10], [0, 10], [0, 0]])
    tracker = track_legs(itinerary_legs(LOOP, LOOP_PLACES, ["A", "E"]), LOOP_PLACES, track.t, track.x, track.y)
    (end,) = [e for e in tracker.events if e.kind == "reached"]
    assert end.place == "E" and end.t == pytest.approx(track.t[-1], abs=0.5)   # after the loop, not at its start
    assert np.nanmax(np.abs(tracker.lateral)) < 0.01


def test_turning_round_and_the_leg_back():
    line = Polyline(np.array([[0, 0], [10, 0]], dtype=float))
    places = {"A": (0.0, 0.0), "B": (10.0, 0.0)}
    track = drive([[0, 0], [10, 0], [0, 0]], left=0.1, pause_at=(1,))
    tracker = track_legs(itinerary_legs(line, places, ["A", "B", "A"]), places, track.t, track.x, track.y)
    events = [(e.kind, e.place) for e in tracker.events]
    assert events == [("start", "A"), ("reached", "B"), ("turn", "B"), ("reached", "A")]
    back = (np.asarray(tracker.leg_of) == 1) & (track.v > 0)
    # Back along the path 0.1 m to the left of the driving direction, i.e. at y = -0.1: + again, not -
    # (where it stood turning round, at y = +0.1, it was right of the leg back: -).
    turning = (np.asarray(tracker.leg_of) == 1) & (track.v == 0)
    turning[-1] = False                                                  # the last row: standing at the end
    assert turning.sum() >= 39 and np.allclose(np.asarray(tracker.lateral)[turning], -0.1)
    assert np.allclose(np.asarray(tracker.lateral)[back][5:-5], 0.1, atol=0.02)
    assert np.allclose(np.asarray(tracker.direction)[back][5:-5], math.pi)
    r = measure(line, places, track, ["A", "B", "A"], True, "reached A", ["A", "B", "A"])
    assert r.completed and [p["turn_round"] for p in r.places] == [False, True, False]
    assert r.heading_error_max_deg == pytest.approx(0.0, abs=1e-6)       # the legs' driving direction


def test_a_place_passed_too_far_away_is_missed_and_the_repeat_not_completed():
    track = drive([[0, 0.7], [10, 0.7], [10.7, 10]])
    tracker = track_legs(itinerary_legs(LOOP, LOOP_PLACES, ["A", "B", "C"]), LOOP_PLACES, track.t, track.x, track.y)
    kinds = [(e.kind, e.place) for e in tracker.events]
    assert kinds[:2] == [("start", "A"), ("missed", "B")] and tracker.reached()[0] == "A"
    assert "B" not in tracker.reached()
    r = measure(LOOP, LOOP_PLACES, track, ["A", "B", "C"], True, "reached C", ["A", "B", "C"])
    assert not r.completed and not r.places[1]["reached"] and r.places[1]["distance_m"] > 0.5


def test_a_repeat_that_stops_short_reaches_no_later_place():
    track = drive([[0, 0], [6, 0]])
    r = measure(LOOP, LOOP_PLACES, track, ["A", "B", "C"], False, "localization failure", ["A"])
    assert r.places_reached == ["A"] and [p["t_s"] is None for p in r.places] == [False, True, True]
    assert not r.completed and r.final_distance_m == pytest.approx(math.hypot(4, 10), abs=0.05)


def test_the_last_place_where_the_chair_stops_before_it_is_decided_at_the_end():
    line = Polyline(np.array([[0, 0], [10, 0]], dtype=float))
    places = {"A": (0.0, 0.0), "B": (10.0, 0.0)}
    track = drive([[0, 0], [9.7, 0]])
    tracker = track_legs(itinerary_legs(line, places, ["A", "B"]), places, track.t, track.x, track.y)
    assert tracker.events[-1].kind == "reached" and tracker.events[-1].distance == pytest.approx(0.3, abs=0.02)


def test_an_overshoot_past_the_last_place_is_final_distance_not_cross_track_error():
    line = Polyline(np.array([[0, 0], [10, 0]], dtype=float))
    places = {"A": (0.0, 0.0), "B": (10.0, 0.0)}
    r = measure(line, places, drive([[0, 0.05], [10.5, 0.05]]), ["A", "B"], True, "reached B", ["A", "B"])
    assert r.cross_track_max_m == pytest.approx(0.05) and r.places[1]["distance_m"] == pytest.approx(0.05, abs=0.01)
    assert r.final_distance_m == pytest.approx(0.5, abs=0.01)
    assert [name for name, ok in r.targets.items() if not ok] == ["final distance <= 0.3 m"]


def test_a_place_is_reached_when_the_chair_stopped_there_not_when_its_turn_on_the_spot_came_closest():
    line = Polyline(np.array([[0, 0], [10, 0]], dtype=float))
    places = {"A": (0.0, 0.0), "B": (10.0, 0.0)}
    track = drive([[0, 0], [10, 0], [0, 0]], left=0.1, pause_at=(1,))
    turning = np.flatnonzero(track.v == 0)[:-1]
    track.y[turning] = np.linspace(0.1, 0.06, len(turning))        # the turn wobbles 4 cm closer to B
    tracker = track_legs(itinerary_legs(line, places, ["A", "B", "A"]), places, track.t, track.x, track.y)
    (b,) = [e for e in tracker.events if e.kind == "reached" and e.place == "B"]
    assert b.distance == pytest.approx(0.06, abs=1e-6)                # the closest approach decides
    assert abs(b.t - track.t[turning[0]]) < 0.2                       # at the stop, 2 s before the closest point


# -- which pass of a shared spot the localizer took (the loop's repeated views) -------------------------
PLAN_INDEXES = [0, 20, 40, 60, 80]        # a snapshot per 0.5 m: A B C D E of the loop


def loop_hypotheses(track, wrong=(0.0, 0.0), shift=0):
    """(t, index) at 0.5 m per snapshot along the 40 m loop; ``shift`` off between ``wrong`` [m, m]."""
    out, s = [], 0.0
    for k in range(1, len(track.t)):
        s += math.hypot(track.x[k] - track.x[k - 1], track.y[k] - track.y[k - 1])
        index = int(round(2 * s))
        if wrong[0] <= s < wrong[1]:
            index += shift
        out.append((track.t[k], index))
    return out[::10]


@pytest.mark.parametrize("wrong, shift, flagged_leg", [
    ((0.0, 0.0), 0, None),     # the right pass all the way
    ((38.0, 41.0), -76, 3),    # back at A's spot the localizer takes the first pass's snapshots
    ((15.0, 19.0), 40, 1),     # on B -> C it jumps ahead to D -> E
    ((15.0, 41.0), 2, None),   # two snapshots ahead: within the slack
])
def test_a_hypothesis_of_the_other_pass_is_off_the_leg(wrong, shift, flagged_leg):
    track = drive([[0, 0], [10, 0], [10, 10], [0, 10], [0, 0]])
    itinerary = ["A", "B", "C", "D", "E"]
    tracker = track_legs(itinerary_legs(LOOP, LOOP_PLACES, itinerary), LOOP_PLACES, track.t, track.x, track.y)
    ranges = leg_snapshot_ranges(itinerary, itinerary, PLAN_INDEXES)
    assert ranges == [(0, 20), (20, 40), (40, 60), (60, 80)]
    off = hypotheses_off_leg(tracker, loop_hypotheses(track, wrong, shift), ranges)
    assert {leg for _, _, leg in off} == ({flagged_leg} if flagged_leg is not None else set())


def test_leg_snapshot_ranges_skip_the_plan_places_between_and_refuse_a_missing_one():
    # itinerary A -> C -> E, the plan passes B and D on the way
    assert leg_snapshot_ranges(["A", "C", "E"], ["A", "B", "C", "D", "E"], PLAN_INDEXES) == [(0, 40), (40, 80)]
    # a loop's place twice: the second A is the plan's second A
    assert leg_snapshot_ranges(["A", "B", "A"], ["A", "B", "A"], [0, 20, 40]) == [(0, 20), (20, 40)]
    with pytest.raises(ValueError, match="does not pass the itinerary's B in order"):
        leg_snapshot_ranges(["A", "C", "B"], ["A", "B", "C"], [0, 20, 40])


def test_hypotheses_before_the_track_or_without_an_index_are_skipped():
    track = drive([[0, 0], [10, 0]])
    tracker = track_legs(itinerary_legs(LOOP, LOOP_PLACES, ["A", "B"]), LOOP_PLACES, track.t, track.x, track.y)
    assert hypotheses_off_leg(tracker, [(track.t[0] - 1.0, 70), (track.t[5], -1)], [(0, 20)]) == []
    assert hypotheses_off_leg(tracker, [(track.t[5], 23)], [(0, 20)]) == [(track.t[5], 23, 0)]
