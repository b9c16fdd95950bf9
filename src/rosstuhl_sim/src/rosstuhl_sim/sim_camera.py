"""sim_camera core: what the simulated camera renders when, without ROS.

The node feeds it the simulated chair's true pose (``sim/ground_truth``)
as it arrives; at the camera's rate (8 fps for the Kodak SP360)
:meth:`SimCamera.next_frame` renders the newest pose and hands back the
image with the pose's stamp, so an image always shows where the chair
really was at its stamp.  A pose older than ``max_pose_age`` is not
rendered (the chair's simulation is not running): no image then, as a
camera whose driver stalled would give none.

Appearance changes (sky, gain, gamma, noise, moved objects) arrive as a
YAML mapping of :class:`rosstuhl_sim.sim_render.Appearance` fields
(:func:`parse_appearance`) and take effect at the next frame.

Times are seconds of one clock passed in; stamps are integer nanoseconds
and are passed through untouched.
"""
import dataclasses
import math
from typing import Any, Callable, List, Optional, Tuple

import numpy as np

from rosstuhl_base.node_params import ParamError, check_range, check_text, short

from .errors import SimError


class SimCameraError(SimError, ValueError):
    """A bad simulated-camera setting (rate, appearance); the message names it."""


@dataclasses.dataclass
class TruePose:
    stamp_ns: int    # the ground truth's stamp
    x: float         # [m] world frame
    y: float         # [m]
    yaw: float       # [rad], counter-clockwise from +x
    received: float  # [s] when it arrived (the caller's clock)


class SimCamera:
    """Decides when to render which pose.

    Parameters
    ----------
    render : callable (x [m], y [m], yaw [rad], t [s]) -> image array
        ``t`` is the pose's stamp in seconds (where the world's people are then).
    rate : float
        Frames per second, > 0.
    max_pose_age : float
        [s] a newest pose older than this is not rendered.
    """

    def __init__(self, render: Callable[[float, float, float], np.ndarray], rate=8.0, max_pose_age=0.5):
        if not (isinstance(rate, (int, float)) and math.isfinite(rate) and rate > 0):
            raise SimCameraError(f"sim_camera rate must be > 0 frames/s, got {rate!r}")
        if not (isinstance(max_pose_age, (int, float)) and max_pose_age > 0):
            raise SimCameraError(f"sim_camera max_pose_age must be > 0 s, got {max_pose_age!r}")
        self.render = render
        self.period = 1.0 / float(rate)
        self.max_pose_age = float(max_pose_age)
        self.pose: Optional[TruePose] = None
        self._next = -math.inf
        self.frames = 0
        self.late = 0          # frames due while the last render was still running

    def on_pose(self, stamp_ns, x, y, yaw, now):
        if all(math.isfinite(v) for v in (x, y, yaw)):
            self.pose = TruePose(int(stamp_ns), float(x), float(y), float(yaw), float(now))

    def wait_time(self, now):
        """Seconds until the next frame is due (0 when due)."""
        return max(0.0, self._next - now)

    def next_frame(self, now) -> Optional[Tuple[int, np.ndarray]]:
        """(stamp ns, image) when a frame is due and a fresh pose is known, else None."""
        if now < self._next:
            return None
        pose = self.pose
        if pose is None or now - pose.received > self.max_pose_age:
            return None
        if now - self._next < self.period:
            self._next += self.period          # on time: keep the rate's phase
        else:
            if self._next > -math.inf:
                self.late += 1                 # a whole period late (a slow render): do not catch up
            self._next = now + self.period
        return self.frame_of(pose)

    def frame_of(self, pose) -> Tuple[int, np.ndarray]:
        """(stamp ns, image) of ``pose`` rendered now, counted in :attr:`frames` (the wall-clock rhythm of
        :meth:`next_frame` and the lockstep camera, which renders each frame pose it is handed, share it)."""
        image = self.render(pose.x, pose.y, pose.yaw, pose.stamp_ns / 1e9)
        self.frames += 1
        return pose.stamp_ns, image


def parse_appearance(text, appearance_class, base=None, source="appearance"):
    """An appearance from a YAML mapping of its fields, over ``base`` (default: the class's defaults).

    Raises SimCameraError naming the unknown field or the bad value.
    """
    import yaml
    try:
        data = yaml.safe_load(text) if isinstance(text, str) else text
    except yaml.YAMLError as exc:
        raise SimCameraError(f"{source}: not YAML: {exc}") from None
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise SimCameraError(f"{source}: must be a mapping of appearance fields, got {type(data).__name__}")
    names = {f.name for f in dataclasses.fields(appearance_class)}
    unknown = sorted(set(data) - names)
    if unknown:
        raise SimCameraError(f"{source}: unknown field(s) {', '.join(map(str, unknown))}; "
                             f"known: {', '.join(sorted(names))}")
    for f in dataclasses.fields(appearance_class):
        value = data.get(f.name)
        numeric = f.type in (float, int, "float", "int")
        if f.name in data and numeric and (isinstance(value, bool) or not isinstance(value, (int, float))):
            raise SimCameraError(f"{source}: {f.name}: must be a number, got {str(value)[:40]!r}")
        if f.name in data and f.type in (str, "str") and not isinstance(value, str):
            raise SimCameraError(f"{source}: {f.name}: must be a name, got {str(value)[:40]!r}")
    try:
        return dataclasses.replace(base, **data) if base is not None else appearance_class(**data)
    except (TypeError, ValueError) as exc:
        raise SimCameraError(f"{source}: {exc}") from None


@dataclasses.dataclass(frozen=True)
class SimCameraNodeParams:
    """The sim_camera node's parameters (``~<field>``); ``calibration`` is required (the node refuses "").

    ``paths`` are lists of [x, y] [m] the generated world keeps free (the route), ``appearance``
    a mapping of :class:`rosstuhl_sim.sim_render.Appearance` fields (checked by parse_appearance).
    """
    calibration: str = ""
    paths: List[Any] = dataclasses.field(default_factory=list)
    world_seed: int = 0
    appearance: Any = dataclasses.field(default_factory=dict)
    camera_height: float = 1.3          # [m] above the ground
    cube_size: int = 256                # [px] side of the rendered cube map's faces
    rate: float = 8.0                   # [Hz] frames
    max_pose_age: float = 0.5           # [s] no ground truth this young: no frame
    frame_id: str = "omnicamera"

    def check(self):
        """Raise ParamError (one line naming the parameter) on a bad value; returns self."""
        check_text("frame_id", self.frame_id)
        _check_paths(self.paths)
        check_range("world_seed", self.world_seed, 0, 2 ** 32 - 1)
        if not isinstance(self.appearance, (dict, str)):
            raise ParamError(f"~appearance must be a mapping (or its YAML text), got {short(self.appearance)}")
        check_range("camera_height", self.camera_height, 0.1, 10.0, unit="m")
        check_range("cube_size", self.cube_size, 16, 4096, unit="px")
        check_range("rate", self.rate, 0.0, 100.0, low_open=True, unit="Hz")
        check_range("max_pose_age", self.max_pose_age, 0.0, 60.0, low_open=True, unit="s")
        check_text("calibration", self.calibration, empty=True)   # required: the node refuses ""
        return self


def _check_paths(paths, max_points=100_000):
    """Raise ParamError unless ``paths`` is a list of lists of finite [x, y] pairs (at most ``max_points`` in all)."""
    def pair(p):
        return (isinstance(p, (list, tuple)) and len(p) == 2
                and all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in p))
    count = 0
    for path in paths:
        if not isinstance(path, (list, tuple)) or not all(pair(p) for p in path):
            raise ParamError(f"~paths must be lists of [x, y] pairs of finite numbers, got {short(path)}")
        count += len(path)
    if count > max_points:
        raise ParamError(f"~paths: at most {max_points} points in all, got {count}")
