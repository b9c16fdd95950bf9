"""The gui node's parameters: GuiNodeParams, config/gui.yaml and docs/gui.md's table agree; bad values: one line."""
import math
import re
from pathlib import Path

import pytest
import yaml

from rosstuhl_base.node_params import defaults, param_names, read_params, read_params_or_exit
from rosstuhl_gui.gui_params import GuiNodeParams

PKG = Path(__file__).resolve().parents[1]
ROOT = PKG.parents[1]


def test_the_yaml_file_is_the_dataclass_defaults():
    values = yaml.safe_load((PKG / "config" / "gui.yaml").read_text())
    assert list(values) == param_names(GuiNodeParams)
    assert values == defaults(GuiNodeParams)


def test_the_docs_table_lists_the_parameters():
    text = (ROOT / "docs" / "gui.md").read_text()
    section = re.search(r"^### Node `gui`\n(.*?)(?=^##)", text, re.S | re.M)
    assert section, "docs/gui.md has no section ### Node `gui`"
    rows = [line for line in section.group(1).splitlines() if line.startswith("| `~")]
    assert {re.match(r"\| `~([a-z_]+)`", r).group(1) for r in rows} == set(param_names(GuiNodeParams))


def test_the_node_reads_its_parameters_through_the_dataclass():
    source = (PKG / "nodes" / "gui_node").read_text()
    assert "read_params_or_exit(GuiNodeParams" in source
    assert not re.search(r"get_param\(\s*[\"']~", source)


def test_the_launch_file_loads_the_yaml_and_lets_fullscreen_override_it():
    launch = (PKG / "launch" / "gui.launch").read_text()
    load = launch.index('file="$(find rosstuhl_gui)/config/gui.yaml"')
    assert load < launch.index('<param name="fullscreen" value="$(arg fullscreen)"/>')


def server(values):
    return lambda name, default: values.get(name[1:], default)


@pytest.mark.parametrize("name, value, match", [
    ("scanning", "sometimes", "~scanning must be one of off, auto, step, got 'sometimes'"),
    ("scan_dwell", 0.0, "~scan_dwell must be 0.2..30 [s], got 0.0"),
    ("long_press", math.inf, "~long_press must be 0.1..10 [s], got inf"),
    ("teach_undo_s", -1.0, "~teach_undo_s must be 0..30 [s], got -1.0"),
    ("switch_key", 0, "~switch_key must be a key code 1..65535, got 0"),
    ("width", 10, "~width must be 100..10000 [px], got 10"),
    ("fullscreen", "yes", "~fullscreen: expected true or false, got 'yes'"),
    ("scan_dwell", float("nan"), "~scan_dwell: NaN"),
])
def test_bad_values_are_one_line_naming_the_parameter(name, value, match):
    with pytest.raises(ValueError, match=re.escape(match)):
        read_params(GuiNodeParams, server({name: value}))


def test_a_bad_parameter_exits_2_with_one_fatal_line():
    lines = []
    with pytest.raises(SystemExit) as exc:
        read_params_or_exit(GuiNodeParams, "gui", server({"scanning": "on"}), lines.append)
    assert exc.value.code == 2
    assert lines == ["gui: ~scanning must be one of off, auto, step, got 'on'"]


def test_the_chair_profiles_fill_the_screen_and_the_sim_profile_does_not():
    profiles = ROOT / "src" / "rosstuhl_bringup" / "config" / "profiles"
    fullscreen = {p.stem: yaml.safe_load(p.read_text())["gui"]["fullscreen"] for p in profiles.glob("*.yaml")}
    assert fullscreen.pop("sim") is False
    assert fullscreen and all(v is True for v in fullscreen.values()), fullscreen
