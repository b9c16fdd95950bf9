"""network_bench's own arithmetic: snapshot poses, plan lengths, disk sums (the measurement itself renders
and loads for minutes: docs/performance.md, "A kilometre network's memories")."""
import importlib.util
import os

import numpy as np
import pytest

from rosstuhl_nav.planner import PlannedSegment, Plan
from rosstuhl_sim.sim_scenario import load_scenario

HERE = os.path.dirname(os.path.abspath(__file__))
spec = importlib.util.spec_from_file_location("network_bench", os.path.join(HERE, "..", "bench", "network_bench.py"))
bench = importlib.util.module_from_spec(spec)
spec.loader.exec_module(bench)
SCENARIO = os.path.join(HERE, "..", "config", "scenarios", "junctions.yaml")


def test_snapshots_every_half_metre_with_each_place_at_its_nearest():
    sc = load_scenario(SCENARIO)
    poses, places = bench.route_poses(sc.route)          # the main road: A at 0 m, J at 15 m, B at 27 m
    assert len(poses) == 55 and np.allclose(np.diff(poses[:, 0]), 0.5)
    assert places == {0: "A", 30: "J", 54: "B"}


def test_a_plan_is_as_long_as_its_segments_on_their_routes():
    sc = load_scenario(SCENARIO)
    plan = Plan([PlannedSegment("m", 0, 1, False, "A", "J", 31), PlannedSegment("b", 0, 1, False, "J", "C", 25)])
    assert bench.plan_length(sc, plan) == pytest.approx(27.0)


def test_disk_bytes_counts_bags_and_packs_apart(tmp_path):
    from rosstuhl_nav.storage import Storage
    storage = Storage(str(tmp_path))
    for kind, name, size in (("snapshots", "a.bag", 100), ("snapshots", "a.k.pack", 7), ("places", "a.bag", 3),
                             ("raw", "a.bag", 1000)):
        os.makedirs(tmp_path / kind, exist_ok=True)
        (tmp_path / kind / name).write_bytes(b"x" * size)
    assert bench.disk_bytes(storage) == {"snapshots": 100, "places": 3, "raw": 1000, "packs": 7}
    assert "cores, load average" in bench.cpu_line()
