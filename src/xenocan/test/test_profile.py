"""Chair profile files: defaults = the Xeno's (docs/xenocan.md), overrides, and clear errors for bad files."""
import pytest

import xenocan
from xenocan.profile import ProfileError


def test_shipped_profile_equals_the_defaults():
    assert xenocan.Profile.load(xenocan.default_profile_path()).to_dict() == xenocan.Profile().to_dict()


def test_defaults_are_the_spec():
    p = xenocan.Profile.default()
    assert (p.joystick_active_id, p.joystick_redirected_id, p.sdo_id) == (0x081, 0x084, 0x702)
    assert (p.gear_button_id, p.gear_report_id, p.horn_id, p.battery_id, p.nmt_id) == (0x091, 0x092, 0x662, 0x7A0, 0)
    assert p.autonomous_gear == 2 and p.command_timeout == 0.1 and p.horn_release == 0.51   # the original: 0.2
    assert p.gear_settle == 0.085 and not p.allow_reverse
    assert [str(f) for f in p.keep_alive_frames] == [
        "672#0701000000000000", "671#0001000000000000", "672#0700000000000000", "671#0000000000000000"]


def test_a_file_overrides_some_keys(tmp_path):
    path = tmp_path / "chair.yaml"
    path.write_text("name: other\nautonomous_gear: 3\nhorn_id: 0x663\ncommand_timeout: 0.3\n"
                    "keep_alive_frames: ['675#01']\n")
    p = xenocan.Profile.load(path)
    assert (p.name, p.autonomous_gear, p.horn_id, p.command_timeout) == ("other", 3, 0x663, 0.3)
    assert [str(f) for f in p.keep_alive_frames] == ["675#01"]
    assert p.battery_id == 0x7A0


def test_an_empty_file_is_the_default(tmp_path):
    path = tmp_path / "empty.yaml"
    path.write_text("")
    assert xenocan.Profile.load(path).to_dict() == xenocan.Profile().to_dict()


@pytest.mark.parametrize("text,message", [
    ("horn_idd: 1\n", "unknown profile keys"),
    ("horn_id: -1\n", "horn_id"),
    ("horn_id: true\n", "horn_id"),
    ("horn_id: 0x081\n", "same id"),                # collides with the joystick
    ("horn_id: 0x800\n", "11-bit"),
    ("horn_byte: 8\n", "horn_byte"),
    ("horn_pressed_value: 256\n", "horn_pressed_value"),
    ("command_timeout: fast\n", "command_timeout"),
    ("command_timeout: .nan\n", "command_timeout"),
    ("command_timeout: 0\n", "command_timeout"),
    ("autonomous_gear: 6\n", "autonomous_gear"),
    ("allow_reverse: 1\n", "allow_reverse"),
    ("joystick_tail: [1, 2, 300]\n", "joystick_tail"),
    ("joystick_tail: [0, 0, 0, 0, 0, 0, 0]\n", "joystick_tail"),
    ("keep_alive_frames: ['672:07']\n", "keep_alive_frames"),
    ("keep_alive_frames: ['672#0Z']\n", "keep_alive_frames"),
    ("keep_alive_frames: ['081#00']\n", "keep_alive"),
    ("- a list\n", "mapping"),
    ("horn_id: [\n", "not valid YAML"),
    ("horn_id: " + "[" * 50000 + "]" * 50000 + "\n", "nested more than 100 deep"),   # refused before PyYAML
])
def test_bad_files_raise_naming_the_key(tmp_path, text, message):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(ProfileError, match=message) as info:
        xenocan.Profile.load(path)
    assert str(path) in str(info.value)


def test_a_missing_file_is_one_line_naming_it(tmp_path):
    with pytest.raises(ProfileError, match=r"absent.yaml: cannot read \(No such file"):
        xenocan.Profile.load(tmp_path / "absent.yaml")
