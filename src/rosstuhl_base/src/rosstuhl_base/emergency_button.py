"""The emergency button: a serial adapter whose modem status line is the button (docs/base.md).

:class:`EmergencyButton` turns readings of that line into the stop source
``stop/emergency_button``: pressed is a stop, and so is any failure to read
the line (adapter unplugged, a port without modem lines).  A press must be
released for ``release_s`` before the stop is lifted (contact bounce); the
stop multiplexer's own hold comes on top.  The reader is injected: a
callable returning the line level (bool) or raising OSError / SerialException.
"""
from dataclasses import dataclass
from typing import Callable, Optional

from .node_params import ParamError, check_range, check_text, short

MODEM_LINES = ("cd", "cts", "dsr", "ri")


class EmergencyButton:
    """Decide the emergency stop from the button line.

    Parameters
    ----------
    read_line : callable() -> bool
        The modem status line (True = asserted); raises on failure.
    pressed_level : bool
        The line level that means "pressed" (the wiring of the real adapter
        is not documented: configurable).
    release_s : float
        The line must show "released" this long [s] before the stop ends.
    """

    def __init__(self, read_line: Callable[[], bool], pressed_level: bool = True, release_s: float = 0.1):
        self.read_line = read_line
        self.pressed_level = bool(pressed_level)
        self.release_s = release_s
        self.released_since: Optional[float] = None
        self.last_error: Optional[str] = None

    def stop(self, now: float) -> bool:
        """Read the line at ``now`` [s]; True while the chair must stay stopped."""
        try:
            pressed = bool(self.read_line()) == self.pressed_level
        except Exception as exc:  # any failure to read the button is a stop
            self.last_error = f"{type(exc).__name__}: {exc}"
            self.released_since = None
            return True
        self.last_error = None
        if pressed:
            self.released_since = None
            return True
        if self.released_since is None:
            self.released_since = now
        return now - self.released_since < self.release_s


@dataclass(frozen=True)
class EmergencyButtonNodeParams:
    """The emergency_button node's parameters (``~<field>``; docs/base.md)."""
    port: str = "/dev/ttyUSB2"          # the serial adapter whose modem line is the button
    reconnect_s: float = 1.0            # [s] between tries to reopen a missing or failed port
    line: str = "cd"                    # the modem status line: cd, cts, dsr or ri
    pressed_level: bool = True          # the line level that means "pressed"
    release_s: float = 0.1              # [s] released this long before the stop ends (contact bounce)
    rate: float = 20.0                  # [Hz] stop/emergency_button publication

    def check(self):
        """Raise ParamError (one line naming the parameter) on a bad value; returns self."""
        check_text("port", self.port)
        if self.line not in MODEM_LINES:
            raise ParamError(f"~line must be one of {', '.join(MODEM_LINES)}, got {short(self.line)}")
        check_range("reconnect_s", self.reconnect_s, 0.01, 3600.0, unit="s")
        check_range("release_s", self.release_s, 0.0, 10.0, unit="s")
        check_range("rate", self.rate, 10.0, 1000.0, unit="Hz")      # the multiplexer's timeout wants >= 10 Hz
        return self
