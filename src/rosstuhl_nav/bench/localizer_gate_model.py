#!/usr/bin/env python3
"""How often the localizer ends a route early or late, on modelled views (docs/navigation.md, the odometry gate).

    /usr/bin/python3 src/rosstuhl_nav/bench/localizer_gate_model.py [--routes 300]   (after source scripts/env.sh)

The localizer core alone (rosstuhl_nav.localizer), fed odometry and aligner
results of a chair driving a 5 m route (12 snapshots 0.45 m apart): views
are sharp every third frame (IDF 20 + 60 m^-1 x distance to the snapshot,
minimum at the snapshot nearest the chair), noisy between (40 + 25 x
distance + Gaussian noise), and 3 % of them match a snapshot two spacings
ahead best (as the view that ended sim_remotes.test's repeat 0.86 m short,
2026-12-24).  A route ends when the last place is reached.  Printed per
configuration (gate, gate_gain, end_m) and noise level: how far short of
the last snapshot the chair was then (negative: past it), and how many
routes ended more than 0.8 m short.  A model, not the closed loop: it ranks
configurations; the closed-loop runs in docs/performance.md judge them.
"""
import math

import numpy as np
from omnicam.cli_args import OneLineParser, int_in

from rosstuhl_nav.localizer import Localizer, LocalizerParams

CONFIGS = [  # (gate [m], gate_gain, end_m [m], what it is)
    (1.0, 1.0, math.inf, "the first gate"),
    (0.6, 1.0, math.inf, "narrowed on the same centre"),
    (0.6, 0.5, math.inf, "odometry's position as the centre"),
    (1.0, 1.0, 0.3, "the first gate with the end rule"),
    (0.6, 0.5, 0.3, "end_m 0.3"),
    (0.6, 0.5, 0.15, "the defaults"),
]


def route(params, seed, sigma, step, spacing=0.45, size=12, outlier=0.03):
    """How far short of the last snapshot [m] the chair was when the last place was reached."""
    rng = np.random.default_rng(seed)
    loc = Localizer(params)
    loc.set_memory(size, ["A", "B"], [0, size - 1], travel=spacing * np.arange(size))
    x = 0.0
    loc.on_odometry(0.0, 0.0)
    for k in range(5000):
        h = loc.hypothesis.index if loc.hypothesis else 0
        idx = np.arange(max(0, h - 5), min(size, h + 6))
        d = np.abs(spacing * idx - x)
        if rng.random() < outlier:
            idfs = 40 + 25 * np.abs(spacing * idx - (x + 2 * spacing)) + rng.normal(0, 3, len(idx))
        elif k % 3 == 0:
            idfs = 20 + 60 * d
        else:
            idfs = 40 + 25 * d + rng.normal(0, sigma, len(idx))
        u = loc.on_result(k * 0.1, idx, idfs, np.zeros(len(idx)), np.zeros(len(idx), bool))
        if len(u.places_reached) == 2:
            break
        x += step
        loc.on_odometry(x, 0.0)
    return spacing * (size - 1) - x


def main(argv=None):
    p = OneLineParser(description=__doc__.splitlines()[0])
    p.add_argument("--routes", type=int_in(1, 100000), default=300, help="routes per configuration and noise level")
    args = p.parse_args(argv)
    for sigma, step in ((10.0, 0.05), (15.0, 0.1)):
        print(f"noise sigma {sigma:g}, {step:g} m of travel per view:")
        for gate, gain, end, what in CONFIGS:
            params = LocalizerParams(gate=gate, gate_gain=gain, end_m=end)
            short = np.array([route(params, s, sigma, step) for s in range(args.routes)])
            print(f"  gate {gate:g} m, gate_gain {gain:g}, end_m {end:g} ({what}): short of the end p50 "
                  f"{np.median(short):.2f} m, p95 {np.percentile(short, 95):.2f} m, most {short.max():.2f} m, "
                  f"past it at most {max(0.0, -short.min()):.2f} m; more than 0.8 m short: "
                  f"{int((short > 0.8).sum())}/{args.routes}")


if __name__ == "__main__":
    main()
