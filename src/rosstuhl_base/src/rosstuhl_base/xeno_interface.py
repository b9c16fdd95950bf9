"""The ROS-free part of xeno_interface: checking Joy input and watching the stop input.

xenocan's engine does the protocol; this module decides what reaches it:

* :func:`joy_command` turns a Joy's axes into (angular, linear) or refuses
  them (too few axes, non-finite values, out of [-1, 1] by more than
  rounding): a bad message is never obeyed as something else;
* :func:`panel_input` picks the control-panel inputs (the driver's
  joystick and buttons) out of the engine's events for ``xeno/panel_events``;
* :class:`StopWatch` holds the chair stopped while ``global_stop`` says so
  *or* has not been heard for ``timeout`` seconds (the multiplexer died).
"""
import math
from dataclasses import dataclass
from typing import Optional, Sequence, Tuple

from .node_params import check_range, check_text

AXIS_TOLERANCE = 1e-3


def joy_command(axes: Sequence[float]) -> Tuple[float, float]:
    """(angular, linear) from ``xeno/joy`` axes [angular, linear] in [-1, 1].

    Raises ValueError for anything else; extra axes are ignored.
    """
    if len(axes) < 2:
        raise ValueError(f"xeno/joy needs axes [angular, linear], got {len(axes)} axes")
    angular, linear = float(axes[0]), float(axes[1])
    for name, value in (("angular", angular), ("linear", linear)):
        if not math.isfinite(value) or abs(value) > 1.0 + AXIS_TOLERANCE:
            raise ValueError(f"xeno/joy {name} axis must be in [-1, 1], got {value}")
    return max(-1.0, min(1.0, angular)), max(-1.0, min(1.0, linear))


class StopWatch:
    """The stop input of the xeno interface: the last ``global_stop``, and its age.

    Parameters
    ----------
    timeout : float or None
        Seconds without a ``global_stop`` message after which the chair is
        stopped; None: the input is not used (the chair is never stopped by it).
    """

    def __init__(self, timeout: Optional[float] = 0.5):
        self.timeout = timeout
        self.stop = True
        self.last = None

    def report(self, stop: bool, now: float):
        self.stop, self.last = bool(stop), now

    def stopped(self, now: float) -> bool:
        if self.timeout is None:
            return False
        if self.last is None or now - self.last > self.timeout:
            return True
        return self.stop


@dataclass(frozen=True)
class PanelInput:
    """A control-panel input from a xenocan event: what ``xeno/panel_events`` carries (PanelEvent.msg)."""

    input: int            # PanelEvent's constant: 0 joystick, 1 horn, 2 mode, 3 gear_button, 4 gear, 5 light
    name: str
    value: int = 0
    angular: float = 0.0  # joystick: deflection in [-1, 1], + = left
    linear: float = 0.0   # joystick: deflection in [-1, 1], + = forward
    stamp: float = 0.0    # the engine's monotonic time of the frame [s]


# xenocan event name -> (PanelEvent constant, name).  light_changed, not light_button:
# one button press repeats frames, the engine debounces them into one change.
PANEL_EVENTS = {"user_joystick": (0, "joystick"), "horn_pressed": (1, "horn"), "mode_changed": (2, "mode"),
                "gear_button": (3, "gear_button"), "gear_changed": (4, "gear"), "light_changed": (5, "light")}


def panel_input(kind: str, value: int, angular: int, linear: int, stamp: float) -> Optional[PanelInput]:
    """The panel input a xenocan event stands for (``kind`` its name), or None for other events."""
    entry = PANEL_EVENTS.get(kind)
    if entry is None:
        return None
    code, name = entry
    if code == 0:
        return PanelInput(code, name, 0, angular / 100.0, linear / 100.0, stamp)
    return PanelInput(code, name, int(value), stamp=stamp)


@dataclass(frozen=True)
class XenoInterfaceNodeParams:
    """The xeno_interface node's parameters (``~<field>``; docs/base.md, xeno_interface).

    ``transport_param`` names another parameter holding the transport URL (the
    simulator's ``sim_chair/peer_url``), waited for; "" uses ``transport``.
    ``profile`` "" is xenocan's config/xeno.yaml.
    """
    transport: str = "socketcan://can0"
    transport_param: str = ""
    profile: str = ""
    stop_timeout: float = 0.5           # [s] global_stop not heard this long is a stop (0: never)
    status_rate: float = 10.0           # [Hz] xeno/status

    def check(self):
        """Raise ParamError (one line naming the parameter) on a bad value; returns self."""
        check_text("transport", self.transport)
        check_text("transport_param", self.transport_param, empty=True)
        check_text("profile", self.profile, empty=True)
        check_range("stop_timeout", self.stop_timeout, 0.0, 60.0, unit="s")
        check_range("status_rate", self.status_rate, 1.0, 1000.0, unit="Hz")
        return self
