#!/usr/bin/env python3
"""Per-view cost of the image aligner, measured side by side in one run.

    python3 src/rosstuhl_nav/bench/image_aligner_bench.py [--snapshots N] [--repeat R]

Prints, for a pipeline configuration (default config/pipeline_lbp.yaml) on
synthetic omnidirectional views (rosstuhl_nav.synthetic):
- the pipeline per image (paid once per snapshot at load, once per view),
- the VCA of one view against a window of 11 snapshots and against the whole memory,
- the ratio of what one view costs when snapshots are preprocessed at load
  versus re-preprocessing the window's snapshots for every view.
"""
import argparse
import json
import os
import time

import numpy as np
import yaml

from rosstuhl_nav import image_aligner, synthetic
from rosstuhl_nav.preprocessing import make_preprocessor


def best_of(fn, repeat):
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return min(times)


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--config", default=os.path.join(here, "..", "config", "pipeline_lbp.yaml"))
    parser.add_argument("--snapshots", type=int, default=1444)
    parser.add_argument("--repeat", type=int, default=5)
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
    reps = int(np.ceil(args.snapshots / len(snaps)))
    memory = np.concatenate([snaps] * reps)[: args.snapshots]   # content does not change the cost
    mem = image_aligner.SyntheticMemory(memory, np.arange(len(memory), dtype=np.int64), np.zeros(len(memory), bool))
    al = image_aligner.ImageAligner(pre, idf=config["idf"])
    al.load(mem)
    view = raw[len(raw) // 2]
    al.set_window(100, 111)
    t_window = best_of(lambda: al.align(view, info), args.repeat)
    al.set_window(0, -1)
    t_global = best_of(lambda: al.align(view, info), args.repeat)
    per_view_naive = t_window + 11 * t_pre   # re-preprocessing the 11 window snapshots for every view
    figures = {
        "config": os.path.basename(args.config), "panorama": list(snaps.shape[1:]), "snapshots": len(memory),
        "pipeline_ms": round(1e3 * t_pre, 2),
        "view_window11_ms": round(1e3 * t_window, 2),
        "view_global_ms": round(1e3 * t_global, 2),
        "preprocess_at_load_speedup": round(per_view_naive / t_window, 1),
        "load_s_for_memory": round(len(memory) * t_pre, 1),
    }
    print(json.dumps(figures))


if __name__ == "__main__":
    main()
