"""The latency probe's arithmetic (LatencyProbe): matching commands to hypotheses, spreads, CPU shares."""
import math

import pytest

from rosstuhl_sim.latency_probe import (MATCH_WINDOW_S, LatencyProbe, cpu_shares, next_command, report_lines,
                                        spread)


def test_spread_in_milliseconds_and_empty_is_nan():
    s = spread([0.010, 0.020, 0.030, 0.040, 0.100])
    assert s["n"] == 5 and s["p50_ms"] == 30.0 and s["max_ms"] == 100.0 and 40.0 < s["p95_ms"] < 100.0
    e = spread([])
    assert e["n"] == 0 and math.isnan(e["p95_ms"])


def test_the_next_command_is_the_first_at_or_after_the_hypothesis_arrival():
    hyps = [(1.050, 1.000), (1.150, 1.100), (5.000, 4.950)]      # (arrival, view stamp)
    cmds = [1.040, 1.052, 1.151, 1.200]
    lat, unmatched = next_command(hyps, cmds)
    assert lat == pytest.approx([0.052, 0.051])                   # 1.040 came before: not this view's command
    assert unmatched == 1                                         # nothing within the window after 5.0 s


def test_a_timer_driven_controller_shows_its_wait_and_a_triggered_one_does_not():
    """The old node: commands on a 20 Hz timer; the new: one per hypothesis, 2 ms later."""
    stamps = [k / 15 for k in range(300)]                         # a 15 Hz camera
    arrivals = [s + 0.040 for s in stamps]                        # 40 ms through the aligner and localizer
    timer = [k / 20 + 0.013 for k in range(401)]
    triggered = [a + 0.002 for a in arrivals]
    old, _ = next_command(list(zip(arrivals, stamps)), timer)
    new, _ = next_command(list(zip(arrivals, stamps)), triggered)
    assert spread(new)["max_ms"] == pytest.approx(42.0)
    assert 60.0 < spread(old)["p95_ms"] <= 90.0                   # up to a whole timer period more
    assert spread(old)["p50_ms"] > spread(new)["p50_ms"] + 15.0


def test_cpu_shares_over_the_repeat_window():
    samples = [(t, "/recorder", 0.05 * t) for t in range(0, 21)] + [(t, "/aligner", 0.5 * t) for t in range(5, 21)]
    shares = cpu_shares(samples, 5.0, 15.0)
    assert shares == {"/recorder": pytest.approx(0.05), "/aligner": pytest.approx(0.5)}
    assert cpu_shares(samples, 30.0, 40.0) == {}


def test_summary_and_its_lines():
    probe = LatencyProbe()
    for k in range(10):
        t = 10.0 + k * 0.1
        probe.on_result(t + 0.03, t)
        probe.on_hypothesis(t + 0.035, t, localized=k != 3)       # one unlocalized view: not measured
        probe.on_cmd_vel(t + 0.037)
        probe.on_cpu(t, "/recorder", 0.001 * k)
    s = probe.summary()
    assert s["stamp_to_result"]["n"] == 10 and s["stamp_to_result"]["p50_ms"] == pytest.approx(30.0)
    assert s["stamp_to_cmd_vel"]["n"] == 9 and s["stamp_to_cmd_vel"]["max_ms"] == pytest.approx(37.0)
    assert s["hypotheses_without_command"] == 0 and s["repeat_s"] == pytest.approx(0.9)
    assert s["cpu_share"]["/recorder"] == pytest.approx(0.01)
    lines = report_lines(s)
    assert lines[2].startswith("image stamp -> next cmd_vel: p50 37.0 ms") and "/recorder 1.0" in lines[-1]
    assert f"within {MATCH_WINDOW_S:g} s: 0" in lines[3]


def test_a_clock_that_goes_back_starts_the_commands_again():
    probe = LatencyProbe()
    probe.on_cmd_vel(100.0)
    probe.on_cmd_vel(0.5)                                         # a new sim time
    probe.on_hypothesis(0.4, 0.38)
    assert probe.summary()["stamp_to_cmd_vel"]["max_ms"] == pytest.approx(120.0)
