"""The protocol state machine step by step, with explicit time (no threads, no sockets)."""
import math

import pytest

import xenocan
from xenocan import EventKind

C = xenocan.Codec()
ZERO = "081#0000006400030000"


class Chair:
    """Drives an XenoProtocol the way a controller would, collecting what it sends."""

    def __init__(self, profile=None, gear=2):
        self.p = xenocan.XenoProtocol(profile or xenocan.Profile())
        self.t = 100.0
        self.p.on_transport_open(True, self.t)
        self.sent = [str(f) for f in self.p.on_tick(self.t)]  # the first keep-alive burst
        if gear is not None:
            self.feed(C.gear_report(gear))
            self.advance(0.1)

    def feed(self, frame):
        out = [str(f) for f in self.p.on_frame(frame, self.t)]
        self.sent += out
        return out

    def advance(self, dt, step=0.01):
        end = self.t + dt
        while self.t < end - 1e-9:
            self.t = min(self.t + step, end)
            self.sent += [str(f) for f in self.p.on_tick(self.t)]

    def joystick(self, angular=0, linear=0):
        """The physical joystick's 0x084 frame; returns the one 0x081 frame sent for it."""
        out = self.feed(C.joystick(0x084, angular, linear))
        assert len(out) == 1 and out[0].startswith("081#")
        return out[0]

    def horn(self):
        for _ in range(3):  # a press repeats frames; the debounce makes it one toggle
            self.feed(C.horn(True))
            self.advance(0.05)
        self.advance(0.6)

    def command(self, angular, linear):
        self.p.set_command(angular, linear, self.t)

    def status(self):
        return self.p.status(self.t)

    def events(self):
        return [e.kind for e in self.p.take_events()]


def test_starts_stopped_in_user_mode_with_gear_unknown():
    s = Chair(gear=None).status()
    assert s.stopped and s.stop_input and not s.autonomous_mode_enabled and s.gear == 0
    assert s.battery_percentage == -1 and math.isnan(s.battery_voltage)


def test_joystick_on_active_id_is_redirected_rate_limited():
    chair = Chair()
    assert chair.feed(C.joystick(0x081, 10, 20)) == ["702#2B00300284000000"]
    chair.advance(0.05)
    assert chair.feed(C.joystick(0x081, 10, 20)) == []      # within redirect_retry
    chair.advance(0.06)
    assert chair.feed(C.joystick(0x081, 10, 20)) == ["702#2B00300284000000"]
    assert EventKind.joystick_redirect_sent in chair.events()
    assert not chair.status().joystick_redirected
    chair.joystick()
    assert chair.status().joystick_redirected


def test_a_joystick_frame_on_the_active_id_is_never_forwarded():
    chair = Chair()
    chair.p.set_stop(False)
    out = chair.feed(C.joystick(0x081, 50, 50))
    assert not any(f.startswith("081#") for f in out)


def test_user_mode_forwards_the_user_payload_unchanged_once_released():
    chair = Chair()
    assert chair.joystick(20, 40) == ZERO        # start stopped
    chair.p.set_stop(False)
    raw = xenocan.Frame(0x084, bytes.fromhex("1428AABBCCDD0102"))
    assert chair.feed(raw) == ["081#1428AABBCCDD0102"]
    assert chair.status().user_angular == 20 and chair.status().user_linear == 40


def test_one_081_per_084():
    chair = Chair()
    chair.p.set_stop(False)
    before = len(chair.sent)
    for i in range(10):
        chair.joystick(i, i)
        chair.advance(0.01)
    motion = [f for f in chair.sent[before:] if f.startswith("081#")]
    assert len(motion) == 10


def test_horn_toggles_mode_debounced():
    chair = Chair()
    chair.horn()
    assert chair.status().autonomous_mode_enabled
    assert chair.events().count(EventKind.mode_changed) == 1
    chair.horn()
    assert not chair.status().autonomous_mode_enabled
    # frames closer than horn_release belong to one press, however long
    for _ in range(30):
        chair.feed(C.horn(True))
        chair.advance(0.3)
    assert chair.status().autonomous_mode_enabled
    # released frames (byte1 = 0) neither toggle nor prolong
    chair.advance(0.6)
    chair.feed(C.horn(False))
    assert chair.status().autonomous_mode_enabled


def test_autonomous_injects_the_command_clipped_no_reverse():
    chair = Chair()
    chair.p.set_stop(False)
    chair.horn()
    chair.command(0.25, 0.5)
    assert chair.joystick(-30, -30) == "081#1932006400030000"
    chair.command(-2.0, 3.0)
    assert chair.joystick() == "081#9C64006400030000"
    chair.command(0.1, -0.5)                          # no reverse under autonomous control
    assert chair.joystick() == "081#0A00006400030000"


def test_reverse_allowed_by_profile():
    profile = xenocan.Profile()
    profile.allow_reverse = True
    chair = Chair(profile)
    chair.p.set_stop(False)
    chair.horn()
    chair.command(0.0, -0.5)
    assert chair.joystick() == "081#00CE006400030000"


def test_command_timeout_gives_zero_motion():
    chair = Chair()
    chair.p.set_stop(False)
    chair.horn()
    chair.command(0.0, 0.5)
    chair.advance(0.09)
    assert chair.joystick() == "081#0032006400030000"
    chair.advance(0.02)                               # 0.11 s old: stale (command_timeout 0.1)
    assert chair.joystick() == ZERO
    assert chair.status().stopped and not chair.status().command_fresh
    chair.command(0.0, 0.5)
    assert chair.joystick() == "081#0032006400030000"


def test_a_command_from_before_autonomous_mode_does_not_survive_its_timeout():
    chair = Chair()
    chair.p.set_stop(False)
    chair.command(0.0, 1.0)
    chair.horn()                                     # takes > 0.1 s
    assert chair.joystick() == ZERO


def test_stop_input_gives_zero_motion_in_both_modes():
    chair = Chair()
    chair.p.set_stop(False)
    chair.horn()
    chair.command(0.0, 0.5)
    chair.p.set_stop(True)
    assert chair.joystick() == ZERO and chair.status().stopped
    chair.p.set_stop(False)
    assert chair.joystick() == "081#0032006400030000"
    chair.horn()
    chair.p.set_stop(True)
    assert chair.joystick(10, 10) == ZERO


def test_gear_is_held_while_autonomous():
    chair = Chair(gear=4)
    chair.p.set_stop(False)
    chair.feed(C.horn(True))
    chair.advance(0.05)
    assert chair.status().autonomous_mode_enabled
    chair.command(0.0, 0.5)
    presses = [f for f in chair.sent if f.startswith("091#")]
    assert presses == ["091#0800000000000000"]       # one press, then wait for the report
    assert chair.joystick() == ZERO                  # wrong gear: no motion
    gear = 4
    for _ in range(5):                               # 4 -> 5 -> 1 -> 2, as the controller cycles
        if gear == 2:
            break
        gear = gear % 5 + 1
        chair.feed(C.gear_report(gear))
        chair.command(0.0, 0.5)
        assert chair.joystick() == ZERO              # settling
        chair.advance(0.09)
    assert gear == 2
    assert len([f for f in chair.sent if f.startswith("091#")]) == 3
    chair.command(0.0, 0.5)
    assert chair.joystick() == "081#0032006400030000"
    assert not chair.status().stopped


def test_gear_press_is_retried_without_report_and_learns_unknown_gear():
    chair = Chair(gear=None)
    chair.horn()
    presses = [f for f in chair.sent if f.startswith("091#")]
    assert len(presses) == 2                         # unknown gear: press; no report: retry after 0.5 s
    chair.feed(C.gear_report(2))
    chair.advance(1.0)
    assert len([f for f in chair.sent if f.startswith("091#")]) == 2


def test_gear_is_not_touched_in_user_mode_but_changes_settle():
    chair = Chair(gear=4)
    chair.p.set_stop(False)
    chair.advance(2.0)
    assert not [f for f in chair.sent if f.startswith("091#")]
    chair.feed(C.gear_report(5))
    assert chair.joystick(10, 10) == ZERO
    chair.advance(0.09)
    assert chair.joystick(10, 10) == "081#0A0A006400030000"


def test_status_decoding():
    chair = Chair()
    chair.feed(C.battery(87, 25.9, True))
    chair.feed(C.indicators(True, False, True))
    chair.feed(C.light_button())
    s = chair.status()
    assert (s.battery_percentage, s.charger_attached) == (87, True)
    assert s.battery_voltage == pytest.approx(25.9)
    assert s.left_blinker_on and not s.right_blinker_on and s.hazard_light_on and s.light_on
    assert s.gear == 2
    kinds = chair.events()
    assert EventKind.battery_changed in kinds and EventKind.light_changed in kinds


def test_nmt_start_resets_the_chair_state():
    chair = Chair()
    chair.p.set_stop(False)
    chair.horn()
    chair.feed(C.battery(50, 24.0, False))
    chair.command(0.0, 0.5)
    chair.feed(C.nmt_start())
    s = chair.status()
    assert not s.autonomous_mode_enabled and s.gear == 0 and s.battery_percentage == -1
    assert not s.command_fresh and not s.stop_input  # the stop input is ours, not the chair's
    events = chair.events()
    assert EventKind.controller_reset in events and events[-1] == EventKind.mode_changed
    chair.feed(C.nmt_start())
    assert chair.events() == [EventKind.controller_reset]  # already in user mode: no mode change


def test_keep_alive_once_per_period():
    chair = Chair(gear=None)
    start = len(chair.sent)
    chair.advance(3.005)
    keep = [f for f in chair.sent[start:] if f[:3] in ("671", "672")]
    assert keep == ["672#0701000000000000", "671#0001000000000000",
                    "672#0700000000000000", "671#0000000000000000"] * 3


def test_garbage_and_unknown_are_counted_and_ignored():
    chair = Chair()
    chair.p.set_stop(False)
    chair.horn()
    chair.command(0.0, 0.5)
    before = chair.status()
    assert chair.feed(xenocan.Frame(0x084, b"\x80")) == []          # short
    assert chair.feed(xenocan.Frame(0x084, b"\x80\x80")) == []      # -128
    assert chair.feed(xenocan.Frame(0x333, b"\x01")) == []
    chair.p.on_garbage(chair.t)
    s = chair.status()
    assert s.frames_malformed == before.frames_malformed + 3
    assert s.frames_unknown == before.frames_unknown + 1
    assert s.frames_received == before.frames_received
    assert s.autonomous_mode_enabled


def test_bus_silence_and_errors_are_reported():
    chair = Chair()
    assert chair.status().can_connected
    chair.advance(1.1)
    assert not chair.status().can_connected
    assert EventKind.bus_lost in chair.events()
    chair.feed(C.battery(50, 24.0, False))
    chair.advance(0.01)
    assert chair.status().can_connected and EventKind.bus_restored in chair.events()
    chair.p.on_sent(False, "write can0: Network is down", chair.t)
    assert chair.status().can_transfer_error and chair.status().send_errors == 1
    chair.p.on_transport_open(False, chair.t)
    assert not chair.status().can_connected
    assert chair.p.on_tick(chair.t + 2) == []                      # nothing sent while closed
    chair.p.on_transport_open(True, chair.t)
    chair.feed(C.battery(50, 24.0, False))
    assert not chair.status().can_transfer_error and chair.status().reconnects == 2


def test_shutdown_moves_the_joystick_back():
    assert [str(f) for f in Chair().p.shutdown_frames()] == ["702#2B00300281000000"]


def test_non_finite_commands_are_refused():
    chair = Chair()
    with pytest.raises(ValueError):
        chair.command(float("nan"), 0.0)
    with pytest.raises(ValueError):
        chair.command(0.0, float("inf"))
    assert not chair.status().command_fresh


def test_error_frames_are_transfer_errors_not_traffic():
    chair = Chair()
    before = chair.status()
    busoff = xenocan.Frame(0x040, bytes(8), error=True)  # CAN_ERR_BUSOFF
    assert chair.feed(busoff) == []
    s = chair.status()
    assert s.error_frames == 1 and s.can_transfer_error
    assert (s.frames_received, s.frames_unknown, s.frames_malformed) == (
        before.frames_received, before.frames_unknown, before.frames_malformed)
    assert EventKind.transfer_error in chair.events()
    chair.feed(C.battery(50, 24.0, False))
    assert not chair.status().can_transfer_error


def test_panel_input_events_in_user_mode():
    """The driver's hands: joystick deflection changes (user mode only) and the buttons, with their time."""
    chair = Chair()
    chair.feed(C.joystick(0x081, 0, 20))            # before redirection the driver drives directly
    chair.joystick(0, 20)                           # same deflection after redirection: no new event
    chair.joystick(-30, 40)
    chair.joystick(-30, 40)
    chair.t += 0.5
    chair.feed(C.gear_button())                     # pressed on the panel (we never hear our own)
    chair.feed(C.light_button())
    events = chair.p.take_events()
    joy = [(e.angular, e.linear) for e in events if e.kind == EventKind.user_joystick]
    assert joy == [(0, 20), (-30, 40)]
    gear = [e for e in events if e.kind == EventKind.gear_button]
    assert len(gear) == 1 and gear[0].value == 2 and gear[0].stamp == pytest.approx(chair.t)
    assert EventKind.light_button in [e.kind for e in events]
    chair.horn()                                    # autonomous: the joystick is not the driver's
    chair.joystick(50, 50)
    kinds = chair.events()
    assert EventKind.horn_pressed in kinds and EventKind.mode_changed in kinds
    assert EventKind.user_joystick not in kinds
    chair.horn()                                    # the driver takes over: the deflection is reported afresh
    chair.joystick(50, 50)
    events = chair.p.take_events()
    assert [(e.angular, e.linear) for e in events if e.kind == EventKind.user_joystick] == [(50, 50)]


def test_a_copied_or_moved_protocol_keeps_its_own_profile():
    """The C++ check (test/protocol_copy_check.cpp): copies, assignments and moves of XenoProtocol
    answer with their own profile after the original's storage holds another protocol."""
    import os
    import subprocess
    from pathlib import Path
    devel = Path(os.environ.get("ROSSTUHL_DEVEL_DIR", Path(__file__).resolve().parents[3] / "devel"))
    binary = devel / "lib" / "xenocan" / "xenocan_protocol_copy_check"
    if not binary.exists():
        pytest.fail(f"{binary} is missing: build the workspace (scripts/setup)")
    run = subprocess.run([str(binary)], capture_output=True, text=True, timeout=30)
    assert run.returncode == 0 and run.stdout == "ok\n", run.stdout + run.stderr
