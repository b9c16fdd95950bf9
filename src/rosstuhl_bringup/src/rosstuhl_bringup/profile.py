"""A chair profile: everything that differs from one chair to the next, in one YAML file (docs/bringup.md).

``config/profiles/<name>.yaml`` has the sections below; every key has a
default except where a section says otherwise, and a key the schema does not
know is an error (a typo must not silently fall back to a default):

* ``can``: ``transport`` (xenocan URL, ``socketcan://can0``) or
  ``from_param`` (the name of a ROS param holding the URL, the simulator's
  ``sim_chair/peer_url``); ``xeno_profile`` (the Xeno's CAN ids and timings).
* ``serial``: ``encoders``, ``gps_imu`` (``""``: no GPS + IMU),
  ``emergency_button`` (``""``: none) device paths, each its own;
  ``gps_imu_profile``, ``emergency_line``, ``emergency_pressed_level``.
* ``camera``: ``source`` (``stream``: the SP360's MJPEG stream at ``url``;
  ``v4l2``: a USB camera at ``device``; ``external``: another node
  publishes the frames, the simulator's rendered camera), ``preset``,
  ``size`` [width, height] px of the frames, ``calibration``.
* ``base``: velocity_controller's limits and gains (the fields of
  :class:`rosstuhl_base.velocity_controller.ControllerParams`), within the
  bounds of its dynamic_reconfigure description (:data:`BASE_BOUNDS`).
* ``navigation``: ``max_linear`` [m/s] (route following's top speed, at most
  ``base.max_linear``), ``pipeline_file``.
* ``storage``: ``root`` (absolute; ``""``: $ROS_HOME/rosstuhl).
* ``gui``: ``start``, ``fullscreen``.
* ``proxy``: ``key_file`` (``""``: no UDP proxy), ``address``, ``port``.

A file named in a profile is a path (absolute, ``~``, or relative to the
profile's folder), a ``package://PKG/PATH`` URL, or a bare name looked up in
the folder of the package that ships such files (``sp360_wifi_1024`` ->
omnicam's ``config/calibrations/sp360_wifi_1024.yaml`` or
``config/sp360_wifi_1024.yaml``).  No ROS in here: package folders come
from a ``find(package) -> folder`` callable (rospkg's in the CLI).
Every error is one line ``FILE: SECTION.KEY: what is wrong``.
"""
import math
import os
from dataclasses import dataclass, field, fields, replace

import yaml

from rosstuhl_base.velocity_controller import ControllerParams
from omnicam.text_files import load_yaml, one_line, short
from rosstuhl_bringup.errors import RosstuhlBringupError

#: velocity_controller's bounds (cfg/VelocityController.cfg; a unit test holds them equal): name -> (min, max).
#: dynamic_reconfigure clamps a value outside them without a word, so a profile may not hold one.
BASE_BOUNDS = {
    "max_linear": (0.01, 2.8), "max_angular": (0.01, 2.0), "max_linear_accel": (0.01, 5.0),
    "max_angular_accel": (0.01, 10.0), "command_timeout": (0.05, 5.0), "odom_timeout": (0.05, 5.0),
    "ff_linear": (0.0, 5.0), "ff_angular": (0.0, 5.0), "kp_linear": (0.0, 10.0), "ki_linear": (0.0, 10.0),
    "kd_linear": (0.0, 10.0), "kp_angular": (0.0, 10.0), "ki_angular": (0.0, 10.0), "kd_angular": (0.0, 10.0),
    "output_margin": (0.0, 1.0), "disagreement_linear": (0.01, 2.0), "disagreement_angular": (0.01, 2.0),
    "disagreement_time": (0.05, 10.0), "integral_limit": (0.01, 1.0),
}
CAMERA_SOURCES = ("stream", "v4l2", "external")
EMERGENCY_LINES = ("cd", "cts", "dsr", "ri")
#: omnicam's camera presets (omnicam.sources.v4l2.PRESETS): name -> frame size [px].
PRESET_SIZES = {"kodak_sp360": (1024, 1024), "kodak_sp360_usb": (1440, 1440), "lorenav": (640, 480)}


class ProfileError(RosstuhlBringupError, ValueError):
    """A profile that must not start: the message is one line naming the file and the key."""


@dataclass(frozen=True)
class CanParams:
    transport: str = "socketcan://can0"
    from_param: str = ""
    xeno_profile: str = "xeno"


@dataclass(frozen=True)
class SerialParams:
    encoders: str = "/dev/ttyUSB0"
    gps_imu: str = "/dev/ttyUSB1"
    gps_imu_profile: str = "gps_imu"
    emergency_button: str = ""
    emergency_line: str = "cd"
    emergency_pressed_level: bool = True


@dataclass(frozen=True)
class CameraParams:
    source: str = "stream"
    url: str = "http://172.16.0.254:9176/"
    device: str = "/dev/video0"
    preset: str = "kodak_sp360"
    size: list = field(default_factory=lambda: [1024, 1024])
    calibration: str = "sp360_wifi_1024"


@dataclass(frozen=True)
class NavigationParams:
    max_linear: float = 0.5
    pipeline_file: str = "pipeline_lbp"


@dataclass(frozen=True)
class StorageParams:
    root: str = ""


@dataclass(frozen=True)
class GuiParams:
    start: bool = True
    fullscreen: bool = True


@dataclass(frozen=True)
class ProxyParams:
    key_file: str = ""
    address: str = "0.0.0.0"
    port: int = 11530


SECTIONS = {"can": CanParams, "serial": SerialParams, "camera": CameraParams, "base": ControllerParams,
            "navigation": NavigationParams, "storage": StorageParams, "gui": GuiParams, "proxy": ProxyParams}
#: where a bare file name is looked up: key -> (package, folders tried in turn)
FILE_HOMES = {
    "can.xeno_profile": ("xenocan", ("config",)),
    "serial.gps_imu_profile": ("rosstuhl_base", ("config",)),
    "camera.calibration": ("omnicam", ("config/calibrations", "config")),
    "navigation.pipeline_file": ("rosstuhl_nav", ("config",)),
    "proxy.key_file": (None, ()),
}


@dataclass(frozen=True)
class ChairProfile:
    """One chair's profile, sections as above; ``path`` is the file it came from, ``files`` its resolved files."""

    path: str
    can: CanParams = CanParams()
    serial: SerialParams = SerialParams()
    camera: CameraParams = CameraParams()
    base: ControllerParams = field(default_factory=ControllerParams)
    navigation: NavigationParams = NavigationParams()
    storage: StorageParams = StorageParams()
    gui: GuiParams = GuiParams()
    proxy: ProxyParams = ProxyParams()
    files: dict = field(default_factory=dict)

    def error(self, key, text):
        return ProfileError(f"{self.path}: {key}: {one_line(text, 400)}")

    def check(self, find):
        """Raise ProfileError on anything that must not start; return a copy with every file resolved
        (``files``: key -> absolute path).  ``find(package)`` gives a package's folder."""
        self._check_can()
        self._check_serial()
        self._check_camera()
        self._check_base()
        self._check_rest()
        files = {}
        for key, (package, folders) in FILE_HOMES.items():
            section, name = key.split(".")
            value = getattr(getattr(self, section), name)
            if value:
                files[key] = self.resolve(key, value, package, folders, find)
        checked = replace(self, files=files)
        checked._check_calibration_size()
        return checked

    def _check_can(self):
        c = self.can
        if not c.from_param and "://" not in c.transport:
            raise self.error("can.transport", f"{c.transport!r} is not a xenocan URL (socketcan://can0, udp://...)")

    def _check_serial(self):
        s = self.serial
        if not s.encoders:
            raise self.error("serial.encoders", "the encoders' port is required")
        if s.emergency_line not in EMERGENCY_LINES:
            raise self.error("serial.emergency_line",
                             f"{s.emergency_line!r} is not one of {', '.join(EMERGENCY_LINES)}")
        seen = {}
        for name in ("encoders", "gps_imu", "emergency_button"):
            port = getattr(s, name)
            if not port:
                continue
            key = os.path.realpath(os.path.expanduser(port)) if "://" not in port else port
            if key in seen:
                raise self.error(f"serial.{name}", f"{port} is also serial.{seen[key]}'s port: each device needs "
                                                   f"its own")
            seen[key] = name

    def _check_camera(self):
        c = self.camera
        if c.source not in CAMERA_SOURCES:
            raise self.error("camera.source", f"{c.source!r} is not one of {', '.join(CAMERA_SOURCES)}")
        if not (isinstance(c.size, list) and len(c.size) == 2 and all(_is_int(v) and v > 0 for v in c.size)):
            raise self.error("camera.size", f"{c.size!r} is not [width, height] in px")
        if c.source == "stream" and not c.url.startswith(("http://", "https://", "rtsp://")):
            raise self.error("camera.url", f"{c.url!r} is not a stream URL (http://, https://, rtsp://)")
        if c.source != "external" and c.preset:
            if c.preset not in PRESET_SIZES:
                raise self.error("camera.preset", f"{c.preset!r} is not one of {', '.join(PRESET_SIZES)}")
            if list(PRESET_SIZES[c.preset]) != list(c.size):
                w, h = PRESET_SIZES[c.preset]
                raise self.error("camera.preset", f"{c.preset} gives {w}x{h} frames, camera.size is "
                                                  f"{c.size[0]}x{c.size[1]}")
        if not c.calibration:
            raise self.error("camera.calibration", "a calibration is required")

    def _check_base(self):
        for f in fields(ControllerParams):
            value = getattr(self.base, f.name)
            if f.name in BASE_BOUNDS:
                low, high = BASE_BOUNDS[f.name]
                if not (math.isfinite(value) and low <= value <= high):
                    raise self.error(f"base.{f.name}", f"{value} is outside [{low}, {high}]")
        try:
            self.base.check()
        except ValueError as exc:
            raise self.error("base", str(exc)) from None

    def _check_rest(self):
        n = self.navigation
        if not (math.isfinite(n.max_linear) and 0.0 < n.max_linear <= self.base.max_linear):
            raise self.error("navigation.max_linear", f"{n.max_linear} is not in (0, base.max_linear = "
                                                      f"{self.base.max_linear}]")
        root = self.storage.root
        if root and not os.path.isabs(os.path.expanduser(root)):
            raise self.error("storage.root", f"{root!r} is not an absolute path")
        if not 0 <= self.proxy.port <= 65535:
            raise self.error("proxy.port", f"{self.proxy.port} is not a UDP port")

    def _check_calibration_size(self):
        path = self.files["camera.calibration"]
        try:
            cal = load_yaml(path, 1 << 20, ValueError, "calibration")
            size = [int(cal["width"]), int(cal["height"])]
        except (TypeError, KeyError, ValueError, OverflowError) as exc:
            raise self.error("camera.calibration",
                             f"{path}: not a calibration with width and height ({one_line(exc)})") from None
        if size != list(self.camera.size):
            raise self.error("camera.calibration", f"{path} is for {size[0]}x{size[1]} frames, camera.size is "
                                                   f"{self.camera.size[0]}x{self.camera.size[1]}")

    def resolve(self, key, value, package, folders, find):
        """The absolute path of the file ``value`` of ``key``; ProfileError if there is none."""
        if value.startswith("package://"):
            pkg, _, rest = value[len("package://"):].partition("/")
            candidates = [os.path.join(self._find(key, pkg, find), rest)]
        elif package is not None and "/" not in value and not value.endswith(".yaml"):
            home = self._find(key, package, find)
            candidates = [os.path.join(home, folder, value + ".yaml") for folder in folders]
        else:
            candidates = [os.path.join(os.path.dirname(os.path.abspath(self.path)), os.path.expanduser(value))]
        for path in candidates:
            if os.path.isfile(path):
                return os.path.abspath(path)
        raise self.error(key, f"no such file: {' or '.join(candidates)}")

    def _find(self, key, package, find):
        try:
            return find(package)
        except Exception:   # rospkg's ResourceNotFound (several lines), a dict's KeyError ...: all say "no package"
            raise self.error(key, f"package {package!r} not found (is the workspace sourced?)") from None


MAX_STRING = 4096      # the longest string value (paths, URLs, names) [characters]


def _is_int(value):
    return isinstance(value, int) and not isinstance(value, bool)


def _typed(path, key, value, default):
    """``value`` as the type of ``default``, or ProfileError."""
    expected = type(default)
    if expected is bool or isinstance(value, bool):
        ok = isinstance(value, bool) and expected is bool
    elif expected is float:
        ok = isinstance(value, (int, float))
    elif expected is int:
        ok = _is_int(value)
    elif expected is str:
        ok = value is None or (isinstance(value, str) and len(value) <= MAX_STRING and "\x00" not in value)
    else:
        ok = isinstance(value, expected)
    if not ok:
        what = f"string of at most {MAX_STRING} characters without NUL" if expected is str else expected.__name__
        raise ProfileError(f"{path}: {key}: {short(value)} is not a {what}")
    if expected is str and value is None:
        return ""
    return expected(value)


def _section(path, name, cls, mapping):
    if mapping is None:
        mapping = {}
    if not isinstance(mapping, dict):
        raise ProfileError(f"{path}: {name}: not a mapping")
    defaults = cls()
    known = {f.name for f in fields(cls)}
    values = {}
    for key, value in mapping.items():
        if key not in known:
            raise ProfileError(f"{path}: {name}.{key}: unknown key (known: {', '.join(sorted(known))})")
        values[key] = _typed(path, f"{name}.{key}", value, getattr(defaults, key))
    return cls(**values)


def parse_profile(path, data):
    """A ChairProfile from the YAML mapping ``data`` read from ``path`` (keys and types checked, not yet
    :meth:`ChairProfile.check`)."""
    if not isinstance(data, dict):
        raise ProfileError(f"{path}: not a mapping of sections ({', '.join(SECTIONS)})")
    sections = {}
    for name, value in data.items():
        if name not in SECTIONS:
            raise ProfileError(f"{path}: {name}: unknown section (known: {', '.join(SECTIONS)})")
        sections[name] = _section(path, name, SECTIONS[name], value)
    return ChairProfile(path=path, **sections)


def load_profile(path, find, overrides=()):
    """Read, override (``"section.key=YAML value"`` strings) and check the profile at ``path``."""
    data = load_yaml(path, 1 << 20, ProfileError, "profile")
    data = {} if data is None else data
    for item in overrides:
        key, eq, text = item.partition("=")
        section, dot, name = key.partition(".")
        if not (eq and dot and section and name):
            raise ProfileError(f"{path}: override {short(item)} is not SECTION.KEY=VALUE")
        if isinstance(data, dict):
            if not isinstance(data.get(section), dict):
                data[section] = {}
            try:
                data[section][name] = yaml.safe_load(text) if text else ""
            except (yaml.YAMLError, RecursionError) as exc:
                raise ProfileError(f"{path}: override {short(key)}: not a YAML value ({one_line(exc)})") from None
    return parse_profile(path, data).check(find)


def profile_from_param(data):
    """The ChairProfile that ``profile launch`` printed into the param ``bringup/profile`` (already checked
    when the stack started: keys and types are read again, the files are taken as resolved then)."""
    if not isinstance(data, dict) or "path" not in data:
        raise ProfileError("bringup/profile: not a profile printed by 'profile launch'")
    sections = {name: value for name, value in data.items() if name in SECTIONS}
    return replace(parse_profile(data["path"], sections), files=dict(data.get("files") or {}))
