"""The bad-input corpus: every file format and parameter the project reads, and its bad variants.

:data:`FORMATS` maps each table row (a format) to a builder ``f(folder) ->
[Case]`` that writes its variant files into ``folder`` and returns the
cases (rosstuhl_sim.bad_inputs judges them).  Builders are deterministic:
the worker process builds the same list and judges cases by index.
Commands and nodes are in :mod:`rosstuhl_sim.bad_input_commands` (which
registers its rows here when rosstuhl_sim.bad_inputs imports it).
"""
import math
import os
import random

from .bad_input_variants import MB, NAN, dump, dump_json, file_variants, leaf_variants, write
from .bad_input_judge import loader_case
from .errors import SimError

HERE = os.path.dirname(os.path.abspath(__file__))
SRC = os.path.abspath(os.path.join(HERE, "..", "..", ".."))      # the workspace's src/

FORMATS = {}

#: (format, case) pairs that fail and are left failing on purpose (docs/bad_inputs.md says why).
KNOWN = set()


def fmt(name):
    def register(builder):
        FORMATS[name] = builder
        return builder
    return register


def build(name, folder):
    """The cases of format ``name``, their files written under ``folder``."""
    sub = os.path.join(folder, "".join(c if c.isalnum() else "_" for c in name))
    os.makedirs(sub, exist_ok=True)
    return FORMATS[name](sub)


def read(package, *path):
    with open(os.path.join(SRC, package, *path)) as f:
        return f.read()


def yaml_cases(name, folder, good_text, load, errors, empty_ok=False, unknown_refused=True, max_leaves=60,
               free_maps=(), open_maps=()):
    """Whole-file damage and one-value changes of ``good_text``, each loaded with ``load(path)``.

    A clean refusal names the file; a one-value change's also names its key.
    """
    import yaml
    cases = file_cases(name, folder, good_text, load, errors, empty_ok=empty_ok)
    doc = yaml.safe_load(good_text)
    for k, (label, new, probe, key) in enumerate(leaf_variants(doc, unknown_refused, max_leaves, free_maps, open_maps)):
        path = write(os.path.join(folder, f"leaf{k}.yaml"), lambda new=new: dump(new))
        cases.append(loader_case(name, label, lambda p=path: load(p), errors, names=(path, key) if key else (path,),
                                 probe=probe, files=(path,)))
    return cases


def file_cases(name, folder, good, load, errors, **options):
    """The whole-file damage of :func:`bad_input_variants.file_variants`, each loaded with ``load(path)``."""
    return [loader_case(name, label, lambda p=path: load(p), errors, names=(path,), probe=probe, files=(path,))
            for label, path, probe in file_variants(folder, good, **options)]


# --- files ---------------------------------------------------------------------------------------

@fmt("scenario YAML")
def _scenario(folder):
    from .sim_scenario import load_scenario
    return yaml_cases("scenario YAML", folder, read("rosstuhl_sim", "config", "scenarios", "short.yaml"),
                      load_scenario, SimError)


@fmt("network scenario YAML")
def _network(folder):
    from .sim_scenario import load_scenario
    return yaml_cases("network scenario YAML", folder, read("rosstuhl_sim", "config", "scenarios", "junctions.yaml"),
                      load_scenario, SimError)


@fmt("--appearance (sim_demo)")
def _appearance(folder):
    import argparse

    from .bad_input_variants import leaf_variants as changes

    from .sim_demo import apply_overrides
    from .sim_scenario import load_scenario
    path = os.path.join(SRC, "rosstuhl_sim", "config", "scenarios", "short.yaml")

    def apply(text):
        args = argparse.Namespace(offset=None, yaw=None, timeout=None, appearance=text)
        return apply_overrides(load_scenario(path), args)
    texts = [("misspelt sky", "{sky: nite}", False, "sky"), ("not YAML", "{gain: [", False, ""),
             ("a list", "[1, 2]", False, ""), ("a number", "7", False, ""), ("empty", "", False, ""),
             ("binary", "\x00\x01\x02\xff", False, ""), ("a 1 MB string", "x" * MB, False, ""),
             ("lists nested 5000 deep", "[" * 5000 + "]" * 5000, False, ""),
             ("unknown field", "{brightness: 2}", False, "brightness")]
    good = {"gain": 0.9, "gamma": 1.0, "noise": 0.0, "sky": "city", "sky_yaw_deg": 0.0}
    for label, new, probe, key in changes(good, True):
        key = "" if label.endswith("512 KB string") else key      # over the option's 1000 characters
        texts.append((label, dump(new, default_flow_style=True).strip(), probe, key))
    return [loader_case("--appearance (sim_demo)", label, lambda t=text: apply(t), SimError,
                        names=("--appearance", key) if key else ("--appearance",), probe=probe)
            for label, text, probe, key in texts]


@fmt("chair profile YAML (bringup)")
def _chair_profile(folder):
    from rosstuhl_bringup.errors import RosstuhlBringupError
    from rosstuhl_bringup.profile import load_profile
    from rosstuhl_bringup.profile_cli import find_package
    return yaml_cases("chair profile YAML (bringup)", folder,
                      read("rosstuhl_bringup", "config", "profiles", "sim.yaml"),
                      lambda p: load_profile(p, find_package), RosstuhlBringupError, empty_ok=True)


@fmt("camera calibration YAML (omnicam)")
def _calibration(folder):
    from omnicam.errors import OmnicamError
    from omnicam.models import load_calibration
    return yaml_cases("camera calibration YAML (omnicam)", folder,
                      read("rosstuhl_sim", "config", "sim_fisheye.yaml"), load_calibration, OmnicamError,
                      open_maps=((),))    # an unknown top-level key is accepted on purpose (docs/bad_inputs.md)


@fmt("pipeline YAML (omnicam)")
def _pipeline(folder):
    from omnicam.errors import OmnicamError
    from omnicam.pipeline import Pipeline
    return yaml_cases("pipeline YAML (omnicam)", folder, read("rosstuhl_nav", "config", "pipeline_lbp.yaml"),
                      Pipeline.from_yaml, OmnicamError)


@fmt("pipeline file (memory calibrate)")
def _pipeline_file(folder):
    from rosstuhl_nav.errors import NavError
    from rosstuhl_nav.memory_tau import read_pipeline_file
    return yaml_cases("pipeline file (memory calibrate)", folder,
                      read("rosstuhl_nav", "config", "pipeline_lbp.yaml"), read_pipeline_file, NavError)


TAU = ("format: rosstuhl-tau\nformat_version: 1\npipeline: []\nidf: sad\ntau: 2.0\n")
CASCADE = TAU + ("stages:\n  - {name: raw, pipeline: [], idf: sad, tau: 2.0}\n"
                 "  - name: lbp\n    pipeline:\n      - Unwrap: None\n      - LBP: {points: 8, radius: 1.0}\n"
                 "    idf: pld\n    tau: 0.3\n")


@fmt("tau file")
def _tau(folder):
    from omnicam.cascade import load_tau_file
    from omnicam.errors import OmnicamError
    return yaml_cases("tau file", folder, TAU, load_tau_file, OmnicamError)


@fmt("cascade file (tau stages)")
def _cascade(folder):
    from omnicam.cascade import load_stages
    from omnicam.errors import OmnicamError
    return yaml_cases("cascade file (tau stages)", folder, CASCADE, load_stages, OmnicamError)


@fmt("GPS/IMU profile YAML")
def _imu_profile(folder):
    from rosstuhl_base.errors import RosstuhlBaseError
    from rosstuhl_base.gps_imu import ImuProfile
    return yaml_cases("GPS/IMU profile YAML", folder, read("rosstuhl_base", "config", "gps_imu.yaml"),
                      ImuProfile.load, RosstuhlBaseError, empty_ok=True)


@fmt("CAN chair profile YAML (xenocan)")
def _xeno_profile(folder):
    from xenocan.errors import XenocanError
    from xenocan.profile import load_profile
    return yaml_cases("CAN chair profile YAML (xenocan)", folder, read("xenocan", "config", "xeno.yaml"),
                      load_profile, XenocanError, empty_ok=True, max_leaves=30)


CANDUMP = "(1.000000) can0 081#0064000300000000\n(1.010000) can0 7A0#5A04B000\n(1.020000) can0 092#000003\n"


@fmt("candump log (xenocan replay)")
def _candump(folder):
    from xenocan.candump import read_log
    from xenocan.errors import XenocanError
    name = "candump log (xenocan replay)"
    cases = file_cases(name, folder, CANDUMP, lambda p: list(read_log(p)), XenocanError, suffix=".log", empty_ok=True)
    lines = [("id of 9 hex digits", "(1.0) can0 123456789#00"), ("odd data digits", "(1.0) can0 081#123"),
             ("9 data bytes", "(1.0) can0 081#000102030405060708"), ("no timestamp", "can0 081#00"),
             ("negative timestamp", "(-1.0) can0 081#00"), ("NaN timestamp", "(nan) can0 081#00"),
             ("non-hex data", "(1.0) can0 081#zz"), ("a 1 MB line", "(1.0) can0 081#" + "0" * MB),
             ("classic: dlc 9", "(1.0) can0 081 [9] 00 01 02 03 04 05 06 07 08"),
             ("classic: dlc a word", "(1.0) can0 081 [x] 00"), ("binary line", "\x00\x01\x02")]
    for k, (label, line) in enumerate(lines):
        path = write(os.path.join(folder, f"line{k}.log"), CANDUMP + line + "\n")
        cases.append(loader_case(name, label, lambda p=path: list(read_log(p)), XenocanError, names=(path,),
                                 files=(path,)))
    return cases


@fmt("UDP proxy key file")
def _key_file(folder):
    from rosstuhl_gui.errors import RosstuhlGuiError
    from rosstuhl_gui.udp_protocol import load_key
    name = "UDP proxy key file"
    good = "0123456789abcdef" * 4 + "\n"
    cases = file_cases(name, folder, good, load_key, RosstuhlGuiError, suffix=".key", text=False, mode=0o600,
                       bytes_ok=True)     # a key is any 16-4096 bytes
    extra = [("readable by others", "open.key", good, 0o644), ("15 bytes", "short.key", "x" * 15, 0o600),
             ("whitespace only", "blank.key", " " * 100, 0o600), ("a 1 MB key", "mb.key", "x" * MB, 0o600)]
    for label, base, text, mode in extra:
        path = write(os.path.join(folder, base), text, mode)
        cases.append(loader_case(name, label, lambda p=path: load_key(p), RosstuhlGuiError, names=(path,),
                                 files=(path,)))
    link = os.path.join(folder, "link.key")
    if not os.path.lexists(link):
        os.symlink(os.path.join(folder, "mb.key"), link)
    cases.append(loader_case(name, "a symbolic link", lambda: load_key(link), RosstuhlGuiError, names=(link,),
                             files=(os.path.join(folder, "mb.key"),)))
    return cases


def _good_bag(path):
    """A small finished bag: 20 String messages and 5 small Images (what snapshots bags hold)."""
    import rosbag
    import rospy
    from sensor_msgs.msg import Image
    from std_msgs.msg import String
    if os.path.exists(path):
        return path
    with rosbag.Bag(path, "w") as bag:
        for k in range(20):
            bag.write("/places", String(data=f"place {k}"), rospy.Time(1 + k))
        for k in range(5):
            bag.write("/image", Image(height=8, width=8, encoding="mono8", step=8, data=bytes(range(64))),
                      rospy.Time(30 + k))
    return path


@fmt("snapshot/raw bag (rosbag)")
def _bag(folder):
    from rosstuhl_nav.bag_io import read_all
    from rosstuhl_nav.errors import NavError
    name = "snapshot/raw bag (rosbag)"
    good_path = _good_bag(os.path.join(folder, "good.bag"))
    with open(good_path, "rb") as f:
        good = f.read()
    cases = file_cases(name, folder, good, read_all, NavError, suffix=".bag", text=False)
    rng = random.Random(7)
    for k in range(12):
        cut = len(good) * (k + 1) // 13
        path = write(os.path.join(folder, f"cut{k}.bag"), good[:cut])
        cases.append(loader_case(name, f"truncated at {cut} of {len(good)} bytes", lambda p=path: read_all(p),
                                 NavError, names=(path,), files=(path,)))
    for k in range(12):
        data = bytearray(good)
        at = rng.randrange(13, len(data))
        data[at:at + 8] = bytes(rng.randrange(256) for _ in range(8))
        path = write(os.path.join(folder, f"noise{k}.bag"), bytes(data))
        cases.append(loader_case(name, f"8 random bytes at {at}", lambda p=path: read_all(p), NavError,
                                 names=(path,), probe=True, files=(path,)))
    path = write(os.path.join(folder, "header_only.bag"), good[:13])
    cases.append(loader_case(name, "the version line only", lambda: read_all(path), NavError, names=(path,),
                             files=(path,)))
    return cases


@fmt("teach.json (sim_demo)")
def _teaching(folder):
    import json

    from .sim_demo import Teaching
    name = "teach.json (sim_demo)"
    good = json.dumps(dict(key="k", session="s", snapshots=3, taught_xy=[[0, 0], [1, 0]],
                           places_xy={"A": [0, 0]}, duration_s=1.0, created="now"))
    cases = file_cases(name, folder, good, Teaching.load, SimError, suffix=".json")
    for k, (label, new, probe, key) in enumerate(leaf_variants(json.loads(good), True, free_maps=[("places_xy",)])):
        path = write(os.path.join(folder, f"leaf{k}.json"), lambda new=new: dump_json(new))
        cases.append(loader_case(name, label, lambda p=path: Teaching.load(p), SimError,
                                 names=(path, key) if key else (path,), probe=probe, files=(path,)))
    return cases


_ODOMETRY = ("file,stamp,x,y,z,qx,qy,qz,qw\n000000.png,1.000000000,0,0,0,0,0,0,1\n"
             "000001.png,2.000000000,0.5,0,0,0,0,0,1\n000002.png,3.000000000,1.0,0,0,0,0,0,1\n")
_GPS = ("file,stamp,latitude,longitude,altitude\n000000.png,1.000000000,52.5,13.3,40\n"
        "000001.png,2.000000000,52.5,13.3,40\n")
_PLACES = "file,stamp,place\n000000.png,1.000000000,A\n000002.png,3.000000000,B\n"


def _memory_folder(folder, k, files=None, links=None):
    """A visual memory folder ``folder/case<k>`` (3 snapshots, odometry.csv, places.csv, camera.yaml)
    with ``files`` ({name: bytes or text}) replacing or adding files and ``links`` ({name: path}) as
    symbolic links to variant files; returns (folder, its pending file paths)."""
    import cv2
    import numpy as np
    case = os.path.join(folder, f"case{k}")
    contents = {f"00000{i}.png": cv2.imencode(".png", np.full((8, 8), 60 * i, np.uint8))[1].tobytes()
                for i in range(3)}
    contents.update({"odometry.csv": _ODOMETRY, "places.csv": _PLACES,
                     "camera.yaml": read("rosstuhl_sim", "config", "sim_fisheye.yaml")})
    contents.update(files or {})
    paths = [write(os.path.join(case, name), data) for name, data in contents.items()
             if name not in (links or {}) and data is not None]
    os.makedirs(case, exist_ok=True)
    for name, target in (links or {}).items():
        link = os.path.join(case, name)
        if not os.path.lexists(link):
            os.symlink(target, link)
    return case, paths


def _import(case):
    import tempfile

    from rosstuhl_nav.storage import Storage
    from rosstuhl_nav.visual_memory_folder import import_memory
    root = tempfile.mkdtemp(prefix="import_", dir=os.path.dirname(case))
    return import_memory(case, Storage(root), "s")


@fmt("memory folder (memory import)")
def _memory_import(folder):
    from rosstuhl_nav.errors import NavError
    name = "memory folder (memory import)"
    cases = []

    def add(label, names, probe=False, **changes):
        case, paths = _memory_folder(folder, len(cases), **changes)
        where = tuple(os.path.join(case, n) if n else case for n in names)
        cases.append(loader_case(name, label, lambda: _import(case), NavError, names=where, probe=probe,
                                 files=paths))
    add("the good folder", (), probe=True)
    add("with gps.csv (valid)", (), probe=True, files={"gps.csv": _GPS})
    for csv_name, good in (("odometry.csv", _ODOMETRY), ("places.csv", _PLACES), ("gps.csv", _GPS),
                           ("camera.yaml", None)):
        good = good or read("rosstuhl_sim", "config", "sim_fisheye.yaml")
        sub = os.path.join(folder, csv_name.replace(".", "_"))
        os.makedirs(sub, exist_ok=True)
        for label, path, probe in file_variants(sub, good, suffix=os.path.splitext(csv_name)[1]):
            # A missing or empty optional file is no file: the folder imports without it.
            probe = probe or label in ("missing file", "empty file", "/dev/null")
            realize_first = [path] if os.path.dirname(path) == sub else []
            case, paths = _memory_folder(folder, len(cases), links={csv_name: path})
            cases.append(loader_case(name, f"{csv_name}: {label}", lambda c=case: _import(c), NavError,
                                     names=(os.path.join(case, csv_name),), probe=probe,
                                     files=paths + realize_first))
    odometry_rows = {
        "x is NaN": _ODOMETRY.replace("0.5,0,0", "nan,0,0"), "x is a word": _ODOMETRY.replace("0.5,0,0", "abc,0,0"),
        "y is missing in a row": _ODOMETRY.replace("0.5,0,0,0,0,0,1", "0.5"),
        "qw is inf": _ODOMETRY.replace("0.5,0,0,0,0,0,1", "0.5,0,0,0,0,0,inf"),
        "a stamp is a word": _ODOMETRY.replace("2.000000000", "two"),
        "a 1 MB stamp": _ODOMETRY.replace("2.000000000", "9" * MB),
        "stamps decrease": _ODOMETRY.replace("3.000000000", "1.500000000"),
        "no y column": _ODOMETRY.replace(",y,", ",why,"),
    }
    for label, text in odometry_rows.items():
        add(f"odometry.csv: {label}", ("odometry.csv",), files={"odometry.csv": text})
    for label, text in {"latitude is a word": _GPS.replace("52.5,13.3,40\n000001", "north,13.3,40\n000001"),
                        "altitude is NaN": _GPS.replace(",40\n", ",nan\n", 1)}.items():
        add(f"gps.csv: {label}", ("gps.csv",), files={"gps.csv": text})
    for label, text in {"a file that is no snapshot": _PLACES.replace("000002.png", "000009.png"),
                        "a place without a name": _PLACES.replace(",B\n", ",\n"),
                        "a stamp is a word": _PLACES.replace("3.000000000", "three"),
                        "a short row": _PLACES + "000001.png\n"}.items():
        add(f"places.csv: {label}", ("places.csv",), files={"places.csv": text})
    add("places.csv: a 1 MB place name", (), probe=True, files={"places.csv": _PLACES.replace(",B", "," + "B" * MB)})
    add("a snapshot cut short", ("000001.png",), files={"000001.png": b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR"})
    add("a snapshot of binary garbage", ("000001.png",), files={"000001.png": bytes(range(256)) * 4})
    missing = os.path.join(folder, "no_such_folder")
    cases.append(loader_case(name, "a missing folder", lambda: _import(missing), NavError, names=(missing,)))
    add("no snapshots", ("",), files={f"00000{i}.png": None for i in range(3)})
    return cases


@fmt("evaluation result HDF5 (omnicam)")
def _result(folder):
    from omnicam.errors import OmnicamError
    from omnicam.evaluation.results import open_result
    name = "evaluation result HDF5 (omnicam)"
    good = b"\x89HDF\r\n\x1a\n" + bytes(range(256)) * 8
    return [c for c in file_cases(name, folder, good, open_result, OmnicamError, suffix=".h5", text=False)
            if c.name not in ("truncated at half", "truncated at 10 bytes", "8 MB of padding")]


# --- parameters and in-memory inputs -------------------------------------------------------------

def _param_classes():
    """(node, dataclass) of every node parameter set read through rosstuhl_base.node_params.read_params."""
    from rosstuhl_gui.udp_proxy import ProxyParams
    from rosstuhl_nav.image_aligner import ImageAlignerNodeParams
    from rosstuhl_nav.indexer import IndexerNodeParams
    from rosstuhl_nav.localizer import LocalizerNodeParams
    from rosstuhl_nav.planner import PlannerNodeParams
    from rosstuhl_nav.recorder import RecorderNodeParams
    from rosstuhl_nav.route_following_controller import RouteFollowingControllerParams
    from rosstuhl_nav.route_following_server import RouteFollowingServerNodeParams
    return [("recorder", RecorderNodeParams), ("indexer", IndexerNodeParams), ("planner", PlannerNodeParams),
            ("image_aligner", ImageAlignerNodeParams), ("localizer", LocalizerNodeParams),
            ("route_following_controller", RouteFollowingControllerParams),
            ("route_following_server", RouteFollowingServerNodeParams), ("udp_proxy", ProxyParams)] \
        + _base_param_classes()


def _base_param_classes():
    """(node, dataclass) of the base, camera, simulator and GUI nodes (issue 21.7)."""
    from omnicam.omnicam_info_publisher import OmnicamInfoPublisherNodeParams
    from omnicam.pipeline import PipelineNodeParams
    from rosstuhl_base.emergency_button import EmergencyButtonNodeParams
    from rosstuhl_base.gps_imu import GpsImuNodeParams
    from rosstuhl_base.stop_multiplexer import StopMultiplexerNodeParams
    from rosstuhl_base.teleop_key import TeleopKeyNodeParams
    from rosstuhl_base.velocity_controller import ControllerParams, VelocityControllerNodeParams
    from rosstuhl_base.wheel_odometry import WheelOdometryNodeParams
    from rosstuhl_base.xeno_interface import XenoInterfaceNodeParams
    from rosstuhl_gui.gui_params import GuiNodeParams
    from rosstuhl_gui.route_views import RouteViewsNodeParams
    from rosstuhl_sim.latency_probe import LatencyProbeNodeParams
    from rosstuhl_sim.sim_camera import SimCameraNodeParams
    from rosstuhl_sim.sim_chair import SimChairNodeParams
    return [("wheel_odometry", WheelOdometryNodeParams), ("gps_imu", GpsImuNodeParams),
            ("stop_multiplexer", StopMultiplexerNodeParams), ("emergency_button", EmergencyButtonNodeParams),
            ("velocity_controller", VelocityControllerNodeParams), ("velocity_controller", ControllerParams),
            ("xeno_interface", XenoInterfaceNodeParams), ("teleop_key", TeleopKeyNodeParams),
            ("omnicam_info_publisher", OmnicamInfoPublisherNodeParams), ("pipeline", PipelineNodeParams),
            ("sim_chair", SimChairNodeParams), ("sim_camera", SimCameraNodeParams), ("gui", GuiNodeParams),
            ("route_views", RouteViewsNodeParams), ("latency_probe", LatencyProbeNodeParams)]


def _param_values(default):
    """(label, value, probe) for a parameter whose default is ``default``."""
    if isinstance(default, bool):
        return [("a word", "yes", False), ("1", 1, False), ("a list", [True], False)]
    if isinstance(default, (int, float)):
        out = [("a word", "abc", False), ("NaN", NAN, False), ("a list", [1], False), ("true", True, False),
               ("a mapping", {"a": 1}, False), ("-1", -1, True), ("0", 0, True), ("1e300", 1e300, True),
               ("-inf", -math.inf, True), ("inf", math.inf, True)]
        if isinstance(default, int):
            out.append(("2.5", 2.5, False))
        return out
    if isinstance(default, str):
        return [("a number", 5, False), ("a list", ["a"], False), ("a 1 MB string", "x" * MB, True),
                ("empty", "", True), ("a string with a newline", "a\nb", True)]
    return [("a word", "abc", True), ("NaN", NAN, True), ("a 1 MB string", "x" * MB, True),
            ("a mapping", {"a": 1}, True), ("nested 10^4 lists", _nested(10 ** 4), True)]


def _nested(depth):
    out = []
    for _ in range(depth):
        out = [out]
    return out


@fmt("node parameters (NodeParams dataclasses)")
def _node_params(folder):
    from rosstuhl_base.node_params import defaults, read_params
    cases = []
    for node, cls in _param_classes():
        for name, default in defaults(cls).items():
            for label, value, probe in _param_values(default):
                def call(cls=cls, name=name, value=value):
                    return read_params(cls, lambda key, d: value if key == "~" + name else d)
                cases.append(loader_case("node parameters (NodeParams dataclasses)", f"{node} ~{name} = {label}",
                                         call, ValueError, names=(name,), probe=probe))
    return cases


@fmt("itinerary / place names (planner)")
def _itinerary(folder):
    import networkx as nx

    from rosstuhl_nav.errors import NavError
    from rosstuhl_nav.planner import plan
    graph = nx.Graph()
    graph.add_nodes_from(["A", "B"])
    items = [("empty", []), ("one place", ["A"]), ("unknown place", ["A", "Nowhere"]),
             ("a 1 MB place name", ["A", "x" * MB]), ("10^5 places", ["A", "B"] * 50000),
             ("None and a number", [None, 5]), ("a nested list", ["A", ["B"]]), ("NUL in a name", ["A", "B\x00"]),
             ("the same place twice", ["A", "A"]), ("a mapping", ["A", {"x": 1}]),
             ("no path between them", ["A", "B"]), ("newline in a name", ["A", "B\nC"])]
    return [loader_case("itinerary / place names (planner)", label, lambda v=value: plan(graph, v), NavError)
            for label, value in items]


@fmt("UDP datagrams (proxy verifier)")
def _datagrams(folder):
    import time

    from rosstuhl_gui.errors import RosstuhlGuiError
    from rosstuhl_gui.udp_protocol import VERSION, Verifier, encode
    key = b"k" * 32
    now = time.time()
    ok = dict(v=VERSION, sid="s1", seq=1, ts=now, cmd="stop")
    rng = random.Random(3)
    raw = [("empty", b""), ("one byte", b"x"), ("random 100 bytes", bytes(rng.randrange(256) for _ in range(100))),
           ("70 KB", b"x" * 70000), ("a wrong MAC", b"\x00" * 32 + b'{"v":1}'),
           ("no MAC", b'{"v": 1, "sid": "s", "seq": 1, "ts": 0}')]
    signed = [("not JSON", None, b"not json"), ("a JSON list", None, b"[1, 2]"),
              ("JSON nested 10^5 deep", None, b"[" * 100000 + b"]" * 100000),
              ("NaN ts", None, b'{"v":%d,"sid":"s","seq":1,"ts":NaN}' % VERSION),
              ("ts a word", dict(ok, ts="now"), None), ("ts an hour old", dict(ok, ts=now - 3600), None),
              ("seq -1", dict(ok, seq=-1), None), ("seq 1e300", dict(ok, seq=1e300), None),
              ("seq true", dict(ok, seq=True), None), ("sid 1 MB", dict(ok, sid="x" * MB), None),
              ("sid a number", dict(ok, sid=5), None), ("no version", {k: v for k, v in ok.items() if k != "v"}, None)]
    datagrams = list(raw)
    for label, payload, body in signed:
        if body is not None:
            import hashlib
            import hmac
            datagrams.append((label, hmac.new(key, body, hashlib.sha256).digest() + body))
        else:
            datagrams.append((label, encode(key, payload)))
    return [loader_case("UDP datagrams (proxy verifier)", label, lambda d=d: Verifier(key).check(d, now),
                        RosstuhlGuiError) for label, d in datagrams]


def _nmea(body):
    checksum = 0
    for c in body.encode():
        checksum ^= c
    return f"${body}*{checksum:02X}\r\n".encode()


GGA = "GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,"


@fmt("NMEA and IMU lines (gps_imu)")
def _nmea_lines(folder):
    from rosstuhl_base.gps_imu import LineParser, imu_line
    lines = [("minutes 60", _nmea(GGA.replace("4807.038", "4860.000"))),
             ("hemisphere X", _nmea(GGA.replace(",N,", ",X,"))),
             ("altitude inf", _nmea(GGA.replace("545.4", "inf"))), ("HDOP 0", _nmea(GGA.replace(",0.9,", ",0,"))),
             ("bad checksum", _nmea(GGA)[:-4] + b"00\r\n"), ("no checksum", b"$" + GGA.encode() + b"\r\n"),
             ("a 1 MB line", b"$GPGGA," + b"1" * MB + b"\r\n"), ("binary", bytes(range(256)) + b"\r\n"),
             ("too few fields", _nmea("GPGGA,123519,4807.038")),
             ("latitude a word", _nmea(GGA.replace("4807.038", "abc"))),
             ("IMU acceleration inf", imu_line(0.01, (0, 0, 0), (math.inf, 0, 1))),
             ("IMU acceleration 9.8e30", imu_line(0.01, (0, 0, 0), (9.8e30, 0, 1))),
             ("IMU angle NaN", imu_line(0.01, (NAN, 0, 0), (0, 0, 1))),
             ("IMU line of words", b"!IMU,a,b,c,d,e,f,g\r\n")]

    def call(data):
        parser = LineParser()
        readings = parser.feed(_nmea(GGA) + data)       # a good fix first: the bad line must not be a second one
        if len(readings) > 1:
            return readings
        raise _Dropped("dropped")
    return [loader_case("NMEA and IMU lines (gps_imu)", label, lambda d=data: call(d), _Dropped)
            for label, data in lines]


class _Dropped(SimError):
    """A stream parser dropped the bad item (that is the clean outcome for a byte stream)."""


@fmt("encoder line noise (framed)")
def _encoder(folder):
    from rosstuhl_base.encoder_frames import FrameStream, encode_frame
    rng = random.Random(5)
    good = encode_frame(1, 10, 10)
    streams = [("10^4 random bytes", bytes(rng.randrange(256) for _ in range(10 ** 4))),
               ("a frame with a bad CRC", good[:-1] + bytes([good[-1] ^ 1])), ("a truncated frame", good[:-3]),
               ("10^4 frame markers", good[:2] * 5000), ("a frame jumping 30000 ticks", encode_frame(2, 30000, 0))]

    def call(data):
        stream = FrameStream(max_ticks=100)
        got = stream.feed(encode_frame(0, 0, 0) + data)
        if got and any(delta != (0, 0) for delta in got):
            return got
        raise _Dropped("dropped")
    return [loader_case("encoder line noise (framed)", label, lambda d=data: call(d), _Dropped)
            for label, data in streams]


def _selftest(folder):
    """Cases that hang, block, blow up and crash the worker, then a clean one: the runner's own test
    (registered only with ROSSTUHL_BAD_INPUTS_SELFTEST=1; test_bad_inputs.py)."""
    import time

    def blow_up():
        return bytearray(1 << 34)

    def block():
        fifo = os.path.join(folder, "fifo")
        if not os.path.exists(fifo):
            os.mkfifo(fifo)
        with open(fifo):
            pass
    calls = [("sleeps", lambda: time.sleep(60)), ("blocks on a FIFO", block), ("16 GiB", blow_up),
             ("aborts", os.abort), ("refuses", lambda: _raise(_Dropped("x: refused")))]
    return [loader_case("self-test", label, call, _Dropped, timeout=2.0) for label, call in calls]


def _raise(exc):
    raise exc


if os.environ.get("ROSSTUHL_BAD_INPUTS_SELFTEST"):
    FORMATS["self-test"] = _selftest
