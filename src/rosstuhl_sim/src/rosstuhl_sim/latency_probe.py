"""The closed loop's own latency, measured from the outside on a running demo (issue 20.6), without ROS.

A probe on the demo's master (``nodes/latency_probe_node``, started by
``scripts/latency_bench``) hands every message it sees to
:class:`LatencyProbe` with its arrival time on the node's clock:

* ``visual_navigation/aligner/result`` and ``visual_navigation/localizer/hypothesis``
  carry the header of the camera view they were computed from, so
  ``arrival - header.stamp`` is the image stamp -> result (hypothesis) latency;
* ``cmd_vel`` has no header, so the command that carries a view is found
  by its value: the probe runs its own copy of the controller's core on the
  same hypotheses (:class:`rosstuhl_nav.route_following_controller.RouteFollowingController`
  with the controller's parameters) and **stamp -> next cmd_vel** is the
  arrival of the first ``cmd_vel`` at or after the view's stamp with the
  value that hypothesis gives, minus the stamp.  Not by arrival order: on a
  loaded machine the probe's callbacks run late, and a command that left the
  controller after its hypothesis often reaches the probe's callback first.
  Hypotheses whose command cannot be told apart (the same value as the
  hypothesis before, no such command within :data:`MATCH_WINDOW_S`: the
  controller idle, the goal over) are counted, not measured.

It also keeps the CPU time of each node (``/proc/<pid>/stat``, sampled by
the node) to report each node's share of a core over the repeat (the
first to the last hypothesis).  Times in seconds; figures in ms.
"""
import bisect
from dataclasses import dataclass

import numpy as np

from rosstuhl_base.node_params import check_text

MATCH_WINDOW_S = 1.0   # [s] a command later than this after a hypothesis is not its command


@dataclass(frozen=True)
class LatencyProbeNodeParams:
    """The latency_probe node's parameters (``~<field>``, read with rosstuhl_base.node_params)."""
    out: str = ""                                  # JSON file the summary is written to at shutdown ("": none)
    controller: str = "/route_following_controller"   # the route-following controller's node name

    def check(self):
        check_text("out", self.out, empty=True)
        check_text("controller", self.controller)


def spread(values_s):
    """{"n", "p50_ms", "p95_ms", "max_ms"} of latencies in seconds (NaN figures when there are none)."""
    v = np.asarray(values_s, dtype=float) * 1e3
    if v.size == 0:
        return {"n": 0, "p50_ms": float("nan"), "p95_ms": float("nan"), "max_ms": float("nan")}
    return {"n": int(v.size), "p50_ms": round(float(np.percentile(v, 50)), 1),
            "p95_ms": round(float(np.percentile(v, 95)), 1), "max_ms": round(float(v.max()), 1)}


def next_command(hypotheses, commands, window=MATCH_WINDOW_S):
    """(latencies [s], unmatched count) of the commands that carry each hypothesis' view.

    ``hypotheses``: (arrival, stamp, expected) in arrival order, ``expected``
    the command value the controller gives for it (None: not measured, e.g.
    not localized); ``commands``: (arrival, value) in arrival order.  The
    command of a hypothesis is the first one arriving at or after its
    view's stamp, within ``window`` of its arrival, with its expected value;
    a hypothesis expecting the same value as the one before is counted as
    unmatched (a keep-alive of that one would pass for it).
    """
    times = [t for t, _ in commands]
    out, unmatched, before = [], 0, None
    for arrival, stamp, expected in hypotheses:
        same, before = expected == before, expected
        if expected is None:
            continue
        found = None
        if not same:
            for i in range(bisect.bisect_left(times, stamp), len(times)):
                if times[i] - arrival > window:
                    break
                if commands[i][1] == expected:
                    found = times[i]
                    break
        if found is None:
            unmatched += 1
        else:
            out.append(found - stamp)
    return out, unmatched


def cpu_shares(samples, start, end):
    """{node: share of one core} over [start, end] from (time, node, cpu seconds) samples in time order.

    Per node: (cpu at the last sample <= end - cpu at the first sample >= start)
    / the time between those samples; nodes with fewer than two such samples are left out.
    """
    per = {}
    for t, node, cpu in samples:
        if start <= t <= end:
            per.setdefault(node, []).append((t, cpu))
    out = {}
    for node, rows in per.items():
        (t0, c0), (t1, c1) = rows[0], rows[-1]
        if t1 > t0:
            out[node] = round((c1 - c0) / (t1 - t0), 4)
    return out


class LatencyProbe:
    """Collects arrivals (node clock, s) and stamps (s); :meth:`summary` gives the figures."""

    def __init__(self):
        self.results, self.hypotheses, self.commands, self.cpu = [], [], [], []

    def on_result(self, arrival, stamp):
        self.results.append((arrival, stamp))

    def on_hypothesis(self, arrival, stamp, expected):
        """A hypothesis arrived; ``expected``: the command value it gives (None: not measured)."""
        self.hypotheses.append((arrival, stamp, expected))

    def on_cmd_vel(self, arrival, value):
        """A command (``value``: e.g. (linear.x, angular.z)) arrived."""
        if self.commands and arrival < self.commands[-1][0]:   # the clock went back (a new sim time): start again
            self.commands.clear()
        self.commands.append((arrival, value))

    def on_cpu(self, t, node, cpu_seconds):
        self.cpu.append((t, node, cpu_seconds))

    def summary(self):
        """Dict of the figures: stamp -> result / hypothesis / next cmd_vel spreads, unmatched count, CPU shares,
    and the raw arrivals (``raw``) they come from."""
        to_cmd, unmatched = next_command(self.hypotheses, self.commands)
        out = {"stamp_to_result": spread([a - s for a, s in self.results]),
               "stamp_to_hypothesis": spread([a - s for a, s, e in self.hypotheses if e is not None]),
               "stamp_to_cmd_vel": spread(to_cmd), "hypotheses_without_command": unmatched}
        if self.hypotheses:
            start, end = self.hypotheses[0][0], self.hypotheses[-1][0]   # the repeat
            out["repeat_s"] = round(end - start, 1)
            out["cpu_share"] = cpu_shares(self.cpu, start, end)
        out["raw"] = {"results": self.results, "hypotheses": self.hypotheses, "commands": self.commands}
        return out


def report_lines(summary):
    """The bench's printed lines of a :meth:`LatencyProbe.summary` (a dict, e.g. read back from JSON)."""
    lines = []
    for key, what in (("stamp_to_result", "image stamp -> aligner result"),
                      ("stamp_to_hypothesis", "image stamp -> hypothesis"),
                      ("stamp_to_cmd_vel", "image stamp -> next cmd_vel")):
        s = summary.get(key, spread([]))
        lines.append(f"{what}: p50 {s['p50_ms']} ms, p95 {s['p95_ms']} ms, max {s['max_ms']} ms (n = {s['n']})")
    unmatched = summary.get("hypotheses_without_command", 0)
    lines.append(f"localized hypotheses whose command could not be told apart: {unmatched}")
    shares = summary.get("cpu_share", {})
    if shares:
        top = sorted(shares.items(), key=lambda kv: -kv[1])
        lines.append(f"CPU over the repeat ({summary.get('repeat_s', 0)} s), % of a core: "
                     + ", ".join(f"{n} {100 * v:.1f}" for n, v in top))
    return lines
