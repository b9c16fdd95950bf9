"""The rule that lets a repeat start, on preflight reports (ROS-free): every front end goes through the Remote."""
import os
import sys

import pytest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from fake_remote import FakeRemote  # noqa: E402
from rosstuhl_gui.preflight_gate import (STALE_S, Preflight, PreflightCheck, preflight_from_statuses,  # noqa: E402
                                         repeat_gate)
from rosstuhl_gui.remote import RemoteError  # noqa: E402

OK_STATUSES = [("preflight: can", 0, "CAN up, 40 frames from the chair in 4 s", ""),
               ("preflight: gps", 1, "no GPS fix yet", "wait under open sky; GPS is not needed to drive"),
               ("preflight: camera", 0, "640 x 640 at 8.0 Hz, calibration matches", ""),
               ("preflight: safe_to_drive", 0, "safe to drive", "")]
CAMERA_FAILS = [("preflight: can", 0, "CAN up", ""),
                ("preflight: camera", 2, "nothing on sensors/omnicamera/image_raw in 4 s (no frames)",
                 "start the node that publishes sensors/omnicamera/image_raw"),
                ("preflight: gps", 2, "/dev/ttyUSB1 missing", "check the GPS + IMU board's cable"),
                ("preflight: safe_to_drive", 2, "NOT safe to drive", "")]


def test_no_preflight_running_allows_with_a_warning():
    gate = repeat_gate(None)
    assert gate.allowed and gate.level == "warn"
    assert gate.text == "no preflight running: repeat allowed without the preflight checks"


def test_all_ok_allows_and_a_warn_is_named():
    p = preflight_from_statuses(OK_STATUSES)
    assert [c.name for c in p.checks] == ["can", "gps", "camera"] and p.safe
    gate = repeat_gate(p)
    assert gate.allowed and gate.level == "ok"
    assert gate.text == "preflight: ok, 1 warning: gps: no GPS fix yet"
    clean = preflight_from_statuses([s for s in OK_STATUSES if "gps" not in s[0]])
    assert repeat_gate(clean).text == "preflight: all ok"


def test_a_failing_check_refuses_naming_it_and_what_to_do():
    p = preflight_from_statuses(CAMERA_FAILS)
    assert p.summary() == "preflight: 2 failing: camera: nothing on sensors/omnicamera/image_raw in 4 s (no frames)"
    gate = repeat_gate(p)
    assert not gate.allowed and gate.level == "fail"
    assert gate.text == ("repeat refused: preflight check camera, gps fail: camera: nothing on "
                         "sensors/omnicamera/image_raw in 4 s (no frames) -> start the node that publishes "
                         "sensors/omnicamera/image_raw")
    one = preflight_from_statuses(CAMERA_FAILS[:2])
    assert repeat_gate(one).text.startswith("repeat refused: preflight check camera fails: camera: nothing")


def test_stale_and_unknown_levels_count_as_fail():
    p = preflight_from_statuses([("preflight: imu", 3, "stale", ""), ("preflight: can", 7, "odd level", "")])
    assert [c.level for c in p.failing] == ["fail", "fail"] and not p.safe
    assert not repeat_gate(p).allowed


def test_a_verdict_alone_refuses_when_it_says_not_safe():
    p = preflight_from_statuses([("preflight: safe_to_drive", 2, "NOT safe to drive", "")])
    assert p.checks == () and not p.safe
    assert repeat_gate(p).text == "repeat refused: the preflight says NOT safe to drive"


def test_other_nodes_statuses_are_ignored():
    assert preflight_from_statuses([("motor driver", 2, "hot", "")]) is None
    p = preflight_from_statuses([("motor driver", 2, "hot", "")] + OK_STATUSES)
    assert repeat_gate(p).allowed


def test_a_silent_preflight_keeps_a_failure_and_warns_about_an_ok():
    ok = Preflight((PreflightCheck("can", "ok", "CAN up"),), True, STALE_S + 5)
    gate = repeat_gate(ok)
    assert gate.allowed and gate.level == "warn" and gate.text == "preflight silent for 20 s (its last report was ok)"
    bad = Preflight((PreflightCheck("can", "fail", "CAN link down", "check the adapter"),), False, 60.0)
    gate = repeat_gate(bad)
    assert not gate.allowed
    assert gate.text == ("repeat refused: preflight check can fails (report 60 s old): can: CAN link down -> "
                         "check the adapter")


def test_the_remote_refuses_a_repeat_while_a_check_fails_and_sends_nothing():
    remote = FakeRemote()
    remote.preflight_ = preflight_from_statuses(CAMERA_FAILS[:2])
    with pytest.raises(RemoteError, match=r"^follow: repeat refused: preflight check camera fails"):
        remote.start_follow(["door", "pond"])
    assert not any(isinstance(c, tuple) and c[0] == "follow" for c in remote.calls)
    remote.preflight_ = preflight_from_statuses(OK_STATUSES)
    assert remote.start_follow(["door", "pond"]).places == ("door", "pond")
    remote.cancel()
    remote.preflight_ = None                # no preflight: allowed (sim demos)
    assert remote.start_follow(["door", "pond"]).places == ("door", "pond")
