"""Scenario suites: the file, the product of runs, resuming, the table and the figure.

The runs here are a small Python program that answers as the demo does (its
``run: output in DIR`` line and a result.json there), so that scheduling,
resuming and the Dask path are checked in seconds; ``suite_smoke`` in
test_suite_cluster.py runs the real demo through the same code.
"""
import os
import sys
import textwrap

import pytest

from rosstuhl_sim import suite as su

SHIPPED = os.path.join(os.path.dirname(__file__), "..", "config", "scenarios")
SUITES = os.path.join(os.path.dirname(__file__), "..", "config", "suites")

# Answers like sim_demo: completed unless the seed is odd; cross-track from the seed.
FAKE_DEMO = textwrap.dedent("""
    import json, os, sys
    a = sys.argv[1:]
    out, seed = a[a.index("--out") + 1], int(a[a.index("--chair-seed") + 1])
    folder = os.path.join(out, "runs", "r%d_%s" % (seed, a[a.index("--law") + 1]))
    os.makedirs(folder, exist_ok=True)
    with open(os.path.join(folder, "result.json"), "w") as f:
        json.dump({"completed": seed % 2 == 0, "itinerary": ["A", "B"], "places_reached": ["A", "B"][:2 - seed % 2],
                   "cross_track_mean_m": 0.01 * seed, "cross_track_p95_m": 0.02 * seed,
                   "cross_track_max_m": 0.03 * seed, "final_distance_m": 0.1, "reason": "reached B",
                   "asked_m": 10.0, "driven_m": 10.0 - 0.5 * seed}, f)
    with open(os.path.join(out, "calls.txt"), "a") as f:
        f.write(" ".join(a) + "\\n")
    print("run: output in " + folder)
    sys.exit(0 if seed % 2 == 0 else 1)
""")


def write(tmp_path, text, name="s.yaml"):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return str(path)


def fake(tmp_path):
    path = tmp_path / "fake_demo.py"
    path.write_text(FAKE_DEMO)
    return (sys.executable, str(path))


def test_the_shipped_suites_load_and_name_at_least_eight_scenario_families():
    families = su.load_suite(os.path.join(SUITES, "families.yaml"), SHIPPED)
    scenarios = {os.path.basename(r.scenario) for r in families.runs}
    assert len(scenarios) >= 8 and len(families.runs) == len(scenarios) * 3 * 2
    assert su.load_suite(os.path.join(SUITES, "smoke.yaml"), SHIPPED).runs[0].law == "converging"
    turns = su.load_suite(os.path.join(SUITES, "turns.yaml"), SHIPPED)
    assert {r.law for r in turns.runs} == {"converging", "feedforward"} and len(turns.runs) == 2 * 3 * 2
    lost = su.load_suite(os.path.join(SUITES, "lost.yaml"), SHIPPED)
    assert len(lost.runs) == 32 and {r.fault for r in lost.runs} == {"", "kidnap", "cover", "freeze"}
    assert len(su.load_suite(os.path.join(SUITES, "lost_smoke.yaml"), SHIPPED).runs) == 8


def test_the_long_haul_asks_for_at_least_5_km_of_repeats_on_the_campus():
    from rosstuhl_sim.sim_scenario import load_scenario
    haul = su.load_suite(os.path.join(SUITES, "long_haul.yaml"), SHIPPED)
    assert {os.path.basename(r.scenario) for r in haul.runs} == {"campus.yaml"} and len(haul.runs) >= 3
    asked = sum(load_scenario(r.scenario).itinerary_length() for r in haul.runs)
    assert asked >= 5000.0 and len({r.seed for r in haul.runs}) == len(haul.runs)
    campus = load_scenario(haul.runs[0].scenario)
    assert campus.timeout >= 2.5 * campus.itinerary_length()      # [s] of simulated time: 0.4 m/s with turns


def test_the_autonomy_rate_rounds_down():
    assert su.autonomy_percent(5369.9, 5370.0) == "99.99" and su.autonomy_percent(10.0, 10.0) == "100.00"
    assert su.autonomy_percent(12.0, 10.0) == "100.00" and su.autonomy_percent(0.0, 10.0) == "0.00"
    assert su.autonomy_percent(9.9949, 10.0) == "99.94"


def test_runs_are_the_product_grouped_by_scenario_with_unique_ids(tmp_path):
    (tmp_path / "mine.yaml").write_text(open(os.path.join(SHIPPED, "short.yaml")).read())
    path = write(tmp_path, """
        scenarios: [opposite_turns, mine.yaml]
        seeds: [0, 1]
        laws: [converging, dissertation]
        appearances: [{}, {sky: night}]
    """)
    s = su.load_suite(path, SHIPPED)
    assert len(s.runs) == 2 * 2 * 2 * 2 and s.name == "s"
    assert [os.path.basename(r.scenario) for r in s.runs[:8]] == ["opposite_turns.yaml"] * 8
    assert s.runs[8].scenario == str(tmp_path / "mine.yaml")         # relative to the suite file
    assert len({r.id for r in s.runs}) == len(s.runs)
    assert [len(g) for g in su.tasks(s)] == [8, 8]
    night = next(r for r in s.runs if r.appearance)
    assert night.argv("OUT")[-2:] == ["--appearance", '{"sky": "night"}']


@pytest.mark.parametrize("text, words", [
    ("[1, 2]", "a suite is a mapping"),
    ("scenarios: [short]\nspeed: 2", "unknown key 'speed'"),
    ("scenarios: []", "scenarios must be a non-empty list"),
    ("scenarios: [nowhere]", "'nowhere' is neither a file nor a shipped scenario (campus, default, "),
    ("scenarios: [short]\nseeds: [1.5]", "seeds: '1.5' is not a int"),
    ("scenarios: [short]\nlaws: [fast]", "laws: unknown law 'fast'"),
    ("scenarios: [short]\nappearances: [{sky: moon}]", "sky: unknown sky 'moon'"),
    ("scenarios: [short]\ntimeout: .nan", "timeout must be a positive number"),
    ("scenarios: [short]\nname: 'a b'", "name must be 1-64 letters"),
    ("scenarios: [short]\nseeds: [" + ", ".join(map(str, range(10001))) + "]", "more than 10000"),
    ("{{{", "cannot read the suite"),
])
def test_a_bad_suite_is_one_line_naming_file_and_key(tmp_path, text, words):
    path = write(tmp_path, text)
    with pytest.raises(su.SuiteError) as err:
        su.load_suite(path, SHIPPED)
    assert str(err.value).startswith(path + ": ") and words in str(err.value) and "\n" not in str(err.value)


# Answers like sim_demo --fault: the kidnap stops in 1.2 s and aborts, the cover never stops; a good run is
# aborted by a localization failure when its seed is odd.
FAULT_DEMO = textwrap.dedent("""
    import json, os, sys
    a = sys.argv[1:]
    out, seed = a[a.index("--out") + 1], int(a[a.index("--chair-seed") + 1])
    fault = a[a.index("--fault") + 1] if "--fault" in a else ""
    folder = os.path.join(out, "runs", "r%d_%s" % (seed, fault))
    os.makedirs(folder, exist_ok=True)
    if fault:
        r = {"fault": fault, "standstill_s": 1.2 if fault == "kidnap" else None, "aborted": fault == "kidnap",
             "completed": fault == "kidnap", "reason": "localization failure: x", "itinerary": ["A", "B"],
             "places_reached": []}
    else:
        r = {"completed": seed == 0, "itinerary": ["A", "B"], "places_reached": ["A", "B"][:2 - seed],
             "cross_track_p95_m": 0.1, "reason": "reached B" if seed == 0 else "localization failure: y"}
        if seed == 0:      # seed 1 as a demo before the autonomy figures: nothing known driven
            r.update(asked_m=14.0, driven_m=14.0)
    with open(os.path.join(folder, "result.json"), "w") as f:
        json.dump(r, f)
    print("run: output in " + folder)
""")


def test_fault_runs_are_rows_of_their_own_with_standstill_and_abort(tmp_path):
    s = su.load_suite(write(tmp_path, "scenarios: [short]\nseeds: [0, 1]\nfaults: [none, kidnap, cover]"), SHIPPED)
    expected = [("", 0), ("", 1), ("kidnap", 0), ("kidnap", 1), ("cover", 0), ("cover", 1)]
    assert [(r.fault, r.seed) for r in s.runs] == expected
    assert s.runs[2].argv("OUT")[-2:] == ["--fault", "kidnap"] and "--fault" not in s.runs[0].argv("OUT")
    plain = su.load_suite(write(tmp_path, "scenarios: [short]\nseeds: [0, 1]", "p.yaml"), SHIPPED)
    assert [r.id for r in plain.runs] == [r.id for r in s.runs[:2]]     # ids of good runs as before faults
    path = tmp_path / "fault_demo.py"
    path.write_text(FAULT_DEMO)
    rows = su.run_suite(s, str(tmp_path / "out"), command=(sys.executable, str(path)), progress=lambda line: None)
    assert [(r["fault"], r["completed"], r["aborted"], r["standstill_s"]) for r in rows] == [
        ("none", True, False, None), ("none", False, True, None), ("kidnap", True, True, 1.2),
        ("kidnap", True, True, 1.2), ("cover", False, False, None), ("cover", False, False, None)]
    assert su.summary_line(rows) == ("1/2 runs completed; worst cross-track p95 0.1 m; false aborts 1/2; "
                                     "autonomy rate 49.50 % (14.0 of 28.3 m); "
                                     "failures stopped within 2 s and aborted 2/4 (slowest standstill 1.2 s)")
    # short.yaml's A -> B -> C is 14.28 m: the run without figures asked for it and is known to have driven none
    assert [(r["asked_m"], r["driven_m"]) for r in rows[:3]] == [(14.0, 14.0), (14.28, 0.0), (None, None)]
    with pytest.raises(su.SuiteError, match="faults: unknown fault 'fog'"):
        su.load_suite(write(tmp_path, "scenarios: [short]\nfaults: [fog]"), SHIPPED)


def test_a_bad_scenario_in_a_suite_is_refused_before_anything_runs(tmp_path):
    (tmp_path / "bad.yaml").write_text("name: bad\nroute: {legs: [{straight: .nan}]}\n")
    with pytest.raises(su.SuiteError, match=r"s\.yaml: scenarios: .*bad\.yaml"):
        su.load_suite(write(tmp_path, "scenarios: [bad.yaml]"), SHIPPED)


def test_a_suite_runs_each_run_once_and_resumes_where_it_stopped(tmp_path):
    s = su.load_suite(write(tmp_path, "scenarios: [short, opposite_turns]\nseeds: [0, 1]"), SHIPPED)
    out, lines = str(tmp_path / "out"), []
    rows = su.run_suite(s, out, jobs=2, progress=lines.append, command=fake(tmp_path))
    assert [r["run"] for r in rows] == [r.id for r in s.runs] and len(lines) == 4
    assert [(r["scenario"], r["seed"], r["completed"], r["exit"], r["places"]) for r in rows] == [
        ("short", 0, True, 0, "2/2"), ("short", 1, False, 1, "1/2"),
        ("opposite_turns", 0, True, 0, "2/2"), ("opposite_turns", 1, False, 1, "1/2")]
    assert rows[1]["cross_track_p95_m"] == 0.02
    calls = open(os.path.join(out, "demo", "calls.txt")).read().splitlines()
    assert len(calls) == 4
    os.remove(os.path.join(out, "rows", s.runs[3].id + ".json"))    # as if interrupted in the last run
    again = su.run_suite(s, out, jobs=1, progress=lines.append, command=fake(tmp_path))
    assert again[:3] == rows[:3] and len(open(os.path.join(out, "demo", "calls.txt")).read().splitlines()) == 5
    assert {**again[3], "wall_s": 0} == {**rows[3], "wall_s": 0}        # run again: only its time differs
    csv_path, md_path = su.write_table(rows, out, "s")
    assert open(csv_path).readline().strip() == ",".join(su.COLUMNS)
    assert open(md_path).read().strip().endswith("2/4 runs completed; worst cross-track p95 0.02 m; false aborts 0/4; "
                                                 "autonomy rate 97.50 % (39.0 of 40.0 m)")
    png = su.write_figure(rows, out, "s")
    assert os.path.getsize(png) > 10000


def test_a_run_that_hangs_is_given_up_and_stopped(tmp_path):
    hang = tmp_path / "hang.py"
    hang.write_text("import time\nprint('run: output in /nowhere', flush=True)\ntime.sleep(600)\n")
    run = su.load_suite(write(tmp_path, "scenarios: [short]"), SHIPPED).runs[0]
    row = su.run_demo(run, str(tmp_path / "out"), timeout=2, command=(sys.executable, str(hang)))
    assert row["exit"] == 124 and not row["completed"] and row["reason"] == "suite: given up after 2 s"


def test_the_same_suite_on_a_two_worker_local_cluster_gives_the_serial_table(tmp_path):
    distributed = pytest.importorskip("distributed")
    s = su.load_suite(write(tmp_path, "scenarios: [short, opposite_turns, loop]\nseeds: [0, 1]"), SHIPPED)
    serial = su.run_suite(s, str(tmp_path / "serial"), progress=lambda line: None, command=fake(tmp_path))
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as c:
        cluster = su.run_suite(s, str(tmp_path / "cluster"), scheduler=c.scheduler_address,
                               progress=lambda line: None, command=fake(tmp_path))
    drop = ("wall_s",)
    assert [{k: v for k, v in r.items() if k not in drop} for r in cluster] == \
        [{k: v for k, v in r.items() if k not in drop} for r in serial]


def test_cli_errors_are_one_line_and_exit_2(tmp_path, capsys):
    assert su.main([write(tmp_path, "scenarios: [nowhere]")], shipped_scenarios=SHIPPED) == 2
    err = capsys.readouterr().err
    assert err.startswith("suite: ") and err.count("\n") == 1
    assert su.main([write(tmp_path, "scenarios: [short]", "ok.yaml"), "--jobs", "0"], shipped_scenarios=SHIPPED) == 2
