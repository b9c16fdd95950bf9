"""The Kivy GUI with a fake Remote, one app per subprocess under Xvfb (Debian's Kivy has no kivy.tests).

gui_driver.py presses the buttons through Kivy's event API and saves a
screenshot of every section; this test checks the Remote calls and what the
screens showed.  Screenshots land in $ROSSTUHL_TEST_SCRATCH/gui (docs/gui.md
shows copies of them).
"""
import json
import os
import shutil
import subprocess
import sys

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
NODES = os.path.join(os.path.dirname(HERE), "nodes")

pytestmark = pytest.mark.skipif(shutil.which("xvfb-run") is None, reason="xvfb-run is not installed (xvfb)")


def kivy_env(tmp_path):
    env = dict(os.environ, KIVY_HOME=str(tmp_path / "kivy"), KIVY_NO_ARGS="1", KIVY_NO_CONSOLELOG="1")
    (tmp_path / "kivy").mkdir(exist_ok=True)
    return env


def run_driver(tmp_path_factory, folder, *args):
    tmp = tmp_path_factory.mktemp(folder)
    out = os.path.join(os.environ.get("ROSSTUHL_TEST_SCRATCH", str(tmp)), folder)
    shutil.rmtree(out, ignore_errors=True)
    proc = subprocess.run(["xvfb-run", "-a", "-s", "-screen 0 1280x800x24", sys.executable,
                           os.path.join(HERE, "gui_driver.py"), out, *args], env=kivy_env(tmp), capture_output=True,
                          text=True, timeout=120)
    result_file = os.path.join(out, "result.json")
    assert os.path.exists(result_file), proc.stdout[-3000:] + proc.stderr[-3000:]
    with open(result_file) as f:
        result = json.load(f)
    assert not result["failure"], result["failure"]
    assert proc.returncode == 0, proc.stderr[-3000:]
    return out, result["checks"], result["calls"]


@pytest.fixture(scope="module")
def session(tmp_path_factory):
    return run_driver(tmp_path_factory, "gui")


@pytest.fixture(scope="module")
def scanning(tmp_path_factory):
    """The GUI in step-scan mode, driven by the space bar alone (Window key events)."""
    return run_driver(tmp_path_factory, "gui_scan", "--scan")


def test_repeat_picks_places_shows_plan_and_starts(session):
    _, checks, calls = session
    assert checks["places"] == ["bench", "door", "pond"]
    assert checks["status_bar"] == ["battery 87 %", "AUTONOMOUS", "CAN ok"]
    assert checks["preflight_ok"] == "preflight: all ok"
    assert checks["route"] == "door  ->  bench  ->  pond"
    assert checks["plan"] == "2 leg(s), about 6 m, 13 snapshots"
    assert ["follow", ["door", "bench", "pond"]] in calls
    assert checks["after_start"] == "following"


def test_the_first_screen_shows_the_preflight_and_a_failing_check_refuses_the_repeat(session):
    _, checks, calls = session
    assert checks["no_preflight"] == ["no preflight running: repeat allowed, nothing checked", "warn"]
    badge, message, screen = checks["refused"]
    assert badge == "preflight: 1 failing: camera: nothing on sensors/omnicamera/image_raw in 4 s (no frames)"
    assert message == ("follow: repeat refused: preflight check camera fails: camera: nothing on "
                       "sensors/omnicamera/image_raw in 4 s (no frames) -> start the node that publishes "
                       "sensors/omnicamera/image_raw")
    assert screen == "repeat"
    # the refused start sent nothing: the one follow call is the start once the preflight was ok
    assert [c for c in calls if c[0] == "follow"][:1] == [["follow", ["door", "bench", "pond"]]]
    assert sum(1 for c in calls if c[0] == "follow" and c[1] == ["door", "bench", "pond"]) == 1


def test_following_shows_progress_and_stop_cancels(session):
    _, checks, calls = session
    assert checks["following"] == ["2 of 3 places reached", "driving to pond", "snapshot 3, heading -6 deg, IDF 3.5"]
    assert "cancel" in calls
    assert checks["after_stop"] == ["repeat", "route ended: cancelled"]


def test_teach_walks_through_the_places(session):
    _, checks, calls = session
    assert checks["teach_reached"] == "Reached gate"
    assert checks["teach_after_mark"] == "Reached pond\n(last: ends teaching)"
    teach = [c for c in calls[calls.index("start_teach"):] if c != "status"][:5]
    assert teach == ["start_teach", ["mark", "gate"], ["mark", "pond"], "stop_teach", "memories"]
    assert checks["teach_done"] == "taught session_2026-12-16-06-00-00: 8 snapshots, places gate pond"
    assert checks["places_after_teach"] == ["bench", "door", "gate", "pond"]


def test_the_last_place_ends_teaching_after_an_undo_window(session):
    _, checks, _ = session
    assert checks["teach_hold"][1:] == ["Undo", False]
    assert checks["teach_hold"][0] in ("pond: the last place\nsaving in 1 s\n(Undo: not there yet)",
                                       "pond: the last place\nsaving in 0 s\n(Undo: not there yet)")
    assert checks["teach_undone"] == ["Reached pond\n(last: ends teaching)",
                                      "undone: pond not marked, teaching goes on", True, False]


def test_errors_are_messages_not_crashes(session):
    _, checks, _ = session
    assert checks["plan_error"] == ["plan: unknown place(s): 'Atlantis'", True]
    assert checks["follow_error"] == ["repeat",
                                      "follow: action server /visual_navigation/follow_route is not available"]
    assert checks["status_lost"] == "no chair status"


def test_a_route_started_elsewhere_is_shown_and_stop_cancels_it(session):
    _, checks, _ = session
    assert checks["observed"] == ["following", "1 of 3 places reached", "following a route started elsewhere"]
    assert checks["observed_stop"] == ["repeat", "the route has ended", True]


def test_the_driver_taking_over_is_shown(session):
    _, checks, _ = session
    assert checks["notice"] == "the driver took over: user mode"


def test_a_screenshot_of_every_section(session):
    out, _, _ = session
    for name in ("repeat", "preflight_fail", "following", "teach", "teach_undo", "error"):
        path = os.path.join(out, f"{name}.png")
        assert os.path.getsize(path) > 5000, path
        with open(path, "rb") as f:
            assert f.read(8) == b"\x89PNG\r\n\x1a\n"


def test_step_scanning_walks_the_big_buttons_in_reading_order(scanning):
    _, checks, _ = scanning
    # tabs, the places (sorted), then the route buttons; START is disabled (no route yet) and skipped
    assert checks["scan_order"] == ["Repeat", "Teach", "bench", "door", "pond", "Undo", "Clear", "Refresh"]


def test_one_switch_chooses_a_route_starts_it_and_stops_it(scanning):
    out, checks, calls = scanning
    assert checks["scan_route"] == "door  ->  pond"
    assert ["follow", ["door", "pond"]] in calls
    assert checks["scan_started"] == "following"
    assert checks["scan_stopped"] == ["repeat", "route ended: cancelled"] and "cancel" in calls
    assert checks["scan_typing"] is True          # space while typing a place name is a space
    assert os.path.getsize(os.path.join(out, "scan.png")) > 5000


def test_missing_display_is_one_line(tmp_path):
    env = {k: v for k, v in kivy_env(tmp_path).items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    proc = subprocess.run([sys.executable, os.path.join(NODES, "gui_node")], env=env, capture_output=True,
                          text=True, timeout=60)
    assert proc.returncode == 1
    assert proc.stderr.strip().splitlines() == [
        "gui: no display (DISPLAY is not set): run it on the chair's screen, or under xvfb-run"]
