"""The latency probe's arithmetic (LatencyProbe): finding the command that carries each view, spreads, CPU shares."""
import math

import pytest

from rosstuhl_sim.latency_probe import LatencyProbe, cpu_shares, next_command, report_lines, spread


def test_spread_in_milliseconds_and_empty_is_nan():
    s = spread([0.010, 0.020, 0.030, 0.040, 0.100])
    assert s["n"] == 5 and s["p50_ms"] == 30.0 and s["max_ms"] == 100.0 and 40.0 < s["p95_ms"] < 100.0
    e = spread([])
    assert e["n"] == 0 and math.isnan(e["p95_ms"])


def test_the_carrying_command_is_the_first_with_its_value_after_the_view():
    A, B, C = (0.5, 0.1), (0.5, 0.2), (0.5, 0.3)
    hyps = [(1.050, 1.000, A), (1.150, 1.100, B), (5.000, 4.950, C)]      # (arrival, view stamp, expected)
    cmds = [(0.990, A), (1.052, A), (1.100, A), (1.148, B), (1.200, B)]   # keep-alives repeat a value
    lat, unmatched = next_command(hyps, cmds)
    # 0.990 came before the view was taken; 1.148 overtook its hypothesis (1.150) on the way to the probe.
    assert lat == pytest.approx([0.052, 0.048])
    assert unmatched == 1                                          # no command with C's value after 4.95 s


def test_a_repeated_value_or_an_unlocalized_view_is_not_measured():
    A, B = (0.5, 0.1), (0.5, 0.3)
    hyps = [(1.05, 1.0, A), (1.15, 1.1, A), (1.25, 1.2, None), (1.35, 1.3, B)]
    cmds = [(1.06, A), (1.16, A), (1.26, (0.0, 0.0)), (1.36, B)]
    lat, unmatched = next_command(hyps, cmds)
    assert lat == pytest.approx([0.06, 0.06]) and unmatched == 1   # the second view's command repeats the first's


def simulate(triggered, frames=300, fps=13.1, through=0.040, reaction=0.002, probe_late=0.0):
    """Commands of a controller on a 20 Hz timer or triggered per hypothesis; the probe sees hypotheses late.

    (A camera rate that is no simple fraction of the timer's, so the timer's wait takes every phase.)
    """
    stamps = [k / fps for k in range(frames)]
    at_controller = [s + through for s in stamps]
    value = [(0.5, 0.001 * (k + 1)) for k in range(frames)]
    if triggered:
        cmds = [(a + reaction, v) for a, v in zip(at_controller, value)]
    else:
        cmds, k = [], -1
        for t in [k / 20 + 0.013 for k in range(int(frames / fps * 20) + 20)]:
            while k + 1 < frames and at_controller[k + 1] <= t:
                k += 1
            if k >= 0:
                cmds.append((t, value[k]))
    hyps = [(a + probe_late, s, v) for a, s, v in zip(at_controller, stamps, value)]
    return next_command(hyps, cmds)


def test_a_timer_driven_controller_shows_its_wait_and_a_triggered_one_does_not():
    old, _ = simulate(False)
    new, unmatched = simulate(True)
    assert unmatched == 0 and spread(new)["max_ms"] == pytest.approx(42.0)
    assert 60.0 < spread(old)["p95_ms"] <= 90.0                   # up to a whole timer period more
    assert spread(old)["p50_ms"] > spread(new)["p50_ms"] + 15.0


def test_a_probe_that_wakes_late_still_finds_the_triggered_command():
    late, unmatched = simulate(True, probe_late=0.100)           # the probe sees each hypothesis 100 ms late
    assert unmatched == 0 and spread(late)["max_ms"] == pytest.approx(42.0)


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
        probe.on_hypothesis(t + 0.035, t, None if k == 3 else (0.5, 0.01 * k))   # one unlocalized view
        probe.on_cmd_vel(t + 0.037, (0.5, 0.01 * k))
        probe.on_cpu(t, "/recorder", 0.001 * k)
    s = probe.summary()
    assert s["stamp_to_result"]["n"] == 10 and s["stamp_to_result"]["p50_ms"] == pytest.approx(30.0)
    assert s["stamp_to_hypothesis"]["n"] == 9
    assert s["stamp_to_cmd_vel"]["n"] == 9 and s["stamp_to_cmd_vel"]["max_ms"] == pytest.approx(37.0)
    assert s["hypotheses_without_command"] == 0 and s["repeat_s"] == pytest.approx(0.9)
    assert s["cpu_share"]["/recorder"] == pytest.approx(0.01)
    lines = report_lines(s)
    assert lines[2].startswith("image stamp -> next cmd_vel: p50 37.0 ms") and "/recorder 1.0" in lines[-1]
    assert lines[3].endswith("could not be told apart: 0") and len(s["raw"]["commands"]) == 10


def test_a_clock_that_goes_back_starts_the_commands_again():
    probe = LatencyProbe()
    probe.on_cmd_vel(100.0, (0.5, 0.0))
    probe.on_cmd_vel(0.5, (0.5, 0.1))                            # a new sim time
    probe.on_hypothesis(0.4, 0.38, (0.5, 0.1))
    assert probe.summary()["stamp_to_cmd_vel"]["max_ms"] == pytest.approx(120.0)


@pytest.mark.parametrize("values, message", [
    ({"out": [1, 2]}, "~out: expected a string"),
    ({"controller": ""}, "~controller must not be empty"),
    ({"controller": "x" * 5000}, "~controller must be at most"),
])
def test_the_nodes_parameters_are_checked(values, message):
    """``~out`` as a list was taken (and the node ran on), ``~controller`` a traceback (issue 21.7's table)."""
    from rosstuhl_base.node_params import read_params
    from rosstuhl_sim.latency_probe import LatencyProbeNodeParams
    with pytest.raises(ValueError, match=message):
        read_params(LatencyProbeNodeParams, lambda name, default: values.get(name[1:], default))
