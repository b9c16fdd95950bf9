"""suite_smoke: the real demo through the suite command's Dask path, on a 2-worker LocalCluster.

One run of ``opposite_turns`` (two 2 m-radius quarter turns in opposite
directions, repeated from the end back to the start: both legs against the
taught direction), taught and repeated by ``sim_demo`` in a worker process
with its own ROS master and ROS_HOME; the row comes from the demo's
result.json, which is measured on ``sim/ground_truth``.
"""
import csv
import os

import pytest

from rosstuhl_sim import suite as su

HERE = os.path.dirname(os.path.abspath(__file__))


@pytest.mark.slow
@pytest.mark.long     # minutes of closed loop: scripts/test-long, not CI (closed_loop.test holds the tight turn there)
@pytest.mark.timeout(900)
def test_the_smoke_suite_runs_the_real_demo_on_a_local_cluster(tmp_path, capsys):
    distributed = pytest.importorskip("distributed")
    suite_file = os.path.join(HERE, "..", "config", "suites", "smoke.yaml")
    shipped = os.path.join(HERE, "..", "config", "scenarios")
    out = str(tmp_path / "smoke")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as c:
        status = su.main([suite_file, "--out", out, "--scheduler", c.scheduler_address], shipped_scenarios=shipped)
    printed = capsys.readouterr().out
    print(printed)
    with open(os.path.join(out, "smoke.csv")) as f:
        (row,) = list(csv.DictReader(f))
    assert row["scenario"] == "opposite_turns" and row["reason"] != "no result", row
    assert os.path.isfile(os.path.join(out, "smoke.png")) and os.path.isfile(os.path.join(out, "smoke.md"))
    # The closed loop on a tight turn and reversed legs, judged from ground truth, with the converging law
    # (smoke.yaml) at the bounds this law met on a fresh clone (2026-12-24: every place reached in order,
    # cross-track mean 0.12 / p95 0.34 / max 0.42 m, final 0.04 m; the default feedforward law is held to
    # closer ones in closed_loop.test).
    assert row["places"] == "3/3", row
    assert float(row["cross_track_max_m"]) <= 0.6 and float(row["cross_track_mean_m"]) <= 0.25, row
    assert float(row["final_distance_m"]) <= 0.5, row
    assert status in (0, 1) and (status == 0) == (row["completed"] == "True")
