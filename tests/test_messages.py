"""Every message, service and action of the workspace builds and round-trips.

The generated classes are filled with non-default values field by field
(nested messages included), serialized, deserialized and compared, so a
message added to any package is covered without touching this file.  The
field lists that other packages build on are pinned separately.
"""
import importlib
import io
import subprocess
from pathlib import Path

import genpy
import pytest
from roslib.message import get_message_class

SRC = Path(__file__).resolve().parents[1] / "src"

_INTS = {"int8": -7, "uint8": 200, "int16": -3000, "uint16": 60000, "int32": -70000,
         "uint32": 4000000000, "int64": -(2**40), "uint64": 2**63 + 5, "char": 65, "byte": -5}
_ACTION_PARTS = ("Action", "ActionGoal", "ActionResult", "ActionFeedback", "Goal", "Result", "Feedback")


def _interfaces():
    """(package, module, class name) of every generated class in the workspace."""
    found = []
    for pkg_xml in sorted(SRC.glob("*/package.xml")):
        pkg = pkg_xml.parent.name
        for f in sorted((pkg_xml.parent / "msg").glob("*.msg")):
            found.append((pkg, "msg", f.stem))
        for f in sorted((pkg_xml.parent / "srv").glob("*.srv")):
            found += [(pkg, "srv", f.stem + "Request"), (pkg, "srv", f.stem + "Response")]
        for f in sorted((pkg_xml.parent / "action").glob("*.action")):
            found += [(pkg, "msg", f.stem + part) for part in _ACTION_PARTS]
    return found


def _value(slot_type, depth=0):
    """A non-default value for one field type, as genpy expects it."""
    base, is_array, length = _split_array(slot_type)
    if is_array:
        n = length if length is not None else 2
        if base in ("uint8", "char"):
            return bytes(range(1, n + 1))
        return [_value(base, depth) for _ in range(n)]
    if base == "bool":
        return True
    if base in _INTS:
        return _INTS[base]
    if base in ("float32", "float64"):
        return 1.5
    if base == "string":
        return "rosstuhl \u00fc"
    if base == "time":
        return genpy.Time(12, 345)
    if base == "duration":
        return genpy.Duration(-3, 5)
    return _filled(get_message_class(base if "/" in base else "std_msgs/" + base), depth + 1)


def _split_array(slot_type):
    if not slot_type.endswith("]"):
        return slot_type, False, None
    base, _, rest = slot_type.partition("[")
    size = rest[:-1]
    return base, True, int(size) if size else None


def _filled(cls, depth=0):
    assert depth < 10, f"{cls._type} nests too deep"
    return cls(**{name: _value(t, depth) for name, t in zip(cls.__slots__, cls._slot_types)})


INTERFACES = _interfaces()


def test_workspace_defines_interfaces():
    names = {f"{p}/{c}" for p, _, c in INTERFACES}
    for expected in ("omnicam/OmniCameraInfo", "rosstuhl_base/XenoStatus", "rosstuhl_nav/MemorySegment",
                     "rosstuhl_nav/AlignerResult", "rosstuhl_nav/PlanRequest", "rosstuhl_nav/AlignerWindowResponse",
                     "rosstuhl_nav/FollowRouteGoal", "rosstuhl_nav/FollowRouteFeedback"):
        assert expected in names


@pytest.mark.parametrize("pkg,module,name", INTERFACES, ids=[f"{p}/{c}" for p, _, c in INTERFACES])
def test_round_trip(pkg, module, name):
    cls = getattr(importlib.import_module(f"{pkg}.{module}"), name)
    original = _filled(cls)
    buf = io.BytesIO()
    original.serialize(buf)
    copy = cls()
    copy.deserialize(buf.getvalue())
    assert copy == original
    assert copy is not original
    # Defaults serialize too (empty arrays, zero stamps).
    buf = io.BytesIO()
    cls().serialize(buf)
    assert cls().deserialize(buf.getvalue()) == cls()


def test_round_trip_detects_a_difference():
    """The comparison above is not vacuous: a changed field breaks equality."""
    from rosstuhl_base.msg import XenoStatus
    a = _filled(XenoStatus)
    b = _filled(XenoStatus)
    b.gear = 1
    assert a != b


@pytest.mark.parametrize("msg_type,fields", [
    ("omnicam/OmniCameraInfo", ["header", "model", "version", "optics", "fov", "pole", "radius",
                                "border_radius", "orientation", "projection", "width", "height", "poly",
                                "inv_poly", "c", "d", "e", "min_fov_deg", "max_fov_deg", "mount_yaw_deg"]),
    ("rosstuhl_base/XenoStatus", ["header", "gear", "stopped", "autonomous_mode_enabled", "battery_percentage",
                                  "battery_voltage", "charger_attached", "light_on", "hazard_light_on",
                                  "left_blinker_on", "right_blinker_on", "can_connected", "can_transfer_error",
                                  "frames_received", "frames_malformed", "frames_unknown", "error_frames"]),
    ("rosstuhl_base/PanelEvent", ["header", "input", "name", "value", "angular", "linear"]),
    ("rosstuhl_nav/MemorySegment", ["memory", "start", "end", "reverse"]),
    ("rosstuhl_nav/AlignerResult", ["header", "headings", "idfs", "stamps", "indexes", "reverse", "offsets",
                                    "stage_names", "stage_taus", "stage_idfs", "stage_headings", "experiences"]),
    ("rosstuhl_nav/MemoryLayout", ["header", "size", "places", "place_indexes", "segment_starts", "segment_reverse",
                                   "travel", "segments", "segment_taus", "poses", "experiences", "experience_segments",
                                   "experience_taus"]),
    ("rosstuhl_nav/FollowRouteGoal", ["itinerary"]),
    ("rosstuhl_nav/FollowRouteResult", ["success", "reason", "places_reached"]),
    ("rosstuhl_nav/FollowRouteFeedback", ["places_reached", "snapshot_index", "heading", "idf"]),
])
def test_field_names_are_stable(msg_type, fields):
    """Other packages build on these names (dissertation Table 3.2 and chapter 3)."""
    assert list(get_message_class(msg_type).__slots__) == fields


def test_omnicamerainfo_pole_is_two_floats():
    from omnicam.msg import OmniCameraInfo
    slots = dict(zip(OmniCameraInfo.__slots__, OmniCameraInfo._slot_types))
    assert slots["pole"] == "float32[2]"
    assert slots["fov"] == "float32"


def test_rosmsg_show_prints_fields():
    out = subprocess.run(["rosmsg", "show", "omnicam/OmniCameraInfo"], check=True,
                         stdout=subprocess.PIPE, text=True, timeout=60).stdout
    for line in ("string model", "float32[2] pole", "float32 border_radius", "string orientation"):
        assert line in out


def test_plan_service_shape():
    from rosstuhl_nav.srv import Plan, PlanRequest, PlanResponse
    assert Plan._request_class is PlanRequest and Plan._response_class is PlanResponse
    assert PlanResponse._slot_types[PlanResponse.__slots__.index("segments")] == "rosstuhl_nav/MemorySegment[]"
