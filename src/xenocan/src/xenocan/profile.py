"""Chair profile files: YAML mappings whose keys are :class:`xenocan.Profile` fields.

Every key is optional (missing ones keep the Xeno's defaults, docs/xenocan.md);
unknown keys, wrong types and inconsistent values (two frames on one id, a
byte index beyond 7) are errors that name the key and the file.
"""
import math
import os
import re
import stat

import yaml

from xenocan._native import Frame, Profile
from xenocan.errors import XenocanError

_BYTES_FIELDS = ("joystick_tail", "sdo_redirect_prefix", "gear_button_payload", "nmt_start_prefix")
_FLOAT_FIELDS = ("keep_alive_period", "command_timeout", "horn_release", "gear_settle",
                 "gear_press_retry", "redirect_retry", "bus_silence_timeout", "reconnect_period",
                 "status_period")
_BOOL_FIELDS = ("allow_reverse", "start_stopped")
MAX_PROFILE_BYTES = 1 << 20     # a profile is a page of YAML; more is a mistake
_INT_FIELDS = ("joystick_active_id", "joystick_redirected_id", "sdo_id", "gear_button_id",
               "gear_report_id", "gear_report_byte", "max_gear", "light_button_id", "horn_id",
               "horn_byte", "horn_pressed_value", "battery_id", "indicators_id", "indicators_byte",
               "left_blinker_mask", "right_blinker_mask", "hazard_mask", "nmt_id", "autonomous_gear")
FIELDS = ("name",) + _INT_FIELDS + _BYTES_FIELDS + _FLOAT_FIELDS + _BOOL_FIELDS + ("keep_alive_frames",)


MAX_FLOW_DEPTH = 100            # brackets nested deeper: refused before PyYAML parses (see safe_load_bounded)


def safe_load_bounded(text):
    """``yaml.safe_load(text)``, but brackets / braces nested over MAX_FLOW_DEPTH deep are a ``yaml.YAMLError``
    at once: PyYAML takes time quadratic in the depth (seconds at 1000) before its own RecursionError.
    Brackets inside strings count too (no profile nests a hundred of them).  The same rule as
    omnicam.text_files.load_yaml, for the packages below omnicam (this one and rosstuhl_base's gps_imu)."""
    depth = deepest = 0
    for c in re.sub(r"[^\[\]{}]", "", text):
        depth = depth + 1 if c in "[{" else max(depth - 1, 0)
        deepest = max(deepest, depth)
        if deepest > MAX_FLOW_DEPTH:
            raise yaml.YAMLError(f"lists or mappings nested more than {MAX_FLOW_DEPTH} deep")
    return yaml.safe_load(text)


def default_profile_path():
    """The shipped profile of the real ROSStuhl's Xeno (equal to ``Profile()``)."""
    source = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "config", "xeno.yaml")
    if os.path.isfile(source):
        return os.path.normpath(source)
    import rospkg  # an installed workspace: config/ is in the package's share folder

    return os.path.join(rospkg.RosPack().get_path("xenocan"), "config", "xeno.yaml")


class ProfileError(XenocanError, ValueError):
    """A chair profile file that cannot be used (the message names the key)."""


def _frame_from_text(text, where):
    """``"672#0701000000000000"`` (candump notation) -> Frame."""
    if not isinstance(text, str) or text.count("#") != 1:
        raise ProfileError(f"{where}: frames are written ID#HEXDATA, got {repr(text)[:200]}")
    ident, data = text.split("#")
    try:
        return Frame(int(ident, 16), bytes.fromhex(data))
    except (ValueError, TypeError) as exc:
        raise ProfileError(f"{where}: bad frame {repr(text)[:200]}: {exc}") from None


def profile_from_dict(values, source="profile"):
    """Build and validate a Profile from a mapping of field -> value.

    Parameters
    ----------
    values : dict
        Keys are Profile fields; byte lists are lists of ints (0..255);
        ``keep_alive_frames`` is a list of ``"ID#HEXDATA"`` strings.
    source : str
        Named in error messages (the file).
    """
    if not isinstance(values, dict):
        raise ProfileError(f"{source}: a chair profile is a YAML mapping, got {type(values).__name__}")
    unknown = sorted(set(values) - set(FIELDS))
    if unknown:
        raise ProfileError(f"{source}: unknown profile keys {repr(unknown)[:200]} (docs/xenocan.md lists the known)")
    profile = Profile()
    for key, value in values.items():
        where = f"{source}: {key}"
        if key == "name":
            if not isinstance(value, str):
                raise ProfileError(f"{where} must be a string")
        elif key in _INT_FIELDS:
            if isinstance(value, bool) or not isinstance(value, int) or value < 0:
                raise ProfileError(f"{where} must be a non-negative integer, got {repr(value)[:200]}")
        elif key in _FLOAT_FIELDS:
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
                raise ProfileError(f"{where} must be a number of seconds, got {repr(value)[:200]}")
            value = float(value)
        elif key in _BOOL_FIELDS:
            if not isinstance(value, bool):
                raise ProfileError(f"{where} must be true or false, got {repr(value)[:200]}")
        elif key in _BYTES_FIELDS:
            if not isinstance(value, list) or not all(
                    isinstance(b, int) and not isinstance(b, bool) and 0 <= b <= 255 for b in value):
                raise ProfileError(f"{where} must be a list of bytes (0..255), got {repr(value)[:200]}")
        elif key == "keep_alive_frames":
            if not isinstance(value, list):
                raise ProfileError(f"{where} must be a list of ID#HEXDATA strings")
            value = [_frame_from_text(v, where) for v in value]
        try:
            setattr(profile, key, value)
        except TypeError as exc:  # e.g. an int beyond the C++ field's range
            raise ProfileError(f"{where}: {exc}") from None
    try:
        profile.validate()
    except ValueError as exc:
        raise ProfileError(f"{source}: {exc}") from None
    return profile


def load_profile(path):
    """Read a chair profile YAML file (see docs/xenocan.md); raises ProfileError."""
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK)     # a FIFO with no writer must not block the open
        with os.fdopen(fd, "rb") as stream:
            if not stat.S_ISREG(os.fstat(fd).st_mode):
                raise ProfileError(f"{path}: not a regular file")
            raw = stream.read(MAX_PROFILE_BYTES + 1)
        if len(raw) > MAX_PROFILE_BYTES:
            raise ProfileError(f"{path}: larger than {MAX_PROFILE_BYTES} bytes: not a chair profile")
        values = safe_load_bounded(raw.decode("utf-8"))
    except OSError as exc:
        raise ProfileError(f"{path}: cannot read ({exc.strerror})") from None
    except UnicodeDecodeError:
        raise ProfileError(f"{path}: not a text file") from None
    except (yaml.YAMLError, RecursionError) as exc:
        raise ProfileError(f"{path}: not valid YAML ({' '.join(str(exc).split())[:200]})") from None
    return profile_from_dict({} if values is None else values, source=str(path))


def profile_to_dict(profile):
    """The inverse of :func:`profile_from_dict` (for writing a profile file)."""
    out = {}
    for key in FIELDS:
        value = getattr(profile, key)
        if key == "keep_alive_frames":
            value = [str(f) for f in value]
        elif key in _BYTES_FIELDS:
            value = list(value)
        out[key] = value
    return out
