"""Single-switch scanning (issue 18.5): one switch's presses -> "step" and "select", with no clock.

For a rider who cannot use the touchscreen, one switch (a key, or a button
on ``gui/switch``) is enough: a highlight walks through the big buttons of
the screen and a long press selects the highlighted one.

- ``step`` mode: each short press moves the highlight one button on.
- ``auto`` mode: the highlight also moves by itself every ``dwell`` seconds
  (it rests while the switch is held, so a long press selects the button it
  began on); a short press moves it on at once.
- In both, holding the switch for ``long_press`` seconds selects, at that
  moment (the rider feels the selection without waiting for the release);
  the release that follows does nothing.

Times are seconds of any monotonic clock, passed in by the caller (the GUI
calls :meth:`tick` every few tens of milliseconds).  Key repeat (press
after press without a release) counts as one press.
"""
STEP, SELECT = "step", "select"

__all__ = ["SwitchScanner", "STEP", "SELECT"]


class SwitchScanner:
    """Presses, releases and ticks in; lists of actions (STEP, SELECT) out.

    Parameters
    ----------
    mode : str
        "off" (every call returns []), "auto" or "step".
    dwell : float
        Auto-scan: seconds on each button [s].
    long_press : float
        Hold this long to select [s].
    """

    def __init__(self, mode, dwell, long_press, now=0.0):
        self.mode, self.dwell, self.long_press = mode, float(dwell), float(long_press)
        self._down_at = None
        self._selected = False
        self._last_step = now

    @property
    def held(self):
        return self._down_at is not None

    def restart(self, now):
        """The dwell starts again (a new screen: the highlight is back on its first button)."""
        self._last_step = now

    def press(self, now):
        if self.mode == "off" or self._down_at is not None:
            return []
        self._down_at, self._selected = now, False
        return []

    def release(self, now):
        if self.mode == "off" or self._down_at is None:
            return []
        held, self._down_at = now - self._down_at, None
        self._last_step = now
        if self._selected:
            return []
        return [SELECT] if held >= self.long_press else [STEP]

    def tick(self, now):
        if self.mode == "off":
            return []
        if self._down_at is not None:
            if not self._selected and now - self._down_at >= self.long_press:
                self._selected = True
                return [SELECT]
            return []
        if self.mode == "auto" and now - self._last_step >= self.dwell:
            self._last_step = now
            return [STEP]
        return []
