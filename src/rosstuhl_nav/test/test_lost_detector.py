"""Lost detection rules (rosstuhl_nav.lost_detector): one table case per rule."""
import math

import pytest

from rosstuhl_nav.lost_detector import Evidence, LostDetector, LostParams, StaleView, contrast

GOOD = Evidence(contrast=0.6)
BAD = Evidence(contrast=0.99)
STALE = Evidence(contrast=0.6, stale=True)
TAU = Evidence(contrast=0.6, above_tau=True)


@pytest.mark.parametrize("idfs, min_window, expected", [
    ([10, 20, 20, 30], 4, 0.5),             # best over median
    ([10, 20, 20], 4, math.nan),            # too few snapshots
    ([10, math.inf, 20, 20, 30], 4, 0.5),   # inf (not compared) left out
    ([0, 0, 0, 0], 4, math.nan),            # zero median
    ([7, 7, 7, 7], 4, 1.0),                 # flat: no snapshot stands out
])
def test_contrast(idfs, min_window, expected):
    got = contrast(idfs, min_window)
    assert (math.isnan(got) and math.isnan(expected)) or got == pytest.approx(expected)


# (stamps [s], evidence per result, expected states, expected speed scales)
P = LostParams(stop_after=0.6, stop_frames=2, abort_after=3.0, recover_frames=2, slow_scale=0.4)
CASES = {
    "good views: full speed": ([0, 0.2, 0.4], [GOOD] * 3, ["localized"] * 3, [1, 1, 1]),
    "above tau alone only slows": ([0, 0.2, 0.4], [TAU] * 3, ["localized"] * 3, [0.4, 0.4, 0.4]),
    "doubt slows first, stops after 0.6 s": (
        [0, 0.25, 0.5, 0.75], [BAD] * 4, ["slowing", "slowing", "slowing", "stopped"], [0.4, 0.4, 0.4, 0]),
    "one stray doubtful view costs one slow result": (
        [0, 0.2, 0.4, 0.6], [GOOD, BAD, GOOD, GOOD], ["localized", "slowing", "slowing", "localized"],
        [1, 0.4, 0.4, 1]),
    "a stop holds until recover_frames good views": (
        [0, 0.7, 0.8, 0.9], [BAD, BAD, GOOD, GOOD], ["slowing", "stopped", "stopped", "localized"],
        [0.4, 0, 0, 1]),
    "time alone does not stop: needs stop_frames in a row": (
        [0, 1.0], [BAD, BAD], ["slowing", "stopped"], [0.4, 0]),
    "a stale view is doubtful": ([0, 0.4, 0.8], [STALE] * 3, ["slowing", "slowing", "stopped"], [0.4, 0.4, 0]),
    "doubt longer than abort_after fails, and stays failed": (
        [0, 0.5, 1.0, 3.1, 3.2], [BAD, BAD, BAD, BAD, GOOD], ["slowing", "slowing", "stopped", "failed", "failed"],
        [0.4, 0.4, 0, 0, 0]),
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_detector_table(name):
    stamps, evidence, states, scales = CASES[name]
    d = LostDetector(P)
    verdicts = [d.on_evidence(t, e) for t, e in zip(stamps, evidence)]
    assert [v.state for v in verdicts] == states
    assert [v.speed_scale for v in verdicts] == pytest.approx(scales)


# (evidence, doubtful): which single results count as doubtful under the default parameters
EVIDENCE_CASES = [
    (Evidence(contrast=0.6), False),
    (Evidence(contrast=0.97), False),                        # night: flat curve, right place
    (Evidence(contrast=0.99), True),                         # flat: nothing stands out
    (Evidence(contrast=0.97, off_odometry=True), True),      # flat and the minimum elsewhere
    (Evidence(contrast=0.85, off_odometry=True), False),     # a clear minimum elsewhere (a turn's lag)
    (Evidence(contrast=math.nan, off_odometry=True), False),  # too few snapshots: no contrast evidence
    (Evidence(contrast=0.6, stale=True), True),
    (Evidence(contrast=0.6, above_tau=True), False),         # only slows
]


@pytest.mark.parametrize("evidence, doubtful", EVIDENCE_CASES)
def test_which_results_are_doubtful(evidence, doubtful):
    assert (LostDetector().on_evidence(0.0, evidence).state == "slowing") == doubtful


def test_the_off_odometry_rule_can_be_switched_off():
    evidence = Evidence(contrast=0.93, off_odometry=True)
    assert LostDetector(LostParams(contrast_off=math.inf)).on_evidence(0.0, evidence).state == "localized"


def test_failure_is_said_once_with_its_reason():
    d = LostDetector(P)
    failures = [d.on_evidence(t, BAD).failure for t in (0, 1, 2, 3.5, 4)]
    assert [bool(f) for f in failures] == [False, False, False, True, False]
    assert failures[3].startswith("localization failure: no snapshot stands out: contrast 0.99 > 0.98 for 3.5 s")


def test_tau_stops_makes_above_tau_doubtful():
    d = LostDetector(LostParams(tau_stops=True))
    assert [d.on_evidence(t, TAU).state for t in (0, 0.2, 0.4)] == ["slowing", "slowing", "stopped"]


def test_contrast_off_and_nan_contrast_are_no_evidence():
    d = LostDetector(LostParams(contrast_lost=math.inf))
    assert d.on_evidence(0, BAD).state == "localized"
    assert LostDetector().on_evidence(0, Evidence()).state == "localized"


def test_status_lines():
    d = LostDetector(P)
    assert d.on_evidence(0, GOOD).line() == "localized"
    assert d.on_evidence(0.1, TAU).line() == "localized, slowing: best IDF above tau"
    assert d.on_evidence(0.2, BAD).line() == "lost: slowing (no snapshot stands out: contrast 0.99 > 0.98, 0.0 s)"
    d.on_evidence(0.5, BAD)
    assert d.on_evidence(0.9, BAD).line().startswith("lost: stopped (no snapshot stands out")


# (results as (indexes, idfs, odometry [m]), expected stale flags)
W = (1, 2, 3)
STALE_CASES = {
    "new IDFs each time": ([(W, (5, 6, 7), 0.0), (W, (5, 7, 7), 0.2)], [False, False]),
    "same IDFs standing still": ([(W, (5, 6, 7), 0.0), (W, (5, 6, 7), 0.0), (W, (5, 6, 7), 0.01)],
                                 [False, False, False]),
    "same IDFs while driving": ([(W, (5, 6, 7), 0.0), (W, (5, 6, 7), 0.1)], [False, True]),
    "stays stale while identical, chair stopped": (
        [(W, (5, 6, 7), 0.0), (W, (5, 6, 7), 0.1), (W, (5, 6, 7), 0.1), (W, (5, 6, 7), 0.1)],
        [False, True, True, True]),
    "ends with a new view": ([(W, (5, 6, 7), 0.0), (W, (5, 6, 7), 0.1), (W, (5, 9, 7), 0.1)],
                             [False, True, False]),
    "a new window is a new view": ([((1, 2, 3), (5, 6, 7), 0.0), ((4, 5, 6), (5, 6, 7), 0.3)], [False, False]),
    "a window moved by one holding the same IDFs is the same view": (
        [((1, 2, 3, 4), (5, 6, 7, 8), 0.0), ((2, 3, 4, 5), (6, 7, 8, 9), 0.1), ((3, 4, 5, 6), (7, 8, 9, 3), 0.1)],
        [False, True, True]),
    "fewer than 3 snapshots in common: no evidence": ([((1, 2), (5, 6), 0.0), ((1, 2), (5, 6), 0.1)],
                                                      [False, False]),
}


@pytest.mark.parametrize("name", sorted(STALE_CASES))
def test_stale_view_table(name):
    results, expected = STALE_CASES[name]
    s = StaleView(0.05)
    assert [s.on_result(i, d, m) for i, d, m in results] == expected


@pytest.mark.parametrize("field, value, message", [
    ("contrast_lost", 0, "lost_contrast must be > 0"),
    ("contrast_off", -1, "lost_contrast_off must be > 0"),
    ("off_m", 0, "lost_off_m must be > 0"),
    ("min_window", 1, "lost_min_window must be >= 2"),
    ("stale_travel", 0, "lost_stale_travel must be > 0"),
    ("slow_scale", 1.5, "lost_slow_scale must be in [0, 1]"),
    ("stop_after", math.inf, "lost_stop_after must be a finite number"),
    ("stop_frames", 0, "must be >= 1"),
    ("abort_after", -1, "failure_time must be >= 0 s"),
    ("recover_margin", -0.1, "lost_recover_margin must be >= 0"),
    ("recover_margin", math.nan, "lost_recover_margin must be >= 0"),
    ("rise_margin", math.nan, "lost_rise_margin must be >= 0"),
    ("rise_frames", 0, "lost_rise_frames must be >= 1"),
    ("baseline_results", 0, "lost_baseline_results must be >= 1"),
    ("baseline_percentile", 101, "lost_baseline_percentile must be in"),
])
def test_params_check(field, value, message):
    with pytest.raises(ValueError, match=message.replace("[", r"\[").replace("]", r"\]").replace("(", r"\(")
                       .replace(")", r"\)")):
        LostParams(**{field: value}).check()


# A kidnap by day, as recorded on 2026-12-24 (contrasts 0.4 - 0.72 on the route, 0.92 - 0.98 after): the
# views' minimum falls within off_m of odometry about every other view, so "off odometry" comes and goes.
ROUTE = [Evidence(contrast=c) for c in (0.61, 0.65, 0.64, 0.67, 0.43, 0.62, 0.45, 0.68, 0.6, 0.58)]
KIDNAP = [Evidence(contrast=c, off_odometry=off) for c, off in
          ((0.97, True), (0.95, True), (0.94, False), (0.95, False), (0.92, True), (0.97, False), (0.98, False),
           (0.94, True), (0.95, False), (0.94, False), (0.96, False), (0.95, True), (0.96, False), (0.95, False))]


def run(detector, evidence, start=0.0, period=0.125):
    return [detector.on_evidence(start + period * i, e) for i, e in enumerate(evidence)]


def test_a_kidnap_by_day_stays_in_doubt_although_off_odometry_comes_and_goes():
    d = LostDetector()
    run(d, ROUTE * 4)
    verdicts = run(d, KIDNAP * 3, start=10.0)
    states = [v.state for v in verdicts]
    assert "localized" not in states                     # no view ended the doubt: none looked like the route's
    stopped = states.index("stopped")
    assert stopped <= 3 and set(states[stopped:]) <= {"stopped", "failed"}
    assert states[-1] == "failed" and sum(1 for v in verdicts if v.failure) == 1


def test_without_the_margin_the_same_views_end_the_doubt_again_and_again():
    d = LostDetector(LostParams(recover_margin=math.inf))
    run(d, ROUTE * 4)
    states = [v.state for v in run(d, KIDNAP * 3, start=10.0)]
    assert states.count("localized") >= 3 and "failed" not in states


def test_a_doubt_on_the_route_ends_on_views_like_the_routes():
    d = LostDetector()
    run(d, ROUTE * 4)
    blip = run(d, [Evidence(contrast=0.93, off_odometry=True)] * 3 + ROUTE[:3], start=10.0)
    assert [v.state for v in blip] == ["slowing"] * 4 + ["localized"] * 2


def test_at_night_the_baseline_is_high_and_any_good_view_ends_a_doubt():
    d = LostDetector()
    night = [Evidence(contrast=c) for c in (0.95, 0.96, 0.94, 0.97, 0.95, 0.96)]
    run(d, night * 6)
    states = [v.state for v in run(d, [Evidence(contrast=0.97, off_odometry=True)] * 3 + night[:3], start=10.0)]
    assert states[-1] == "localized"


def test_doubtful_views_never_enter_the_baseline():
    d = LostDetector(LostParams(baseline_results=4))
    run(d, ROUTE[:4])
    run(d, [Evidence(contrast=0.97, off_odometry=True)] * 2 + ROUTE[:2], start=10.0)   # a doubt, ended
    # Doubtful results were not counted: the baseline is still the route's, so the next doubt needs route-like views.
    states = [v.state for v in run(d, [Evidence(contrast=0.97, off_odometry=True), Evidence(contrast=0.95),
                                       Evidence(contrast=0.95), Evidence(contrast=0.95)], start=20.0)]
    assert "localized" not in states


def test_before_the_baseline_is_full_any_good_view_ends_a_doubt():
    # The first seconds of a route: the chair may still stand at its start, its views all alike.
    d = LostDetector()
    run(d, [Evidence(contrast=0.56)] * 12)
    states = [v.state for v in run(d, KIDNAP[:2] + [Evidence(contrast=0.8)] * 2, start=2.0)]
    assert states[-1] == "localized"
    full = LostDetector()
    run(full, [Evidence(contrast=0.56)] * 32)
    states = [v.state for v in run(full, KIDNAP[:2] + [Evidence(contrast=0.8)] * 2, start=5.0)]
    assert states[-1] != "localized"        # 0.8 > 0.56 + 0.15: not like the route's views


def test_equation_4_2_has_no_margin():
    assert LostParams.equation_4_2().recover_margin == math.inf


# The figure-eight's good repeat that aborted (2026-12-24): on its circles the far sky dominates the views, so
# the window's curve is flat (contrast 0.93 - 0.95) and its minimum lands over 1.5 m from odometry, but the
# best IDF stays as low as on the route before (40 against 16 - 52).  A kidnapped chair's best IDF rose:
# the median of three results 1.68 - 1.76 x the route's 90th percentile by day, 1.24 - 1.33 x at night with
# 30 % of the objects moved (against <= 1.16 x on nine recorded good repeats and three routes before a kidnap).
CIRCLE = [Evidence(contrast=c, best_idf=b) for c, b in
          ((0.64, 41.0), (0.5, 24.3), (0.82, 42.8), (0.72, 45.8), (0.4, 16.5), (0.84, 43.2), (0.49, 22.1),
           (0.81, 36.5), (0.45, 31.6), (0.83, 44.7), (0.77, 45.9), (0.53, 36.3), (0.87, 47.0), (0.65, 31.0),
           (0.69, 44.7), (0.54, 51.7))]
FLAT_BUT_MATCHED = [Evidence(contrast=c, off_odometry=True, best_idf=b) for c, b in
                    ((0.93, 40.2), (0.95, 38.0), (0.94, 44.1), (0.95, 40.2), (0.93, 36.0), (0.95, 41.5))]


def test_off_odometry_on_a_flat_curve_is_no_doubt_while_the_best_idf_has_not_risen():
    d = LostDetector()
    run(d, CIRCLE * 2)
    verdicts = run(d, FLAT_BUT_MATCHED * 6, start=10.0)    # 4.5 s of it
    assert {v.state for v in verdicts} == {"localized"}


def test_off_odometry_with_a_risen_best_idf_is_doubtful_and_the_doubt_holds_while_it_stays_risen():
    d = LostDetector()
    run(d, CIRCLE * 2)                                     # 90th percentile of the best IDFs: 47.0
    kidnap = [Evidence(contrast=c, off_odometry=off, best_idf=b) for c, off, b in
              ((0.9, True, 59.0), (0.96, True, 60.1), (0.91, False, 61.0), (0.95, True, 62.0), (0.93, False, 61.5),
               (0.94, False, 60.7), (0.92, True, 62.3))]
    states = [v.state for v in run(d, kidnap * 4, start=10.0)]
    # The first result: the median of three best IDFs has not risen yet; from the second on, it has.
    assert states[0] == "localized" and states[1] == "slowing"
    assert "localized" not in states[1:]     # the off-odometry-free views are risen too: no end of the doubt
    assert states[-1] == "failed"


def test_a_view_that_is_not_risen_can_end_a_doubt_again():
    d = LostDetector()
    run(d, CIRCLE * 2)
    states = [v.state for v in run(d, [Evidence(contrast=0.95, off_odometry=True, best_idf=70.0)] * 3
                                   + CIRCLE[:4], start=10.0)]
    assert states[1] != "localized" and states[-1] == "localized"


def test_before_the_idf_baseline_is_known_off_odometry_is_doubtful_as_before():
    d = LostDetector()
    run(d, CIRCLE[:10])                                    # fewer than baseline_results good results
    assert run(d, FLAT_BUT_MATCHED[:2], start=10.0)[-1].state == "slowing"


def test_without_the_rise_margin_a_flat_curve_off_odometry_is_doubtful():
    d = LostDetector(LostParams(rise_margin=math.inf))
    run(d, CIRCLE * 2)
    assert run(d, FLAT_BUT_MATCHED[:2], start=10.0)[-1].state == "slowing"
