"""Localizer core: hypothesis rule, window, places, failure detection, relocalization."""
import math

import numpy as np
import pytest

from rosstuhl_nav.aligner_cascade import StageResult
from rosstuhl_nav.localizer import Localizer, LocalizerParams
from rosstuhl_nav.lost_detector import LostParams

EQ42 = LostParams.equation_4_2()   # the dissertation's rule alone (the tests of tau below)


def result(loc, stamp, centre, window, sharp=1.0, floor=0.0, stages=None):
    """A V-shaped IDF curve over ``window`` with its minimum at ``centre``; ``stages(idx)`` a cascade's results."""
    idx = np.arange(*window)
    idfs = floor + sharp * np.abs(idx - centre)
    return loc.on_result(stamp, idx, idfs, 0.01 * idx, np.zeros(len(idx), bool),
                         stages=stages(idx) if stages else ())


def make(size=20, **kw):
    loc = Localizer(LocalizerParams(**kw))
    loc.set_memory(size, ["A", "B", "C"], [0, 10, size - 1])
    return loc


def test_first_result_sets_the_hypothesis_and_recentres_the_window():
    loc = make(half_window=3)
    assert loc.initial_window() == (0, 4)
    u = result(loc, 0.0, 2, (0, 4))
    assert u.hypothesis.index == 2 and u.window == (0, 6)
    assert u.new_places == ["A"] and u.places_reached == ["A"]
    assert u.hypothesis.heading == pytest.approx(0.02)


def test_hypothesis_changes_only_after_min_travel():
    loc = make(half_window=3)
    loc.on_odometry(0.0, 0.0)
    result(loc, 0.0, 2, (0, 6))
    loc.on_odometry(0.15, 0.0)
    assert result(loc, 0.1, 4, (0, 6)).hypothesis.index == 2          # 0.15 m < 0.2 m
    loc.on_odometry(0.25, 0.0)
    u = result(loc, 0.2, 4, (0, 6))
    assert u.hypothesis.index == 4 and u.window == (1, 8)
    assert result(loc, 0.3, 5, (1, 8)).hypothesis.index == 4          # travel counter reset


def test_places_are_reached_in_order_and_stay_reached():
    loc = make(half_window=2, min_travel=0.0)
    reached = []
    window = loc.initial_window()
    for k in range(20):
        u = result(loc, k, min(k, 19), window)
        reached += u.new_places
        window = u.window
    assert reached == ["A", "B", "C"]
    u = result(loc, 30, 15, (13, 18))     # a jump back does not un-reach places
    assert u.places_reached == ["A", "B", "C"] and u.new_places == []


def test_failure_fires_once_after_failure_time_above_tau():
    loc = make(tau=0.5, failure_time=2.0, lost=EQ42)
    assert result(loc, 0.0, 0, (0, 6)).failure is None
    for t in (1.0, 2.0, 3.0):                         # above tau from t = 1
        u = result(loc, t, 0, (0, 6), floor=1.0)
        assert u.failure is None and not u.hypothesis.localized
    u = result(loc, 3.5, 0, (0, 6), floor=1.0)
    assert u.failure and "above tau" in u.failure
    assert (u.failure_idf, u.failure_duration) == (1.0, 2.5)
    assert result(loc, 4.0, 0, (0, 6), floor=1.0).failure is None   # once


def test_a_good_view_resets_the_failure_timer():
    loc = make(tau=0.5, failure_time=2.0, lost=EQ42)
    for t in np.arange(0, 10, 0.5):
        floor = 1.0 if int(t) % 2 else 0.0           # 1 s above, 1 s below
        assert result(loc, t, 0, (0, 6), floor=floor).failure is None


def test_relocalization_searches_globally_and_jumps_when_below_tau():
    loc = make(size=40, half_window=3, tau=0.5, failure_time=10.0, relocalize=True, lost=EQ42)
    result(loc, 0.0, 2, (0, 6))
    u = result(loc, 1.0, 2, (0, 6), floor=1.0)        # lost: widen to everything
    assert u.window == (0, 40)
    u = result(loc, 2.0, 30, (0, 40))                 # found again far ahead, no travel needed
    assert u.hypothesis.index == 30 and u.window == (27, 34) and u.hypothesis.localized


def test_no_memory_or_empty_result_changes_nothing():
    loc = Localizer()
    assert loc.on_result(0.0, [], [], [], []).hypothesis is None
    with pytest.raises(ValueError):
        LocalizerParams(tau=math.nan).check()


@pytest.mark.parametrize("indexes, idfs, headings, reverse, message", [
    ([0, 1], [1.0], [0.0, 0.0], [False, False], "differ in length"),
    ([0], [math.nan], [0.0], [False], "NaN"),
    ([25], [1.0], [0.0], [False], "outside the memory"),
])
def test_malformed_results_are_refused_without_changing_anything(indexes, idfs, headings, reverse, message):
    loc = make()
    result(loc, 0.0, 2, (0, 6))
    with pytest.raises(ValueError, match=message):
        loc.on_result(1.0, indexes, idfs, headings, reverse)
    assert loc.hypothesis.index == 2


@pytest.mark.parametrize("travel, expected", [
    (0.25, 4),    # 1 + 4 snapshots/m * 0.25 m = 2 ahead of 2 at most: the best allowed is 4
    (0.5, 5),     # 3 ahead: 5
    (2.0, 8),     # far enough: the view's best, 8
])
def test_hypothesis_does_not_run_ahead_of_the_odometry(travel, expected):
    loc = make(half_window=6)
    loc.on_odometry(0.0, 0.0)
    result(loc, 0.0, 2, (0, 9))
    loc.on_odometry(travel, 0.0)
    assert result(loc, 0.1, 8, (0, 9)).hypothesis.index == expected


def test_the_advance_bound_can_be_switched_off():
    loc = make(half_window=6, max_advance_per_m=math.inf)
    loc.on_odometry(0.0, 0.0)
    result(loc, 0.0, 2, (0, 9))
    loc.on_odometry(0.25, 0.0)
    assert result(loc, 0.1, 8, (0, 9)).hypothesis.index == 8
    with pytest.raises(ValueError, match="max_advance_per_m"):
        LocalizerParams(max_advance_per_m=0).check()


def reversed_plan(half_window=3):
    """Forward segment 0..9, then the same way back: 10..18 reversed (the junction snapshot 9 once)."""
    loc = Localizer(LocalizerParams(half_window=half_window))
    loc.set_memory(19, ["A", "D", "C"], [0, 9, 18], [0, 10], [False, True])
    return loc


def test_at_a_reversal_junction_the_hypothesis_turns_round_at_once():
    loc = reversed_plan()
    loc.on_odometry(0.0, 0.0)
    result(loc, 0.0, 7, (4, 11))
    loc.on_odometry(1.0, 0.0)
    u = result(loc, 0.1, 9, (6, 13))                  # reaches the junction D ...
    assert u.hypothesis.index == 10                    # ... and moves on to the reversed leg's first snapshot
    assert u.new_places == ["D"] and u.window == (7, 14)
    loc.on_odometry(1.5, 0.0)
    assert result(loc, 0.2, 9, (7, 14)).hypothesis.index == 10   # never back into the forward leg


def network_junction(reverse, memories):
    """Snapshots 0..9 of one segment, 10..18 of the next (reversed or not), from ``memories``; the hypothesis at
    snapshot 5 (2.5 m); odometry 0.5 m on, at 3.0 m (the junction's snapshot 9 lies at 4.5 m)."""
    loc = Localizer(LocalizerParams(half_window=3, max_advance_per_m=math.inf, gate=math.inf))
    loc.set_memory(19, ["A", "J", "C"], [0, 9, 18], [0, 10], [False, reverse],
                   travel=np.r_[0.5 * np.arange(10), 4.5 + 0.5 * np.arange(9)], segment_memories=memories)
    loc.on_odometry(0.0, 0.0)
    result(loc, 0.0, 5, (2, 9))
    loc.on_odometry(0.5, 0.0)
    return loc


@pytest.mark.parametrize("memories, held", [(["main", "link"], True), (["main", "main"], False), ([], False)])
def test_at_a_network_junction_the_turn_waits_for_odometry_to_reach_it(memories, held):
    """A view that matches the junction's snapshot 1.5 m early does not start the turn where the next segment
    is another memory's: the hypothesis stays at the junction (steering the chair on) until odometry's
    position is there.  Within one memory (a dead end) the turn starts at once, as before."""
    loc = network_junction(True, memories)
    assert result(loc, 0.1, 9, (3, 10)).hypothesis.index == (9 if held else 10)    # held: no turn yet
    loc.on_odometry(2.0, 0.0)                           # odometry at the junction
    assert result(loc, 0.2, 9, (6, 13)).hypothesis.index == 10
    with pytest.raises(ValueError, match="segment_memories"):
        loc.set_memory(19, [], [], [0, 10], [False, True], segment_memories=["one"])


@pytest.mark.parametrize("memories, moves_on", [(["main", "branch"], True), (["main", "main"], False)])
def test_at_a_network_junction_without_a_change_of_direction_the_next_memory_follows_once_odometry_is_there(
        memories, moves_on):
    """main's last snapshot and branch's first lie at the junction: once odometry is there the hypothesis moves
    on to the branch (whose heading turns the chair on the spot), even while the junction's view matches best;
    within one memory the views decide, as before."""
    loc = network_junction(False, memories)
    assert result(loc, 0.1, 9, (3, 10)).hypothesis.index == 9     # at the junction's snapshot, odometry short
    loc.on_odometry(2.0, 0.0)
    assert result(loc, 0.2, 9, (6, 13)).hypothesis.index == (10 if moves_on else 9)


def test_after_a_turn_round_the_leg_just_driven_is_not_off_odometry():
    """The same memory forward then back: the forward leg's snapshots are the reversed leg's, IDF for IDF.

    Before the fix the first of the two equal minima (the forward leg's) was taken as the window's best,
    2x the distance driven since the junction from odometry's position: "off odometry" 0.75 m after the
    turn round, and with a night-flat curve (contrast 0.97) the default demo aborted there.
    """
    loc = Localizer(LocalizerParams(half_window=6, lost=LostParams(contrast_off=0.9, off_m=1.5)))
    position = 0.5 * np.r_[np.arange(10), np.arange(9, -1, -1)]        # [m] where each snapshot was taken
    loc.set_memory(20, ["A", "D", "A2"], [0, 9, 19], [0, 10], [False, True],
                   travel=np.r_[0.5 * np.arange(10), 4.5 + 0.5 * np.arange(10)])
    window, states = (0, 7), []
    route = np.r_[np.arange(0.0, 4.5, 0.25), np.arange(4.5, 1.0, -0.25)]    # [m] along the taught leg
    odometry = np.r_[0.0, np.cumsum(np.abs(np.diff(route)))]               # [m] driven: forward, then back
    for k, (x, driven) in enumerate(zip(route, odometry)):
        loc.on_odometry(driven, 0.0)
        idx = np.arange(*window)
        flat = 10.0 + 0.5 * np.abs(position[idx] - x)           # equal minima on both legs: contrast 0.92-0.95
        u = loc.on_result(0.1 * k, idx, flat, np.zeros(len(idx)), np.zeros(len(idx), bool))
        window, states = u.window, states + [u.verdict.state]
    assert u.hypothesis.index >= 16 and set(states) == {"localized"}


def test_a_forward_junction_is_not_a_turn():
    loc = Localizer(LocalizerParams(half_window=3))
    loc.set_memory(19, ["A", "B", "C"], [0, 9, 18], [0, 10], [False, False])
    loc.on_odometry(0.0, 0.0)
    result(loc, 0.0, 7, (4, 11))
    loc.on_odometry(1.0, 0.0)
    assert result(loc, 0.1, 9, (6, 13)).hypothesis.index == 9
    with pytest.raises(ValueError, match="segment_starts"):
        loc.set_memory(5, [], [], [0, 2], [False])


def test_the_hypothesis_may_move_back_within_a_segment():
    loc = make(half_window=6)
    loc.on_odometry(0.0, 0.0)
    result(loc, 0.0, 6, (0, 13))
    loc.on_odometry(1.0, 0.0)
    assert result(loc, 0.1, 3, (0, 13)).hypothesis.index == 3


def test_each_segment_has_its_memorys_tau():
    loc = Localizer(LocalizerParams(tau=math.inf, failure_time=0.5, min_travel=0.0, half_window=3, lost=EQ42))
    loc.set_memory(20, [], [], segment_starts=[0, 10], segment_reverse=[False, False], segment_taus=[2.0, math.inf])
    assert (loc.tau_at(3), loc.tau_at(10)) == (2.0, math.inf)
    for t in (0.0, 0.4, 0.8):                         # in segment 0, above its tau 2: fires after 0.5 s
        u = result(loc, t, 3, (0, 7), floor=3.0)
    assert u.failure and "above tau for 0.8 s (best IDF 3, tau 2)" in u.failure
    loc.set_memory(20, [], [], segment_starts=[0, 10], segment_reverse=[False, False], segment_taus=[2.0, math.inf])
    loc.hypothesis = None
    for t in (0.0, 0.4, 0.8, 1.2):                    # in segment 1, no tau there: never fires
        assert result(loc, t, 12, (9, 16), floor=30.0).failure is None
    with pytest.raises(ValueError, match="segment_taus"):
        loc.set_memory(20, [], [], segment_starts=[0, 10], segment_reverse=[False, False], segment_taus=[1.0])


def test_a_deeper_cascade_stage_gives_the_match_when_stage_0_is_above_tau():
    loc = make(half_window=3, tau=0.5, failure_time=0.5, min_travel=0.0, lost=EQ42)

    def deeper(idx):          # a stage that sees what stage 0 cannot: the further on, the better, below its tau
        return [StageResult("deep", 1.0, 0.3 - 0.02 * idx, np.full(len(idx), 0.3))]
    u = result(loc, 0.0, 2, (0, 6), floor=0.1, stages=deeper)      # stage 0 accepts: the stage is not used
    assert u.stage == "" and u.hypothesis.index == 2
    got = []
    for t in (0.4, 0.8, 1.2):
        u = result(loc, t, 2, (0, 6), floor=5.0, stages=deeper)
        got.append(u.hypothesis.index)
    # Only the snapshots the hypothesis may move to count (here: at most 1 ahead without travel).
    assert u.failure is None and got == [3, 4, 5] and u.stage == "deep"
    h = u.hypothesis
    assert (h.index, h.idf, h.heading, h.localized) == (5, pytest.approx(0.2), 0.3, True)
    never = lambda idx: [StageResult("deep", 0.1, 0.3 - 0.02 * idx, np.zeros(len(idx)))]   # noqa: E731
    for t in (1.6, 2.0, 2.4):                          # no stage accepts: above tau, the detector fires
        u = result(loc, t, 4, (1, 8), floor=5.0, stages=never)
    assert u.failure and not u.hypothesis.localized


def gated(size=30, spacing=0.5, **kw):
    """A memory with snapshots every ``spacing`` metres of odometry."""
    loc = Localizer(LocalizerParams(**kw))
    loc.set_memory(size, ["A", "B"], [0, size - 1], travel=spacing * np.arange(size))
    return loc


@pytest.mark.parametrize("travel, view_best, expected", [
    # Hypothesis 14 (7.0 m along the memory); the chair drives ``travel`` metres and the view's
    # best match is ``view_best``.  The gate is 7.0 + travel +- (0.6 + 0.1 * travel) m.
    (0.3, 11, 14),   # 1.5 m behind (the tight-turn failure): outside [6.67, 7.93]; the best inside is 14
    (0.3, 15, 15),   # 0.2 m from odometry: taken
    (0.3, 16, 15),   # 0.7 m ahead of odometry (sim_remotes' repeat that ended 0.86 m short): the best inside
    (1.0, 15, 15),   # 0.5 m behind odometry, inside [7.3, 8.7]: taken (the gate is no ban on going back)
    (1.0, 19, 17),   # 9.5 m: outside; the best inside is 17 (8.5 m)
    (2.0, 14, 14),   # the view still matches 14 best after 2 m: it stays (no push by odometry alone)
    (2.0, 11, 14),   # ... and a match 1.5 m behind it is still refused
])
def test_the_odometry_gate_keeps_the_hypothesis_where_the_chair_has_driven(travel, view_best, expected):
    loc = gated(half_window=6, max_advance_per_m=math.inf)
    loc.on_odometry(0.0, 0.0)
    result(loc, 0.0, 14, (8, 21))
    assert loc.hypothesis.index == 14
    loc.on_odometry(travel, 0.0)
    assert result(loc, 0.1, view_best, (8, 21)).hypothesis.index == expected


def test_the_gate_is_off_without_travel_distances_or_when_infinite():
    for loc in (make(size=30, half_window=6, max_advance_per_m=math.inf),
                gated(half_window=6, max_advance_per_m=math.inf, gate=math.inf)):
        loc.on_odometry(0.0, 0.0)
        result(loc, 0.0, 14, (8, 21))
        loc.on_odometry(0.3, 0.0)
        assert result(loc, 0.1, 11, (8, 21)).hypothesis.index == 11


@pytest.mark.parametrize("gain, expected", [(1.0, 15), (0.5, 14)])
def test_a_change_one_snapshot_early_does_not_push_the_true_snapshot_out_of_the_gate(gain, expected):
    """Lockstep runs of the short scenario (2026-12-24): the hypothesis often changed a whole spacing early;
    centred on the new snapshot (gain 1) the gate then left out the snapshot the chair was at, and the
    hypothesis ran ahead change by change until the route ended 2.6 - 3.6 m short."""
    loc = gated(half_window=6, max_advance_per_m=math.inf, gate_gain=gain)
    loc.on_odometry(0.0, 0.0)
    result(loc, 0.0, 14, (8, 21))                  # 14 (7.0 m): odometry's position 7.0 m
    loc.on_odometry(0.25, 0.0)
    assert result(loc, 0.1, 15, (9, 22)).hypothesis.index == 15    # one early: 7.5 m; gain 0.5: 7.375 m
    assert loc.along == pytest.approx(7.5 if gain == 1 else 7.375)
    loc.on_odometry(0.45, 0.0)                     # 0.2 m on: the gate is 7.7 (gain 1) or 7.575 +- 0.62 m
    assert result(loc, 0.2, 14, (9, 22)).hypothesis.index == expected   # 14 at 7.0 m: outside / inside


@pytest.mark.parametrize("end_m, driven, reached", [
    (0.3, 3.0, ["A"]),                 # the view matches the last snapshot (4.5 m) at 3 m: odometry disagrees
    (0.3, 4.0, ["A"]),
    (0.3, 4.3, ["A"]),                 # within 0.3 m of it, but odometry's position leads by half a spacing
    (0.3, 4.45, ["A", "B"]),           # 4.45 - 0.25 m of lead: within 0.3 m of it
    (math.inf, 3.0, ["A", "B"]),       # off: the hypothesis alone, as before
])
def test_the_last_place_waits_for_odometry(end_m, driven, reached):
    loc = Localizer(LocalizerParams(half_window=10, gate=math.inf, max_advance_per_m=math.inf, end_m=end_m))
    loc.set_memory(10, ["A", "B"], [0, 9], travel=0.5 * np.arange(10))
    loc.on_odometry(0.0, 0.0)
    result(loc, 0.0, 0, (0, 10))
    loc.on_odometry(3.0, 0.0)
    u = result(loc, 0.1, 9, (0, 10))
    assert u.hypothesis.index == 9 and loc.along == pytest.approx(3.0)    # no pull by the last change
    loc.on_odometry(driven, 0.0)
    assert result(loc, 0.2, 9, (0, 10)).places_reached == reached


def test_the_lead_is_half_the_typical_spacing_not_the_last_one():
    # A teaching ends with a snapshot where the chair stopped, a few centimetres after the one before.
    travel = np.r_[0.5 * np.arange(9), 4.03]
    loc = Localizer(LocalizerParams(half_window=10, gate=math.inf, max_advance_per_m=math.inf, end_m=0.15))
    loc.set_memory(10, ["A", "B"], [0, 9], travel=travel)
    loc.on_odometry(0.0, 0.0)
    result(loc, 0.0, 0, (0, 10))
    loc.on_odometry(4.0, 0.0)
    assert result(loc, 0.1, 9, (0, 10)).places_reached == ["A"]        # 4.0 - 0.25 < 4.03 - 0.15
    loc.on_odometry(4.2, 0.0)
    assert result(loc, 0.2, 9, (0, 10)).places_reached == ["A", "B"]   # 4.2 - 0.25 >= 3.88


def test_when_the_gate_leaves_nothing_in_the_window_the_other_bounds_apply_alone():
    loc = gated(half_window=2, max_advance_per_m=math.inf)
    loc.on_odometry(0.0, 0.0)
    result(loc, 0.0, 4, (2, 7))
    loc.on_odometry(5.0, 0.0)                     # the gate: 7.0 +- 1.1 m = snapshots 12..16
    assert result(loc, 0.1, 3, (2, 7)).hypothesis.index == 3     # none in the window: the bounds alone


@pytest.mark.parametrize("travel, message", [
    ([0.0, 1.0], "2 distances for 3 snapshots"),
    ([0.0, 1.0, 0.5], "decreases"),
    ([0.0, math.nan, 1.0], "not finite"),
])
def test_bad_travel_distances_are_refused(travel, message):
    loc = Localizer()
    with pytest.raises(ValueError, match=message):
        loc.set_memory(3, [], [], travel=travel)


@pytest.mark.parametrize("field, value", [("gate", 0.0), ("gate", math.nan), ("gate_per_m", -0.1), ("gate_gain", 0.0),
                                          ("gate_gain", 1.5), ("gate_gain", math.nan), ("end_m", -0.1),
                                          ("end_m", math.nan)])
def test_bad_gate_parameters_are_refused(field, value):
    with pytest.raises(ValueError, match=field):
        LocalizerParams(**{field: value}).check()


@pytest.mark.parametrize("travel, view_best, state", [
    (0.0, 10, "localized"),     # the window's minimum where odometry says: a clear one
    (0.0, 14, "slowing"),       # 2 m ahead of odometry with a flat curve: doubtful
    (2.0, 14, "localized"),     # 2 m driven since: that is where the chair is
])
def test_a_flat_window_whose_minimum_is_off_odometry_is_doubtful(travel, view_best, state):
    loc = gated(lost=LostParams(contrast_off=0.9, off_m=1.0))   # measured at 1 m (the default is 1.5 m)
    idx = np.arange(5, 16)
    loc.on_result(0.0, idx, 10.0 + np.abs(idx - 10), np.zeros(len(idx)), np.zeros(len(idx), bool))
    loc.on_odometry(0.0, 0.0)
    loc.on_odometry(travel, 0.0)
    flat = 10.0 + 0.1 * np.abs(idx - view_best)    # contrast 0.96-0.97: the night sky's, no more
    u = loc.on_result(0.5, idx, flat, np.zeros(len(idx)), np.zeros(len(idx), bool))
    assert u.verdict.state == state
