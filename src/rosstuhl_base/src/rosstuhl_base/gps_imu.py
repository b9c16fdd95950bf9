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
from dataclasses import dataclass
from typing import List, Optional, Union

import pynmea2
import yaml

from rosstuhl_base.errors import RosstuhlBaseError

#: NMEA 0183 allows 82 characters; the IMU lines are shorter.  Room for receivers that bend the rule.
MAX_LINE = 256

#: rad per unit of the Arduino's angle fields
ANGLE_UNITS = {"deg": math.pi / 180.0, "rad": 1.0}
STANDARD_GRAVITY = 9.80665
#: m/s^2 per unit of the Arduino's acceleration fields (lsb_2g: raw MPU-6050 counts, +-2 g range)
ACCEL_UNITS = {"g": STANDARD_GRAVITY, "m/s2": 1.0, "lsb_2g": STANDARD_GRAVITY / 16384.0}


class ImuProfileError(RosstuhlBaseError, ValueError):
    """A gps_imu profile that cannot be used (names the file and the key)."""


@dataclass
class ImuProfile:
    """What the Arduino's IMU line means, and the receiver's accuracy.

    ``angle_unit``: ``deg`` | ``rad``; ``accel_unit``: ``g`` | ``m/s2`` |
    ``lsb_2g``; ``gps_accuracy``: the receiver's horizontal standard
    deviation per axis at HDOP 1 [m] (the Adafruit v3 states 1.8 m), the
    vertical one is ``vertical_factor`` times that; the ``*_variance``
    values go on the diagonal of the Imu message's covariances.
    """

    angle_unit: str = "deg"
    accel_unit: str = "g"
    gps_accuracy: float = 1.8
    vertical_factor: float = 2.0
    orientation_variance: float = 0.0012    # (2 deg)^2 [rad^2]; yaw drifts: no magnetometer
    accel_variance: float = 0.0016          # (0.04 m/s^2)^2

    def __post_init__(self):
        if self.angle_unit not in ANGLE_UNITS:
            raise ImuProfileError(f"angle_unit must be one of {', '.join(ANGLE_UNITS)}, got {self.angle_unit!r}")
        if self.accel_unit not in ACCEL_UNITS:
            raise ImuProfileError(f"accel_unit must be one of {', '.join(ACCEL_UNITS)}, got {self.accel_unit!r}")
        for name in ("gps_accuracy", "vertical_factor", "orientation_variance", "accel_variance"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not value > 0 \
                    or not math.isfinite(value):
                raise ImuProfileError(f"{name} must be a positive number, got {value!r}")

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
            with open(path) as f:
                values = yaml.safe_load(f)
        except OSError as exc:
            raise ImuProfileError(f"{path}: cannot read: {exc.strerror}") from None
        except yaml.YAMLError as exc:
            raise ImuProfileError(f"{path}: not YAML: {exc}") from None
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
    fixes: int = 0               # GpsFix produced
    no_fix: int = 0              # GGA/RMC sentences that said "no fix"
    imu_samples: int = 0         # ImuSample produced
    nmea_other: int = 0          # valid NMEA sentences of types not used (GSA, GSV, VTG, ...)
    bad_checksums: int = 0       # NMEA lines whose checksum does not match
    malformed: int = 0           # lines starting with $ or ! that do not parse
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
        c.imu_samples += 1
        return ImuSample(dt=values[0] / 1000.0, angles=tuple(v * a for v in values[1:4]),
                         accel=tuple(v * g for v in values[4:7]))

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
        except (ValueError, TypeError, AttributeError):
            # pynmea2 parses lazily: a field of the wrong shape surfaces here.
            c.malformed += 1
            return None
        c.nmea_other += 1
        return None

    def _from_gga(self, msg) -> Optional[GpsFix]:
        quality = int(msg.gps_qual or 0)
        if quality == 0 or not msg.lat or not msg.lon:
            self.counters.no_fix += 1
            return None
        hdop = float(msg.horizontal_dil) if msg.horizontal_dil else math.nan
        self.last_hdop = hdop
        altitude = math.nan
        if msg.altitude is not None and msg.altitude != "":
            altitude = float(msg.altitude) + (float(msg.geo_sep) if msg.geo_sep else 0.0)
        return self._fix(msg.latitude, msg.longitude, altitude, quality,
                         int(msg.num_sats) if msg.num_sats else 0, hdop, "GGA")

    def _from_rmc(self, msg) -> Optional[GpsFix]:
        if msg.status != "A" or not msg.lat or not msg.lon:
            self.counters.no_fix += 1
            return None
        return self._fix(msg.latitude, msg.longitude, math.nan, 1, 0, math.nan, "RMC")

    def _fix(self, lat, lon, alt, quality, satellites, hdop, sentence):
        lat, lon = float(lat), float(lon)
        if not (math.isfinite(lat) and math.isfinite(lon) and abs(lat) <= 90 and abs(lon) <= 180):
            raise ValueError("position out of range")
        sigma = hdop * self.profile.gps_accuracy if math.isfinite(hdop) else math.nan
        self.counters.fixes += 1
        return GpsFix(latitude=lat, longitude=lon, altitude=alt, quality=quality, satellites=satellites,
                      hdop=hdop, horizontal_sigma=sigma, vertical_sigma=sigma * self.profile.vertical_factor,
                      sentence=sentence)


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
