"""Unit tests of the GPS + IMU line parser (rosstuhl_base.gps_imu) on real NMEA captures and bad input."""
import math
from pathlib import Path

import pynmea2
import pytest

from rosstuhl_base.fix_gate import EARTH_RADIUS, FixGate, FixGateError, FixGateParams, distance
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
    bad.write_text("angle_unit: " + "[" * 50000 + "]" * 50000)     # PyYAML took seconds before its RecursionError
    with pytest.raises(ImuProfileError, match="bad.yaml: not YAML: lists or mappings nested more than 100 deep"):
        ImuProfile.load(bad)


# --- fields out of spec -------------------------------------------------------------------------
GGA_FIELDS = ["064951.000", "2307.1256", "N", "12016.4438", "E", "1", "8", "0.95", "39.9", "M", "17.8", "M", "", ""]
GGA_NAMES = ["time", "lat", "ns", "lon", "ew", "quality", "satellites", "hdop", "altitude", "altitude_unit",
             "geoid", "geoid_unit", "age", "station"]


def gga(**changes):
    fields = list(GGA_FIELDS)
    for name, value in changes.items():
        fields[GGA_NAMES.index(name)] = value
    return nmea_sentence("GPGGA", fields)


OUT_OF_SPEC_GGA = [
    dict(lat="2360.0000"), dict(lat="2399.9999"), dict(lon="12060.5000"),       # minutes >= 60
    dict(lat="9100.0000"), dict(lat="9000.0001"), dict(lon="18000.5000"), dict(lon="99916.4438"),  # degrees
    dict(lat="230.71256"), dict(lat="02307.1256"), dict(lon="2016.4438"), dict(lat="2307.12e6"),   # not ddmm.mmmm
    dict(lat="-2307.1256"), dict(lat="23O7.1256"),
    dict(ns="X"), dict(ns="n"), dict(ns=""), dict(ew="X"), dict(ew="N"), dict(ns="E"),          # hemispheres
    dict(altitude="inf"), dict(altitude="nan"), dict(altitude="1e5"), dict(altitude="99999.9"),  # altitude
    dict(altitude="-1500.0"), dict(altitude_unit="F"), dict(geoid="500.0"), dict(geoid="-inf"),
    dict(hdop="0"), dict(hdop="0.00"), dict(hdop="-1.0"), dict(hdop="100.5"), dict(hdop="NaN"),   # HDOP
    dict(quality="9"), dict(quality="A"), dict(satellites="100"), dict(satellites="-1"),
    dict(time="250000.000"), dict(time="066051.000"), dict(time="064961.000"), dict(time="0649.51"),
    dict(age="-3.0"), dict(station="2048"),
]


@pytest.mark.parametrize("changes", OUT_OF_SPEC_GGA, ids=lambda c: "-".join(f"{k}={v}" for k, v in c.items()))
def test_a_checksum_valid_gga_with_a_field_out_of_spec_is_dropped_and_counted(changes):
    parser = LineParser()
    assert parser.feed(gga(**changes)) == []
    c = parser.counters
    assert (c.fix_out_of_range, c.fixes, c.bad_checksums) == (1, 0, 0), parser.fault
    assert parser.fault
    # The same parser takes the sentence as the receiver sent it.
    [fix] = parser.feed(gga())
    assert fix.latitude == pytest.approx(23 + 7.1256 / 60)


@pytest.mark.parametrize("changes", [dict(lat="9000.0000", ns="S"), dict(lat="0000.0000", lon="18000.0000"),
                                     dict(lat="2359.9999"), dict(hdop="99.99"), dict(hdop="0.5"),
                                     dict(altitude="-430.5", geoid="-106.0"), dict(altitude="8848.0"),
                                     dict(altitude="", altitude_unit="", geoid="", geoid_unit=""),
                                     dict(hdop=""), dict(satellites="", time=""), dict(time="235960.000"),
                                     dict(quality="2", age="3.2", station="0123")])
def test_edges_of_the_spec_are_fixes(changes):
    parser = LineParser()
    [fix] = parser.feed(gga(**changes))
    assert parser.counters.fix_out_of_range == 0
    assert math.isfinite(fix.latitude) and abs(fix.latitude) <= 90 and abs(fix.longitude) <= 180


def rmc(**changes):
    names = ["time", "status", "lat", "ns", "lon", "ew", "speed", "course", "date", "variation", "variation_ew",
             "mode"]
    fields = ["064951.000", "A", "2307.1256", "N", "12016.4438", "E", "0.03", "165.48", "260406", "3.05", "W", "A"]
    for name, value in changes.items():
        fields[names.index(name)] = value
    return nmea_sentence("GPRMC", fields)


@pytest.mark.parametrize("changes", [dict(status="X"), dict(lat="2307.1256", ns="Q"), dict(lon="12099.0000"),
                                     dict(speed="-1.0"), dict(course="361.0"), dict(date="320406"),
                                     dict(date="261306"), dict(variation="3.05", variation_ew="N"),
                                     dict(time="246000.000")])
def test_rmc_fields_out_of_spec(changes):
    parser = LineParser()
    assert parser.feed(rmc(**changes)) == [] and parser.counters.fix_out_of_range == 1
    assert len(parser.feed(rmc(course="360.00"))) == 1         # a course that rounds up to 360


# --- IMU samples beyond the sensor ---------------------------------------------------------------
@pytest.mark.parametrize("line", [b"!20,0,0,0,0,0,1e308", b"!20,0,0,0,1e30,0,1", b"!20,0,0,0,0,2.01,1",
                                  b"!20,0,0,0,-2.5,0,1", b"!20,400,0,0,0,0,1", b"!20,0,0,-361,0,0,1"])
def test_imu_samples_beyond_the_sensors_range_are_dropped(line):
    parser = LineParser()
    assert parser.feed(line + b"\r\n") == []
    assert (parser.counters.imu_out_of_range, parser.counters.imu_samples) == (1, 0), parser.fault
    # 2 g is the MPU-6050's full scale: a saturated axis is still a sample.
    assert len(parser.feed(b"!20,0,0,0,2.0,-2.0,1\r\n")) == 1


def test_imu_angles_faster_than_the_gyro_are_dropped():
    profile = ImuProfile()            # 250 deg/s + 5 deg: 10 deg in 20 ms
    parser = LineParser(profile)
    angles = [0.0, 9.0, 18.0, 60.0, 27.0, 36.0, 179.0, -178.0, -170.0]    # 60: a glitch; 179 -> -178 wraps
    out = parser.feed(b"".join(b"!20,0,0,%.1f,0,0,1\r\n" % a for a in angles))
    assert [round(math.degrees(s.angles[2])) for s in out] == [0, 9, 18, 36, -178, -170]
    # The glitch and the sample after it (its jump back) are dropped; 36 -> 179 is a jump too.
    assert parser.counters.imu_out_of_range == 3
    # The tolerance scales with dt: 60 deg in 250 ms is within 250 deg/s.
    assert len(LineParser(profile).feed(b"!20,0,0,0,0,0,1\r\n!250,0,0,60,0,0,1\r\n")) == 2
    with pytest.raises(ImuProfileError, match="gyro_range must be a positive number"):
        ImuProfile(gyro_range=0)


# --- fixes farther than the chair could have driven -----------------------------------------------
def fix_at(north_m, east_m=0.0, hdop="1.00", base=(52.0, 13.0)):
    """A GGA sentence ``north_m``, ``east_m`` [m] from ``base``."""
    lat = base[0] + math.degrees(north_m / EARTH_RADIUS)
    lon = base[1] + math.degrees(east_m / (EARTH_RADIUS * math.cos(math.radians(base[0]))))
    lat_text, ns = nmea_degrees(lat, "N", "S", 2)
    lon_text, ew = nmea_degrees(lon, "E", "W", 3)
    return nmea_sentence("GPGGA", ["120000.000", lat_text, ns, lon_text, ew, "1", "08", hdop, "50.0", "M", "39.0",
                                   "M", "", ""])


def gated(lines_at):
    """The fixes of [(sentence, arrival time)] the gate passes, and the gate."""
    parser, gate = LineParser(), FixGate()
    out = [fix for line, now in lines_at for fix in parser.feed(line) if gate.accept(fix, now)]
    return out, gate


def test_the_gate_passes_what_the_chair_can_drive_and_drops_the_rest():
    # HDOP 1: sigma 1.8 m each, bound 2.78 m/s x dt + 6 x 2.55 m = 18.05 m after 1 s.
    out, gate = gated([(fix_at(0), 0.0), (fix_at(17.5), 1.0), (fix_at(50.0), 2.0), (fix_at(19.0), 3.0),
                       (fix_at(60.0), 13.0)])
    assert [round(Datum_north(f)) for f in out] == [0, 17, 19, 60]       # 50 m in 1 s is dropped
    assert (gate.counters.accepted, gate.counters.jumps, gate.counters.reanchors) == (4, 1, 0)
    assert gate.bound(out[0], 0.0, out[1], 1.0) == pytest.approx(2.78 + 6 * math.hypot(1.8, 1.8))
    # A poor HDOP widens the allowance, as it widens the published covariance.
    out, gate = gated([(fix_at(0), 0.0), (fix_at(40.0, hdop="4.00"), 1.0)])
    assert len(out) == 2


def Datum_north(fix, base=52.0):
    return math.radians(fix.latitude - base) * EARTH_RADIUS


def test_a_wrong_first_fix_is_replaced_when_the_fixes_after_it_agree():
    wrong = fix_at(0.0, base=(53.0, 13.0))                      # 111 km north of the chair
    lines = [(wrong, 0.0)] + [(fix_at(float(k)), float(k)) for k in range(1, 6)]
    out, gate = gated(lines)
    # The first is trusted as it comes; three agreeing fixes after it move the reference.
    assert [round(Datum_north(f)) for f in out][1:] == [3, 4, 5]
    assert (gate.counters.jumps, gate.counters.reanchors) == (2, 1)
    # Scattered corrupted fixes never agree: each is dropped, the chair's own pass.
    lines = [(fix_at(0.0), 0.0), (fix_at(0.0, base=(53.0, 13.0)), 1.0), (fix_at(1.0), 2.0),
             (fix_at(0.0, base=(52.0, 14.0)), 3.0), (fix_at(0.0, base=(51.0, 13.0)), 4.0),
             (fix_at(0.0, base=(52.5, 13.0)), 5.0), (fix_at(2.0), 6.0)]
    out, gate = gated(lines)
    assert [round(Datum_north(f)) for f in out] == [0, 1, 2]
    assert (gate.counters.jumps, gate.counters.reanchors) == (4, 0)
    with pytest.raises(FixGateError, match="~max_speed must be a number > 0"):
        FixGate(FixGateParams(max_speed=0.0))
    with pytest.raises(FixGateError, match="~reanchor_fixes must be an integer >= 2"):
        FixGate(FixGateParams(reanchor_fixes=1))


def adjacent_swaps(line):
    """Every sentence made by swapping two neighbouring, different characters between ``$`` and ``*``."""
    text = line.decode("ascii").strip()
    start, star = 1, text.index("*")
    for i in range(start, star - 1):
        if text[i] != text[i + 1]:
            yield text[:i] + text[i + 1] + text[i] + text[i + 2:] + "\r\n"


def test_swapped_characters_of_real_sentences_never_publish_a_fix_off_by_more_than_the_chair_can_drive():
    """Swapping two characters keeps NMEA's XOR checksum: each real fix sentence, then each of its
    swap variants 1 s later; a published variant lies within the speed bound of the real fix."""
    sentences = [line for name in ("mtk3339.nmea", "nmea0183_reference.nmea")
                 for line in (DATA / name).read_bytes().splitlines(True) if line[3:6] in (b"GGA", b"RMC")]
    params = FixGateParams()
    variants = published = 0
    worst = 0.0
    for line in sentences:
        [real] = LineParser().feed(line) or [None]
        if real is None:
            continue                                           # the no-fix GGA
        sigma = real.horizontal_sigma if math.isfinite(real.horizontal_sigma) else params.unknown_sigma
        bound = params.max_speed * 1.0 + params.error_sigmas * math.hypot(sigma, sigma)
        for variant in adjacent_swaps(line):
            body, checksum = variant[1:].strip().split("*")
            assert int(checksum, 16) == pynmea2.NMEASentence.checksum(body)      # the checksum still holds
            variants += 1
            parser, gate = LineParser(), FixGate()
            assert gate.accept(parser.feed(line)[0], 0.0)
            for fix in parser.feed(variant.encode("ascii")):
                if gate.accept(fix, 1.0):
                    published += 1
                    off = distance(real, fix)
                    worst = max(worst, off)
                    assert off <= bound, f"{variant.strip()}: {off:.0f} m off (bound {bound:.1f} m)"
    print(f"{variants} checksum-valid swap variants of {len(sentences)} real sentences: {published} published, "
          f"at most {worst:.2f} m off")
    assert variants > 200 and published > 0
