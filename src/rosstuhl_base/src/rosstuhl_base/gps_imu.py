"""The GPS + IMU serial line of the real chair, parsed (the core of the ``gps_imu`` node).

An Arduino Nano with an Adafruit GPS Breakout v3 and an MPU-6050 sends, on
one USB serial port at 115200 baud, two kinds of lines ending in ``\\n``
(``\\r\\n`` as well):

* NMEA 0183 sentences from the GPS, starting with ``$`` (``$GPGGA,...*hh``);
  parsed with pynmea2 (Debian's python3-nmea2), checksums checked.  GGA
  gives a :class:`GpsFix` (position, fix quality, satellites, HDOP); RMC
  only when the receiver sends no GGA at all (then without HDOP or
  altitude).  Other sentence types (GSA, GSV, VTG, ...) are counted and
  skipped.
* IMU samples, ``!dt_ms,angle_x,angle_y,angle_z,accel_x,accel_y,accel_z``:
  the milliseconds since the previous sample, three angles and three
  accelerations in the Arduino's units, which no document states: an
  :class:`ImuProfile` says what they are (degrees or radians; g, m/s^2 or
  raw MPU-6050 counts at +-2 g) and :class:`ImuSample` is always SI
  (radians, m/s^2).

Checksum-valid is not valid: the XOR checksum survives any swap of two
characters, so every field of a GGA or RMC is checked against its spec
before a fix comes out (``ddmm.mmmm`` with minutes < 60, degrees within
90 / 180, hemispheres N/S/E/W only, a time of day, fix quality 0-8, HDOP
> 0, a finite altitude within ``ALTITUDE_RANGE``, ...), and IMU samples
against the sensor's range (:class:`ImuProfile`: accelerations within
``accel_range``, angles within one turn, and angles that change no faster
than ``gyro_range`` allows since the previous sample).  What fails is
dropped and counted (``fix_out_of_range``, ``imu_out_of_range``).  A fix
that is in spec but farther than the chair could have driven is the
business of :class:`rosstuhl_base.fix_gate.FixGate`.

The line can start mid-sentence, carry noise, lose bytes or never end:
:class:`LineParser` counts every such case in :class:`LineCounters` and
never raises for what arrives on the wire.  A line longer than
``max_line`` bytes is dropped as it streams in (the buffer never holds
more than ``max_line`` bytes, also for a megabyte without a newline); a
``$`` or ``!`` inside a line (both are reserved characters in NMEA and do
not occur in IMU numbers) means the previous line was cut: it is counted
as partial and the new one starts there.  No clock: the node stamps what
comes out with the arrival time.
"""
import math
import os
import re
from dataclasses import dataclass
from typing import List, Optional, Union

import pynmea2
import yaml

from rosstuhl_base.errors import RosstuhlBaseError
from rosstuhl_base.fix_gate import FixGateParams
from rosstuhl_base.node_params import check_range, check_text
from xenocan.profile import safe_load_bounded

#: NMEA 0183 allows 82 characters; the IMU lines are shorter.  Room for receivers that bend the rule.
MAX_LINE = 256

#: rad per unit of the Arduino's angle fields
ANGLE_UNITS = {"deg": math.pi / 180.0, "rad": 1.0}
STANDARD_GRAVITY = 9.80665
#: m/s^2 per unit of the Arduino's acceleration fields (lsb_2g: raw MPU-6050 counts, +-2 g range)
ACCEL_UNITS = {"g": STANDARD_GRAVITY, "m/s2": 1.0, "lsb_2g": STANDARD_GRAVITY / 16384.0}
#: [m] the GGA altitude above mean sea level a chair can be at (the Dead Sea shore is at -430 m)
ALTITUDE_RANGE = (-1000.0, 9000.0)
#: [m] the geoid's height above the WGS 84 ellipsoid lies within -106 m and +85 m on Earth
GEOID_SEPARATION_LIMIT = 150.0
#: NMEA 0183 prints HDOP with two decimals; 99.99 is the worst it can say
HDOP_LIMIT = 99.99

_TIME = re.compile(r"(\d\d)(\d\d)(\d\d)(\.\d+)?")
_DATE = re.compile(r"(\d\d)(\d\d)(\d\d)")
_LATITUDE = re.compile(r"(\d{2})(\d{2}(?:\.\d+)?)")       # ddmm.mmmm
_LONGITUDE = re.compile(r"(\d{3})(\d{2}(?:\.\d+)?)")      # dddmm.mmmm
_DECIMAL = re.compile(r"-?\d+(?:\.\d*)?")                 # no exponent, inf or nan


class ImuProfileError(RosstuhlBaseError, ValueError):
    """A gps_imu profile that cannot be used (names the file and the key)."""


@dataclass
class ImuProfile:
    """What the Arduino's IMU line means, and the receiver's accuracy.

    ``angle_unit``: ``deg`` | ``rad``; ``accel_unit``: ``g`` | ``m/s2`` |
    ``lsb_2g``; ``gps_accuracy``: the receiver's horizontal standard
    deviation per axis at HDOP 1 [m] (the Adafruit v3 states 1.8 m), the
    vertical one is ``vertical_factor`` times that; the ``*_variance``
    values go on the diagonal of the Imu message's covariances.  The
    MPU-6050's full scales (its power-on ranges by default): ``accel_range``
    [g] per axis (2, 4, 8 or 16; ``lsb_2g`` counts cannot exceed 2),
    ``gyro_range`` [deg/s] (250, 500, 1000 or 2000): the angles may change
    by at most that rate times the sample's dt plus
    ``angle_step_tolerance`` [deg] (the accelerometer's part in the
    sketch's angle filter, and noise).
    """

    angle_unit: str = "deg"
    accel_unit: str = "g"
    gps_accuracy: float = 1.8
    vertical_factor: float = 2.0
    orientation_variance: float = 0.0012    # (2 deg)^2 [rad^2]; yaw drifts: no magnetometer
    accel_variance: float = 0.0016          # (0.04 m/s^2)^2
    accel_range: float = 2.0                # [g] the MPU-6050's +-2 g (AFS_SEL 0)
    gyro_range: float = 250.0               # [deg/s] the MPU-6050's +-250 deg/s (FS_SEL 0)
    angle_step_tolerance: float = 5.0       # [deg]

    def __post_init__(self):
        if not isinstance(self.angle_unit, str) or self.angle_unit not in ANGLE_UNITS:
            raise ImuProfileError(f"angle_unit must be one of {', '.join(ANGLE_UNITS)}, "
                                  f"got {repr(self.angle_unit)[:200]}")
        if not isinstance(self.accel_unit, str) or self.accel_unit not in ACCEL_UNITS:
            raise ImuProfileError(f"accel_unit must be one of {', '.join(ACCEL_UNITS)}, "
                                  f"got {repr(self.accel_unit)[:200]}")
        for name in ("gps_accuracy", "vertical_factor", "orientation_variance", "accel_variance", "accel_range",
                     "gyro_range", "angle_step_tolerance"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not value > 0 \
                    or not math.isfinite(value):
                raise ImuProfileError(f"{name} must be a positive number, got {repr(value)[:200]}")

    @property
    def accel_limit(self):
        """[m/s^2] the largest acceleration per axis the sensor can report."""
        return self.accel_range * STANDARD_GRAVITY

    @property
    def angle_scale(self):
        return ANGLE_UNITS[self.angle_unit]

    @property
    def accel_scale(self):
        return ACCEL_UNITS[self.accel_unit]

    @classmethod
    def from_dict(cls, values, source="profile"):
        if not isinstance(values, dict):
            raise ImuProfileError(f"{source}: a gps_imu profile is a mapping, got {type(values).__name__}")
        known = set(cls.__dataclass_fields__)
        unknown = sorted(set(values) - known)
        if unknown:
            raise ImuProfileError(f"{source}: unknown key {unknown[0]!r} (known: {', '.join(sorted(known))})")
        try:
            return cls(**values)
        except ImuProfileError as exc:
            raise ImuProfileError(f"{source}: {exc}") from None

    @classmethod
    def load(cls, path):
        """The profile in YAML file ``path``; ImuProfileError naming the file and key when it is wrong."""
        try:
            if os.path.exists(path) and not os.path.isfile(path):   # a FIFO would block the open, a device never end
                raise ImuProfileError(f"{path}: cannot read: not a regular file")
            with open(path, "rb") as f:
                text = f.read(1 << 20)
            if len(text) >= 1 << 20:
                raise ImuProfileError(f"{path}: 1 MB or more: not a gps_imu profile")
            values = safe_load_bounded(text.decode("utf-8"))
        except OSError as exc:
            raise ImuProfileError(f"{path}: cannot read: {exc.strerror}") from None
        except (yaml.YAMLError, RecursionError, UnicodeDecodeError) as exc:
            raise ImuProfileError(f"{path}: not YAML: {' '.join(str(exc).split())[:200]}") from None
        return cls.from_dict(values or {}, source=path)


def default_profile_path():
    """The shipped profile of the real chair's Arduino (equal to ``ImuProfile()``)."""
    source = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "config", "gps_imu.yaml")
    if os.path.isfile(source):
        return os.path.normpath(source)
    import rospkg  # an installed workspace: config/ is in the package's share folder

    return os.path.join(rospkg.RosPack().get_path("rosstuhl_base"), "config", "gps_imu.yaml")


@dataclass
class GpsFix:
    """One position fix from a GGA (or RMC-only) sentence.

    ``latitude``/``longitude`` in degrees (+ = north/east), ``altitude`` in
    metres above the WGS 84 ellipsoid (GGA's height above mean sea level
    plus its geoid separation; NaN from RMC), ``quality`` the GGA fix
    quality (1 GPS, 2 DGPS/SBAS, 4/5 RTK, ...), ``hdop`` NaN when unknown.
    ``horizontal_sigma``/``vertical_sigma`` [m] are the standard deviations
    the profile gives for that HDOP (NaN when unknown).
    """

    latitude: float
    longitude: float
    altitude: float
    quality: int
    satellites: int
    hdop: float
    horizontal_sigma: float
    vertical_sigma: float
    sentence: str        # "GGA" or "RMC"


@dataclass
class ImuSample:
    """One IMU line in SI units: angles [rad] (roll x, pitch y, yaw z), accelerations [m/s^2]."""

    dt: float                    # [s] since the Arduino's previous sample
    angles: tuple                # (x, y, z) [rad]
    accel: tuple                 # (x, y, z) [m/s^2]


@dataclass
class LineCounters:
    """What the parser saw since it started (never reset)."""

    bytes: int = 0
    fixes: int = 0               # GpsFix produced (before the FixGate)
    no_fix: int = 0              # GGA/RMC sentences that said "no fix"
    imu_samples: int = 0         # ImuSample produced
    nmea_other: int = 0          # valid NMEA sentences of types not used (GSA, GSV, VTG, ...)
    bad_checksums: int = 0       # NMEA lines whose checksum does not match
    malformed: int = 0           # lines starting with $ or ! that do not parse
    fix_out_of_range: int = 0    # checksum-valid GGA/RMC with a field out of spec: dropped
    imu_out_of_range: int = 0    # IMU lines beyond the sensor's range or rate: dropped
    partial: int = 0             # lines cut short by the start of the next one
    overlong: int = 0            # lines longer than max_line: dropped
    garbage_bytes: int = 0       # bytes outside any line (noise, a stream joined mid-line) or in dropped lines


Reading = Union[GpsFix, ImuSample]


class LineParser:
    """Cut the byte stream into lines and parse them; see the module docstring."""

    def __init__(self, profile: Optional[ImuProfile] = None, max_line: int = MAX_LINE):
        self.profile = profile or ImuProfile()
        self.max_line = max_line
        self.counters = LineCounters()
        self.line = bytearray()      # the line being assembled (starts with $ or !)
        self.dropping = False        # inside an overlong line: discard until its end
        self.seen_gga = False
        self.last_hdop = math.nan
        self.last_angles = None      # [rad] of the previous IMU line in range, for the rate check
        self.fault = None            # why the last line was dropped as out of spec

    # --- bytes -> lines ------------------------------------------------------------------
    def feed(self, data: bytes) -> List[Reading]:
        """Append ``data``; return the readings of every line it completed."""
        c = self.counters
        c.bytes += len(data)
        out = []
        start = 0
        n = len(data)
        while start < n:
            # The next byte that ends or starts a line.
            cut = _next_special(data, start)
            chunk = data[start:cut]
            if self.dropping:
                c.garbage_bytes += len(chunk)
            elif self.line:
                if len(self.line) + len(chunk) > self.max_line:
                    c.garbage_bytes += len(self.line) + len(chunk)
                    c.overlong += 1
                    self.line.clear()
                    self.dropping = True
                else:
                    self.line += chunk
            else:
                c.garbage_bytes += len(chunk)
            if cut >= n:
                break
            byte = data[cut]
            if byte in b"\r\n":
                self.dropping = False
                if self.line:
                    reading = self._parse_line(bytes(self.line))
                    self.line.clear()
                    if reading is not None:
                        out.append(reading)
            else:  # $ or !: a new line starts here
                if self.line:
                    c.partial += 1
                    c.garbage_bytes += len(self.line)
                    self.line.clear()
                self.dropping = False
                self.line.append(byte)
            start = cut + 1
        return out

    # --- lines -> readings ---------------------------------------------------------------
    def _parse_line(self, line: bytes) -> Optional[Reading]:
        c = self.counters
        try:
            text = line.decode("ascii")
        except UnicodeDecodeError:
            c.malformed += 1
            return None
        if text[0] == "!":
            return self._parse_imu(text)
        return self._parse_nmea(text)

    def _parse_imu(self, text: str) -> Optional[ImuSample]:
        c = self.counters
        fields = text[1:].split(",")
        try:
            if len(fields) != 7:
                raise ValueError
            values = [float(f) for f in fields]
        except ValueError:
            c.malformed += 1
            return None
        if not all(math.isfinite(v) for v in values) or values[0] < 0:
            c.malformed += 1
            return None
        a, g = self.profile.angle_scale, self.profile.accel_scale
        sample = ImuSample(dt=values[0] / 1000.0, angles=tuple(v * a for v in values[1:4]),
                           accel=tuple(v * g for v in values[4:7]))
        self.fault = self._imu_fault(sample)
        previous, self.last_angles = self.last_angles, sample.angles if self.fault is None else None
        if self.fault is None and previous is not None:
            self.fault = self._rate_fault(sample, previous)
        if self.fault is not None:
            c.imu_out_of_range += 1
            return None
        c.imu_samples += 1
        return sample

    def _imu_fault(self, sample):
        limit = self.profile.accel_limit
        if not all(math.isfinite(v) and abs(v) <= limit for v in sample.accel):
            return f"acceleration {sample.accel} beyond the sensor's +-{limit:.2f} m/s^2"
        if not all(abs(v) <= 2 * math.pi + 1e-3 for v in sample.angles):
            return f"angles {sample.angles} beyond one turn"
        return None

    def _rate_fault(self, sample, previous):
        """The angles moved faster than the gyro can measure since the previous sample (which stays the reference
        only while in range: a glitch drops itself and the sample after it, then the rate check holds again)."""
        p = self.profile
        step = math.radians(p.gyro_range * sample.dt + p.angle_step_tolerance)
        for now, before in zip(sample.angles, previous):
            if abs(math.remainder(now - before, 2 * math.pi)) > step:
                return f"angles {sample.angles} moved more than {math.degrees(step):.1f} deg in {sample.dt:.3f} s"
        return None

    def _parse_nmea(self, text: str) -> Optional[GpsFix]:
        c = self.counters
        try:
            msg = pynmea2.parse(text, check=True)
        except pynmea2.ChecksumError:
            c.bad_checksums += 1
            return None
        except (pynmea2.ParseError, ValueError, AttributeError, TypeError):
            c.malformed += 1
            return None
        try:
            if isinstance(msg, pynmea2.types.talker.GGA):
                self.seen_gga = True
                return self._from_gga(msg)
            if isinstance(msg, pynmea2.types.talker.RMC):
                return None if self.seen_gga else self._from_rmc(msg)
        except OutOfSpec as exc:
            self.fault = str(exc)
            c.fix_out_of_range += 1
            return None
        except (ValueError, TypeError, AttributeError):
            # pynmea2 parses lazily: a field of the wrong shape surfaces here.
            c.malformed += 1
            return None
        c.nmea_other += 1
        return None

    def _from_gga(self, msg) -> Optional[GpsFix]:
        f = _fields(msg, 14)
        time_of_day(f[0])
        quality = _integer(f[5], "fix quality", 0, 8) if f[5] else 0
        if quality == 0 or not f[1] or not f[3]:
            self.counters.no_fix += 1
            return None
        lat = coordinate(f[1], f[2], _LATITUDE, 90.0, "NS", "latitude")
        lon = coordinate(f[3], f[4], _LONGITUDE, 180.0, "EW", "longitude")
        satellites = _integer(f[6], "satellites", 0, 99) if f[6] else 0
        hdop = _decimal(f[7], "HDOP", 0.0, HDOP_LIMIT, open_low=True) if f[7] else math.nan
        altitude = math.nan
        if f[8]:
            altitude = _decimal(f[8], "altitude", *ALTITUDE_RANGE, unit=f[9])
            if f[10]:
                altitude += _decimal(f[10], "geoid separation", -GEOID_SEPARATION_LIMIT, GEOID_SEPARATION_LIMIT,
                                     unit=f[11])
        if f[12]:
            _decimal(f[12], "age of the differential data", 0.0, 9999.0)
        if f[13]:
            _integer(f[13], "differential station", 0, 1023)
        self.last_hdop = hdop
        return self._fix(lat, lon, altitude, quality, satellites, hdop, "GGA")

    def _from_rmc(self, msg) -> Optional[GpsFix]:
        f = _fields(msg, 11)
        time_of_day(f[0])
        if f[1] not in ("A", "V"):
            raise OutOfSpec(f"RMC status {f[1]!r} is neither A nor V")
        if f[1] != "A" or not f[2] or not f[4]:
            self.counters.no_fix += 1
            return None
        lat = coordinate(f[2], f[3], _LATITUDE, 90.0, "NS", "latitude")
        lon = coordinate(f[4], f[5], _LONGITUDE, 180.0, "EW", "longitude")
        if f[6]:
            _decimal(f[6], "speed [knots]", 0.0, 1000.0)
        if f[7]:
            _decimal(f[7], "course", 0.0, 360.0)
        if f[8]:
            m = _DATE.fullmatch(f[8])
            if not m or not (1 <= int(m[1]) <= 31 and 1 <= int(m[2]) <= 12):
                raise OutOfSpec(f"date {f[8]!r} is no ddmmyy")
        if f[9]:
            _decimal(f[9], "magnetic variation", 0.0, 180.0, unit=f[10], units="EW")
        return self._fix(lat, lon, math.nan, 1, 0, math.nan, "RMC")

    def _fix(self, lat, lon, alt, quality, satellites, hdop, sentence):
        sigma = hdop * self.profile.gps_accuracy if math.isfinite(hdop) else math.nan
        self.counters.fixes += 1
        return GpsFix(latitude=lat, longitude=lon, altitude=alt, quality=quality, satellites=satellites,
                      hdop=hdop, horizontal_sigma=sigma, vertical_sigma=sigma * self.profile.vertical_factor,
                      sentence=sentence)


# --- the fields of GGA and RMC, each against its spec -------------------------------------
class OutOfSpec(RosstuhlBaseError, ValueError):
    """A field of a checksum-valid sentence that breaks NMEA 0183 or leaves the range it can have."""


def _fields(msg, count):
    """The first ``count`` data fields of ``msg`` as text ('' where the sentence has fewer)."""
    data = list(msg.data[:count])
    return [str(v) for v in data] + [""] * (count - len(data))


def time_of_day(text):
    """Check a ``hhmmss(.sss)`` UTC time (empty: the receiver has none yet)."""
    if not text:
        return
    m = _TIME.fullmatch(text)
    if not m or int(m[1]) > 23 or int(m[2]) > 59 or int(m[3]) > 60:    # 60: a leap second
        raise OutOfSpec(f"time {text!r} is no hhmmss.sss")


def coordinate(text, hemisphere, pattern, limit, letters, name):
    """Degrees (+ north / east) of a ``ddmm.mmmm`` / ``dddmm.mmmm`` field and its hemisphere letter."""
    m = pattern.fullmatch(text)
    if not m:
        raise OutOfSpec(f"{name} {text!r} is not {'d' * (2 if limit <= 90 else 3)}mm.mmmm")
    degrees, minutes = int(m[1]), float(m[2])
    if minutes >= 60.0:
        raise OutOfSpec(f"{name} {text!r}: {minutes} minutes")
    value = degrees + minutes / 60.0
    if value > limit:
        raise OutOfSpec(f"{name} {text!r} beyond {limit:g} degrees")
    if hemisphere not in tuple(letters):          # one letter: '' is in every string
        raise OutOfSpec(f"{name} hemisphere {hemisphere!r} is not {' or '.join(letters)}")
    return -value if hemisphere == letters[1] else value


def _decimal(text, name, low, high, open_low=False, unit=None, units="M"):
    """A decimal field within [low, high] (``open_low``: > low); ``unit`` its unit field, one of ``units``."""
    if not _DECIMAL.fullmatch(text):
        raise OutOfSpec(f"{name} {text!r} is no decimal number")
    value = float(text)
    if value > high or value < low or (open_low and value <= low):
        raise OutOfSpec(f"{name} {value:g} outside {'(' if open_low else '['}{low:g}, {high:g}]")
    if unit is not None and unit not in tuple(units):
        raise OutOfSpec(f"{name} in unit {unit!r}, not {' or '.join(units)}")
    return value


def _integer(text, name, low, high):
    if not text.isdigit() or not low <= int(text) <= high:
        raise OutOfSpec(f"{name} {text!r} is no integer in {low}..{high}")
    return int(text)


def _next_special(data: bytes, start: int) -> int:
    """Index of the first line end (\\r, \\n) or line start ($, !) at or after ``start``; len(data) if none."""
    best = len(data)
    for ch in (b"\n", b"\r", b"$", b"!"):
        i = data.find(ch, start, best)
        if i >= 0:
            best = i
    return best


# --- the other direction (the simulated chair's Arduino) -----------------------------------
def imu_line(dt, angles, accel, profile: Optional[ImuProfile] = None) -> bytes:
    """The IMU line for SI values (``dt`` [s], angles [rad], accelerations [m/s^2]) in the profile's units."""
    profile = profile or ImuProfile()
    a, g = profile.angle_scale, profile.accel_scale
    fields = [f"{dt * 1000.0:.0f}"] + [f"{v / a:.3f}" for v in angles] + [f"{v / g:.4f}" for v in accel]
    return ("!" + ",".join(fields) + "\r\n").encode("ascii")


def nmea_sentence(talker_type: str, fields) -> bytes:
    """One NMEA sentence line with its checksum, e.g. ``nmea_sentence("GPGGA", [...])``."""
    msg = pynmea2.parse(f"${talker_type}," + ",".join(fields), check=False)
    return (str(msg) + "\r\n").encode("ascii")


def nmea_degrees(value: float, positive: str, negative: str, degree_digits: int):
    """(``ddmm.mmmm`` text, hemisphere letter) for a latitude (2 degree digits) or longitude (3)."""
    hemi = positive if value >= 0 else negative
    value = abs(value)
    degrees = int(value)
    minutes = (value - degrees) * 60.0
    if round(minutes, 5) >= 60.0:
        degrees, minutes = degrees + 1, 0.0
    return f"{degrees:0{degree_digits}d}{minutes:08.5f}", hemi


_GATE = FixGateParams()


@dataclass(frozen=True)
class GpsImuNodeParams:
    """The gps_imu node's parameters (``~<field>``; docs/base.md, gps_imu).

    ``profile`` "" is the package's config/gps_imu.yaml; the fix gate's four are
    :class:`rosstuhl_base.fix_gate.FixGateParams` (same names, same defaults).
    """
    port: str = "/dev/ttyUSB1"           # serial port or pyserial URL of the Arduino
    baud: int = 115200
    reconnect_s: float = 1.0             # [s] between tries to reopen a missing or failed port
    profile: str = ""                    # the IMU profile YAML ("": config/gps_imu.yaml)
    max_line: int = MAX_LINE             # [bytes] longer lines are dropped
    gps_frame_id: str = "gps"
    imu_frame_id: str = "imu"
    max_speed: float = _GATE.max_speed
    error_sigmas: float = _GATE.error_sigmas
    unknown_sigma: float = _GATE.unknown_sigma
    reanchor_fixes: int = _GATE.reanchor_fixes

    def check(self):
        """Raise a ValueError naming the parameter (one line) on a bad value; returns self."""
        for name in ("port", "gps_frame_id", "imu_frame_id"):
            check_text(name, getattr(self, name))
        check_text("profile", self.profile, empty=True)
        check_range("baud", self.baud, 50, 4_000_000)
        check_range("reconnect_s", self.reconnect_s, 0.01, 3600.0, unit="s")
        check_range("max_line", self.max_line, 82, 1 << 20)      # an NMEA sentence is up to 82 characters
        self.gate_params()
        return self

    def gate_params(self):
        """The FixGateParams of these, checked (FixGateError names the parameter)."""
        return FixGateParams(self.max_speed, self.error_sigmas, self.unknown_sigma, self.reanchor_fixes).check()
