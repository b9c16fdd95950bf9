#!/usr/bin/env python3
"""Render the route network of the relocalization benchmark (``omnicam bench relocalize``), then run it.

The network: corners (0,0) (80,0) (80,50) (0,50) (0,0) (40,0) (40,50) [m]
(a 80 x 50 m loop with a middle leg across it, 350 m), one snapshot every
0.2424 m (1444 snapshots; the crossings are passed twice), world seed 5,
the 160 px camera (config/sim_fisheye_160.yaml, cube faces 48 px), grey.
The queries: 100 of those poses (seeded choice), each moved 0.2 m to the
left and turned by a uniform random yaw, rendered in the same world.

    source scripts/env.sh
    /usr/bin/python3 src/rosstuhl_sim/bench/relocalize_network.py OUT [--bench] [--snapshots N ...]

writes OUT/memory_poses.csv, OUT/query_poses.csv, OUT/memory, OUT/queries
(visual memory folders, docs/simulation.md); with --bench it then runs
``omnicam bench relocalize`` on them (the table of docs/performance.md).
Rendering takes about 0.2 - 0.7 s per view on 2 busy cores.
"""
import argparse
import os
import sys

import numpy as np

CORNERS = [[0, 0], [80, 0], [80, 50], [0, 50], [0, 0], [40, 0], [40, 50]]
STEP, COUNT, QUERIES, SEED = 0.2426, 1444, 100, 5


def write_poses(out):
    from rosstuhl_sim import render_memory as rm
    poses = rm.route_poses(CORNERS, STEP)[:COUNT]
    rng = np.random.default_rng(1)
    q = rm.offset_poses(poses[rng.choice(len(poses), QUERIES, replace=False)], 0.2)
    q[:, 2] = np.angle(np.exp(1j * (q[:, 2] + rng.uniform(-np.pi, np.pi, len(q)))))
    paths = {}
    for name, p in (("memory_poses.csv", poses), ("query_poses.csv", q)):
        paths[name] = os.path.join(out, name)
        np.savetxt(paths[name], p, delimiter=",", header="x,y,yaw", comments="")
    return paths


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("out")
    p.add_argument("--bench", action="store_true", help="then run omnicam bench relocalize on the folders")
    p.add_argument("--snapshots", nargs="+", default=["1444", "10000", "100000"])
    args = p.parse_args(argv)
    from rosstuhl_sim import sim_render
    from rosstuhl_sim.sim_memory import main as sim_memory
    os.makedirs(args.out, exist_ok=True)
    poses = write_poses(args.out)
    calib = os.path.join(sim_render.CONFIG_DIR, "sim_fisheye_160.yaml")
    for folder, csv in (("memory", "memory_poses.csv"), ("queries", "query_poses.csv")):
        rc = sim_memory(["render", "--poses", poses[csv], "--world-route", poses["memory_poses.csv"], "--calib",
                         calib, "--seed", str(SEED), "--cube-size", "48", "--grey", "--quiet",
                         os.path.join(args.out, folder)])
        if rc:
            return rc
    if args.bench:
        from omnicam.cli import main as omnicam
        return omnicam(["bench", "relocalize", "--memory", os.path.join(args.out, "memory"),
                        "--queries", os.path.join(args.out, "queries"), "--snapshots", *args.snapshots])
    return 0


if __name__ == "__main__":
    sys.exit(main())
