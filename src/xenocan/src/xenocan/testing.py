"""Test helpers: a scripted controller on the chair's side of a transport.

Used by xenocan's tests and usable by other packages' tests (``from
xenocan.testing import Controller``).  It is no stand-in for the chair: it
sends exactly the frames a test scripts and records what comes back.
"""
import time

import xenocan


class Controller:
    """The chair's side of a bus, scripted by a test: sends frames, collects what arrives."""

    def __init__(self, transport):
        self.transport = transport
        self.codec = xenocan.Codec()

    def send(self, frame):
        assert self.transport.send(frame), self.transport.last_error

    def frames(self, duration, stop_when=None):
        """Everything received within `duration` s (str, candump notation)."""
        out = []
        end = time.monotonic() + duration
        while time.monotonic() < end:
            r = self.transport.receive(min(0.01, max(0.0, end - time.monotonic())))
            if r.status == xenocan.ReceiveStatus.frame:
                out.append(str(r.frame))
                if stop_when and stop_when(out[-1]):
                    break
        return out

    def expect(self, prefix, timeout=1.0):
        """The first received frame starting with `prefix`; fails after `timeout` s."""
        got = self.frames(timeout, stop_when=lambda f: f.startswith(prefix))
        assert got and got[-1].startswith(prefix), f"no {prefix} within {timeout} s, got {got}"
        return got[-1]

    def joystick(self, angular=0, linear=0, timeout=0.5):
        """Send one 0x084 joystick frame; the 0x081 frame sent in answer."""
        self.send(self.codec.joystick(0x084, angular, linear))
        return self.expect("081#", timeout)

    def press_horn(self):
        self.send(self.codec.horn(True))


def wait_for(predicate, timeout=2.0):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if predicate():
            return True
        time.sleep(0.005)
    return predicate()
