"""One default per parameter: each navigation node's dataclass, config/navigation.yaml and docs/navigation.md agree.

The dataclass of a node holds its private parameters and their defaults;
the YAML file navigation.launch loads must list exactly those keys with
exactly those values, the docs table of the node must name exactly those
parameters, and the node executable must read no private parameter
around the dataclass.
"""
import math
import re
from pathlib import Path

import pytest
import yaml

from rosstuhl_base.node_params import ParamError, defaults, param_names, read_params, read_params_or_exit
from rosstuhl_nav.image_aligner import ImageAlignerNodeParams
from rosstuhl_nav.indexer import IndexerNodeParams
from rosstuhl_nav.localizer import LocalizerNodeParams, failure_threshold
from rosstuhl_nav.planner import PlannerNodeParams
from rosstuhl_nav.recorder import RecorderNodeParams
from rosstuhl_nav.route_following_controller import RouteFollowingControllerParams
from rosstuhl_nav.route_following_server import RouteFollowingServerNodeParams

ROOT = Path(__file__).resolve().parents[1]
NAV = ROOT / "src" / "rosstuhl_nav"
NODES = {
    "recorder": RecorderNodeParams,
    "indexer": IndexerNodeParams,
    "planner": PlannerNodeParams,
    "image_aligner": ImageAlignerNodeParams,
    "localizer": LocalizerNodeParams,
    "route_following_controller": RouteFollowingControllerParams,
    "route_following_server": RouteFollowingServerNodeParams,
}


def nav_yaml():
    return yaml.safe_load((NAV / "config" / "navigation.yaml").read_text())


def docs_params(node):
    """The ``~names`` of the param rows in docs/navigation.md's section ``### node``."""
    text = (ROOT / "docs" / "navigation.md").read_text()
    section = re.search(rf"^### {node}\n(.*?)(?=^##)", text, re.S | re.M)
    assert section, f"docs/navigation.md has no section ### {node}"
    names = set()
    for line in section.group(1).splitlines():
        if line.startswith("| param |"):
            names.update(re.findall(r"`~([a-z_]+)`", line.split("|")[2]))
    return names


def test_the_yaml_file_has_one_section_per_node():
    assert sorted(nav_yaml()) == sorted(NODES)


@pytest.mark.parametrize("node", sorted(NODES))
def test_yaml_keys_and_values_are_the_dataclass_defaults(node):
    section = nav_yaml()[node]
    assert list(section) == param_names(NODES[node]), f"config/navigation.yaml section {node}"
    assert section == defaults(NODES[node])


@pytest.mark.parametrize("node", sorted(NODES))
def test_docs_table_lists_the_parameters(node):
    assert docs_params(node) == set(param_names(NODES[node]))


@pytest.mark.parametrize("node", sorted(NODES))
def test_the_node_reads_its_private_parameters_only_through_the_dataclass(node):
    source = (NAV / "nodes" / f"{node}_node").read_text()
    assert "read_params_or_exit(" in source
    assert not re.search(r"get_param\(\s*[\"']~", source), f"{node}_node reads a ~parameter by itself"


@pytest.mark.parametrize("node", sorted(NODES))
def test_defaults_pass_their_own_check(node):
    read_params(NODES[node], lambda name, default: default)


def server(values):
    return lambda name, default: values.get(name[1:], default)


@pytest.mark.parametrize("cls, name, value, match", [
    (LocalizerNodeParams, "gate", float("nan"), "~gate: NaN"),
    (LocalizerNodeParams, "gate", -1.0, "gate must be > 0"),
    (LocalizerNodeParams, "tau", 0.0, "~tau must be > 0"),
    (LocalizerNodeParams, "half_window", 2.5, "~half_window: expected an integer"),
    (LocalizerNodeParams, "relocalize", "yes", "~relocalize: expected true or false"),
    (RecorderNodeParams, "snapshot_turn_deg", 0.0, "~snapshot_turn_deg must be > 0"),
    (RecorderNodeParams, "topics", "odom", "~topics: expected a list"),
    (IndexerNodeParams, "scan_period", 0.0, "~scan_period must be > 0"),
    (RouteFollowingControllerParams, "law", "magic", "law must be one of"),
    (RouteFollowingServerNodeParams, "stop_rate", math.inf, "~stop_rate must be positive and finite"),
    (ImageAlignerNodeParams, "threads", -1, "~threads must be >= 0"),
])
def test_bad_values_are_one_line_naming_the_parameter(cls, name, value, match):
    with pytest.raises(ValueError, match=re.escape(match)):
        read_params(cls, server({name: value}))


def test_a_bad_parameter_exits_2_with_one_fatal_line():
    lines = []
    with pytest.raises(SystemExit) as exc:
        read_params_or_exit(LocalizerNodeParams, "localizer", server({"gate": "wide"}), lines.append)
    assert exc.value.code == 2 and lines == ["localizer: ~gate: expected a number, got 'wide'"]


def test_inf_is_off_and_ints_are_taken_for_floats():
    p = read_params(LocalizerNodeParams, server({"gate": math.inf, "max_advance_per_m": math.inf, "tau": 12}))
    assert p.core().gate == math.inf and p.tau == 12.0 and isinstance(p.tau, float)
    assert isinstance(ParamError("x"), ValueError)


def test_which_tau_the_localizer_runs_with():
    default = LocalizerNodeParams()
    assert failure_threshold(default).per_memory and failure_threshold(default).tau is None
    assert failure_threshold(LocalizerNodeParams(tau=12.0)).tau == 12.0
    assert failure_threshold(LocalizerNodeParams(cascade_file="c.yaml"), cascade_taus=(7.0, 9.0)).tau == 7.0
    off = failure_threshold(LocalizerNodeParams(memory_tau=False))
    assert off.tau is None and not off.per_memory and "off" in off.line


def launched_params(launch, args):
    """{param name: value} as roslaunch's own loader sets them from ``launch`` with ``args`` (no master)."""
    import roslaunch.config
    config = roslaunch.config.load_config_default([(str(launch), list(args))], None, verbose=False)
    return {name: p.value for name, p in config.params.items()}


@pytest.mark.parametrize("law", ["feedforward", "converging", "dissertation"])
def test_every_steering_preset_launches_parameters_the_nodes_accept(law):
    # The presets pass "inf" and "false" as launch arguments: a <param> without a type made "inf" a
    # string, the recorder refused it and --law dissertation never taught a route (2026-12-24).
    from rosstuhl_sim.sim_demo import STEERING_PRESETS
    preset = STEERING_PRESETS[law]
    params = launched_params(NAV / "launch" / "navigation.launch", [f"{k}:={v}" for k, v in preset.items()])
    for node, cls in NODES.items():
        values = read_params(cls, lambda name, default: params.get(f"/{node}/{name[1:]}", default))
        for key, text in preset.items():
            if key in param_names(cls):
                assert str(getattr(values, key)).lower() == text.lower() or getattr(values, key) == float(text), (
                    node, key, getattr(values, key), text)
