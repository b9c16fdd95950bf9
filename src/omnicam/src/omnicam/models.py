"""Camera models of omnidirectional cameras (dissertation 3.1.3, 4.5.1).

Both models map a viewing direction in the robot's frame, given as azimuth
``psi`` (radians, positive to the left, 0 = the robot's front) and elevation
above the horizon, to a pixel ``(x = column, y = row)`` of the
omnidirectional image (origin at the centre of the top-left pixel), and back.

Mounting: ``mount_yaw_deg`` (``m``) is the robot azimuth seen straight up in
the image from the pole (the camera's yaw relative to the robot).  The
default 0 is the dissertation's mounting (4.5.1: image top = front).  In
ideal image coordinates relative to the pole a direction at distance
``rho`` lies at

    (x'', y'') = (rho sin(psi - m), -rho cos(psi - m))      (x right, y down)

so an unmirrored ``upward`` camera (seen from below, looking at the sky)
has the robot's left (psi = +90 deg) to the image's right when m = 0.
``m = 180`` is the layout of eq. 4.18 - 4.19, ``rho (cos(psi + pi/2),
sin(psi + pi/2))``: front below the pole, left to the left.  A
``downward`` camera sees the world mirrored, so there ``x''`` changes
sign, and its elevation is measured downwards from the optical axis (the
centre of the image looks at the floor, elevation -90 deg).

:class:`NaiveModel` (Table 3.2) is equidistant: the angle to the optical axis
grows linearly with ``rho``, reaching ``fov / 2`` at ``border_radius``; only
``rho <= radius`` holds valid image data.

:class:`ScaramuzzaModel` is OCamCalib's (Scaramuzza et al. 2006): a sensor
point ``(u', v')`` relative to the centre maps to ideal coordinates through
the affine ``A = [[c, d], [e, 1]]`` (OCamCalib's row-first order), and the
ray of an ideal point at distance ``rho`` is ``(u'', v'', f(rho))`` with
``f(rho) = poly[0] + poly[1] rho + ...``; the angle to the optical axis is
``atan2(rho, -f(rho))`` (eq. 4.24) and its inverse is piecewise linear
(eq. 4.23).

Models are immutable and hashable (remap tables are cached per model).
Files: :func:`load_calibration` reads OCamCalib's ``calib_results.txt`` and
the YAML format of docs/omnicam.md; ``to_msg`` / :func:`from_msg` convert
to and from ``omnicam/OmniCameraInfo``.
"""

import dataclasses
import math
import numbers
import os
from abc import ABC, abstractmethod

import numpy as np

from omnicam.errors import OmnicamError
from omnicam.text_files import load_yaml, one_line, read_text, short

__all__ = ["CalibrationError", "CameraModel", "NaiveModel", "ScaramuzzaModel", "PanoramaModel",
           "load_calibration", "load_ocamcalib", "from_dict", "from_msg", "common_view", "CommonView"]


class CalibrationError(OmnicamError, ValueError):
    """A calibration file or message that cannot describe a camera."""


ORIENTATIONS = ("upward", "downward")
MAX_CALIBRATION_BYTES = 1 << 20     # a calibration is a few lines; more is a mistake


@dataclasses.dataclass(frozen=True)
class CameraModel(ABC):
    """Fields shared by all projections (those of OmniCameraInfo)."""

    width: int
    height: int
    pole: tuple  # (x, y) [px]
    radius: float  # valid image data for rho <= radius [px]
    border_radius: float
    orientation: str = "upward"
    model: str = ""
    version: str = ""
    optics: str = ""
    min_fov_deg: float = 0.0  # both 0: the whole valid ring
    max_fov_deg: float = 0.0
    mount_yaw_deg: float = 0.0  # robot azimuth seen straight up in the image (0: top = front)

    projection = ""

    def __post_init__(self):
        if self.orientation not in ORIENTATIONS:
            raise CalibrationError(f"orientation: must be 'upward' or 'downward', got {self.orientation!r}")
        if not (int(self.width) > 0 and int(self.height) > 0):
            raise CalibrationError(f"width/height: must be > 0, got {self.width} x {self.height}")
        if len(self.pole) != 2 or not all(np.isfinite(self.pole)):
            raise CalibrationError(f"pole: must be two finite numbers, got {self.pole!r}")
        if not (self.radius > 0 and np.isfinite(self.radius)):
            raise CalibrationError(f"radius: must be > 0, got {self.radius!r}")
        if not np.isfinite(self.mount_yaw_deg):
            raise CalibrationError(f"mount_yaw_deg: must be a finite angle, got {self.mount_yaw_deg!r}")
        if not (np.isfinite(self.min_fov_deg) and np.isfinite(self.max_fov_deg)):   # NaN passed the test below
            raise CalibrationError(f"min_fov_deg, max_fov_deg: must be finite elevations [deg], got "
                                   f"{self.min_fov_deg!r}, {self.max_fov_deg!r}")
        if self.min_fov_deg > self.max_fov_deg:
            raise CalibrationError(f"min_fov_deg {self.min_fov_deg} > max_fov_deg {self.max_fov_deg}")

    # --- the projection ---------------------------------------------------
    @abstractmethod
    def off_axis(self, rho):
        """Angle to the optical axis [rad] of ideal radius `rho` [px] (array in, array out)."""

    @abstractmethod
    def rho_of_off_axis(self, angle):
        """Inverse of :meth:`off_axis`: ideal radius [px] of an angle to the optical axis [rad]."""

    @abstractmethod
    def ideal_to_image(self, xi, yi):
        """Pixel (x, y) of ideal coordinates (x'', y'') relative to the pole."""

    @abstractmethod
    def image_to_ideal(self, x, y):
        """Inverse of :meth:`ideal_to_image`: ideal coordinates (x'', y'') of pixels (x, y)."""

    @property
    def fov(self):
        """Full field of view [rad]."""
        return float(2 * self.off_axis(np.array([self.radius]))[0])

    def elevation_of_off_axis(self, angle):
        angle = np.asarray(angle, dtype=np.float64)
        return np.pi / 2 - angle if self.orientation == "upward" else angle - np.pi / 2

    def off_axis_of_elevation(self, elevation):
        elevation = np.asarray(elevation, dtype=np.float64)
        return np.pi / 2 - elevation if self.orientation == "upward" else elevation + np.pi / 2

    def project(self, azimuth, elevation):
        """Pixel coordinates (x, y) of directions [rad]; NaN outside the valid ring.

        Parameters
        ----------
        azimuth, elevation : arrays of one shape [rad]

        Returns
        -------
        x, y : float64 arrays of that shape
        """
        psi = np.asarray(azimuth, dtype=np.float64) - math.radians(self.mount_yaw_deg)
        rho = self.rho_of_off_axis(self.off_axis_of_elevation(elevation))
        rho = np.where((rho >= 0) & (rho <= self.radius), rho, np.nan)
        xi = rho * np.sin(psi)
        yi = -rho * np.cos(psi)
        if self.orientation == "downward":
            xi = -xi
        return self.ideal_to_image(xi, yi)

    def directions(self, x, y):
        """Viewing directions of pixels, the inverse of :meth:`project`.

        Parameters
        ----------
        x, y : arrays of one shape, pixel coordinates (column, row)

        Returns
        -------
        azimuth, elevation : float64 arrays of that shape [rad], azimuth in (-pi, pi]
        valid : bool array, True inside the valid ring (``rho <= radius``)
        """
        xi, yi = self.image_to_ideal(x, y)
        rho = np.hypot(xi, yi)
        if self.orientation == "downward":
            xi = -xi
        psi = np.arctan2(xi, -yi) + math.radians(self.mount_yaw_deg)
        azimuth = np.angle(np.exp(1j * psi))
        with np.errstate(invalid="ignore"):
            elevation = self.elevation_of_off_axis(self.off_axis(rho))
        return azimuth, elevation, rho <= self.radius

    def valid_elevation_range_deg(self):
        """(lowest, highest) elevation [deg] inside the valid ring."""
        e = np.degrees(self.elevation_of_off_axis(self.off_axis(np.array([0.0, self.radius]))))
        return float(min(e)), float(max(e))

    def elevation_range_deg(self):
        """The VFOV used for unwrapping: the requested one within the valid ring [deg]."""
        lo, hi = self.valid_elevation_range_deg()
        if self.min_fov_deg == 0 and self.max_fov_deg == 0:
            return lo, hi
        lo2, hi2 = max(lo, self.min_fov_deg), min(hi, self.max_fov_deg)
        if lo2 >= hi2:
            raise CalibrationError(f"VFOV [{self.min_fov_deg}, {self.max_fov_deg}] deg lies outside the "
                                   f"camera's valid elevations [{lo:.1f}, {hi:.1f}] deg")
        return lo2, hi2

    def resolution_deg(self):
        """Mean angular resolution of the image [deg per px] across the valid ring."""
        a = self.off_axis(np.array([0.0, self.radius]))
        return float(np.degrees(abs(a[1] - a[0])) / self.radius)

    def with_vfov(self, min_fov_deg, max_fov_deg):
        """A copy limited to elevations [min_fov_deg, max_fov_deg] (ReducedVerticalFOV)."""
        return dataclasses.replace(self, min_fov_deg=float(min_fov_deg), max_fov_deg=float(max_fov_deg))

    # --- conversion -------------------------------------------------------
    def to_dict(self):
        """The YAML form (field names of OmniCameraInfo)."""
        d = dataclasses.asdict(self)
        d["projection"] = self.projection
        d["pole"] = [float(v) for v in self.pole]
        d["fov"] = self.fov
        for k, v in list(d.items()):
            if isinstance(v, tuple):
                d[k] = [float(x) for x in v]
        return d

    def to_msg(self, header=None):
        """An ``omnicam/OmniCameraInfo`` message with these parameters."""
        from omnicam.msg import OmniCameraInfo
        msg = OmniCameraInfo()
        if header is not None:
            msg.header = header
        d = self.to_dict()
        for k in ("model", "version", "optics", "orientation", "projection"):
            setattr(msg, k, d[k])
        msg.fov = d["fov"]
        msg.pole = d["pole"]
        msg.radius = d["radius"]
        msg.border_radius = d["border_radius"]
        msg.width, msg.height = int(self.width), int(self.height)
        msg.min_fov_deg, msg.max_fov_deg = self.min_fov_deg, self.max_fov_deg
        msg.mount_yaw_deg = self.mount_yaw_deg
        msg.poly = list(d.get("poly", []))
        msg.inv_poly = list(d.get("inv_poly", []))
        msg.c, msg.d, msg.e = d.get("c", 1.0), d.get("d", 0.0), d.get("e", 0.0)
        return msg


@dataclasses.dataclass(frozen=True)
class NaiveModel(CameraModel):
    """Equidistant model of Table 3.2: needs ``fov`` [rad] as well (see module doc)."""

    fov_rad: float = math.radians(180.0)

    projection = "naive"

    def __post_init__(self):
        super().__post_init__()
        if not (0 < self.fov_rad <= 2 * math.pi):
            raise CalibrationError(f"fov: must be in (0, 2 pi] rad, got {self.fov_rad!r}")
        if not self.border_radius > 0:
            raise CalibrationError(f"border_radius: must be > 0, got {self.border_radius!r}")

    @property
    def fov(self):
        return float(self.fov_rad)

    def off_axis(self, rho):
        return np.asarray(rho, dtype=np.float64) * (self.fov_rad / 2) / self.border_radius

    def rho_of_off_axis(self, angle):
        return np.asarray(angle, dtype=np.float64) * self.border_radius / (self.fov_rad / 2)

    def ideal_to_image(self, xi, yi):
        return xi + self.pole[0], yi + self.pole[1]

    def image_to_ideal(self, x, y):
        return np.asarray(x, dtype=np.float64) - self.pole[0], np.asarray(y, dtype=np.float64) - self.pole[1]

    def to_dict(self):
        d = super().to_dict()
        del d["fov_rad"]
        return d


@dataclasses.dataclass(frozen=True)
class ScaramuzzaModel(CameraModel):
    """OCamCalib model; ``pole`` is the distortion centre (x = OCamCalib's yc, y = xc)."""

    poly: tuple = ()
    inv_poly: tuple = ()
    c: float = 1.0
    d: float = 0.0
    e: float = 0.0

    projection = "scaramuzza"

    def __post_init__(self):
        super().__post_init__()
        if len(self.poly) < 2 or not all(np.isfinite(self.poly)):
            raise CalibrationError(f"poly: needs at least 2 finite coefficients, got {self.poly!r}")
        if abs(self.c - self.d * self.e) < 1e-12:
            raise CalibrationError("c, d, e: the affine matrix [[c, d], [e, 1]] is singular")
        rho = np.linspace(0, self.radius, 2048)
        a = self.off_axis(rho)
        if not np.all(np.diff(a) > 0):
            raise CalibrationError("poly: the angle to the optical axis does not grow monotonically "
                                   f"up to radius {self.radius} px; the calibration cannot be inverted")
        object.__setattr__(self, "_grid", (rho, a))

    def f(self, rho):
        """OCamCalib's f(rho) (eq. 4.22)."""
        return np.polynomial.polynomial.polyval(np.asarray(rho, dtype=np.float64), self.poly)

    def off_axis(self, rho):
        rho = np.asarray(rho, dtype=np.float64)
        return np.arctan2(rho, -self.f(rho))

    def rho_of_off_axis(self, angle):
        rho, a = self._grid
        angle = np.asarray(angle, dtype=np.float64)
        return np.interp(angle, a, rho, left=np.nan, right=np.nan)

    def ideal_to_image(self, xi, yi):
        # OCamCalib orders coordinates (row, column): [row - xc, col - yc] = A [row'', col''].
        row = self.c * yi + self.d * xi + self.pole[1]
        col = self.e * yi + xi + self.pole[0]
        return col, row

    def image_to_ideal(self, x, y):
        mr = np.asarray(y, dtype=np.float64) - self.pole[1]
        mc = np.asarray(x, dtype=np.float64) - self.pole[0]
        yi = (mr - self.d * mc) / (self.c - self.d * self.e)
        return mc - self.e * yi, yi

    def image_to_ray(self, x, y):
        """OCamCalib's cam2world: unit rays (row'', col'', f) of pixels (x, y), shape (..., 3)."""
        det = self.c - self.d * self.e
        mr = np.asarray(y, dtype=np.float64) - self.pole[1]
        mc = np.asarray(x, dtype=np.float64) - self.pole[0]
        xp = (mr - self.d * mc) / det
        yp = (-self.e * mr + self.c * mc) / det
        z = self.f(np.hypot(xp, yp))
        v = np.stack([xp, yp, z], axis=-1)
        return v / np.linalg.norm(v, axis=-1, keepdims=True)

    def ray_to_image_invpoly(self, rays):
        """OCamCalib's world2cam with ``inv_poly``: pixels (x, y) of rays (..., 3)."""
        if not self.inv_poly:
            raise CalibrationError("inv_poly: this calibration has no inverse polynomial")
        rays = np.asarray(rays, dtype=np.float64)
        norm = np.hypot(rays[..., 0], rays[..., 1])
        theta = np.arctan(rays[..., 2] / norm)
        rho = np.polynomial.polynomial.polyval(theta, self.inv_poly)
        xr, yr = rays[..., 0] / norm * rho, rays[..., 1] / norm * rho
        row = xr * self.c + yr * self.d + self.pole[1]
        col = xr * self.e + yr + self.pole[0]
        return col, row


@dataclasses.dataclass(frozen=True)
class PanoramaModel:
    """Geometry of an unwrapped panorama (what Unwrap passes down the pipeline).

    Column ``u`` looks at azimuth ``-(u - W/2) 360/W`` deg (0 straight ahead,
    positive to the left); row ``v`` at elevation
    ``max_fov_deg - (v + 0.5) (max_fov_deg - min_fov_deg) / H``.
    """

    width: int
    height: int
    min_fov_deg: float
    max_fov_deg: float
    camera: object = None  # the CameraModel it was unwrapped from

    def resized(self, width, height):
        return dataclasses.replace(self, width=int(width), height=int(height))

    @property
    def azimuth_resolution_deg(self):
        return 360.0 / self.width

    @property
    def elevation_resolution_deg(self):
        return (self.max_fov_deg - self.min_fov_deg) / self.height


# --- files and messages ----------------------------------------------------

_COMMON = ("model", "version", "optics", "orientation", "min_fov_deg", "max_fov_deg", "mount_yaw_deg")


def _integer(value, name):
    """An integer field (640 or 640.0): ``true`` or 640.5 is refused, not read as 1 or 640."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real) \
            or not math.isfinite(value) or value != int(value):
        raise ValueError(f"field {name!r} must be an integer, got {short(value)}")
    return int(value)


def _text(value, name):
    """A text field (model, version, ...): a string (or a number, as YAML reads ``version: 2``), not a list."""
    if isinstance(value, bool) or not isinstance(value, (str, numbers.Real)) or len(str(value)) > 1000:
        raise ValueError(f"field {name!r} must be a string of at most 1000 characters, got {short(value)}")
    return str(value)


def _number(value, name):
    """A finite number field (NaN, inf, ``true`` and strings are refused)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(value):
        raise ValueError(f"field {name!r} must be a finite number, got {short(value)}")
    return float(value)


def from_dict(d, source="calibration"):
    """A model from the YAML / message field names (see docs/omnicam.md)."""
    if not isinstance(d, dict):
        raise CalibrationError(f"{source}: expected a mapping of calibration fields, got {type(d).__name__}")
    projection = d.get("projection", "naive")
    try:
        common = dict(width=_integer(d["width"], "width"), height=_integer(d["height"], "height"))
        if not isinstance(d["pole"], (list, tuple)) or len(d["pole"]) != 2:
            raise ValueError(f"field 'pole' must be [x, y] in px, got {short(d['pole'])}")
        common["pole"] = tuple(_number(v, "pole") for v in d["pole"])
        for k in _COMMON:
            if k in d and d[k] is not None:
                common[k] = _number(d[k], k) if k.endswith("_deg") else _text(d[k], k)
        if projection == "naive":
            return NaiveModel(radius=_number(d["radius"], "radius"),
                              border_radius=_number(d["border_radius"], "border_radius"),
                              fov_rad=_number(d["fov"], "fov"), **common)
        if projection == "scaramuzza":
            w, h = common["width"], common["height"]
            x, y = common["pole"]
            inner = min(x, y, w - 1 - x, h - 1 - y)
            outer = math.hypot(max(x, w - 1 - x), max(y, h - 1 - y))
            return ScaramuzzaModel(radius=float(d.get("radius") or inner),
                                   border_radius=float(d.get("border_radius") or outer),
                                   poly=tuple(_number(v, "poly") for v in d["poly"]),
                                   inv_poly=tuple(_number(v, "inv_poly") for v in d.get("inv_poly") or ()),
                                   c=float(d.get("c", 1.0)), d=float(d.get("d", 0.0)), e=float(d.get("e", 0.0)),
                                   **common)
    except KeyError as e:
        raise CalibrationError(f"{source}: missing field {e.args[0]!r} for projection {projection!r}") from None
    except (TypeError, ValueError) as e:
        if isinstance(e, CalibrationError):
            raise CalibrationError(f"{source}: {e}") from None
        raise CalibrationError(f"{source}: bad field value ({one_line(e)})") from None
    raise CalibrationError(f"{source}: projection: unknown projection {short(projection)} "
                           "(expected 'naive' or 'scaramuzza')")


def from_msg(msg):
    """A model from an ``omnicam/OmniCameraInfo`` message."""
    d = {k: getattr(msg, k) for k in ("model", "version", "optics", "orientation", "projection", "width",
                                      "height", "radius", "border_radius", "fov", "min_fov_deg", "max_fov_deg",
                                      "poly", "inv_poly", "c", "d", "e")}
    d["pole"] = list(msg.pole)
    d["projection"] = d["projection"] or "naive"
    # Messages from bags recorded before the field existed were taken with the old layout (eq. 4.18).
    d["mount_yaw_deg"] = getattr(msg, "mount_yaw_deg", 180.0)
    return from_dict(d, "OmniCameraInfo")


def load_ocamcalib(path):
    """A :class:`ScaramuzzaModel` from OCamCalib's ``calib_results.txt``.

    Five data lines, each after a ``#`` comment: the direct polynomial
    (count, coefficients), the inverse polynomial, the centre "row column"
    (0-based), the affine "c d e", the image size "height width".
    """
    text = read_text(path, MAX_CALIBRATION_BYTES, CalibrationError, "calibration")
    lines = [ln.split() for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]
    names = ("polynomial", "inverse polynomial", "centre", "affine parameters", "image size")
    if len(lines) != 5:
        raise CalibrationError(f"{path}: expected 5 data lines ({', '.join(names)}), found {len(lines)}")
    try:
        values = [[float(v) for v in ln] for ln in lines]
    except ValueError as e:
        raise CalibrationError(f"{path}: not a number ({e})") from None
    for i in (0, 1):
        n = values[i][0]
        if n != int(n) or int(n) != len(values[i]) - 1:
            raise CalibrationError(f"{path}: {names[i]} says {values[i][0]:g} coefficients "
                                   f"but has {len(values[i]) - 1}")
    for i, n in ((2, 2), (3, 3), (4, 2)):
        if len(values[i]) != n:
            raise CalibrationError(f"{path}: {names[i]} needs {n} numbers, got {len(values[i])}")
    (xc, yc), (c, d, e), (h, w) = values[2], values[3], values[4]
    return from_dict(dict(projection="scaramuzza", width=w, height=h, pole=[yc, xc], poly=values[0][1:],
                          inv_poly=values[1][1:], c=c, d=d, e=e, model=os.path.basename(path),
                          optics="fisheye"), path)


def load_calibration(path):
    """A camera model from a YAML file (``.yaml`` / ``.yml``) or OCamCalib's text file.

    Raises
    ------
    CalibrationError
        Missing file, malformed content or impossible parameters, naming the file.
    """
    if not os.path.isfile(path):
        raise CalibrationError(f"{path}: no such calibration file")
    if path.endswith((".yaml", ".yml")):
        return from_dict(load_yaml(path, MAX_CALIBRATION_BYTES, CalibrationError, "calibration"), path)
    return load_ocamcalib(path)


@dataclasses.dataclass(frozen=True)
class CommonView:
    """Shared VFOV and resolution of two cameras (knowledge transfer, 4.5.2)."""

    min_fov_deg: float
    max_fov_deg: float
    resolution_deg: float

    @property
    def width(self):
        return int(round(360.0 / self.resolution_deg))

    @property
    def height(self):
        return max(1, int(round((self.max_fov_deg - self.min_fov_deg) / self.resolution_deg)))


def common_view(a, b, resolution_deg=None):
    """VFOV ``[max(min_a, min_b), min(max_a, max_b)]`` and a common resolution.

    The resolution defaults to the coarser of the two cameras' own, so
    neither panorama is upsampled.  Unwrap both with
    ``unwrap(image, model.with_vfov(v.min_fov_deg, v.max_fov_deg), v.width, v.height)``.
    """
    lo_a, hi_a = a.elevation_range_deg()
    lo_b, hi_b = b.elevation_range_deg()
    lo, hi = max(lo_a, lo_b), min(hi_a, hi_b)
    if lo >= hi:
        raise CalibrationError(f"the cameras share no elevations ([{lo_a}, {hi_a}] and [{lo_b}, {hi_b}] deg)")
    res = resolution_deg or max(a.resolution_deg(), b.resolution_deg())
    return CommonView(lo, hi, float(res))
