"""Relocalization at scale on a small rendered network: the index's top-1 is brute force's, and the benchmark runs.

The memory is a small route network rendered in the simulated world (an L
with a spur, 0.25 m apart); the queries are rendered 0.2 m to the left of
some of its poses and turned, so brute force has a true nearest snapshot.
"""
import re

import numpy as np
import pytest
import yaml

from omnicam import vca
from omnicam.cli import main as omnicam_main
from omnicam.relocalize import GlobalIndex, IndexParams
from omnicam.relocalize_bench import DEFAULT_PIPELINE, load_folder
from rosstuhl_sim import render_memory as rm
from rosstuhl_sim.sim_memory import main

CAMERA = dict(projection="naive", model="small test camera", version="t", optics="fisheye", orientation="upward",
              width=160, height=160, pole=[79.5, 79.5], radius=79.0, border_radius=79.5, fov=3.735)


def write_poses(path, poses):
    path.write_text("x,y,yaw\n" + "".join(f"{x!r},{y!r},{yaw!r}\n" for x, y, yaw in poses))
    return str(path)


@pytest.fixture(scope="module")
def network(tmp_path_factory):
    """{'memory': folder, 'queries': folder} rendered in one world (seed 11)."""
    root = tmp_path_factory.mktemp("network")
    calib = root / "cam.yaml"
    calib.write_text(yaml.safe_dump(CAMERA))
    poses = rm.route_poses([[0, 0], [6, 0], [6, 4], [6, 0], [9, 0]], 0.25)
    rng = np.random.default_rng(3)
    q = rm.offset_poses(poses[rng.choice(len(poses), 8, replace=False)], 0.2)
    q[:, 2] += rng.uniform(-np.pi, np.pi, len(q))
    mem_csv = write_poses(root / "memory.csv", poses)
    out = {}
    for name, csv in (("memory", mem_csv), ("queries", write_poses(root / "queries.csv", q))):
        out[name] = str(root / name)
        assert main(["render", "--poses", csv, "--world-route", mem_csv, "--calib", str(calib), "--seed", "11",
                     "--cube-size", "48", "--grey", "--quiet", out[name]]) == 0
    return out


def test_index_top1_equals_brute_force_on_a_rendered_network(network):
    memory, idf = load_folder(network["memory"], DEFAULT_PIPELINE)
    queries, _ = load_folder(network["queries"], DEFAULT_PIPELINE)
    assert memory.shape[1:] == (36, 144) and idf == "sad"
    index = GlobalIndex.build(memory, idf, IndexParams(k=8))
    for view in queries:
        D, S = vca.localize(view, memory, idf)
        r = index.query(view, threads=1)
        assert (r.index, r.shift) == (int(np.argmin(D)), int(S[np.argmin(D)]))
        assert len(r.candidates) == 8 < len(memory)


def test_bench_relocalize_prints_one_line_per_size(network, capsys):
    rc = omnicam_main(["bench", "relocalize", "--memory", network["memory"], "--queries", network["queries"],
                       "--snapshots", "40", "300", "--k", "64", "--threads", "1"])
    assert rc == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].startswith("relocalization benchmark: ") and "cores" in lines[0]
    for line, n in zip(lines[1:], (40, 300)):
        m = re.fullmatch(rf"relocalize N={n}: ([\d.]+) ms/query \(brute force ([\d.]+) ms\), "
                         r"top-1 agreement ([\d.]+) %; CPU .* over 8 queries", line)
        assert m, line
        assert float(m.group(3)) >= 87.5   # at most one of the 8 queries differs
    assert len(lines) == 3


def test_bench_relocalize_needs_both_folders(capsys):
    assert omnicam_main(["bench", "relocalize", "--snapshots", "10"]) == 2
    assert "needs --memory and --queries" in capsys.readouterr().err
