#!/usr/bin/env python3
"""The lost detector's "risen best IDF" on recorded repeats (docs/performance.md, "When the chair is lost").

Usage: ``/usr/bin/python3 src/rosstuhl_sim/bench/lost_rise.py BAG [BAG ...]``: bags recorded during a
``sim_demo`` repeat (``rosbag record`` on its master) with ``visual_navigation/aligner/result``,
``.../localizer/hypothesis``, ``.../aligner/memory`` and ``sim/ground_truth``.  Per bag it prints, over the
results before a kidnap (the largest ground-truth jump over 1 m, 10 s or more after the first result), the
ratio the detector tests (``lost_detector.LostParams.rise_margin``): the window's best IDF, the median of
the last ``--frames`` results, over the ``--percentile`` of the last ``--baseline`` results' best IDFs; and
after a kidnap the first ``--show`` ratios and contrasts.  It also counts the route's results that the
off-odometry rule would doubt with and without the ratio.

No ROS master: it reads the bags with ``rosbag`` only.
"""
import argparse
import collections
import sys

import numpy as np

from rosstuhl_nav.lost_detector import LostParams

D = LostParams()   # the detector's defaults: the analysis asks what the shipped rule saw


def parse_args(argv):
    p = argparse.ArgumentParser(prog="lost_rise.py", description=__doc__.splitlines()[0])
    p.add_argument("bags", nargs="+", help="rosbag files of demo repeats")
    p.add_argument("--frames", type=int, default=D.rise_frames,
                   help=f"results the best IDF is a median over ({D.rise_frames})")
    p.add_argument("--baseline", type=int, default=D.baseline_results,
                   help=f"good results the baseline is taken over ({D.baseline_results})")
    p.add_argument("--percentile", type=float, default=D.baseline_percentile,
                   help=f"the baseline's percentile ({D.baseline_percentile:g})")
    p.add_argument("--threshold", type=float, default=1.0 + D.rise_margin,
                   help=f"ratio counted as risen ({1.0 + D.rise_margin:g})")
    p.add_argument("--show", type=int, default=20, help="ratios printed after a kidnap (20)")
    return p.parse_args(argv)


def read(path):
    """(travel per snapshot, [(stamp, indexes, idfs)], {stamp: hypothesis index}, truth (n, 3) t x y)."""
    import rosbag
    with rosbag.Bag(path) as bag:
        layouts = [m for _, m, _ in bag.read_messages(topics=["/visual_navigation/aligner/memory"]) if m.size]
        results = [(m.header.stamp.to_sec(), np.array(m.indexes), np.array(m.idfs))
                   for _, m, _ in bag.read_messages(topics=["/visual_navigation/aligner/result"])]
        hyps = {m.header.stamp.to_sec(): m.index
                for _, m, _ in bag.read_messages(topics=["/visual_navigation/localizer/hypothesis"])}
        truth = np.array([(m.header.stamp.to_sec(), m.pose.pose.position.x, m.pose.pose.position.y)
                          for _, m, _ in bag.read_messages(topics=["/sim/ground_truth"])])
    if not layouts or not results or len(truth) < 2:
        raise ValueError(f"{path}: no loaded memory, aligner results or ground truth recorded")
    return np.array(layouts[-1].travel), results, hyps, truth


def kidnap_time(results, truth):
    """Stamp of the largest ground-truth jump over 1 m at least 10 s after the first result (inf: none)."""
    jump = np.hypot(*np.diff(truth[:, 1:3], axis=0).T)
    jump[truth[1:, 0] < results[0][0] + 10.0] = 0.0
    k = int(np.argmax(jump))
    return truth[k + 1, 0] if jump[k] > 1.0 else np.inf


def rows(path, args):
    """(stamp, contrast, ratio, off odometry, after the kidnap) per result with a full baseline."""
    travel, results, hyps, truth = read(path)
    tk = kidnap_time(results, truth)
    recent, last = collections.deque(maxlen=args.baseline), collections.deque(maxlen=args.frames)
    out = []
    for t, idx, idfs in results:
        if len(idfs) < D.min_window or t not in hyps:
            continue
        last.append(idfs.min())
        if len(recent) == recent.maxlen:
            ratio = float(np.median(last)) / np.percentile(recent, args.percentile)
            off = abs(travel[idx[np.argmin(idfs)]] - travel[hyps[t]]) > D.off_m
            out.append((t, idfs.min() / np.median(idfs), ratio, off, t >= tk))
        if t < tk:
            recent.append(idfs.min())
    return np.array(out, dtype=float)


def main(argv):
    args = parse_args(argv)
    for path in args.bags:
        try:
            r = rows(path, args)
        except (OSError, ValueError) as exc:
            print(f"lost_rise.py: {exc}", file=sys.stderr)
            return 1
        route, after = r[r[:, 4] == 0], r[r[:, 4] == 1]
        off = (route[:, 1] > D.contrast_off) & (route[:, 3] > 0)
        p50, p99, top = np.percentile(route[:, 2], [50, 99, 100])
        print(f"{path}: {len(route)} route results, ratio p50 {p50:.2f} / p99 {p99:.2f} / max {top:.2f}; "
              f"off odometry with contrast > {D.contrast_off:g}: {int(off.sum())}, of them risen: "
              f"{int((off & (route[:, 2] > args.threshold)).sum())}")
        if len(after):
            print(f"  after the kidnap: ratio {np.round(after[:args.show, 2], 2).tolist()}, "
                  f"contrast {np.round(after[:args.show, 1], 2).tolist()}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
