"""rosstuhl_bringup.profile and the ``profile`` CLI: the shipped profiles check, and every kind of bad
profile is refused with one line naming the file and the key (docs/bringup.md)."""
import os
import re
from dataclasses import fields
from pathlib import Path
from xml.etree import ElementTree

import pytest
import yaml

from rosstuhl_base.velocity_controller import ControllerParams
from rosstuhl_bringup import profile_cli
from rosstuhl_bringup.profile import BASE_BOUNDS, PRESET_SIZES, ProfileError, load_profile

SRC = Path(__file__).resolve().parents[2]
PROFILES = SRC / "rosstuhl_bringup" / "config" / "profiles"
SHIPPED = sorted(p.stem for p in PROFILES.glob("*.yaml"))


def find(package):
    """The package's folder in this source tree (what rospkg finds in the built workspace)."""
    folder = SRC / package
    if not (folder / "package.xml").is_file():
        raise KeyError(package)
    return str(folder)


def write(folder, name, data):
    path = folder / name
    path.write_text(data if isinstance(data, str) else yaml.safe_dump(data))
    return str(path)


def calibration(folder, width, height, name="cal.yaml"):
    return write(folder, name, {"projection": "naive", "width": width, "height": height,
                                "pole": [width / 2, height / 2], "radius": height / 2, "fov": 3.7})


def good(tmp_path, **sections):
    """A valid real-chair profile (with a calibration of its own beside it), sections replaced."""
    calibration(tmp_path, 1024, 1024)
    data = {"camera": {"source": "stream", "preset": "kodak_sp360", "size": [1024, 1024],
                       "calibration": "cal.yaml"},
            "serial": {"encoders": "/dev/ttyUSB0", "gps_imu": "/dev/ttyUSB1", "emergency_button": "/dev/ttyUSB2"}}
    for name, values in sections.items():
        data.setdefault(name, {}).update(values)
    return write(tmp_path, "chair.yaml", data)


def refused(path, overrides=()):
    with pytest.raises(ProfileError) as info:
        load_profile(path, find, overrides)
    text = str(info.value)
    assert "\n" not in text
    assert text.startswith(f"{path}: "), text
    return text


@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_profiles_check(name):
    path = PROFILES / f"{name}.yaml"
    data = yaml.safe_load(path.read_text())
    cal = data["camera"]["calibration"]
    if "/" not in cal and not any((SRC / "omnicam" / d / f"{cal}.yaml").is_file()
                                  for d in ("config/calibrations", "config")):
        pytest.skip(f"omnicam's shipped calibration {cal} is not in this checkout (branch bringup-camera)")
    profile = load_profile(str(path), find)
    assert os.path.isfile(profile.files["camera.calibration"])
    ports = [p for p in (profile.serial.encoders, profile.serial.gps_imu, profile.serial.emergency_button) if p]
    assert len(set(ports)) == len(ports)


def test_the_shipped_profiles_are_the_dissertations_cameras_and_the_sim():
    assert {"dissertation_sp360", "dissertation_lorenav", "sim"} <= set(SHIPPED)


def test_a_good_profile_resolves_its_files(tmp_path):
    p = load_profile(good(tmp_path), find)
    assert p.files["camera.calibration"] == str(tmp_path / "cal.yaml")
    assert p.files["can.xeno_profile"] == str(SRC / "xenocan" / "config" / "xeno.yaml")
    assert p.files["navigation.pipeline_file"] == str(SRC / "rosstuhl_nav" / "config" / "pipeline_lbp.yaml")
    assert "proxy.key_file" not in p.files


@pytest.mark.parametrize("sections, key, text", [
    ({"camera": {"colour": "red"}}, "camera.colour", "unknown key"),
    ({"wheels": {"count": 4}}, "wheels", "unknown section"),
    ({"base": {"kp_linaer": 1.0}}, "base.kp_linaer", "unknown key"),
    ({"gui": {"fullscreen": "yes"}}, "gui.fullscreen", "is not a bool"),
    ({"base": {"max_linear": "fast"}}, "base.max_linear", "is not a float"),
    ({"camera": {"calibration": "no_such_calibration"}}, "camera.calibration", "no such file"),
    ({"camera": {"calibration": "package://no_such_package/cal.yaml"}}, "camera.calibration", "not found"),
    ({"proxy": {"key_file": "missing.key"}}, "proxy.key_file", "no such file"),
    ({"can": {"xeno_profile": "/nonexistent/xeno.yaml"}}, "can.xeno_profile", "no such file"),
    ({"serial": {"emergency_button": "/dev/ttyUSB1"}}, "serial.emergency_button",
     "/dev/ttyUSB1 is also serial.gps_imu's port"),
    ({"serial": {"gps_imu": "/dev/ttyUSB0", "emergency_button": ""}}, "serial.gps_imu", "also serial.encoders"),
    ({"camera": {"size": [640, 640], "preset": ""}}, "camera.calibration",
     "is for 1024x1024 frames, camera.size is 640x640"),
    ({"camera": {"preset": "lorenav"}}, "camera.preset", "lorenav gives 640x480 frames"),
    ({"camera": {"size": [1024]}}, "camera.size", "is not [width, height]"),
    ({"camera": {"source": "usb"}}, "camera.source", "is not one of"),
    ({"camera": {"url": "172.16.0.254"}}, "camera.url", "is not a stream URL"),
    ({"base": {"kp_linear": 11.0}}, "base.kp_linear", "outside [0.0, 10.0]"),
    ({"base": {"max_linear": 3.0}}, "base.max_linear", "outside [0.01, 2.8]"),
    ({"base": {"ki_angular": -0.1}}, "base.ki_angular", "outside"),
    ({"base": {"ff_linear": float("nan")}}, "base.ff_linear", "outside"),
    ({"navigation": {"max_linear": 0.8}}, "navigation.max_linear", "base.max_linear = 0.5"),
    ({"storage": {"root": "relative/folder"}}, "storage.root", "not an absolute path"),
    ({"proxy": {"port": 70000}}, "proxy.port", "is not a UDP port"),
    ({"serial": {"emergency_line": "dtr"}}, "serial.emergency_line", "is not one of"),
    ({"can": {"transport": "can0"}}, "can.transport", "is not a xenocan URL"),
])
def test_each_bad_value_is_one_line_naming_file_and_key(tmp_path, sections, key, text):
    message = refused(good(tmp_path, **sections))
    assert message.startswith(f"{tmp_path / 'chair.yaml'}: {key}: "), message
    assert text in message, message


def test_two_names_of_one_port_are_one_port(tmp_path):
    link = tmp_path / "gps"
    os.symlink(os.devnull, link)
    message = refused(good(tmp_path, serial={"gps_imu": str(link), "encoders": os.devnull, "emergency_button": ""}))
    assert ": serial.gps_imu: " in message and "also serial.encoders" in message


def test_the_documented_emergency_port_no_longer_collides():
    """docs/base.md used to say emergency_port:=/dev/ttyUSB1, the GPS + IMU's default port."""
    base_doc = (SRC.parent / "docs" / "base.md").read_text()
    assert "emergency_port:=/dev/ttyUSB1" not in base_doc


def test_a_calibration_without_a_size_is_refused(tmp_path):
    write(tmp_path, "flat.yaml", {"projection": "naive"})
    message = refused(good(tmp_path, camera={"calibration": "flat.yaml"}))
    assert ": camera.calibration: " in message and "not a calibration with width and height" in message


@pytest.mark.parametrize("text, what", [
    ("camera: [unclosed", "not valid YAML"), ("- a list\n", "not a mapping of sections"),
    ("camera: 3\n", "camera: not a mapping"),
])
def test_malformed_files_are_one_line(tmp_path, text, what):
    assert what in refused(write(tmp_path, "chair.yaml", text))


def test_a_missing_profile_is_one_line(tmp_path):
    assert "cannot read the profile" in refused(str(tmp_path / "nope.yaml"))


def test_overrides_replace_values_and_are_checked_like_them(tmp_path):
    path = good(tmp_path)
    p = load_profile(path, find, ["gui.start=false", "storage.root=/srv/rosstuhl", "serial.gps_imu="])
    assert (p.gui.start, p.storage.root, p.serial.gps_imu) == (False, "/srv/rosstuhl", "")
    assert ": base.kp_linear: " in refused(path, ["base.kp_linear=20"])
    assert ": gui.colour: unknown key" in refused(path, ["gui.colour=red"])
    assert "is not SECTION.KEY=VALUE" in refused(path, ["fullscreen"])


def test_base_bounds_are_velocity_controllers_dynamic_reconfigure_bounds():
    cfg = (SRC / "rosstuhl_base" / "cfg" / "VelocityController.cfg").read_text()
    bounds = {m.group(1): (float(m.group(2)), float(m.group(3))) for m in re.finditer(
        r'add\("(\w+)", double_t, 0, "[^"]*", [-0-9.e]+, ([-0-9.e]+), ([-0-9.e]+)\)', cfg)}
    assert BASE_BOUNDS == bounds
    floats = {f.name for f in fields(ControllerParams) if f.type in (float, "float")}
    assert floats == set(BASE_BOUNDS)


def test_preset_sizes_are_omnicams():
    from omnicam.sources.v4l2 import PRESETS
    for name, (w, h, _fps) in PRESETS.items():
        assert PRESET_SIZES[name] == (w, h)


# --- the CLI -------------------------------------------------------------------------------

def test_cli_check_ok_and_refused(tmp_path, capsys):
    path = good(tmp_path)
    assert profile_cli.main(["check", path]) == 0
    assert capsys.readouterr().out.strip() == f"{path}: ok"
    assert profile_cli.main(["check", path, "base.kp_angular=-1"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith(f"profile: {path}: base.kp_angular: "), err


def test_cli_launch_writes_stack_launchs_arguments(tmp_path, capsys):
    path = good(tmp_path, proxy={"key_file": "k.key"}, serial={"gps_imu": ""})
    write(tmp_path, "k.key", "0" * 64)
    out = tmp_path / "rosstuhl_bringup_x.launch"
    assert profile_cli.main(["launch", path, str(out), "gui.fullscreen=false"]) == 0
    printed = yaml.safe_load(capsys.readouterr().out)
    assert printed["gui"]["fullscreen"] is False and printed["files"]["proxy.key_file"] == str(tmp_path / "k.key")
    include = ElementTree.parse(out).getroot().find("include")
    assert include.get("file") == "$(find rosstuhl_bringup)/launch/stack.launch"
    args = {a.get("name"): a.get("value") for a in include.findall("arg")}
    stack = ElementTree.parse(SRC / "rosstuhl_bringup" / "launch" / "stack.launch").getroot()
    assert set(args) == {a.get("name") for a in stack.findall("arg")}
    assert (args["proxy"], args["key_file"], args["gps_imu"], args["fullscreen"]) == (
        "true", str(tmp_path / "k.key"), "false", "false")
    assert (args["camera"], args["camera_source"], args["camera_path"]) == (
        "true", "video", "http://172.16.0.254:9176/")
    assert yaml.safe_load(args["base_params"]) == {f.name: getattr(ControllerParams(), f.name)
                                                   for f in fields(ControllerParams)}


def test_cli_launch_refuses_a_substitution_and_writes_nothing(tmp_path, capsys):
    path = good(tmp_path, serial={"encoders": "$(env PORT)"})
    out = tmp_path / "rosstuhl_bringup_y.launch"
    assert profile_cli.main(["launch", path, str(out)]) == 2
    assert "encoder_port" in capsys.readouterr().err and not out.exists()


def test_cli_launch_removes_only_stale_generated_files(tmp_path):
    old, new, other = (tmp_path / "rosstuhl_bringup_old.launch", tmp_path / "rosstuhl_bringup_new.launch",
                       tmp_path / "mine.launch")
    for p in (old, new, other):
        p.write_text("<launch/>")
    os.utime(old, (0, 0))
    os.utime(other, (0, 0))
    profile_cli.remove_stale(str(tmp_path / "rosstuhl_bringup_z.launch"))
    assert not old.exists() and new.exists() and other.exists()


def test_profile_names_are_the_packages_profiles():
    assert profile_cli.profile_path("sim", find) == str(PROFILES / "sim.yaml")
    assert profile_cli.profile_path("/x/y.yaml", find) == "/x/y.yaml"
