#!/usr/bin/env python3
"""The lost detector's evidence on rendered views (docs/navigation.md, "When the chair is lost").

    /usr/bin/python3 src/rosstuhl_sim/bench/lost_evidence.py [WORLD_SEED ...]

A 20 m route (three legs) is rendered into a memory every 0.5 m; views
are rendered 0.2 m beside every second snapshot, yawed up to 0.3 rad, under
five appearances (good repeats) and as failures (kidnapped 3, 5 and 8 m
off the route and turned at random, a black and a grey image, the same
poses in another world).  Each view is aligned (LBP/PLD, the default
pipeline) with the 11 snapshots of the window around its true snapshot;
printed per case: the contrast (best over median IDF) and how often the
minimum lies more than 2 snapshots (1 m) from the true one, and the
fraction of views the default rule calls doubtful.  No ROS; about 2 min
per world on 2 cores.
"""
import collections
import math
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
PIPELINE = os.path.join(HERE, "..", "..", "rosstuhl_nav", "config", "pipeline_lbp.yaml")
CALIBRATION = os.path.join(HERE, "..", "config", "sim_fisheye.yaml")
CORNERS = [[0, 0], [8, 0], [8, 6], [3, 9]]
HALF_WINDOW = 5


def cases(Appearance):
    return {"taught sky": Appearance(), "gain 0.9": Appearance(gain=0.9),
            "night": Appearance(sky="night", gain=0.8, gamma=1.2, noise_sigma=4.0),
            "gain 0.6 gamma 1.5": Appearance(gain=0.6, gamma=1.5, noise_sigma=6.0),
            "moved objects": Appearance(moved_fraction=0.3, removed_fraction=0.1, seed=2),
            "sunset": Appearance(sky="sunset")}


def measure(seed):
    """{case: [(contrast, snapshots off), ...]} for world ``seed``."""
    from omnicam import models, vca
    from omnicam.relocalize_bench import load_pipeline
    from rosstuhl_sim import render_memory as rm
    from rosstuhl_sim.sim_render import Appearance, OmniRenderer
    from rosstuhl_sim.sim_world import SimWorld
    poses = rm.route_poses(CORNERS, 0.5)
    model = models.load_calibration(CALIBRATION)
    pipeline, pmodel = load_pipeline(PIPELINE, CALIBRATION)

    def renderer(app, world_seed):
        world = SimWorld.generate(seed=world_seed, paths=[poses[:, :2]], clearance=1.2)
        return OmniRenderer(world, model, camera_height=1.3, cube_size=128, appearance=app)

    def feat(img):
        return pipeline.apply(img, pmodel)[0]
    r = renderer(Appearance(), seed)
    memory = np.stack([feat(r.render(*p)) for p in poses])

    def evidence(view, i):
        a, b = max(0, i - HALF_WINDOW), min(len(memory), i + HALF_WINDOW + 1)
        d = np.asarray(vca.localize(view, memory[a:b], pipeline.default_idf)[0], float)
        return float(d.min() / np.median(d)), abs(a + int(np.argmin(d)) - i)
    rng = np.random.default_rng(1)
    beside = rm.offset_poses(poses, 0.2)
    idx = range(2, len(poses) - 2, 2)
    out = collections.defaultdict(list)
    for name, app in cases(Appearance).items():
        r.set_appearance(app)
        for i in idx:
            x, y, yaw = beside[i]
            out[name].append(evidence(feat(r.render(x, y, yaw + rng.uniform(-0.3, 0.3))), i))
    r.set_appearance(Appearance())
    for d in (3, 5, 8):
        for i in idx:
            x, y, _ = rm.offset_poses(poses[i:i + 1], d * rng.choice([-1, 1]))[0]
            out[f"kidnap {d} m"].append(evidence(feat(r.render(x, y, rng.uniform(-math.pi, math.pi))), i))
    shape = (model.height, model.width, 3)
    for name, value in (("black", 0), ("grey", 128)):
        view = feat(np.full(shape, value, np.uint8))
        out[name] = [evidence(view, i) for i in idx]
    other = renderer(Appearance(), seed + 100)
    out["another world"] = [evidence(feat(other.render(*poses[i])), i) for i in idx]
    r.close()
    other.close()
    return out


def main(argv):
    from rosstuhl_nav.lost_detector import Evidence, LostDetector
    seeds = [int(a) for a in argv] or [27, 3]
    print(f"lost evidence: LBP/PLD, window of {2 * HALF_WINDOW + 1}, worlds {seeds}, CPU {cpu()}")
    print(f"{'case':20s} {'world':>5s} {'views':>5s} {'contrast p50':>12s} {'max':>6s} {'off >1 m':>8s} "
          f"{'doubtful':>8s}")
    for seed in seeds:
        for name, rows in measure(seed).items():
            c = np.array([r[0] for r in rows])
            off = np.array([r[1] > 2 for r in rows])
            doubtful = [LostDetector().on_evidence(0.0, Evidence(contrast=float(k), off_odometry=bool(o))).state
                        != "localized" for k, o in zip(c, off)]
            print(f"{name:20s} {seed:5d} {len(rows):5d} {np.median(c):12.3f} {c.max():6.3f} {off.mean():8.0%} "
                  f"{np.mean(doubtful):8.0%}")
    return 0


def cpu():
    try:
        with open("/proc/cpuinfo") as f:
            return next(line.split(":", 1)[1].strip() for line in f if line.startswith("model name"))
    except (OSError, StopIteration):
        return "unknown"


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
