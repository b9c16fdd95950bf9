"""Keyboard teleoperation: which key changes the commanded velocity how (no terminal, no ROS)."""
from dataclasses import dataclass

from .node_params import check_range, check_text

LINEAR_STEP = 0.1    # [m/s] per key press
ANGULAR_STEP = 0.1   # [rad/s] per key press
LIMIT = 1.0          # the velocity controller applies the chair's own, tighter limits

KEYS = {
    "w": (LINEAR_STEP, 0.0), "\x1b[A": (LINEAR_STEP, 0.0),
    "x": (-LINEAR_STEP, 0.0), "\x1b[B": (-LINEAR_STEP, 0.0),
    "a": (0.0, ANGULAR_STEP), "\x1b[D": (0.0, ANGULAR_STEP),
    "d": (0.0, -ANGULAR_STEP), "\x1b[C": (0.0, -ANGULAR_STEP),
}
HELP = ("w/x or up/down: faster/slower   a/d or left/right: turn left/right   "
        "s or space: stop   h: horn (sim: toggle autonomous)   q: quit")


@dataclass
class TeleopState:
    linear: float = 0.0
    angular: float = 0.0

    def press(self, key):
        """Apply ``key``; return an action name ("move", "stop", "horn", "quit") or None."""
        if key in KEYS:
            dl, da = KEYS[key]
            self.linear = round(max(-LIMIT, min(LIMIT, self.linear + dl)), 3)
            self.angular = round(max(-LIMIT, min(LIMIT, self.angular + da)), 3)
            return "move"
        if key in ("s", " "):
            self.linear = self.angular = 0.0
            return "stop"
        if key == "h":
            return "horn"
        if key in ("q", "\x03"):
            self.linear = self.angular = 0.0
            return "quit"
        return None


@dataclass(frozen=True)
class TeleopKeyNodeParams:
    """The teleop_key node's parameters (``~<field>``)."""
    horn_service: str = "sim_chair/press_horn"   # std_srvs/Trigger the h key calls
    rate: float = 20.0                 # [Hz] cmd_vel while driving (the velocity controller's timeout is 0.15 s)

    def check(self):
        """Raise ParamError (one line naming the parameter) on a bad value; returns self."""
        check_text("horn_service", self.horn_service)
        check_range("rate", self.rate, 10.0, 100.0, unit="Hz")
        return self
