"""The base, camera, simulator and GUI nodes read their private parameters through a checked dataclass.

Issue 21.7: thirteen nodes read ``rospy.get_param("~name", default)`` themselves and took a word or
NaN without a word, died with a traceback deep in a constructor, or stopped with a line about
something else.  Each now reads a ``*NodeParams`` dataclass through
``rosstuhl_base.node_params.read_params_or_exit``: one default per parameter (the field's), one
fatal line naming node and parameter, exit status 2.  The running nodes are judged end to end by
``rosrun rosstuhl_sim bad_inputs "node private parameters (every node)"`` (docs/bad_inputs.md).
"""
import dataclasses
import math
import re
from pathlib import Path

import pytest

from omnicam.omnicam_info_publisher import OmnicamInfoPublisherNodeParams
from omnicam.pipeline import PipelineNodeParams
from rosstuhl_base.emergency_button import EmergencyButtonNodeParams
from rosstuhl_base.gps_imu import GpsImuNodeParams
from rosstuhl_base.node_params import (ParamError, check_range, check_text, check_texts, defaults, read_params,
                                       read_params_or_exit, short)
from rosstuhl_base.stop_multiplexer import StopMultiplexer, StopMultiplexerNodeParams
from rosstuhl_base.teleop_key import TeleopKeyNodeParams
from rosstuhl_base.velocity_controller import ControllerParams, VelocityControllerNodeParams
from rosstuhl_base.wheel_odometry import WheelOdometryNodeParams
from rosstuhl_base.xeno_interface import XenoInterfaceNodeParams
from rosstuhl_gui.route_views import RouteViewsNodeParams

ROOT = Path(__file__).resolve().parents[1]
# node executable -> its dataclass; the required ones get a value for their required parameter.
NODES = {
    "rosstuhl_base/nodes/wheel_odometry_node": WheelOdometryNodeParams,
    "rosstuhl_base/nodes/gps_imu_node": GpsImuNodeParams,
    "rosstuhl_base/nodes/stop_multiplexer_node": StopMultiplexerNodeParams,
    "rosstuhl_base/nodes/emergency_button_node": EmergencyButtonNodeParams,
    "rosstuhl_base/nodes/velocity_controller_node": VelocityControllerNodeParams,
    "rosstuhl_base/nodes/xeno_interface_node": XenoInterfaceNodeParams,
    "rosstuhl_base/nodes/teleop_key_node": TeleopKeyNodeParams,
    "omnicam/nodes/omnicam_info_publisher_node": OmnicamInfoPublisherNodeParams,
    "omnicam/nodes/pipeline_node": PipelineNodeParams,
    "rosstuhl_gui/nodes/route_views_node": RouteViewsNodeParams,
}
REQUIRED = {OmnicamInfoPublisherNodeParams: {"calibration": "calib.yaml"}}


def server(values):
    return lambda name, default: values.get(name[1:], default)


def sim_classes():
    """The simulator's two (rosstuhl_sim needs its built messages and renderer modules)."""
    sim_chair = pytest.importorskip("rosstuhl_sim.sim_chair")
    sim_camera = pytest.importorskip("rosstuhl_sim.sim_camera")
    return {"rosstuhl_sim/nodes/sim_chair_node": sim_chair.SimChairNodeParams,
            "rosstuhl_sim/nodes/sim_camera_node": sim_camera.SimCameraNodeParams}


def all_nodes():
    return {**NODES, **sim_classes()}


SIM_NODES = ["rosstuhl_sim/nodes/sim_chair_node", "rosstuhl_sim/nodes/sim_camera_node"]


@pytest.mark.parametrize("node", sorted(NODES) + SIM_NODES)
def test_the_node_reads_its_private_parameters_only_through_the_dataclass(node):
    source = (ROOT / "src" / node).read_text()
    assert "read_params_or_exit(" in source
    assert not re.search(r"get_param\(\s*[\"']~", source), f"{node} reads a ~parameter by itself"


def test_defaults_pass_their_own_check():
    for cls in list(all_nodes().values()) + [ControllerParams]:
        values = REQUIRED.get(cls, {"calibration": "c.yaml"} if "calibration" in defaults(cls) else {})
        read_params(cls, server(values))


def wrong_values(default):
    if isinstance(default, bool):
        return ["yes", 1]
    if isinstance(default, (int, float)):
        return ["abc", math.nan, [1], True] + ([2.5] if isinstance(default, int) else [])
    if isinstance(default, str):
        return [5, ["a"]]
    if isinstance(default, list):
        return ["abc", 5]
    return []


@pytest.mark.parametrize("node", sorted(NODES) + ["sim_chair", "sim_camera"])
def test_every_wrong_type_is_one_line_naming_the_parameter(node):
    cls = NODES.get(node) or sim_classes()[f"rosstuhl_sim/nodes/{node}_node"]
    base = REQUIRED.get(cls, {"calibration": "c.yaml"} if "calibration" in defaults(cls) else {})
    for name, default in defaults(cls).items():
        for value in wrong_values(default):
            with pytest.raises(ValueError) as exc:
                read_params(cls, server({**base, name: value}))
            text = str(exc.value)
            assert f"~{name}" in text and "\n" not in text and len(text) < 400, (name, value, text)


@pytest.mark.parametrize("cls, name, value, match", [
    (StopMultiplexerNodeParams, "timeout", 0.0, "~timeout must be >= 0.01 and <= 10 [s], got 0.0"),
    (StopMultiplexerNodeParams, "sources", ["user_stop", ""], "~sources must not be empty"),
    (StopMultiplexerNodeParams, "rate", math.inf, "~rate must be >= 1 and <= 1000 [Hz], got inf"),
    (WheelOdometryNodeParams, "pose_covariance_diagonal", [1, 2, 3], "~pose_covariance_diagonal must be 6 finite"),
    (WheelOdometryNodeParams, "wheel_radius", -0.1, "~wheel_radius must be >= 0.01"),
    (WheelOdometryNodeParams, "port", "", "~port must not be empty"),
    (WheelOdometryNodeParams, "port", "x" * 10 ** 6, "~port must be at most 4096 characters"),
    (GpsImuNodeParams, "max_speed", 0.0, "~max_speed must be a number > 0"),
    (GpsImuNodeParams, "max_line", 10, "~max_line must be >= 82"),
    (EmergencyButtonNodeParams, "line", "dcd", "~line must be one of cd, cts, dsr, ri, got 'dcd'"),
    (EmergencyButtonNodeParams, "rate", 2.0, "~rate must be >= 10"),
    (VelocityControllerNodeParams, "status_timeout", 0.0, "~status_timeout must be > 0"),
    (XenoInterfaceNodeParams, "stop_timeout", -1.0, "~stop_timeout must be >= 0"),
    (TeleopKeyNodeParams, "rate", 5.0, "~rate must be >= 10"),
    (OmnicamInfoPublisherNodeParams, "max_fov_deg", 120.0, "~max_fov_deg must be a number in -90..90"),
    (OmnicamInfoPublisherNodeParams, "image", "image\nraw", "~image must be at most 4096 characters without control"),
    (PipelineNodeParams, "pipeline", "lbp", "~pipeline must be a list of one-key mappings"),
    (RouteViewsNodeParams, "frame_id", "a\0b", "~frame_id must be at most 4096 characters without control"),
])
def test_bad_values_are_refused_in_one_line(cls, name, value, match):
    base = dict(REQUIRED.get(cls, {}))
    with pytest.raises(ValueError, match=re.escape(match)):
        read_params(cls, server({**base, name: value}))


def test_sim_ranges():
    classes = sim_classes()
    chair, camera = classes["rosstuhl_sim/nodes/sim_chair_node"], classes["rosstuhl_sim/nodes/sim_camera_node"]
    for values, match in (({"gear": 6}, "~gear must be >= 1 and <= 5"),
                          ({"datum": [1, 2]}, "~datum must be [] or [latitude"),
                          ({"motor_gain": 0.0}, "~motor_gain must be >= 0.05"),
                          ({"ground_truth_rate": 0.0}, "~ground_truth_rate must be >= 1")):
        with pytest.raises(ParamError, match=re.escape(match)):
            read_params(chair, server(values))
    for values, match in (({"paths": [[[0, 0], [1]]]}, "~paths must be lists of [x, y] pairs"),
                          ({"cube_size": 10 ** 6}, "~cube_size must be >= 16 and <= 4096 [px]"),
                          ({"rate": 0.0}, "~rate must be > 0")):
        with pytest.raises(ParamError, match=re.escape(match)):
            read_params(camera, server(values))


def test_a_bad_parameter_exits_2_with_one_fatal_line():
    lines = []
    with pytest.raises(SystemExit) as exc:
        read_params_or_exit(StopMultiplexerNodeParams, "stop_multiplexer", server({"timeout": "soon"}), lines.append)
    assert exc.value.code == 2 and lines == ["stop_multiplexer: ~timeout: expected a number, got 'soon'"]


def test_long_bad_values_are_cut_in_the_message():
    with pytest.raises(ParamError) as exc:
        read_params(StopMultiplexerNodeParams, server({"sources": "x" * 10 ** 6}))
    assert len(str(exc.value)) < 300 and "(1000002 characters)" in str(exc.value)
    assert short("abc") == "'abc'" and len(short("y" * 5000)) < 250


def test_the_helpers():
    assert check_range("a", 0.5, 0.0, 1.0) == 0.5 and check_range("a", math.inf) == math.inf
    with pytest.raises(ParamError, match=r"^~a must be > 0 \[s\], got 0$"):
        check_range("a", 0, 0.0, low_open=True, unit="s")
    assert check_text("t", "", empty=True) == ""
    with pytest.raises(ParamError, match="at most 64 strings"):
        check_texts("l", ["a"] * 65)


def test_the_stop_timeouts_fit_the_publishers():
    """Three periods of the 20 Hz stop sources and cmd_vel, five of the 50 Hz xeno/joy (docs/base.md)."""
    assert StopMultiplexerNodeParams().timeout == StopMultiplexer().timeout == 0.15
    assert ControllerParams().command_timeout == 0.15 and VelocityControllerNodeParams().rate == 50.0
    assert EmergencyButtonNodeParams().rate == 20.0 and TeleopKeyNodeParams().rate == 20.0
    assert all(f.default is not dataclasses.MISSING or f.default_factory is not dataclasses.MISSING
               for cls in NODES.values() for f in dataclasses.fields(cls))
