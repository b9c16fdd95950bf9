"""The emergency button: a serial adapter whose modem status line is the button (docs/base.md).

:class:`EmergencyButton` turns readings of that line into the stop source
``stop/emergency_button``: pressed is a stop, and so is any failure to read
the line (adapter unplugged, a port without modem lines).  A press must be
released for ``release_s`` before the stop is lifted (contact bounce); the
stop multiplexer's own hold comes on top.  The reader is injected: a
callable returning the line level (bool) or raising OSError / SerialException.
"""
from typing import Callable, Optional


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
