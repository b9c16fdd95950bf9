"""Unit tests of the GPS + IMU line parser (rosstuhl_base.gps_imu) on real NMEA captures and bad input."""
import math
from pathlib import Path

import pytest

from rosstuhl_base.gps_imu import (GpsFix, ImuProfile, ImuSample, LineParser, ImuProfileError, STANDARD_GRAVITY,
                                   default_profile_path, imu_line, nmea_degrees, nmea_sentence)

DATA = Path(__file__).resolve().parent / "data" / "nmea"
DATASHEET_GGA = b"$GPGGA,064951.000,2307.1256,N,12016.4438,E,1,8,0.95,39.9,M,17.8,M,,*65\r\n"


def test_mtk3339_capture_gives_one_fix_from_gga():
    parser = LineParser()
    out = parser.feed((DATA / "mtk3339.nmea").read_bytes())
    assert len(out) == 1
    fix = out[0]
    assert isinstance(fix, GpsFix) and fix.sentence == "GGA"
    assert fix.latitude == pytest.approx(23 + 7.1256 / 60, abs=1e-9)
    assert fix.longitude == pytest.approx(120 + 16.4438 / 60, abs=1e-9)
    assert fix.altitude == pytest.approx(39.9 + 17.8)          # MSL + geoid separation = ellipsoid
    assert (fix.quality, fix.satellites, fix.hdop) == (1, 8, 0.95)
    assert fix.horizontal_sigma == pytest.approx(0.95 * 1.8)
    assert fix.vertical_sigma == pytest.approx(2 * 0.95 * 1.8)
    c = parser.counters
    # GSA, 3 x GSV, VTG are valid but unused; RMC is skipped once GGA is known; the last GGA has no fix.
    assert (c.fixes, c.nmea_other, c.no_fix, c.bad_checksums, c.malformed, c.garbage_bytes) == (1, 5, 1, 0, 0, 0)


def test_reference_capture_southern_and_western_hemispheres():
    parser = LineParser()
    [fix] = parser.feed((DATA / "nmea0183_reference.nmea").read_bytes())
    assert fix.latitude == pytest.approx(48 + 7.038 / 60) and fix.longitude == pytest.approx(11 + 31.0 / 60)
    south = nmea_sentence("GPGGA", ["123519", "4807.038", "S", "01131.000", "W", "2", "08", "0.9",
                                    "545.4", "M", "46.9", "M", "", ""])
    [fix] = parser.feed(south)
    assert fix.latitude < 0 and fix.longitude < 0 and fix.quality == 2


def test_rmc_gives_fixes_when_the_receiver_sends_no_gga():
    parser = LineParser()
    rmc = [line for line in (DATA / "mtk3339.nmea").read_bytes().splitlines(True) if b"RMC" in line][0]
    [fix] = parser.feed(rmc)
    assert fix.sentence == "RMC" and math.isnan(fix.hdop) and math.isnan(fix.altitude)
    assert math.isnan(fix.horizontal_sigma)
    void = nmea_sentence("GPRMC", ["064952.000", "V", "", "", "", "", "", "", "260406", "", "", "N"])
    assert parser.feed(void) == [] and parser.counters.no_fix == 1


def test_the_datasheets_misprinted_checksum_is_rejected():
    parser = LineParser()
    assert parser.feed(DATASHEET_GGA) == []
    assert parser.counters.bad_checksums == 1
    assert parser.feed(DATASHEET_GGA.replace(b"*65", b"")) == []    # no checksum at all: not trusted
    assert parser.counters.bad_checksums == 2


def test_imu_lines_in_profile_units():
    deg = LineParser(ImuProfile(angle_unit="deg", accel_unit="g"))
    [s] = deg.feed(b"!20,1.5,-2.0,90.0,0.01,-0.02,1.0\n")
    assert isinstance(s, ImuSample) and s.dt == pytest.approx(0.02)
    assert s.angles == pytest.approx((math.radians(1.5), math.radians(-2.0), math.pi / 2))
    assert s.accel == pytest.approx((0.01 * STANDARD_GRAVITY, -0.02 * STANDARD_GRAVITY, STANDARD_GRAVITY))
    raw = LineParser(ImuProfile(angle_unit="rad", accel_unit="lsb_2g"))
    [s] = raw.feed(b"!20,0.1,0,0,0,0,16384\n")
    assert s.angles[0] == pytest.approx(0.1) and s.accel[2] == pytest.approx(STANDARD_GRAVITY)


@pytest.mark.parametrize("profile", [ImuProfile(), ImuProfile(angle_unit="rad", accel_unit="m/s2")])
def test_imu_line_round_trip(profile):
    line = imu_line(0.02, (0.01, -0.02, 1.5), (0.3, -0.1, 9.8), profile)
    [s] = LineParser(profile).feed(line)
    assert s.dt == pytest.approx(0.02)
    assert s.angles == pytest.approx((0.01, -0.02, 1.5), abs=1e-4)
    assert s.accel == pytest.approx((0.3, -0.1, 9.8), abs=1e-3)


def test_partial_lines_garbage_and_split_reads():
    parser = LineParser()
    good = (DATA / "nmea0183_reference.nmea").read_bytes().splitlines(True)[0]
    # Joined mid-line, noise between lines, a sentence cut by the next one, an IMU line cut short.
    stream = (b"8,M,,*47\r\n" + b"\x00\xff\x13garbage\r\n" + good[:30] + good + b"!20,1,2" + b"!20,0,0,0,0,0,1\n"
              + b"!20,1,2,3\n" + b"!x,1,2,3,4,5,6\n" + b"$GP\xff\xfeGGA\r\n" + b"\n\n\r\r")
    out = []
    for i in range(0, len(stream), 7):      # arrives in small pieces
        out += parser.feed(stream[i:i + 7])
    assert [type(r).__name__ for r in out] == ["GpsFix", "ImuSample"]
    c = parser.counters
    assert c.partial == 2 and c.malformed == 3 and c.fixes == 1 and c.imu_samples == 1
    assert c.garbage_bytes == len(b"8,M,,*47") + len(b"\x00\xff\x13garbage") + 30 + len(b"!20,1,2")
    assert c.bytes == len(stream)


def test_a_megabyte_line_is_dropped_with_bounded_memory():
    parser = LineParser()
    good = (DATA / "nmea0183_reference.nmea").read_bytes().splitlines(True)[0]
    big = b"$GPGGA," + b"1" * (1 << 20)
    for i in range(0, len(big), 65536):
        assert parser.feed(big[i:i + 65536]) == []
        assert len(parser.line) <= parser.max_line
    assert parser.feed(b"\r\n" + good) and parser.counters.overlong == 1
    assert parser.counters.garbage_bytes == len(big)
    # Also when the flood has no line start at all.
    assert parser.feed(b"7" * (1 << 20)) == [] and len(parser.line) == 0


def test_random_bytes_never_raise():
    import random
    rng = random.Random(7)
    parser = LineParser()
    alphabet = b"$!,*.\r\n0123456789ABCDEFGPNSEW-"
    for _ in range(300):
        parser.feed(bytes(rng.choice(alphabet) for _ in range(rng.randint(0, 120))))
    assert parser.counters.bytes > 0


def test_nmea_degrees_and_sentences_are_what_the_parser_reads():
    lat, ns = nmea_degrees(-33.8567844, "N", "S", 2)
    lon, ew = nmea_degrees(151.2152967, "E", "W", 3)
    line = nmea_sentence("GPGGA", ["010203.00", lat, ns, lon, ew, "1", "9", "1.0", "10.0", "M", "20.0", "M", "", ""])
    [fix] = LineParser().feed(line)
    assert fix.latitude == pytest.approx(-33.8567844, abs=1e-7)
    assert fix.longitude == pytest.approx(151.2152967, abs=1e-7)
    assert nmea_degrees(10.99999999999, "N", "S", 2)[0] == "1100.00000"


def test_profiles(tmp_path):
    assert ImuProfile.load(default_profile_path()) == ImuProfile()
    bad = tmp_path / "bad.yaml"
    bad.write_text("angle_unit: gradians\n")
    with pytest.raises(ImuProfileError, match=r"bad.yaml: angle_unit must be one of deg, rad"):
        ImuProfile.load(bad)
    bad.write_text("angel_unit: deg\n")
    with pytest.raises(ImuProfileError, match="unknown key 'angel_unit'"):
        ImuProfile.load(bad)
    bad.write_text("gps_accuracy: -1\n")
    with pytest.raises(ImuProfileError, match="gps_accuracy must be a positive number"):
        ImuProfile.load(bad)
    with pytest.raises(ImuProfileError, match="cannot read"):
        ImuProfile.load(tmp_path / "missing.yaml")
