#!/usr/bin/env python3
"""Per-view cost of the image aligner, measured side by side in one run.

    python3 src/rosstuhl_nav/bench/image_aligner_bench.py [--config FILE] [--snapshots N ...] [--loop-max N]

Prints the CPU, then one JSON line per memory size N, for a pipeline
configuration (default config/pipeline_lbp.yaml) on synthetic
omnidirectional views (rosstuhl_nav.synthetic):
- the pipeline per image (paid once per snapshot at load, once per view),
- one view against a window of 11 snapshots (with off-route directions), the
  aligner's way and the per-snapshot loop of before, side by side,
- one global view (all N snapshots, the aligner's defaults: sub-column
  headings, off-route directions at 45 deg) three ways: the off-route
  directions through ``omnicam.off_route.off_route_direction`` once per
  snapshot (the aligner before the batch), through one
  ``off_route_directions`` call (the aligner now), and with ``off_route``
  off; with the ratios, and whether the two ways gave identical offsets,
- the ratio of what one view costs when snapshots are preprocessed at load
  versus re-preprocessing the window's snapshots for every view,
- the same global view through the relocalization index
  (``~global_index_above`` below N: the exact VCA and off-route term on the
  index's ``~global_candidates`` = 256 snapshots only), and whether its best
  snapshot is brute force's.
Global-view times are wall time (``*_ms``) and process CPU time over every
thread (``*_cpu_ms``), each the least of the repeats, with the load average:
on a machine shared with other work the wall time mostly measures the
others, the CPU time what the aligner ran.
The per-snapshot loop is timed once (not best of R) above ``--loop-max``
snapshots' worth of repeats, and skipped beyond it.
"""
import argparse
import json
import os
import time

import numpy as np
import yaml

from omnicam import vca
from omnicam.off_route import off_route_direction
from rosstuhl_base.cpu_info import cpu_model
from rosstuhl_nav import image_aligner, synthetic
from rosstuhl_nav.image_aligner import ImageAlignerNodeParams
from rosstuhl_nav.preprocessing import make_preprocessor


def best_of(fn, repeat):
    """The least wall time of ``repeat`` calls [s]."""
    return best_of_wall_cpu(fn, repeat)[0]


def best_of_wall_cpu(fn, repeat):
    """The least wall time and the least process CPU time (every thread) of ``repeat`` calls [s].

    On a loaded machine the wall time waits for the other processes; the
    CPU time counts only what the call itself ran.
    """
    wall, cpu = [], []
    for _ in range(repeat):
        t, c = time.perf_counter(), time.process_time()
        fn()
        cpu.append(time.process_time() - c)
        wall.append(time.perf_counter() - t)
    return min(wall), min(cpu)


def align_per_snapshot_loop(al, image, info):
    """:meth:`ImageAligner.align` as it was before the batch: the off-route direction once per snapshot."""
    start, end = al.window
    query = np.asarray(al.preprocess(image, info))
    snapshots = al.memory.images[start:end]
    curves = vca.rotational_idfs(query, snapshots, idf=al.idf, threads=al.threads)
    S, D = vca.refine_shifts(curves)
    width = query.shape[1]
    headings = np.asarray(vca.heading_from_shift(np.asarray(S), width), dtype=float)
    whole = np.rint(np.asarray(S)).astype(int) % width
    offsets = np.array([off_route_direction(query, snap, int(k), idf=al.idf,
                                            half_width_deg=al.off_route_half_width_deg).tx
                        for snap, k in zip(snapshots, whole)])
    idx = np.arange(start, end)
    return idx, headings, np.asarray(D, dtype=float), al.memory.stamps[idx], al.memory.reverse[idx], offsets


def global_index(pre, config, mem, view, info, brute, repeat, threads):
    """The global view through the relocalization index: wall / CPU ms, and is its best snapshot brute force's."""
    al = image_aligner.ImageAligner(pre, idf=config["idf"], global_index_above=1, threads=threads)
    al.load(mem)
    al.set_window(0, -1)
    t, c = best_of_wall_cpu(lambda: al.align(view, info), repeat)
    out = al.align(view, info)
    same = int(out[0][np.argmin(out[2])]) == int(brute[0][np.argmin(brute[2])])
    return {"global_index_ms": round(1e3 * t, 2), "global_index_cpu_ms": round(1e3 * c, 2),
            "global_index_candidates": int(len(out[0])), "global_index_same_best": bool(same)}


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--config", default=os.path.join(here, "..", "config", "pipeline_lbp.yaml"))
    parser.add_argument("--snapshots", type=int, nargs="+", default=[1444, 10000, 50000])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--threads", type=int, default=ImageAlignerNodeParams.threads,
                        help="VCA threads, as the node's ~threads (default %(default)s: all cores)")
    parser.add_argument("--loop-max", type=int, default=10000,
                        help="largest N whose per-snapshot loop is timed (default 10000)")
    args = parser.parse_args()
    from omnicam.msg import OmniCameraInfo
    with open(args.config) as f:
        config = yaml.safe_load(f)
    pre = make_preprocessor(config["pipeline"])
    info = OmniCameraInfo(**synthetic.omni_model())
    poses = synthetic.route([(0, 0), (30, 0)], step=0.5)
    world = synthetic.World(1, avoid=poses[:, :2])
    raw = [world.omni_image(*p) for p in poses]
    t_pre = best_of(lambda: pre(raw[0], info), args.repeat)
    snaps = np.stack([pre(im, info) for im in raw])
    # A view 0.3 m beside the route: off-route directions with votes.
    view = world.omni_image(poses[len(poses) // 2][0], poses[len(poses) // 2][1] + 0.3, poses[len(poses) // 2][2])
    print(json.dumps({"cpu": cpu_model(), "cores": os.cpu_count(), "threads": args.threads, "simd": vca.simd_level(),
                      "config": os.path.basename(args.config), "panorama": list(snaps.shape[1:])}))
    for n in args.snapshots:
        reps = int(np.ceil(n / len(snaps)))
        memory = np.concatenate([snaps] * reps)[:n]   # content does not change the cost
        mem = image_aligner.SyntheticMemory(memory, np.arange(n, dtype=np.int64), np.zeros(n, bool))
        al = image_aligner.ImageAligner(pre, idf=config["idf"], threads=args.threads)
        al.load(mem)
        al.set_window(min(100, n - 11), min(111, n))
        t_window, cpu_window = best_of_wall_cpu(lambda: al.align(view, info), args.repeat)
        t_window_loop, cpu_window_loop = best_of_wall_cpu(lambda: align_per_snapshot_loop(al, view, info), args.repeat)
        al.set_window(0, -1)
        t_batch, cpu_batch = best_of_wall_cpu(lambda: al.align(view, info), args.repeat)
        new = al.align(view, info)
        figures = {"snapshots": n, "pipeline_ms": round(1e3 * t_pre, 2), "view_window11_ms": round(1e3 * t_window, 2),
                   "view_window11_cpu_ms": round(1e3 * cpu_window, 2),
                   "view_window11_loop_cpu_ms": round(1e3 * cpu_window_loop, 2),
                   "view_window11_loop_over_batch_cpu": round(cpu_window_loop / max(cpu_window, 1e-9), 2),
                   "global_batch_ms": round(1e3 * t_batch, 2), "global_batch_cpu_ms": round(1e3 * cpu_batch, 2)}
        if n <= args.loop_max:
            loop_repeat = max(1, min(args.repeat, args.loop_max // n))
            t_loop, cpu_loop = best_of_wall_cpu(lambda: align_per_snapshot_loop(al, view, info), loop_repeat)
            old = align_per_snapshot_loop(al, view, info)
            figures.update(global_loop_ms=round(1e3 * t_loop, 1), loop_over_batch=round(t_loop / t_batch, 1),
                           loop_over_batch_cpu=round(cpu_loop / cpu_batch, 1),
                           identical=bool(np.array_equal(old[5], new[5]) and np.array_equal(old[2], new[2])))
        figures.update(global_index(pre, config, mem, view, info, new, args.repeat, args.threads))
        al.off_route = False
        t_off, cpu_off = best_of_wall_cpu(lambda: al.align(view, info), args.repeat)
        per_view_naive = t_window + 11 * t_pre   # re-preprocessing the 11 window snapshots for every view
        figures.update(global_off_route_off_ms=round(1e3 * t_off, 2),
                       global_off_route_off_cpu_ms=round(1e3 * cpu_off, 2),
                       batch_over_off=round(t_batch / t_off, 2), batch_over_off_cpu=round(cpu_batch / cpu_off, 2),
                       batch_cpu_us_per_snapshot=round(1e6 * (cpu_batch - cpu_off) / n, 2),
                       load_average=round(os.getloadavg()[0], 1),
                       offsets_nonzero=int(np.count_nonzero(new[5])),
                       preprocess_at_load_speedup=round(per_view_naive / t_window, 1),
                       load_s_for_memory=round(n * t_pre, 1),
                       memory_mb=round(image_aligner.plan_bytes(n, snaps[0]) / 1e6, 1))
        print(json.dumps(figures), flush=True)


if __name__ == "__main__":
    main()
