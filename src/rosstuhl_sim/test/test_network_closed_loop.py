"""junctions.yaml in closed loop: three routes taught as three memories, one repeat across all of them.

The real demo (``sim_demo``, its own ROS master on a free port), taught and repeated in a temporary
output folder and judged on ground truth: every place in order, each memory steering its own leg, the
quarter turns on the spot at the junctions J and C, and at B a quarter turn into the main road driven
back against its teaching (the localizer's turn at another memory's junction, once odometry is there;
docs/simulation.md, "Turning at a junction").  About 3-4 minutes on a loaded 2-core machine.
"""
import json
import os
import subprocess
import sys

import pytest
import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
DEMO = os.path.join(HERE, "..", "nodes", "sim_demo")


@pytest.mark.slow
@pytest.mark.long     # minutes of closed loop: scripts/test-long, not CI
@pytest.mark.timeout(900)
def test_a_repeat_across_three_memories_turns_at_the_junctions(tmp_path):
    with open(os.path.join(HERE, "..", "config", "scenarios", "junctions.yaml")) as f:
        scenario = yaml.safe_load(f)
    scenario["repeat"]["itinerary"] = ["A", "J", "C", "B", "J"]       # and back along the main road
    (tmp_path / "junctions.yaml").write_text(yaml.safe_dump(scenario))
    env = dict(os.environ, ROS_HOME=str(tmp_path / "home"))
    proc = subprocess.run([sys.executable, DEMO, "--scenario", str(tmp_path / "junctions.yaml"), "--out",
                           str(tmp_path / "out"), "--quiet"], capture_output=True, text=True, env=env, timeout=850)
    print(proc.stdout[-3000:], proc.stderr[-3000:])
    (folder,) = [line.split()[3] for line in proc.stdout.splitlines() if line.startswith("run: output in ")]
    with open(os.path.join(folder, "result.json")) as f:
        r = json.load(f)
    with open(os.path.join(os.path.dirname(os.path.dirname(folder)), "teach.json")) as f:
        taught = json.load(f)
    sessions = [taught["session"]] + [t["session"] for t in taught["routes"]]
    assert [t["name"] for t in taught["routes"]] == ["branch", "link"] and len(set(sessions)) == 3
    assert r["places_reached"] == ["A", "J", "C", "B", "J"], r["places"]
    # Each memory steered its own leg: a fair share of the hypotheses from each one.
    assert set(r["extra"]["steered_by"]) == set(sessions) and min(r["extra"]["steered_by"].values()) > 0.15
    assert r["cross_track_p95_m"] <= 0.25 and r["cross_track_max_m"] <= 0.4 and r["final_distance_m"] <= 0.3, r
    assert r["driven_m"] == pytest.approx(r["asked_m"], abs=0.5) and proc.returncode == 0
