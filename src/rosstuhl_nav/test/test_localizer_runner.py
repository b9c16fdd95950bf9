"""The localizer node's runner (layouts, results, window requests, tau) with fake publishers and service."""
import math

import numpy as np
import pytest

from rosstuhl_nav.errors import ServiceUnavailable
from rosstuhl_nav.localizer import (Localizer, LocalizerParams, LocalizerRunner, Update, failure_msg, hypothesis_msg,
                                    places_msg, resolve_tau)
from rosstuhl_nav.lost_detector import LostParams


class Aligner:
    """The window service: answers ``answers`` in turn (True, False or an exception), then True."""

    def __init__(self, *answers):
        self.calls, self.answers = [], list(answers)

    def __call__(self, start, end):
        self.calls.append((start, end))
        answer = self.answers.pop(0) if self.answers else True
        if isinstance(answer, Exception):
            raise answer
        return answer


def make(aligner, **params):
    out = {"hyp": [], "places": [], "fail": [], "log": [], "verdict": []}
    runner = LocalizerRunner(Localizer(LocalizerParams(half_window=2, **params)),
                             publish_hypothesis=lambda header, h: out["hyp"].append((header, h)),
                             publish_places=lambda stamp, places: out["places"].append((stamp, list(places))),
                             publish_failure=lambda stamp, u: out["fail"].append((stamp, u)),
                             set_window=aligner, log=out["log"].append, publish_verdict=out["verdict"].append)
    return runner, out


def view(runner, header, t, centre, window, floor=0.0):
    idx = np.arange(*window)
    runner.on_result(header, t, idx, floor + np.abs(idx - centre), 0.01 * idx, np.zeros(len(idx), bool))


def test_layout_then_results_publish_and_ask_each_new_window_once():
    aligner = Aligner()
    runner, out = make(aligner)
    runner.on_layout("L1", 10, ["A", "B"], [0, 9])
    assert out["places"] == [("L1", [])] and aligner.calls == [(0, 3)]
    view(runner, "h1", 0.0, 1, (0, 3))
    assert out["hyp"][-1][0] == "h1" and out["hyp"][-1][1].index == 1
    assert out["places"][-1] == ("L1", ["A"])                       # the load's stamp, not the view's
    assert aligner.calls == [(0, 3), (0, 4)]                        # recentred on snapshot 1
    view(runner, "h2", 0.1, 1, (0, 4))
    assert aligner.calls == [(0, 3), (0, 4)] and len(out["hyp"]) == 2   # same window: no call
    assert out["places"][-1] == ("L1", ["A"]) and len(out["places"]) == 2   # nothing new: not again


def test_a_refused_or_failed_window_is_asked_again_with_the_next_result():
    aligner = Aligner(True, False, ServiceUnavailable("/visual_navigation/aligner/window: timed out"))
    runner, out = make(aligner)
    runner.on_layout("L", 10, [], [])
    view(runner, "h", 0.0, 1, (0, 3))          # refused
    view(runner, "h", 0.1, 1, (0, 3))          # no answer: logged
    view(runner, "h", 0.2, 1, (0, 3))          # accepted
    view(runner, "h", 0.3, 1, (0, 4))
    assert aligner.calls == [(0, 3), (0, 4), (0, 4), (0, 4)]
    assert out["log"] == ["cannot set the aligner window: /visual_navigation/aligner/window: timed out"]


def test_the_layout_travel_reaches_the_core():
    runner, _ = make(Aligner())
    runner.on_layout("L", 3, [], [], [0], [False], [0.0, 0.5, 1.0])
    assert runner.core.travel.tolist() == [0.0, 0.5, 1.0]


def test_a_new_layout_forgets_the_window_and_an_empty_one_asks_none():
    aligner = Aligner()
    runner, out = make(aligner)
    runner.on_layout("L1", 10, [], [])
    runner.on_layout("L2", 10, [], [])
    assert aligner.calls == [(0, 3), (0, 3)]                        # asked again for the new load
    runner.on_layout("L3", 0, [], [])
    assert aligner.calls == [(0, 3), (0, 3)] and out["places"][-1] == ("L3", [])


def test_failure_is_published_once_with_the_load_stamp():
    runner, out = make(Aligner(), tau=1.0, failure_time=0.5, lost=LostParams.equation_4_2())
    runner.on_layout("L", 10, [], [])
    for k in range(8):
        view(runner, "h", 0.1 * k, 1, (0, 3), floor=2.0)             # best IDF 2 > tau 1
    assert len(out["fail"]) == 1
    stamp, update = out["fail"][0]
    assert stamp == "L" and update.failure.startswith("localization failure: best IDF above tau for 0.6 s "
                                                      "(best IDF 2, tau 1)")


def test_a_flat_window_slows_then_stops_then_fails_and_each_verdict_is_published():
    runner, out = make(Aligner(), failure_time=1.0)
    runner.on_layout("L", 10, [], [])
    view(runner, "h", 0.0, 2, (0, 5))                                 # a clear minimum: full speed
    for k in range(1, 7):                                             # flat: no snapshot stands out
        runner.on_result("h", 0.25 * k, np.arange(5), np.full(5, 7.0) + 0.01 * k, np.zeros(5), np.zeros(5, bool))
    assert [v.state for v in out["verdict"]] == ["localized"] + ["slowing"] * 2 + ["stopped"] * 3 + ["failed"]
    assert [v.speed_scale for v in out["verdict"]] == [1.0, 0.4, 0.4, 0.0, 0.0, 0.0, 0.0]
    assert [h.localized for _, h in out["hyp"]] == [True] * 3 + [False] * 4
    assert len(out["fail"]) == 1
    assert "no snapshot stands out: contrast 1.00 > 0.98 for 1.2 s" in out["fail"][0][1].failure


def test_a_bad_result_is_logged_and_ignored():
    runner, out = make(Aligner())
    runner.on_layout("L", 5, [], [])
    runner.on_result("h", 0.0, [7], [1.0], [0.0], [False])             # index outside the memory
    assert out["hyp"] == [] and out["log"] == ["ignored an aligner result: aligner result indexes outside the "
                                               "memory of 5 snapshots"]


def test_resolve_tau(tmp_path):
    from omnicam.cascade import TauFileError
    assert resolve_tau(math.inf) == math.inf and resolve_tau(0.25) == 0.25
    path = tmp_path / "tau.yaml"
    path.write_text("format: rosstuhl-tau\nformat_version: 1\npipeline: []\nidf: sad\ntau: 0.125\n")
    assert resolve_tau(math.inf, str(path), [], "sad") == 0.125           # the file overrides ~tau
    with pytest.raises(TauFileError, match="calibrated for IDF 'sad'"):
        resolve_tau(0.3, str(path), [], "zssd")


def test_converters_to_messages():
    from std_msgs.msg import Header
    from rosstuhl_nav.localizer import Hypothesis
    from rosstuhl_nav.stamps import ns_to_time
    header = Header(stamp=ns_to_time(5))
    m = hypothesis_msg(header, Hypothesis(3, 0.5, 1.25, True, False, -0.5))
    assert (m.header, m.index, m.heading, m.idf, m.reverse, m.localized, m.offset) == \
        (header, 3, 0.5, 1.25, True, False, -0.5)
    p = places_msg(ns_to_time(9), ("A", "B"))
    assert p.header.stamp.to_nsec() == 9 and p.places == ["A", "B"]
    assert places_msg(None, []).header.stamp.to_nsec() == 0
    f = failure_msg(ns_to_time(9), Update(failure="lost", failure_idf=2.0, failure_duration=3.5))
    assert (f.header.stamp.to_nsec(), f.reason, f.idf, f.duration) == (9, "lost", 2.0, 3.5)


def test_the_global_search_is_logged_when_it_starts_and_ends():
    aligner = Aligner()
    runner, out = make(aligner, tau=5.0, relocalize=True, gate=math.inf)
    runner.on_layout("L", 10, [], [])
    view(runner, "h", 0.0, 1, (0, 3))                 # below tau: no search, nothing logged
    assert out["log"] == []
    view(runner, "h", 0.1, 1, (0, 3), floor=9.0)      # above tau: the whole memory
    assert aligner.calls[-1] == (0, 10)
    assert out["log"] == ["lost: relocalizing against the whole memory of 10 snapshots (the aligner searches "
                          "memories over its ~global_index_above coarse to fine)"]
    view(runner, "h", 0.2, 7, (0, 10), floor=9.0)     # still lost: said once
    assert len(out["log"]) == 1
    view(runner, "h", 0.3, 7, (0, 10))                # below tau again: jumps to the global minimum
    assert out["log"][1:] == ["relocalized: snapshot 7, IDF 0"]
    assert aligner.calls[-1] != (0, 10)
