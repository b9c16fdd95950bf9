"""The gui node's parameters (``~name``, config/gui.yaml), ROS-free and Kivy-free so tests read them alone."""
import math
from dataclasses import dataclass

from rosstuhl_base.node_params import short

from .errors import RosstuhlGuiError

__all__ = ["GuiNodeParams", "GuiParamError", "SCANNING_MODES"]

#: off: touch only; auto: the highlight steps by itself every scan_dwell s; step: each short press steps
SCANNING_MODES = ("off", "auto", "step")


class GuiParamError(RosstuhlGuiError, ValueError):
    """A gui parameter out of range: one line naming it."""


@dataclass(frozen=True)
class GuiNodeParams:
    """The touchscreen GUI's parameters (docs/gui.md, "Parameters"); defaults in the fields."""
    fullscreen: bool = False          # fill the screen (the chair profiles say true, bringup's gui.fullscreen)
    width: int = 1024                 # [px] window size when not fullscreen
    height: int = 600                 # [px]
    timeout: float = 10.0             # [s] the Remote's call timeout
    scanning: str = "off"             # single-switch scanning: off, auto or step (SCANNING_MODES)
    scan_dwell: float = 1.5           # [s] auto-scan: the highlight rests this long on each button
    long_press: float = 0.8           # [s] the switch held this long selects the highlighted button
    switch_key: int = 32              # Kivy key code of the keyboard switch (32: space; 13: Enter)
    # [s] after the last place is tapped, Undo is offered this long before the mark is stored and
    # teaching ends (0: at once)
    teach_undo_s: float = 3.0

    def check(self):
        """Raise GuiParamError (one line naming the parameter) on a bad value; returns self."""
        if self.scanning not in SCANNING_MODES:
            raise GuiParamError(f"~scanning must be one of {', '.join(SCANNING_MODES)}, got {short(self.scanning)}")
        for name in ("width", "height"):
            if not 100 <= getattr(self, name) <= 10000:
                raise GuiParamError(f"~{name} must be 100..10000 [px], got {getattr(self, name)}")
        for name, low, high in (("timeout", 0.1, 600.0), ("scan_dwell", 0.2, 30.0), ("long_press", 0.1, 10.0),
                                ("teach_undo_s", 0.0, 30.0)):
            value = getattr(self, name)
            if not (math.isfinite(value) and low <= value <= high):
                raise GuiParamError(f"~{name} must be {low:g}..{high:g} [s], got {value}")
        if not 0 < self.switch_key < 2 ** 16:
            raise GuiParamError(f"~switch_key must be a key code 1..65535, got {self.switch_key}")
        return self
