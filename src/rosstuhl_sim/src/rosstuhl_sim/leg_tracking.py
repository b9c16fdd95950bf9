"""Which leg of an itinerary the chair drives, judged on ground truth: the cross-track error to that leg,
when and how close each place was reached, and where the chair turned round.

A repeat follows an itinerary (places in order, e.g. ``A B C D C``) over a taught path (the chair's true
path while it was taught, its places marked along it in order).  Each pair of successive places is a
:class:`Leg`: the part of the taught path between them, in the order it is driven: along the taught
direction or against it (the chair turns round at the place between two legs of opposite direction).

:class:`LegTracker` takes the chair's true positions one at a time (the demo's console feeds it live,
:func:`rosstuhl_sim.sim_report.measure` a recorded track) and keeps

* the **leg being driven**, from the first; the cross-track error of each sample is measured to that
  leg alone, near the chair's progress along it (within ``window_m``), never to the nearest point of
  the whole taught path, so a chair that drives another leg of a loop, or the right road the wrong way
  round, shows its true error; before the leg's start or past its end it is measured square to the
  leg's direction there (an overshoot is the final distance's, not cross-track error);
* **reaching a place**: once the chair's progress comes within ``approach_m`` of the leg's end, its
  closest approach to the end place's taught position (where it was marked) is followed; when the
  chair's distance to the place grows ``leave_m`` beyond that closest distance (it passed the place,
  or turned round there and left), the place is reached (closest distance <= ``reach_m``) or missed, at the time the
  chair first came within ``ARRIVED_M`` of that closest distance, and the next leg begins at the
  closest point (the samples since are measured again on it).
  The last place is decided the same way, or at :meth:`LegTracker.close` when the track ends first
  (the chair stopped there).  The first place is where the repeat starts: it counts as reached at the
  first sample, at whatever distance the chair was put down.

Units: metres, seconds, radians; +lateral = left of the driving direction.  No ROS, no clock.
"""
import math
from dataclasses import dataclass
from typing import Dict, List, Optional

import numpy as np

from .route_geometry import Polyline


@dataclass(frozen=True)
class Leg:
    """One leg: from place ``start`` to ``end``, the taught path between them as driven (``path``)."""
    start: str
    end: str
    s_start: float           # arc length of ``start`` on the taught path [m]
    s_end: float             # arc length of ``end`` [m]
    path: Polyline           # from start to end, in the driving direction

    @property
    def along_taught(self):
        """True when driven in the taught direction, False against it."""
        return self.s_end >= self.s_start

    @property
    def length(self):
        return self.path.length


def place_arc_lengths(taught: Polyline, places_xy: Dict[str, tuple], tolerance=0.25):
    """Arc length [m] on ``taught`` of each place, the places in the order they were marked (the mapping's
    order).  Each place is searched for from the previous one on, so a path that passes a place's spot
    twice (a loop) gives the pass where it was marked: the first point within ``tolerance`` [m], the
    closest of that pass; the closest point after the previous place where no point is that close."""
    pts, s = taught.points, taught.arc_lengths()
    out, start = {}, 0
    for name, xy in places_xy.items():
        d = np.hypot(pts[start:, 0] - xy[0], pts[start:, 1] - xy[1])
        near = np.flatnonzero(d <= tolerance)
        if len(near):
            end = near[0] + int(np.argmax(d[near[0]:] > tolerance)) if np.any(d[near[0]:] > tolerance) else len(d)
            i = near[0] + int(np.argmin(d[near[0]:end]))
        else:
            i = int(np.argmin(d))
        start += i
        out[name] = float(s[start])
    return out


def itinerary_legs(taught: Polyline, places_xy: Dict[str, tuple], itinerary: List[str], others=()):
    """The :class:`Leg` list of ``itinerary`` (>= 2 places of ``places_xy``) on the taught path.

    ``others``: the taught paths of a network's further routes, (Polyline, places_xy) each: then each
    leg lies on the first taught path where its two places were marked one after the other (a network
    scenario's itinerary with every place on the way, :meth:`rosstuhl_sim.sim_scenario.Scenario.steps`).
    """
    if others:
        return _network_legs([(taught, places_xy)] + list(others), itinerary)
    s = place_arc_lengths(taught, places_xy)
    missing = [p for p in itinerary if p not in s]
    if missing:
        raise KeyError(f"itinerary place(s) {', '.join(missing)} not among the taught places {', '.join(s)}")
    return [Leg(a, b, s[a], s[b], taught.section(s[a], s[b])) for a, b in zip(itinerary, itinerary[1:])]


def _network_legs(paths, itinerary):
    arcs = [place_arc_lengths(taught, places) for taught, places in paths]
    legs = []
    for a, b in zip(itinerary, itinerary[1:]):
        for (taught, places), s in zip(paths, arcs):
            names = list(places)
            if a in s and b in s and abs(names.index(a) - names.index(b)) == 1:
                legs.append(Leg(a, b, s[a], s[b], taught.section(s[a], s[b])))
                break
        else:
            raise KeyError(f"no taught route has places {a} and {b} one after the other")
    return legs


def network_places(places_xy: Dict[str, tuple], others=()):
    """Every place of a network: ``places_xy`` then the further routes' new ones (a junction's position is
    where the first route marked it)."""
    merged = dict(places_xy)
    for _, places in others:
        for name, xy in places.items():
            merged.setdefault(name, xy)
    return merged


@dataclass(frozen=True)
class PlaceEvent:
    """``kind``: "start" (the first place), "reached", "missed" (passed farther than the reach radius),
    "turn" (turning round at ``place``); ``order``: 1-based position in the itinerary."""
    kind: str
    place: str
    order: int
    t: float                 # [s] of the track's clock
    x: float
    y: float
    distance: float          # [m] from the place's taught position at the closest point


class _WindowedPath:
    """Projection onto a leg restricted to arc lengths [lo, hi] (a segment partly inside is cut).

    The leg is extended ``extension`` [m] straight on beyond both ends, so a chair that stands before
    the start or drives on past the end is measured square to the leg's direction there (its distance
    along the leg is the final distance's business, not cross-track error); arc lengths stay the leg's
    own (negative before its start, above its length after its end).
    """

    def __init__(self, path: Polyline, extension=2.0):
        pts = path.points
        seg = np.diff(pts, axis=0)
        ln = np.hypot(seg[:, 0], seg[:, 1])
        ok = np.flatnonzero(ln > 0)
        u0, u1 = (seg[ok[0]] / ln[ok[0]], seg[ok[-1]] / ln[ok[-1]]) if len(ok) else (np.zeros(2), np.zeros(2))
        self.points = np.vstack([pts[0] - extension * u0, pts, pts[-1] + extension * u1])
        self.seg = np.diff(self.points, axis=0)
        self.len = np.hypot(self.seg[:, 0], self.seg[:, 1])
        self.s = np.concatenate([[0.0], np.cumsum(self.len)]) - extension
        self.length, self.extension = path.length, extension

    def project(self, x, y, lo, hi):
        """(s, lateral, yaw) of the nearest point with lo <= s <= hi (clamped into the extended leg)."""
        lo, hi = max(lo, -self.extension), min(hi, self.length + self.extension)
        first = min(max(int(np.searchsorted(self.s, lo, side="right")) - 1, 0), len(self.len) - 1)
        last = min(max(int(np.searchsorted(self.s, hi, side="left")), first + 1), len(self.len))
        seg, ln, s0, p0 = self.seg[first:last], self.len[first:last], self.s[first:last], self.points[first:last]
        rel = np.array([x, y]) - p0
        safe = np.where(ln > 0, ln, 1.0)
        t = np.where(ln > 0, np.einsum("ij,ij->i", rel, seg) / safe ** 2, 0.0)
        t = np.clip(t, np.clip((lo - s0) / safe, 0, 1), np.clip((hi - s0) / safe, 0, 1))
        d2 = np.sum((p0 + t[:, None] * seg - [x, y]) ** 2, axis=1)
        i = int(np.argmin(d2))
        cross = seg[i, 0] * rel[i, 1] - seg[i, 1] * rel[i, 0]
        lateral = math.copysign(math.sqrt(d2[i]), cross) if d2[i] > 0 else 0.0
        yaw = math.atan2(seg[i, 1], seg[i, 0]) if ln[i] > 0 else self._yaw_near(first + i)
        return float(s0[i] + t[i] * ln[i]), lateral, yaw

    def _yaw_near(self, i):
        """Direction of the nearest segment of non-zero length to segment ``i`` (0 if there is none)."""
        ok = np.flatnonzero(self.len > 0)
        if not len(ok):
            return 0.0
        j = ok[np.argmin(np.abs(ok - i))]
        return float(math.atan2(self.seg[j, 1], self.seg[j, 0]))


#: [m] a place is arrived at when the chair first comes this close to its closest approach to it.
ARRIVED_M = 0.05


class LegTracker:
    """Follows a repeat along its itinerary's legs (see the module docstring).

    Per sample it keeps ``lateral`` [m] (to the leg being driven), ``direction`` [rad] (of that leg
    there, driving direction) and ``leg_of`` (the leg's index); ``events`` are the :class:`PlaceEvent`
    so far in time order.
    """

    def __init__(self, legs: List[Leg], places_xy: Dict[str, tuple], reach_m=0.5, approach_m=1.0,
                 leave_m=0.1, window_m=1.0):
        if not legs:
            raise ValueError("an itinerary of at least two places (one leg) is needed")
        self.legs, self.places_xy = legs, {k: (float(v[0]), float(v[1])) for k, v in places_xy.items()}
        self.reach_m, self.approach_m, self.leave_m, self.window_m = reach_m, approach_m, leave_m, window_m
        self._paths = [_WindowedPath(leg.path) for leg in legs]
        self.t, self.xy = [], []
        self.lateral, self.direction, self.leg_of = [], [], []
        self.events: List[PlaceEvent] = []
        self.leg = 0                # the leg being driven
        self.done = False           # the last place is decided
        self._progress = 0.0
        self._near = None           # (distance, sample) of the closest approach to the leg's end so far
        self._approach = 0          # the sample where the approach to the leg's end began

    @property
    def itinerary(self):
        return [self.legs[0].start] + [leg.end for leg in self.legs]

    def progress_m(self):
        """Distance [m] along the itinerary so far: the legs decided (their places reached or missed) and the
        progress along the leg being driven, within its length (what the chair drove of what was asked)."""
        done = sum(leg.length for leg in self.legs[:self.leg])
        if self.done:
            return done + self.legs[-1].length
        return done + min(max(self._progress, 0.0), self.legs[self.leg].length) if self.t else 0.0

    def reached(self):
        """Names of the places reached so far, in itinerary order (a missed one is left out)."""
        return [e.place for e in self.events if e.kind in ("start", "reached")]

    def add(self, t, x, y):
        """One ground-truth sample; returns the events it completed (a list, often empty)."""
        before = len(self.events)
        self.t.append(float(t))
        self.xy.append((float(x), float(y)))
        for store in (self.lateral, self.direction, self.leg_of):
            store.append(math.nan)
        i = len(self.t) - 1
        if i == 0:
            self._event("start", self.legs[0].start, 1, 0)
        while i < len(self.t):
            switched = self._step(i)
            i = i + 1 if switched is None else switched + 1
        return self.events[before:]

    def close(self):
        """The track has ended: decide a place whose closest approach is pending; returns its events."""
        before = len(self.events)
        if self._near is not None and not self.done:
            self._decide()
        return self.events[before:]

    def _step(self, i):
        """Measure sample ``i`` on the current leg; returns the sample the next leg starts after, or None."""
        x, y = self.xy[i]
        s, lateral, yaw = self._paths[self.leg].project(x, y, self._progress - self.window_m,
                                                        self._progress + self.window_m)
        self._progress = s
        self.lateral[i], self.direction[i], self.leg_of[i] = lateral, yaw, self.leg
        if self.done:
            return None
        leg = self.legs[self.leg]
        ex, ey = self.places_xy[leg.end]
        d = math.hypot(x - ex, y - ey)
        if self._near is None and s >= leg.length - self.approach_m:
            self._near, self._approach = (d, i), i
        if self._near is None:
            return None
        if d < self._near[0]:
            self._near = (d, i)
        elif d > self._near[0] + self.leave_m:
            return self._decide()
        return None

    def _decide(self):
        """The current leg's end is reached or missed by its closest approach, at the time the chair first
        came within ``ARRIVED_M`` of that (a chair that stops there and turns on the spot arrived when it
        stopped, not when its last wobble came closest); the next leg starts at the closest point."""
        distance, i = self._near
        leg, order = self.legs[self.leg], self.leg + 2
        ex, ey = self.places_xy[leg.end]
        arrived = next(j for j in range(self._approach, i + 1)
                       if math.hypot(self.xy[j][0] - ex, self.xy[j][1] - ey) <= distance + ARRIVED_M)
        self._event("reached" if distance <= self.reach_m else "missed", leg.end, order, arrived, distance)
        self._near = None
        if self.leg + 1 == len(self.legs):
            self.done = True
            return None
        if _turns_round(leg, self.legs[self.leg + 1]):
            self._event("turn", leg.end, order, i, distance)
        self.leg += 1
        self._progress = 0.0
        return i

    def _event(self, kind, place, order, i, distance=None):
        x, y = self.xy[i]
        if distance is None:
            px, py = self.places_xy[place]
            distance = math.hypot(x - px, y - py)
        self.events.append(PlaceEvent(kind, place, order, self.t[i], x, y, float(distance)))


def _turns_round(leg: Leg, following: Leg):
    """The chair turns round between the two legs: they are driven in opposite directions with respect to
    their taught paths and point more than 90 deg apart there (on one route always 180; two routes of a
    network that meet in line, one taught the other way round, are driven straight on)."""
    if following.along_taught == leg.along_taught:
        return False
    change = math.remainder(following.path.at(0.0)[2] - leg.path.at(leg.length)[2], 2 * math.pi)
    return abs(change) > math.pi / 2


def track_legs(legs: List[Leg], places_xy, t, x, y, **params) -> LegTracker:
    """A :class:`LegTracker` fed a whole track (arrays of equal length) and closed."""
    tracker = LegTracker(legs, places_xy, **params)
    for row in zip(t, x, y):
        tracker.add(*row)
    tracker.close()
    return tracker


def place_visits(tracker: LegTracker, t0=0.0) -> List[Dict[str, Optional[float]]]:
    """One entry per itinerary place: place, order, reached (bool), t_s (since ``t0``), distance_m, x, y,
    turn_round (the chair turned round there); t_s/distance/x/y None for a place never come to."""
    decided = {e.order: e for e in tracker.events if e.kind in ("start", "reached", "missed")}
    turns = {e.order for e in tracker.events if e.kind == "turn"}
    out = []
    for order, place in enumerate(tracker.itinerary, start=1):
        e = decided.get(order)
        out.append({"place": place, "order": order, "reached": bool(e and e.kind != "missed"),
                    "t_s": None if e is None else round(e.t - t0, 2),
                    "distance_m": None if e is None else round(e.distance, 3),
                    "x": None if e is None else round(e.x, 3), "y": None if e is None else round(e.y, 3),
                    "turn_round": order in turns})
    return out


def leg_snapshot_ranges(itinerary, plan_places, place_indexes):
    """Per itinerary leg, the (first, last) synthetic-memory snapshot index of its part of the plan.

    ``plan_places`` / ``place_indexes``: the loaded plan's places in travel order and each one's snapshot
    index (the aligner's layout); the plan may pass places between the itinerary's, so each itinerary place
    is matched to the plan's next place of that name.  Raises ValueError when the plan lacks one.
    """
    at, j = [], 0
    for place in itinerary:
        while j < len(plan_places) and plan_places[j] != place:
            j += 1
        if j == len(plan_places):
            raise ValueError(f"the plan {list(plan_places)} does not pass the itinerary's {place} in order")
        at.append(int(place_indexes[j]))
        j += 1
    return list(zip(at, at[1:]))


def hypotheses_off_leg(tracker: LegTracker, hypotheses, ranges, slack=2):
    """The hypotheses of a snapshot outside the leg the chair was on (ground truth) when they came.

    ``hypotheses``: (t, snapshot index) pairs on the tracker's clock (index < 0: none yet, skipped);
    ``ranges``: :func:`leg_snapshot_ranges`; ``slack`` snapshots either side are the leg's too (the
    localizer may see the next leg's first snapshot before the tracker decides the place).  A localizer
    that took the other pass of a spot a route passes twice shows here.  Returns (t, index, leg) triples.
    """
    t = np.asarray(tracker.t, dtype=float)
    out = []
    for when, index in hypotheses:
        i = int(np.searchsorted(t, when, side="right")) - 1
        if index < 0 or i < 0 or not math.isfinite(tracker.leg_of[i]):
            continue
        leg = int(tracker.leg_of[i])
        lo, hi = ranges[leg]
        if not lo - slack <= index <= hi + slack:
            out.append((float(when), int(index), leg))
    return out
