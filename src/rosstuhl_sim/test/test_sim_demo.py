"""Scenarios, the demo's options and files, and the ground-truth report (no ROS)."""
import json
import math
import os
import re

import numpy as np
import pytest
import yaml

from rosstuhl_sim import sim_demo
from rosstuhl_sim.route_geometry import Polyline
from rosstuhl_sim.sim_report import Targets, Track, measure, write_report
from rosstuhl_sim.sim_scenario import ScenarioError, load_scenario, parse_scenario

CONFIG = os.path.join(os.path.dirname(__file__), "..", "config", "scenarios")


@pytest.mark.parametrize("name", ["default", "short", "remotes", "opposite_turns", "loop"])
def test_shipped_scenarios_load_and_their_camera_params_match(name):
    sc = load_scenario(os.path.join(CONFIG, f"{name}.yaml"))
    with open(os.path.join(CONFIG, f"{name}_camera.yaml")) as f:
        shipped = yaml.safe_load(f)
    assert shipped == yaml.safe_load(yaml.safe_dump(sim_demo.camera_params(sc))), \
        f"{name}_camera.yaml is stale: rewrite it from sim_demo.camera_params"
    assert sc.itinerary[0] in [p[0] for p in sc.route.places]   # opposite_turns starts at its last place


def test_default_scenario_has_a_reversed_leg_and_fits_the_time_budget():
    sc = load_scenario(os.path.join(CONFIG, "default.yaml"))
    s = [sc.route.place(p) for p in sc.itinerary]
    assert any(b < a for a, b in zip(s, s[1:]))                  # one leg against the demonstrated direction
    assert 40 <= sc.route.length <= 100 and len(sc.route.places) >= 3


def base():
    return {"route": {"legs": [{"place": "A"}, {"straight": 4.0}, {"place": "B"}]}}


@pytest.mark.parametrize("change, message", [
    ({"colour": 1}, r"unknown key\(s\) colour"),
    ({"repeat": {"itinerary": ["A", "Q"]}}, "unknown place.*Q"),
    ({"repeat": {"itinerary": ["A"]}}, "at least two place names"),
    ({"repeat": {"start_offset": float("nan")}}, "repeat.start_offset must be a finite number"),
    ({"repeat": {"start_offset": 1e300}}, r"repeat.start_offset must be within \+-100, got 1e\+300"),
    ({"repeat": {"start_yaw_deg": -400}}, r"repeat.start_yaw_deg must be within \+-360"),
    ({"repeat": {"speed": 1}}, r"unknown key\(s\) repeat.speed"),
    ({"teach": {"speed": 0}}, "teach.speed must be > 0"),
    ({"world_seed": -1}, "world_seed must be an integer"),
    ({"camera": {"calibration": ""}}, "camera.calibration"),
    ({"route": {"legs": [{"straight": -2}]}}, "leg 1: straight must be > 0"),
    ({"repeat": {"appearance": {"gain": -1}}}, "repeat.appearance: Appearance.gain: must be > 0"),
    ({"repeat": {"appearance": {"glow": 1}}}, r"repeat.appearance: unknown field\(s\) glow"),
    ({"repeat": {"appearance": {"sky": "mars"}}}, "repeat.appearance: sky: unknown sky 'mars'"),
    ({"teach_appearance": {"removed_fraction": 2}}, "teach_appearance: Appearance.removed_fraction"),
    ({"route": {"legs": [{"place": "A"}, {"straight": 20000.0}, {"place": "B"}]}}, "at most 10000 m"),
    ({"route": {"legs": [{"place": "A"}] + [{"straight": 0.1}] * 2001 + [{"place": "B"}]}}, "2000 legs"),
    ({"route": {"legs": [{"place": "A" * 300}, {"straight": 4.0}, {"place": "B"}]}}, "longer than 200 characters"),
])
def test_bad_scenarios_name_file_and_key(change, message):
    data = {**base(), **change}
    with pytest.raises(ScenarioError, match=message):
        parse_scenario(data, source="my.yaml")
    with pytest.raises(ScenarioError, match="my.yaml"):
        parse_scenario(data, source="my.yaml")


def test_unreadable_and_non_yaml_files(tmp_path):
    with pytest.raises(ScenarioError, match="cannot read"):
        load_scenario(str(tmp_path / "missing.yaml"))
    bad = tmp_path / "bad.yaml"
    bad.write_text("route: [")
    with pytest.raises(ScenarioError, match="not valid YAML"):
        load_scenario(str(bad))
    deep = tmp_path / "deep.yaml"
    deep.write_text("route: " + "[" * 100000 + "]" * 100000)      # nesting beyond the parser's recursion
    with pytest.raises(ScenarioError, match="not valid YAML"):
        load_scenario(str(deep))
    huge = tmp_path / "huge.yaml"
    huge.write_text("name: x\n" + "# padding\n" * 200000)
    with pytest.raises(ScenarioError, match="a scenario holds at most 1048576"):
        load_scenario(str(huge))


@pytest.mark.parametrize("text, message", [
    ("{gain: .nan}", "Appearance.gain: must be > 0"),
    ("{gain: nan}", "gain: must be a number, got 'nan'"),
    ("{sky: nowhere}", "unknown sky 'nowhere'"),
    ("[1, 2]", "must be a mapping"),
    ("{" * 900, "not YAML"),
    ("x" * 1001, "a mapping of at most 1000"),
])
def test_a_bad_appearance_option_is_one_line_before_anything_starts(text, message):
    args = sim_demo.parse_args(["--appearance", text])
    scenario = parse_scenario(base(), source="my.yaml")
    with pytest.raises(sim_demo.DemoError, match=message):
        sim_demo.apply_overrides(scenario, args)


def test_start_pose_is_beside_the_first_place_and_yawed():
    sc = parse_scenario({**base(), "repeat": {"itinerary": ["A", "B"], "start_offset": 0.3, "start_yaw_deg": 10}})
    x, y, yaw = sc.start_pose()
    assert (x, y, math.degrees(yaw)) == (pytest.approx(0.0), pytest.approx(0.3), pytest.approx(10.0))
    back = parse_scenario({**base(), "repeat": {"itinerary": ["B", "A"], "start_offset": 0.3}})
    x, y, yaw = back.start_pose()                               # facing back along the route: left is -y
    assert (x, y, yaw) == (pytest.approx(4.0), pytest.approx(-0.3), pytest.approx(math.pi))


def test_teach_key_changes_with_what_the_memory_depends_on_only():
    a = parse_scenario(base())
    assert a.teach_key() == parse_scenario({**base(), "repeat": {"start_offset": 0.5}}).teach_key()
    assert a.teach_key() != parse_scenario({**base(), "world_seed": 4}).teach_key()
    assert a.teach_key(sim_demo.memory_settings("converging")) != a.teach_key(sim_demo.memory_settings("dissertation"))


def test_options_and_overrides():
    args = sim_demo.parse_args(["--offset", "0.6", "--yaw", "-5", "--appearance", "{gain: 0.7}", "--law",
                                "dissertation"])
    sc = sim_demo.apply_overrides(parse_scenario(base()), args)
    assert (sc.start_offset, sc.start_yaw_deg, sc.appearance) == (0.6, -5.0, {"gain": 0.7})
    with pytest.raises(sim_demo.DemoError, match="--offset must be a finite number"):
        sim_demo.parse_args(["--offset", "nan"])
    with pytest.raises(sim_demo.DemoError, match=r"--offset must be within \+-100 \(a scenario's limit\), got 1e\+300"):
        sim_demo.parse_args(["--offset", "1e300"])
    with pytest.raises(sim_demo.DemoError, match=r"--yaw must be within \+-360"):
        sim_demo.parse_args(["--yaw", "1000"])
    with pytest.raises(sim_demo.DemoError, match="--appearance must be a mapping"):
        sim_demo.apply_overrides(parse_scenario(base()), sim_demo.parse_args(["--appearance", "[1]"]))
    with pytest.raises(SystemExit):
        sim_demo.parse_args(["--law", "magic"])


def test_lockstep_is_the_default_and_real_time_and_the_rate_cap_are_options():
    args = sim_demo.parse_args([])
    assert not args.real_time and args.rate_cap is None
    assert sim_demo.parse_args(["--real-time"]).real_time
    assert sim_demo.parse_args(["--rate-cap", "4"]).rate_cap == 4.0
    for bad in ("0", "-1", "nan", "inf"):
        with pytest.raises(sim_demo.DemoError, match="--rate-cap must be a number > 0"):
            sim_demo.parse_args(["--rate-cap", bad])
    with pytest.raises(sim_demo.DemoError, match="--rate-cap is for lockstep"):
        sim_demo.parse_args(["--real-time", "--rate-cap", "2"])


def test_teaching_round_trip(tmp_path):
    t = sim_demo.Teaching("k", "s1", 12, [[0, 0], [1, 0]], {"A": [0, 0]}, 3.5, "now")
    t.save(str(tmp_path / "teach.json"))
    assert sim_demo.Teaching.load(str(tmp_path / "teach.json")) == t


def test_a_place_without_coordinates_in_teach_json_is_named(tmp_path):
    t = sim_demo.Teaching("k", "s1", 12, [[0, 0], [1, 0]], {"A": [0, 0], "B": 1}, 3.5, "now")
    t.save(str(tmp_path / "teach.json"))
    with pytest.raises(sim_demo.DemoError, match=r"teach.json: places_xy.'B': must be \[x, y\] in m, got 1$"):
        sim_demo.Teaching.load(str(tmp_path / "teach.json"))


def straight_track(offset=0.0, length=10.0, n=201, t0=100.0):
    x = np.linspace(0, length, n)
    return Track(t0 + np.arange(n) * 0.1, x, np.full(n, offset), np.zeros(n), np.full(n, 0.5))


def test_measure_on_a_known_track(tmp_path):
    taught = Polyline(np.array([[0.0, 0.0], [10.0, 0.0]]))
    places = {"A": (0.0, 0.0), "B": (10.0, 0.0)}
    r = measure(taught, places, straight_track(offset=0.05), ["A", "B"], True, "reached B", ["A", "B"])
    assert r.completed and r.cross_track_mean_m == pytest.approx(0.05) and r.cross_track_max_m == pytest.approx(0.05)
    assert r.final_distance_m == pytest.approx(0.05) and r.distance_m == pytest.approx(10.0)
    assert r.heading_error_max_deg == pytest.approx(0.0) and all(r.targets.values())
    assert r.places_reached == ["A", "B"] and r.places[1]["t_s"] == pytest.approx(20.0, abs=0.2)
    wide = measure(taught, places, straight_track(offset=0.2), ["A", "B"], True, "reached B", ["A", "B"])
    assert not wide.completed                                   # every place, but the mean misses its target
    assert [n for n, ok in wide.targets.items() if not ok] == ["cross-track mean <= 0.1 m"]
    late = measure(taught, places, straight_track(), ["A", "B"], True, "reached B", ["A", "B"], end_time=105.0)
    assert late.final_distance_m == pytest.approx(7.5)             # where the chair was at the end: x = 2.5 m
    assert not late.completed and not late.targets["final distance <= 0.3 m"]
    short = measure(taught, places, straight_track(offset=1.5), ["A", "B"], False, "no progress", ["A"])
    assert not short.completed and not short.targets["every place reached in order, within 0.5 m"]
    assert short.places[1]["reached"] is False and short.places[1]["distance_m"] == pytest.approx(1.5)
    assert "NOT COMPLETED: 1/2 places" in short.summary()
    json_path, png_path = write_report(str(tmp_path), r, taught, places, straight_track(offset=0.05),
                                       [(100.0, 1, 0.1, 5.0, 0.0), (101.0, 2, -0.1, 6.0, 1.0)], tau=8.0)
    assert json.load(open(json_path))["cross_track_mean_m"] == pytest.approx(0.05)
    assert os.path.getsize(png_path) > 10_000
    again = Track.from_rows(np.loadtxt(str(tmp_path / "ground_truth.csv"), delimiter=",", skiprows=1))
    assert measure(taught, places, again, ["A", "B"], True, "reached B", ["A", "B"]).cross_track_mean_m == \
        pytest.approx(0.05)
    hyps = np.loadtxt(str(tmp_path / "hypotheses.csv"), delimiter=",", skiprows=1)
    assert hyps.tolist() == [[100.0, 1, 0.1, 5.0, 0.0, 0], [101.0, 2, -0.1, 6.0, 1.0, 0]]
    # The demo's rows carry the experience too (sim_chair_client); no hypotheses: a header only.
    write_report(str(tmp_path), r, taught, places, straight_track(offset=0.05), [(100.0, 1, 0.1, 5.0, 0.0, 2)])
    assert np.loadtxt(str(tmp_path / "hypotheses.csv"), delimiter=",", skiprows=1).tolist() == \
        [100.0, 1, 0.1, 5.0, 0.0, 2]
    write_report(str(tmp_path), r, taught, places, straight_track(offset=0.05))
    assert open(tmp_path / "hypotheses.csv").read() == "t,snapshot,heading,idf,reverse,experience\n"


def test_the_start_offset_is_the_cross_track_max_allowed_where_it_is_larger():
    taught = Polyline(np.array([[0.0, 0.0], [10.0, 0.0]]))
    places = {"A": (0.0, 0.0), "B": (10.0, 0.0)}
    n = 201
    x = np.linspace(0, 10, n)
    y = np.where(x < 0.5, 0.6 * (1 - x / 0.5), 0.0)            # put down 0.6 m aside, on the path after 0.5 m
    r = measure(taught, places, Track(np.arange(n) * 0.1, x, y, np.zeros(n), np.full(n, 0.5)), ["A", "B"], True,
                "reached B", ["A", "B"])
    assert r.start_offset_m == pytest.approx(0.6) and r.targets["cross-track max <= 0.60 m (the start offset)"]


def test_result_json_is_strict_json_without_nan_or_infinity(tmp_path):
    taught = Polyline(np.array([[0.0, 0.0], [10.0, 0.0]]))
    places = {"A": (0.0, 0.0), "B": (10.0, 0.0)}
    empty = Track(*(np.zeros(0) for _ in range(5)))
    r = measure(taught, places, empty, ["A", "B"], False, "goal state 4", [],
                extra={"tau": float("nan"), "ratio": np.float64("inf"), "deep": [float("-inf"), 1.5]})
    assert r.cross_track_mean_m is None and r.final_distance_m is None and not r.completed
    json_path, png_path = write_report(str(tmp_path), r, taught, places, empty, [])
    text = open(json_path).read()
    assert "NaN" not in text and "Infinity" not in text
    data = json.loads(text, parse_constant=lambda name: pytest.fail(f"{name} in result.json"))
    assert data["extra"] == {"tau": None, "ratio": None, "deep": [None, 1.5]} and data["final_distance_m"] is None
    assert os.path.getsize(png_path) > 10_000
    with pytest.raises(ValueError, match="Targets.reach_m"):
        Targets(reach_m=float("nan")).check()


def test_the_png_title_fits_and_says_not_completed(tmp_path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from rosstuhl_sim.sim_report import _title
    taught = Polyline(np.array([[0.0, 0.0], [10.0, 0.0]]))
    places = {"A": (0.0, 0.0), "B": (10.0, 0.0)}
    r = measure(taught, places, straight_track(offset=1.5), ["A", "B"], False,
                "localization failure: best IDF 57.35 above tau 54.38 for 3.1 s " * 3, ["A"])
    fig = plt.figure(figsize=(11, 12), dpi=100)
    _title(fig, r, "ROSStuhl teach and repeat in simulation: a title of some length " * 2)
    fig.canvas.draw()
    box = fig.bbox
    texts = [t for t in fig.texts if t.get_text()]
    assert texts[0].get_text() == "NOT COMPLETED"
    for t in texts:
        e = t.get_window_extent()
        assert box.x0 <= e.x0 and e.x1 <= box.x1 and box.y0 <= e.y0 and e.y1 <= box.y1, t.get_text()[:60]
    plt.close(fig)


def test_report_lines_print_every_place_and_target():
    taught = Polyline(np.array([[0.0, 0.0], [10.0, 0.0]]))
    places = {"A": (0.0, 0.0), "B": (10.0, 0.0)}
    r = measure(taught, places, straight_track(offset=1.5), ["A", "B"], True, "reached B", ["A", "B"])
    lines = sim_demo.report_lines(r)
    assert lines[0] == "the route server said success (reached B); it passed 2/2 of the itinerary's places"
    assert lines[1] == "  reached A (1/2) at 0 s, 1.50 m from the place"
    assert lines[2] == "  MISSED  B (2/2) at 19 s, 1.50 m from the place"    # within 5 cm of 1.50 m at x = 9.6 m
    assert "  MISSED every place reached in order, within 0.5 m" in lines
    assert "  ok     the route server reported success" in lines


def test_gui_and_rviz_need_a_display(monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    with pytest.raises(sim_demo.DemoError, match="--gui needs a display"):
        sim_demo.parse_args(["--gui"])
    monkeypatch.setenv("DISPLAY", ":99")
    assert sim_demo.parse_args(["--rviz"]).rviz


def test_the_demo_runs_with_the_taught_memorys_own_tau(tmp_path):
    from rosstuhl_nav import memory_tau, synthetic
    from rosstuhl_nav.storage import Storage
    storage = Storage(str(tmp_path / "storage"))
    poses = synthetic.route([(0, 0), (4, 0)], step=0.1)
    synthetic.write_session(storage, "s", None, poses, {0: "A", 40: "B"},
                            image_fn=lambda x, y, yaw: np.full((4, 16), 20 + round(20 * x), np.uint8))
    (tmp_path / "p.yaml").write_text("pipeline: []\nidf: sad\n")
    tau, path, note = sim_demo.ensure_tau(storage.root, "s", str(tmp_path / "p.yaml"))   # none yet: calibrated
    assert path == memory_tau.tau_path(storage, "s") and note.startswith("calibrated now") and tau > 0
    assert sim_demo.ensure_tau(storage.root, "s", str(tmp_path / "p.yaml"))[2] == "calibrated by the recorder"
    (tmp_path / "q.yaml").write_text("pipeline: []\nidf: ssd\n")
    with pytest.raises(sim_demo.DemoError, match="failure detection: .*s.tau.yaml: calibrated for IDF 'sad'"):
        sim_demo.ensure_tau(storage.root, "s", str(tmp_path / "q.yaml"))
    rows = [(0.0, 1, 0.0, idf, 0.0) for idf in (1.0, 2.0, 4.0)]
    assert sim_demo.idf_summary(rows, 8.0) == {"tau": 8.0, "idf_max": 4.0, "idf_p95": 3.8, "idf_max_over_tau": 0.5}
    assert sim_demo.idf_summary([], 8.0) == {}


def test_the_place_counter_counts_the_itinerary_only():
    # The plan of A -> E passes B, C, D on the way, and a loop passes C twice: "places 2/3", never 6/5.
    itinerary = ["A", "C", "E"]
    assert sim_demo.itinerary_reached(["A", "B", "C", "D", "C"], itinerary) == ["A", "C"]
    assert sim_demo.itinerary_reached(["B", "C", "A"], itinerary) == ["A"]     # C before A does not count
    line = sim_demo.repeat_line(3.0, 1.0, ["A", "C"], itinerary, 7, 1.5, 0.1, 0.02)
    assert "places 2/3 (A C)" in line


@pytest.mark.parametrize("heading_deg, reverse, shown", [(-11.2, False, "-11.2"), (177.0, True, " -3.0"),
                                                         (-178.5, True, " +1.5"), (3.0, False, " +3.0")])
def test_headings_are_printed_in_the_driving_direction(heading_deg, reverse, shown):
    line = sim_demo.repeat_line(3.0, 1.0, ["A"], ["A", "B"], 7, 80.0, math.radians(heading_deg), -0.04,
                                reverse=reverse)
    assert f"heading {shown} deg, cross-track -0.04 m" in line


def test_place_event_lines():
    from rosstuhl_sim.leg_tracking import PlaceEvent
    assert sim_demo.event_line(PlaceEvent("reached", "C", 3, 112.4, 0, 0, 0.123), 5, 10.0) == \
        "[repeat] reached C (3/5) at 102 s, 0.12 m from the place"
    assert sim_demo.event_line(PlaceEvent("missed", "C", 3, 112.4, 0, 0, 0.72), 5, 10.0) == \
        "[repeat] MISSED C (3/5) at 102 s, 0.72 m from the place (more than 0.5 m)"
    assert sim_demo.event_line(PlaceEvent("turn", "D", 4, 150.0, 0, 0, 0.1), 5, 10.0) == "[repeat] turning round at D"
    assert sim_demo.event_line(PlaceEvent("start", "A", 1, 10.0, 0, 0, 0.3), 5, 10.0) == \
        "[repeat] start at A (1/5), 0.30 m from the place"


def test_tau_lines_warn_when_tau_is_suspicious(tmp_path):
    good, bad = tmp_path / "good.tau.yaml", tmp_path / "bad.tau.yaml"
    good.write_text("tau: 105.6\nrecall: 0.93\n")
    bad.write_text("tau: 54.38\nrecall: 0.07\n")
    lines = sim_demo.tau_lines(105.6, str(good), "calibrated by the recorder")
    assert lines == [f"failure detection on: tau 105.6 of the taught memory (recall 0.93 on its taught views) "
                     f"({good}, calibrated by the recorder)"]
    lines = sim_demo.tau_lines(54.38, str(bad), "calibrated by the recorder")
    assert len(lines) == 2 and lines[1].startswith("WARNING: tau 54.38 is suspicious: at the taught views' own "
                                                   "threshold only 7% of their correct matches pass")
    zero = sim_demo.tau_lines(0.0, str(tmp_path / "missing.yaml"), "calibrated by the recorder")
    assert zero[0].startswith("failure detection on: tau 0 of the taught memory (") and "recall" not in zero[0]
    assert zero[1].startswith("WARNING: tau 0 is not a positive number")


def test_idf_summary_never_divides_by_a_zero_tau():
    rows = [(0.0, 1, 0.0, idf, 0.0) for idf in (1.0, 2.0, float("nan"), 4.0)]
    assert sim_demo.idf_summary(rows, 0.0) == {"tau": 0.0, "idf_max": 4.0, "idf_p95": 3.8, "idf_max_over_tau": None}
    assert sim_demo.idf_summary(rows, float("nan"))["tau"] is None


def test_scenarios_are_found_by_name_or_from_where_the_user_stands(tmp_path, monkeypatch):
    mine = tmp_path / "routes" / "mine.yaml"
    mine.parent.mkdir()
    mine.write_text("x")
    (tmp_path / "short.yaml").write_text("mine, not the shipped one")
    assert sim_demo.find_scenario("short", CONFIG) == os.path.join(CONFIG, "short.yaml")
    assert sim_demo.find_scenario("short.yaml", CONFIG, cwd=str(tmp_path / "routes")) == \
        os.path.join(CONFIG, "short.yaml")
    assert sim_demo.find_scenario("short.yaml", CONFIG, cwd=str(tmp_path)) == str(tmp_path / "short.yaml")
    assert sim_demo.find_scenario("routes/mine.yaml", CONFIG, cwd=str(tmp_path)) == str(mine)
    monkeypatch.chdir(tmp_path / "routes")
    assert sim_demo.find_scenario("mine.yaml", CONFIG) == str(mine)        # the process's current directory
    with pytest.raises(sim_demo.DemoError, match=r"^--scenario nowhere: .*/routes/nowhere: cannot read \(no such "
                                                 r"file\) and no shipped scenario of that name; shipped: "
                                                 r"(\w+, )*default, (\w+, )*remotes, short(, \w+)*$"):
        sim_demo.find_scenario("nowhere", CONFIG)
    with pytest.raises(sim_demo.DemoError, match=r"shipped: (\w+, )*default, (\w+, )*remotes, short"):
        sim_demo.find_scenario("elsewhere/short.yaml", CONFIG)               # a path is not a shipped name


def test_steering_presets_are_navigation_overrides_only():
    from rosstuhl_nav.recorder import RecorderNodeParams
    assert sim_demo.STEERING_PRESETS["feedforward"] == {}     # navigation.yaml as it is
    assert sim_demo.STEERING_PRESETS["converging"] == {"law": "converging"}
    assert sim_demo.memory_settings("converging")["snapshot_turn_deg"] == str(RecorderNodeParams.snapshot_turn_deg)
    assert sim_demo.memory_settings("feedforward") == sim_demo.memory_settings("converging")   # one memory
    assert sim_demo.memory_settings("dissertation")["snapshot_turn_deg"] == "inf"
    assert all(v in ("inf", "false", "heading", "1") for v in sim_demo.STEERING_PRESETS["dissertation"].values())


@pytest.mark.parametrize("argv, message", [
    (["--fault-at", "0"], "--fault-at must be a positive number of metres, got 0.0"),
    (["--fault-at", "nan"], "--fault-at must be a positive number"),
    (["--kidnap-m", "-3"], "--kidnap-m must be a positive number of metres, got -3.0"),
])
def test_bad_fault_options_are_one_line(argv, message):
    with pytest.raises(sim_demo.DemoError, match=message):
        sim_demo.parse_args(["--fault", "kidnap"] + argv)


def test_fault_options():
    args = sim_demo.parse_args(["--fault", "freeze", "--fault-at", "4.5"])
    assert (args.fault, args.fault_at, args.kidnap_m) == ("freeze", 4.5, 5.0)
    assert sim_demo.parse_args([]).fault is None
    with pytest.raises(SystemExit):
        sim_demo.parse_args(["--fault", "fog"])


# -- multi-experience memories: --experience, --teach-appearance, what the report says -------------------
def test_experience_and_teach_appearance_options():
    args = sim_demo.parse_args(["--experience", "{sky: sunset, gain: 0.6}", "--experience", "{sky: night}",
                                "--teach-appearance", "{gain: 0.9}"])
    sc = sim_demo.apply_overrides(parse_scenario(base()), args)
    assert args.experiences == [{"sky": "sunset", "gain": 0.6}, {"sky": "night"}]
    assert sc.teach_appearance == {"gain": 0.9}
    assert sim_demo.apply_overrides(parse_scenario(base()), sim_demo.parse_args([])) and \
        sim_demo.parse_args([]).experience == []
    for option, text, message in (("--experience", "{sky: mars}", "--experience: sky: unknown sky 'mars'"),
                                  ("--experience", "[1]", "--experience must be a mapping"),
                                  ("--teach-appearance", "{gain: -1}", "--teach-appearance: Appearance.gain"),
                                  ("--experience", "{" * 900, "--experience is not YAML")):
        with pytest.raises(sim_demo.DemoError, match=re.escape(message)):
            sim_demo.apply_overrides(parse_scenario(base()), sim_demo.parse_args([option, text]))


def test_teaching_other_experiences_gives_a_memory_of_its_own():
    sc = parse_scenario(base())
    alone = sim_demo.layout_for("/out", sc)
    assert alone == sim_demo.layout_for("/out", sc, experiences=[])      # the key of a single teaching stays
    both = sim_demo.layout_for("/out", sc, experiences=[{"sky": "sunset"}])
    assert both != alone and both != sim_demo.layout_for("/out", sc, experiences=[{"sky": "night"}])
    # sim/appearance applies a mapping over the current one: the full set of fields switches for good.
    full = sim_demo.full_appearance({"sky": "sunset", "gain": 0.6})
    assert (full["sky"], full["gain"], full["gamma"], full["noise_sigma"]) == ("sunset", 0.6, 1.0, 0.0)


def test_a_teaching_with_experiences_round_trips_and_a_bad_record_is_named(tmp_path):
    path = str(tmp_path / "teach.json")
    t = sim_demo.Teaching("k", "s1", 12, [[0, 0], [1, 0]], {"A": [0, 0]}, 3.5, "now",
                          [{"session": "s2", "snapshots": 11, "appearance": {"sky": "sunset"}}])
    t.save(path)
    assert sim_demo.Teaching.load(path) == t
    t.experiences = [{"session": 3}]
    t.save(path)
    with pytest.raises(sim_demo.DemoError, match="experiences: must be a list"):
        sim_demo.Teaching.load(path)


def test_experience_summary_says_who_steered_and_the_idf_over_its_own_tau():
    # A plan of two segments, the first from 'day', the second from 'dusk' (the cheaper of each), and the other
    # memory of each as experiences 1 (dusk, segment 0) and 2 (day, segment 1).
    teachings = sim_demo.PlanTeachings([0, 5], ["day", "dusk"], [40.0, 25.0], ["dusk", "day"], [25.0, 40.0])
    assert teachings.of(3, 0) == ("day", 40.0) and teachings.of(7, 0) == ("dusk", 25.0)
    assert teachings.of(7, 2) == ("day", 40.0) and teachings.of(3, 1) == ("dusk", 25.0)
    assert teachings.of(3, 3)[0] == "?" and math.isnan(teachings.of(3, 3)[1])
    rows = [(0.0, 1, 0.0, 10.0, 0.0, 0), (0.1, 2, 0.0, 20.0, 0.0, 1), (0.2, 6, 0.0, 30.0, 0.0, 0),
            (0.3, 7, 0.0, float("nan"), 0.0, 2)]
    out = sim_demo.experience_summary(rows, teachings)
    assert out["steered_by"] == {"day": 0.333, "dusk": 0.667}
    assert out["idf_over_own_tau_max"] == 1.2 and out["idf_over_own_tau_p95"] == pytest.approx(1.16, abs=1e-3)
    assert sim_demo.experience_summary(rows[:1], sim_demo.PlanTeachings()) == {"steered_by": {"?": 1.0}}
    assert sim_demo.experience_summary([], teachings) == {}
    assert sim_demo.experience_summary([(0.0, 1, 0.0, 1.0, 0.0)], teachings) == {}   # rows of old: no column
