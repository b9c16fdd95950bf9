"""XenoInterface: the protocol on a transport in real threads (memory bus)."""
import threading
import time

import pytest

import xenocan
from xenocan import EventKind
from xenocan.testing import wait_for

ZERO = "081#0000006400030000"


def to_autonomous(interface, controller):
    controller.send(controller.codec.gear_report(2))
    controller.press_horn()
    assert wait_for(lambda: interface.status().autonomous_mode_enabled)
    time.sleep(0.1)  # gear settle


def test_redirect_forward_and_shutdown(chair_on_memory):
    interface, controller = chair_on_memory
    controller.send(controller.codec.joystick(0x081, 0, 0))
    assert controller.expect("702#") == "702#2B00300284000000"
    assert controller.joystick(10, 20) == ZERO            # starts stopped
    interface.set_stop(False)
    assert controller.joystick(10, 20) == "081#0A14006400030000"
    interface.stop()
    assert controller.expect("702#") == "702#2B00300281000000"


def test_keep_alive_is_sent(chair_on_memory):
    _, controller = chair_on_memory
    got = controller.frames(0.2)
    assert got[:4] == ["672#0701000000000000", "671#0001000000000000",
                       "672#0700000000000000", "671#0000000000000000"]


def test_autonomous_command_timeout_and_stop(chair_on_memory):
    interface, controller = chair_on_memory
    interface.set_stop(False)
    to_autonomous(interface, controller)
    interface.set_command(0.0, 0.4)
    assert controller.joystick() == "081#0028006400030000"
    time.sleep(0.25)                                     # the commanding side went quiet
    assert controller.joystick() == ZERO
    assert interface.status().stopped
    interface.set_command(0.1, 0.4)
    assert controller.joystick() == "081#0A28006400030000"
    interface.set_stop(True)
    assert controller.joystick() == ZERO


def test_commanding_thread_dies_chair_stops(chair_on_memory):
    interface, controller = chair_on_memory
    interface.set_stop(False)
    to_autonomous(interface, controller)

    def commander():
        for _ in range(20):
            interface.set_command(0.0, 0.5)
            time.sleep(0.02)
        # ...and the thread ends without a word

    thread = threading.Thread(target=commander)
    thread.start()
    assert wait_for(lambda: interface.status().command_fresh)
    assert controller.joystick() == "081#0032006400030000"
    thread.join()
    time.sleep(0.21)
    assert controller.joystick() == ZERO


def test_a_hung_callback_does_not_delay_the_joystick_frames(memory_bus, fast_profile, controller_on):
    controller = controller_on(memory_bus)
    interface = xenocan.XenoInterface(xenocan.open_transport(f"memory://{memory_bus}"), fast_profile)
    release = threading.Event()
    interface.on_status(lambda s: release.wait(5))     # blocks the callback thread
    interface.start()
    try:
        interface.set_stop(False)
        time.sleep(0.1)
        t0 = time.monotonic()
        assert controller.joystick(1, 1, timeout=1.0) == "081#0101006400030000"
        assert time.monotonic() - t0 < 1.0  # the callback thread is blocked for 5 s
    finally:
        release.set()
        interface.stop()


# The broken callback's traceback is printed through sys.unraisablehook, on purpose.
@pytest.mark.filterwarnings("ignore::pytest.PytestUnraisableExceptionWarning")
def test_callbacks_get_status_and_events_and_errors_are_contained(memory_bus, fast_profile, controller_on):
    controller = controller_on(memory_bus)
    interface = xenocan.XenoInterface(xenocan.open_transport(f"memory://{memory_bus}"), fast_profile)
    statuses, events = [], []

    def on_status(status):
        statuses.append(status)
        if len(statuses) == 2:
            raise RuntimeError("a broken callback")

    interface.on_status(on_status)
    interface.on_event(events.append)
    interface.start()
    try:
        controller.send(controller.codec.battery(77, 24.5, False))
        controller.press_horn()
        assert wait_for(lambda: any(s.battery_percentage == 77 for s in statuses))
        assert wait_for(lambda: EventKind.mode_changed in [e.kind for e in events])
        assert wait_for(lambda: interface.callback_errors == 1)
        n = len(statuses)
        assert wait_for(lambda: len(statuses) > n + 3)    # still called after the error
    finally:
        interface.stop()


def test_bus_loss_detected_and_reconnected(chair_on_memory, memory_bus):
    interface, controller = chair_on_memory
    interface.set_stop(False)
    controller.send(controller.codec.battery(50, 24.0, False))
    assert wait_for(lambda: interface.status().can_connected)
    xenocan.set_memory_bus_down(memory_bus, True)
    assert wait_for(lambda: not interface.status().can_connected)
    assert wait_for(lambda: interface.status().can_transfer_error)
    time.sleep(0.2)                                      # several failed reopen attempts
    xenocan.set_memory_bus_down(memory_bus, False)
    controller.transport.reopen()
    assert controller.expect("672#") == "672#0701000000000000"   # keep-alive restarts at once
    assert controller.joystick(3, 4) == "081#0304006400030000"
    status = interface.status()
    assert status.can_connected and not status.can_transfer_error and status.reconnects >= 2


def test_silence_is_a_bus_loss(chair_on_memory):
    interface, controller = chair_on_memory
    events = []
    controller.send(controller.codec.battery(50, 24.0, False))
    assert wait_for(lambda: interface.status().can_connected)
    assert wait_for(lambda: not interface.status().can_connected, timeout=1.0)
    controller.send(controller.codec.battery(50, 24.0, False))
    assert wait_for(lambda: interface.status().can_connected)
    assert not events


def test_start_with_the_bus_absent_then_it_comes(memory_bus, fast_profile, controller_on):
    xenocan.set_memory_bus_down(memory_bus, True)
    anchor = xenocan.open_transport(f"memory://{memory_bus}", require_open=False)  # keeps the bus alive
    transport = xenocan.open_transport(f"memory://{memory_bus}", require_open=False)
    assert not transport.is_open
    interface = xenocan.XenoInterface(transport, fast_profile)
    interface.start()
    try:
        time.sleep(0.15)
        assert not interface.status().can_connected
        xenocan.set_memory_bus_down(memory_bus, False)
        anchor.reopen()
        controller = controller_on(memory_bus)
        controller.expect("672#")                         # the interface is back on the bus
        interface.set_stop(False)
        assert controller.joystick(5, 5) == "081#0505006400030000"
    finally:
        interface.stop()


def test_stop_ends_with_zero_motion_before_the_hand_back(chair_on_memory):
    interface, controller = chair_on_memory
    interface.set_stop(False)
    to_autonomous(interface, controller)
    done = threading.Event()

    def joystick_cadence():  # the physical joystick's 0x084 rhythm, 10 ms
        while not done.is_set():
            controller.send(controller.codec.joystick(0x084, 0, 0))
            interface.set_command(0.0, 0.5)  # a commander still driving
            time.sleep(0.01)

    thread = threading.Thread(target=joystick_cadence)
    thread.start()
    try:
        assert controller.expect("081#0032") == "081#0032006400030000"
        interface.stop()
        got = controller.frames(0.3, stop_when=lambda f: f.startswith("702#"))
    finally:
        done.set()
        thread.join()
    motion = [f for f in got if f.startswith("081#")]
    assert got[-1] == "702#2B00300281000000"
    assert motion and motion[-1] == ZERO, got


def test_a_reader_that_falls_behind_loses_the_newest_frames_and_counts_them(memory_bus):
    """memory://: a full receive queue (4096 frames) drops what comes after, like a CAN FIFO, and counts it."""
    sender, slow, fast = (xenocan.open_transport(f"memory://{memory_bus}") for _ in range(3))
    assert sender.frames_dropped == slow.frames_dropped == fast.frames_dropped == 0
    received = []
    for k in range(4096 + 10):
        assert sender.send(xenocan.Frame(0x100 + k % 0x600, k.to_bytes(2, "big")))
        received.append(fast.receive(0.0))                     # this one keeps up
    assert fast.frames_dropped == 0 and all(r.status.name == "frame" for r in received)
    assert slow.frames_dropped == 10 and sender.frames_dropped == 0
    kept = [int.from_bytes(bytes(slow.receive(0.0).frame.data[:2]), "big") for _ in range(4096)]
    assert kept == list(range(4096)) and slow.receive(0.0).status.name == "timeout"
    assert xenocan.open_transport("udp://127.0.0.1:0").frames_dropped == 0   # the kernel's drops are not seen


def test_on_simulated_time_a_standing_clock_times_nothing_out(chair_on_memory):
    """set_time(): the command watchdog and keep-alives follow the given clock, not the wall's."""
    interface, controller = chair_on_memory
    interface.set_time(100.0)
    assert interface.time() == 100.0
    interface.set_stop(False)
    to_autonomous(interface, controller)
    interface.set_time(101.0)                            # past the gear's settling time
    interface.set_command(0.0, 0.4)
    controller.frames(0.05)                              # what was due at 101 s (a keep-alive)
    time.sleep(0.3)                                      # longer than command_timeout in wall time ...
    assert controller.joystick() == "081#0028006400030000"   # ... but no simulated time passed
    assert not [f for f in controller.frames(0.3) if f.startswith(("671#", "672#"))]   # no keep-alive due
    interface.set_time(101.3)                            # now the command is 0.3 s old
    assert controller.joystick() == ZERO
    assert interface.status().stopped
