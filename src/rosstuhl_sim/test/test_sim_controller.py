"""The simulated controller against xenocan's real protocol engine on an in-process bus."""
import itertools
import threading
import time

import pytest

xenocan = pytest.importorskip("xenocan")

from rosstuhl_base.encoder_frames import FRAME_SIZE, FrameStream  # noqa: E402 (after importorskip)
from rosstuhl_sim.sim_controller import CandumpLog, SimController  # noqa: E402 (after importorskip)

_bus_names = itertools.count()


class Rig:
    """A SimController looping in a thread, a XenoInterface on the same memory bus."""

    def __init__(self, gear=1, frame_log=None):
        bus = f"memory://sim_test_{next(_bus_names)}"
        self.packets = []
        self.stream = FrameStream()
        self.sim = SimController(xenocan.open_transport(bus), gear=gear,
                                 encoder_sink=lambda p: self.packets.extend(self.stream.feed(p)),
                                 frame_log=frame_log)
        self.chair = xenocan.XenoInterface(xenocan.open_transport(bus))
        self.running = True
        self.thread = threading.Thread(target=self.loop, daemon=True)

    def loop(self):
        while self.running:
            self.sim.receive(0.005)
            self.sim.tick(xenocan.XenoInterface.now())

    def __enter__(self):
        self.thread.start()
        self.chair.start()
        return self

    def __exit__(self, *exc):
        self.chair.stop()
        time.sleep(0.05)
        self.running = False
        self.thread.join()

    def wait(self, predicate, timeout):
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if predicate():
                return True
            time.sleep(0.01)
        return False

    def drive(self, angular, linear, seconds):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.chair.set_command(angular=angular, linear=linear)
            time.sleep(0.02)


def test_redirection_horn_gear_and_driving():
    with Rig(gear=1) as rig:
        sim, chair = rig.sim, rig.chair
        chair.set_stop(False)
        assert rig.wait(lambda: sim.joystick_id == 0x084, 2.0)          # redirected
        assert rig.wait(lambda: chair.status().battery_percentage == 87, 2.0)
        rig.drive(0.0, 0.5, 0.5)
        assert sim.model.linear == 0.0                                   # user mode: not obeyed
        sim.press_horn(xenocan.XenoInterface.now())
        assert rig.wait(lambda: chair.status().autonomous_mode_enabled, 2.0)
        assert rig.wait(lambda: sim.gear == 2 and chair.status().gear == 2, 3.0)   # gear held at 2
        rig.drive(0.0, 0.5, 1.5)
        assert sim.model.linear > 0.4                                    # gear 2: 0.5 -> 0.55 m/s
        chair.set_stop(True)
        assert rig.wait(lambda: sim.model.linear == 0.0, 1.0)
        assert sum(left + right for left, right in rig.packets) > 0
    assert sim.joystick_id == 0x081                                     # handed back at shutdown


def test_command_timeout_brakes_the_chair():
    with Rig(gear=2) as rig:
        rig.chair.set_stop(False)
        rig.sim.press_horn(xenocan.XenoInterface.now())
        assert rig.wait(lambda: rig.chair.status().autonomous_mode_enabled, 2.0)
        rig.drive(0.3, 0.5, 1.0)
        assert rig.sim.model.linear > 0.2
        assert rig.wait(lambda: rig.sim.model.linear == 0.0, 1.0)       # no command: zero frames


def test_a_cut_can_link_brakes_the_chair_and_silences_the_bus():
    """``link_up`` false: the power module hears nothing (brakes after drive_timeout), the
    interface hears nothing (can_connected goes false after bus_silence_timeout); back up, it drives."""
    with Rig(gear=2) as rig:
        sim, chair = rig.sim, rig.chair
        chair.set_stop(False)
        sim.press_horn(xenocan.XenoInterface.now())
        assert rig.wait(lambda: chair.status().autonomous_mode_enabled and sim.gear == 2, 3.0)
        rig.drive(0.0, 0.5, 1.0)
        assert sim.model.linear > 0.4
        sim.link_up = False
        time.sleep(0.03)                                          # a receive already under way ends
        received = sim.counters.frames_received
        end = time.monotonic() + 1.5
        while time.monotonic() < end and (sim.model.linear != 0.0 or chair.status().can_connected):
            chair.set_command(angular=0.0, linear=0.5)        # the interface still commands
            time.sleep(0.02)
        assert sim.model.linear == 0.0 and not chair.status().can_connected
        assert sim.counters.frames_received == received          # nothing arrived
        sim.link_up = True
        assert rig.wait(lambda: chair.status().can_connected, 2.0)
        rig.drive(0.0, 0.5, 1.0)
        assert sim.model.linear > 0.2


def test_bad_frames_are_counted_not_obeyed():
    sim = SimController(xenocan.open_transport("memory://sim_test_bad"))
    sim.tick(0.0)
    sim.handle(xenocan.Frame(0x081, b"\x10"), 0.0)                      # too short
    sim.handle(xenocan.Frame(0x123, b"\x00" * 8), 0.0)                  # unknown
    sim.handle(xenocan.Frame(0x702, b"\x2b\x00\x30\x02"), 0.0)          # short SDO
    assert sim.counters.frames_malformed >= 1
    assert sim.counters.frames_received == 3
    assert sim.joystick_id == 0x081 and sim.drive == (0, 0)


def test_traffic_goes_to_a_candump_log(tmp_path):
    from xenocan.candump import read_log
    path = tmp_path / "sim.log"
    log = CandumpLog(path)
    with Rig(frame_log=log) as rig:
        assert rig.wait(lambda: rig.sim.joystick_id == 0x084, 2.0)
        time.sleep(0.1)   # a few redirected joystick frames
    log.close()
    frames = [frame for _, frame in read_log(path)]
    ids = {frame.can_id for frame in frames}
    assert {0x000, 0x092, 0x081, 0x084, 0x702, 0x7A0} <= ids
    sdo = [f for f in frames if f.can_id == 0x702]
    assert sdo[0].data == bytes([0x2B, 0x00, 0x30, 0x02, 0x84, 0, 0, 0])
    lines = path.read_text().splitlines()
    assert any(line.endswith(" R") and "#2B003002" in line for line in lines)   # received SDO
    assert any(line.endswith(" T") and " 084#" in line for line in lines)       # sent joystick


def test_user_mode_drives_by_the_chairs_own_joystick():
    with Rig(gear=2) as rig:
        rig.chair.set_stop(False)
        assert rig.wait(lambda: rig.sim.joystick_id == 0x084, 2.0)
        rig.sim.set_user_joystick(0.0, 0.5)           # redirected: passed through by the xeno
        assert rig.wait(lambda: rig.sim.model.linear > 0.4, 2.0)
        assert not rig.chair.status().autonomous_mode_enabled
        rig.chair.set_stop(True)                      # the generic stop holds the user too
        assert rig.wait(lambda: rig.sim.model.linear == 0.0, 1.0)


def test_panel_buttons_reach_the_xeno_interface_as_input_events():
    events = []
    with Rig(gear=2) as rig:
        rig.chair.on_event(lambda e: events.append((e.kind.name, e.value, e.angular, e.linear)))
        assert rig.wait(lambda: rig.sim.joystick_id == 0x084, 2.0)
        rig.sim.set_user_joystick(-0.25, 0.5)
        assert rig.wait(lambda: ("user_joystick", 0, -25, 50) in events, 2.0)
        now = xenocan.XenoInterface.now()
        rig.sim.press_gear_button(now)
        rig.sim.press_light_button(now)
        assert rig.wait(lambda: ("gear_button", 2, 0, 0) in events and ("gear_changed", 3, 0, 0) in events, 2.0)
        assert rig.wait(lambda: ("light_changed", 1, 0, 0) in events, 2.0)
        assert rig.sim.gear == 3 and rig.chair.status().gear == 3


class FloodTransport:
    """A transport with an endless queue of well-formed joystick frames (a flood on the port)."""

    def __init__(self, profile):
        frame = xenocan.Codec(profile).joystick(profile.joystick_active_id, 0, 10)
        self.frame = frame
        self.reads = 0
        self.sent = []

    def receive(self, timeout):
        self.reads += 1
        return FakeReceived(self.frame)

    def send(self, frame):
        self.sent.append(frame)
        return True


class FakeReceived:
    status = xenocan.ReceiveStatus.frame

    def __init__(self, frame):
        self.frame = frame


def test_a_flood_cannot_starve_the_loop():
    # Before: receive() drained until idle, so an endless flood never returned.
    profile = xenocan.Profile()
    transport = FloodTransport(profile)
    sim = SimController(transport, profile, encoder_sink=lambda p: None)
    packets_before = sim.sequence
    start = time.monotonic()
    now = 0.0
    for _ in range(50):          # 50 loop turns of a flooded sim, each with its bounded work
        sim.receive(0.005)
        now += 0.02
        sim.tick(now)
    assert time.monotonic() - start < 5.0
    assert transport.reads <= 50 * (SimController.max_frames_per_receive + SimController.max_drops_per_receive + 1)
    assert sim.counters.frames_received == 50 * SimController.max_frames_per_receive
    assert sim.counters.frames_dropped == 50 * SimController.max_drops_per_receive
    assert sim.sequence - packets_before >= 49   # encoder packets still go out every tick


def test_injected_encoder_noise_is_spread_over_the_packets():
    out = []
    sim = SimController(xenocan.open_transport(f"memory://sim_noise_{next(_bus_names)}"),
                        encoder_sink=out.append)
    sim.inject_encoder_noise(1000, per_packet=300)
    for i in range(10):
        sim.tick(i * 0.02)
    assert sim.noise_pending == 0 and sim.garbage_bytes_sent == 1000
    assert sorted(len(chunk) for chunk in out if len(chunk) != FRAME_SIZE)[-4:] == [100, 300, 300, 300]
