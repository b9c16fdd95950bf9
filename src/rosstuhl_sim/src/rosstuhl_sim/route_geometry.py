"""Routes as polylines in the plane: built from legs, and the chair's error with respect to one.

A scenario's route (docs/simulation.md) is a start pose and a list of legs:
``{straight: L}`` (metres), ``{arc: {radius: R, angle: A}}`` (metres,
degrees; positive A turns left) and ``{place: NAME}`` (a named place where
the route is at that point).  :func:`build_route` samples it into a
:class:`Polyline`; the same class measures a driven path against the
taught one (:meth:`Polyline.project`): cross-track error and heading error.

Frames and signs: x, y in metres in the simulator's world frame; yaw in
radians counter-clockwise from +x (REP 103); a lateral offset is positive
to the LEFT of the route's direction of travel.
"""
import math
from dataclasses import dataclass, field
from typing import List, Tuple

import numpy as np
from omnicam.text_files import short

from .errors import SimError


class RouteError(SimError, ValueError):
    """A route description that cannot be built; the message names the leg."""


@dataclass
class Polyline:
    """Points (K, 2) [m] in travel order and named places at arc lengths [m]."""
    points: np.ndarray
    places: List[Tuple[str, float]] = field(default_factory=list)

    def __post_init__(self):
        self.points = np.asarray(self.points, dtype=float).reshape(-1, 2)
        if len(self.points) < 2:
            raise RouteError("a route needs at least two points")
        seg = np.diff(self.points, axis=0)
        self._seg = seg
        self._len = np.hypot(seg[:, 0], seg[:, 1])
        self._s = np.concatenate([[0.0], np.cumsum(self._len)])

    @property
    def length(self):
        """Total arc length [m]."""
        return float(self._s[-1])

    def place(self, name):
        """Arc length [m] of a named place (KeyError if unknown)."""
        for n, s in self.places:
            if n == name:
                return s
        raise KeyError(f"route has no place {name!r}; its places are {', '.join(n for n, _ in self.places)}")

    def at(self, s):
        """(x, y, yaw) of the point at arc length ``s`` [m] (clamped to the route)."""
        s = min(max(float(s), 0.0), self.length)
        i = int(np.clip(np.searchsorted(self._s, s, side="right") - 1, 0, len(self._len) - 1))
        f = 0.0 if self._len[i] == 0 else (s - self._s[i]) / self._len[i]
        x, y = self.points[i] + f * self._seg[i]
        return float(x), float(y), float(math.atan2(self._seg[i, 1], self._seg[i, 0]))

    def arc_lengths(self):
        """(K,) arc length [m] of each point from the first."""
        return self._s.copy()

    def section(self, s_from, s_to):
        """The part of the route between arc lengths ``s_from`` and ``s_to`` [m] as a new Polyline, in the
        order from ``s_from`` to ``s_to`` (reversed, with its left and right swapped, when ``s_to < s_from``);
        both ends interpolated, at least two points (a zero-length section: the same point twice)."""
        lo, hi = sorted((min(max(float(s), 0.0), self.length) for s in (s_from, s_to)))
        inner = self.points[(self._s > lo) & (self._s < hi)]
        pts = np.vstack([self.at(lo)[:2], inner, self.at(hi)[:2]])
        return Polyline(pts[::-1] if s_to < s_from else pts)

    def project(self, x, y, s_min=None, s_max=None):
        """Nearest point of the route to (x, y).

        ``s_min`` / ``s_max`` [m] restrict the search to part of the route
        (e.g. one leg of an itinerary, so a route passing near itself is
        not confused).

        Returns
        -------
        s : float
            Arc length of the nearest point [m].
        lateral : float
            Signed distance [m], positive when (x, y) is left of the route.
        yaw : float
            Direction of the route there [rad].
        """
        p = np.array([x, y], dtype=float)
        rel = p - self.points[:-1]
        with np.errstate(invalid="ignore", divide="ignore"):
            t = np.where(self._len > 0, np.einsum("ij,ij->i", rel, self._seg) / self._len ** 2, 0.0)
        t = np.clip(t, 0.0, 1.0)
        near = self.points[:-1] + t[:, None] * self._seg
        d2 = np.sum((near - p) ** 2, axis=1)
        s_all = self._s[:-1] + t * self._len
        if s_min is not None or s_max is not None:
            lo = -np.inf if s_min is None else s_min
            hi = np.inf if s_max is None else s_max
            d2 = np.where((s_all >= lo - 1e-9) & (s_all <= hi + 1e-9), d2, np.inf)
        i = int(np.argmin(d2))
        cross = self._seg[i, 0] * rel[i, 1] - self._seg[i, 1] * rel[i, 0]
        lateral = math.copysign(math.sqrt(d2[i]), cross) if d2[i] > 0 else 0.0
        return float(s_all[i]), float(lateral), float(math.atan2(self._seg[i, 1], self._seg[i, 0]))


def build_route(spec, step=0.05, source="route", max_length=10000.0, max_legs=2000):
    """A :class:`Polyline` from a route description (see the module docstring).

    Parameters
    ----------
    spec : dict with ``start: [x, y, yaw_deg]`` and ``legs: [...]``
    step : float
        Sampling distance [m].
    source : str
        Named in errors (e.g. the scenario file).
    max_length, max_legs : float, int
        Longest route [m] and most legs: refused before a point is sampled
        (a ``straight: 1e9`` would otherwise sample 2e10 points).
    """
    if not isinstance(spec, dict) or not isinstance(spec.get("legs"), list):
        raise RouteError(f"{source}: needs 'legs', a list of straight/arc/place entries")
    unknown = sorted(str(k) for k in set(spec) - {"start", "legs"})
    if unknown:
        raise RouteError(f"{source}: {short(unknown[0])}: unknown key (known: legs, start)")
    if len(spec["legs"]) > max_legs:
        raise RouteError(f"{source}: legs: {len(spec['legs'])} legs; at most {max_legs} legs")
    start = spec.get("start", [0.0, 0.0, 0.0])
    if not isinstance(start, (list, tuple)) or len(start) != 3:
        raise RouteError(f"{source}: start must be [x, y, yaw_deg], got {short(start)}")
    x, y, yaw_deg = (_finite(v, f"{source}: start") for v in start)
    yaw = math.radians(yaw_deg)
    points = [(x, y)]
    s = 0.0
    places = []
    for k, leg in enumerate(spec["legs"]):
        where = f"{source}: leg {k + 1}"
        if not isinstance(leg, dict) or len(leg) != 1:
            raise RouteError(f"{where}: each leg is one of {{straight: L}}, {{arc: {{radius, angle}}}}, "
                             f"{{place: NAME}}, got {short(leg)}")
        (kind, value), = leg.items()
        if kind == "place":
            if not isinstance(value, str) or not value.strip():
                raise RouteError(f"{where}: a place needs a name, got {short(value)}")
            if any(n == value for n, _ in places):
                raise RouteError(f"{where}: place {short(value)} appears twice")
            places.append((value, s))
            continue
        if kind == "straight":
            length = _within(s, _positive(value, f"{where}: straight"), max_length, f"{where}: straight")
            n = max(1, int(math.ceil(length / step)))
            for i in range(1, n + 1):
                d = length * i / n
                points.append((x + d * math.cos(yaw), y + d * math.sin(yaw)))
            x, y = points[-1]
            s += length
        elif kind == "arc":
            if not isinstance(value, dict) or set(value) != {"radius", "angle"}:
                raise RouteError(f"{where}: arc needs exactly radius [m] and angle [deg], got {short(value)}")
            radius = _positive(value["radius"], f"{where}: arc radius")
            angle = math.radians(_finite(value["angle"], f"{where}: arc angle"))
            if angle == 0:
                raise RouteError(f"{where}: arc angle must not be 0")
            sign = 1.0 if angle > 0 else -1.0
            cx, cy = x - sign * radius * math.sin(yaw), y + sign * radius * math.cos(yaw)
            length = _within(s, radius * abs(angle), max_length, f"{where}: arc radius x angle")
            n = max(1, int(math.ceil(length / step)))
            for i in range(1, n + 1):
                a = yaw + angle * i / n
                points.append((cx + sign * radius * math.sin(a), cy - sign * radius * math.cos(a)))
            x, y = points[-1]
            yaw += angle
            s += length
        else:
            raise RouteError(f"{where}: unknown leg kind {short(kind)} (straight, arc, place)")
    if len(points) < 2:
        raise RouteError(f"{source}: the route has no length")
    return Polyline(np.asarray(points), places)


def _within(s, length, max_length, where):
    """``length`` [m] of a leg starting at ``s`` [m], or RouteError when the route would pass ``max_length``."""
    if s + length > max_length:
        raise RouteError(f"{where}: the route would be {s + length:.3g} m long, at most {max_length:.0f} m")
    return length


def _finite(value, what):
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise RouteError(f"{what} must be a finite number, got {short(value)}")
    return float(value)


def _positive(value, what):
    value = _finite(value, what)
    if value <= 0:
        raise RouteError(f"{what} must be > 0, got {short(value)}")
    return value


def path_length(xy):
    """Length [m] of a driven path (N, 2)."""
    xy = np.asarray(xy, dtype=float).reshape(-1, 2)
    return float(np.sum(np.hypot(*np.diff(xy, axis=0).T))) if len(xy) > 1 else 0.0
