"""Encode/decode of every Xeno frame against the byte layouts of docs/xenocan.md (table-driven)."""
import math

import pytest

import xenocan
from xenocan import Frame, Kind

CODEC = xenocan.Codec()


def frame(text):
    ident, data = text.split("#")
    return Frame(int(ident, 16), bytes.fromhex(data))


# (candump frame, kind, expected decoded fields)
DECODE_TABLE = [
    ("081#0000006400030000", Kind.joystick_active, dict(angular=0, linear=0)),
    ("081#9C64006400030000", Kind.joystick_active, dict(angular=-100, linear=100)),
    ("084#0A32", Kind.joystick_redirected, dict(angular=10, linear=50)),
    ("084#F6CE006400030000", Kind.joystick_redirected, dict(angular=-10, linear=-50)),
    ("702#2B00300284000000", Kind.sdo, dict(redirect=True, new_id=0x84)),
    ("702#2B00300281000000", Kind.sdo, dict(redirect=True, new_id=0x81)),
    ("702#4000300200000000", Kind.sdo, dict(redirect=False)),
    ("091#0800000000000000", Kind.gear_button, {}),
    ("092#0000030000000000", Kind.gear_report, dict(gear=3)),
    ("092#000000", Kind.gear_report, dict(gear=0)),
    ("161#0100000000000000", Kind.light_button, {}),
    ("662#0001000000000000", Kind.horn, dict(pressed=True)),
    ("662#0000000000000000", Kind.horn, dict(pressed=False)),
    ("662#0002", Kind.horn, dict(pressed=False)),
    ("7A0#570A1E0100000000", Kind.battery, dict(battery_percent=87, battery_voltage=25.9, charger_attached=True)),
    ("7A0#00000000", Kind.battery, dict(battery_percent=0, battery_voltage=0.0, charger_attached=False)),
    ("7A0#6409C400", Kind.battery, dict(battery_percent=100, battery_voltage=25.0, charger_attached=False)),
    ("0A2#05", Kind.indicators, dict(indicators_raw=5, left_blinker=True, right_blinker=False, hazard=True)),
    ("0A2#0200000000000000", Kind.indicators, dict(left_blinker=False, right_blinker=True, hazard=False)),
    ("000#0103010000000000", Kind.nmt, dict(start=True)),
    ("000#010301", Kind.nmt, dict(start=True)),
    ("000#0203", Kind.nmt, dict(start=False)),
    ("672#0701000000000000", Kind.keep_alive, {}),
    ("671#0000000000000000", Kind.keep_alive, {}),
    # malformed: known ids with short or impossible payloads
    ("081#00", Kind.malformed, {}),
    ("084#", Kind.malformed, {}),
    ("084#8000", Kind.malformed, {}),          # -128: beyond -100..100, never obeyed
    ("081#0065", Kind.malformed, {}),          # 101
    ("702#2B0030", Kind.malformed, {}),
    ("092#0000", Kind.malformed, {}),
    ("092#0000060000000000", Kind.malformed, {}),  # gear 6 > max_gear
    ("662#01", Kind.malformed, {}),
    ("7A0#570A1E", Kind.malformed, {}),
    ("7A0#FF0A1E00", Kind.malformed, {}),      # -1 %
    ("7A0#65000000", Kind.malformed, {}),      # 101 %
    ("7A0#32800000", Kind.malformed, {}),      # negative voltage
    ("0A2#", Kind.malformed, {}),
    ("000#", Kind.malformed, {}),
    # unknown ids
    ("123#00", Kind.unknown, {}),
    ("7FF#0102030405060708", Kind.unknown, {}),
    ("00E#50C01C8F00000000", Kind.unknown, {}),
]


@pytest.mark.parametrize("text,kind,fields", DECODE_TABLE, ids=[t for t, _, _ in DECODE_TABLE])
def test_decode_table(text, kind, fields):
    decoded = CODEC.decode(frame(text))
    assert decoded.kind == kind, decoded.reason
    for name, value in fields.items():
        got = getattr(decoded, name)
        if isinstance(value, float):
            assert got == pytest.approx(value)
        else:
            assert got == value, name
    if kind in (Kind.malformed, Kind.unknown):
        assert decoded.reason


def test_extended_remote_and_error_frames_are_unknown():
    # R-Net's joystick 0x02000100 masks to nothing of ours; an extended 0x081 is not our 0x081.
    for f in (Frame(0x02000100, b"\x00\x00", extended=True), Frame(0x081, bytes(8), extended=True)):
        assert CODEC.decode(f).kind == Kind.unknown
    remote = Frame.from_wire((0x081 | 0x40000000).to_bytes(4, "little") + bytes([2, 0, 0, 0]) + bytes(8))
    assert remote.remote and CODEC.decode(remote).kind == Kind.unknown
    error = Frame.from_wire((0x004 | 0x20000000).to_bytes(4, "little") + bytes([8, 0, 0, 0]) + bytes(8))
    assert error.error and CODEC.decode(error).kind == Kind.unknown


# (encoder call, expected candump frame): the layouts of docs/xenocan.md, byte for byte
ENCODE_TABLE = [
    (lambda c: c.joystick(0x081, 0, 0), "081#0000006400030000"),
    (lambda c: c.joystick(0x081, -100, 100), "081#9C64006400030000"),
    (lambda c: c.joystick(0x084, 250, -250), "084#649C006400030000"),  # clipped
    (lambda c: c.sdo_redirect(0x084), "702#2B00300284000000"),
    (lambda c: c.sdo_redirect(0x081), "702#2B00300281000000"),
    (lambda c: c.gear_button(), "091#0800000000000000"),
    (lambda c: c.gear_report(2), "092#0000020000000000"),
    (lambda c: c.horn(True), "662#0001000000000000"),
    (lambda c: c.horn(False), "662#0000000000000000"),
    (lambda c: c.battery(87, 25.9, True), "7A0#570A1E0100000000"),
    (lambda c: c.battery(100, 25.0, False), "7A0#6409C40000000000"),
    (lambda c: c.indicators(True, False, True), "0A2#0500000000000000"),
    (lambda c: c.nmt_start(), "000#0103010000000000"),
    (lambda c: c.light_button(), "161#0000000000000000"),
]


@pytest.mark.parametrize("encode,text", ENCODE_TABLE, ids=[t for _, t in ENCODE_TABLE])
def test_encode_table(encode, text):
    assert str(encode(CODEC)) == text


@pytest.mark.parametrize("encode,text", ENCODE_TABLE, ids=[t for _, t in ENCODE_TABLE])
def test_encoded_frames_decode_to_their_own_kind(encode, text):
    assert CODEC.decode(encode(CODEC)).kind not in (Kind.malformed, Kind.unknown)


def test_encoders_refuse_what_the_frame_cannot_carry():
    with pytest.raises(ValueError):
        CODEC.battery(101, 25.0, False)
    with pytest.raises(ValueError):
        CODEC.battery(50, -1.0, False)
    with pytest.raises(ValueError):
        CODEC.gear_report(6)
    with pytest.raises(ValueError):
        CODEC.sdo_redirect(0x100)


def test_wire_layout_is_struct_can_frame():
    f = frame("084#0A32006400030000")
    wire = f.to_wire()
    assert len(wire) == 16
    assert wire[:4] == (0x084).to_bytes(4, "little") and wire[4] == 8 and wire[5:8] == bytes(3)
    assert wire[8:] == bytes.fromhex("0A32006400030000")
    assert Frame.from_wire(wire) == f
    ext = Frame(0x02000100, b"\x01\x02", extended=True)
    assert Frame.from_wire(ext.to_wire()) == ext
    assert ext.to_wire()[:4] == (0x02000100 | 0x80000000).to_bytes(4, "little")


@pytest.mark.parametrize("wire", [b"", bytes(15), bytes(17), bytes(72),
                                  (0x081).to_bytes(4, "little") + bytes([9]) + bytes(11),
                                  (0x800).to_bytes(4, "little") + bytes(12)])
def test_from_wire_rejects_what_is_no_can_frame(wire):
    with pytest.raises(ValueError):
        Frame.from_wire(wire)


def test_frame_constructor_checks_ranges():
    with pytest.raises(ValueError):
        Frame(0x800, b"")
    with pytest.raises(ValueError):
        Frame(0x081, bytes(9))
    assert Frame(0x1FFFFFFF, b"", extended=True).can_id == 0x1FFFFFFF


def test_codec_follows_a_profile():
    profile = xenocan.Profile()
    profile.horn_id = 0x663
    profile.horn_byte = 0
    codec = xenocan.Codec(profile)
    assert codec.decode(frame("663#01")).pressed
    assert codec.decode(frame("662#0001000000000000")).kind == Kind.unknown
    assert math.isnan(codec.decode(frame("662#00")).battery_voltage)


def test_enums_are_complete_and_named_alike():
    assert len(xenocan.Kind.__members__) == 13 and "?" not in xenocan.Kind.__members__
    assert len(xenocan.EventKind.__members__) == 16 and "?" not in xenocan.EventKind.__members__
