"""What a repeat in simulation achieved, measured on the simulator's ground truth.

:func:`measure` compares the path the chair really drove during a
FollowRoute goal with the path it really drove while it was taught (both
from ``sim/ground_truth``, never from the nodes under test), leg by leg of
the itinerary (:mod:`rosstuhl_sim.leg_tracking`): each itinerary place
reached in order (within ``Targets.reach_m`` of where it was taught) or
missed, when, and where the chair turned round; cross-track error to the
leg being driven; heading error to that leg's driving direction while
driving forwards; the final distance to the last place, and the duration.
The repeat is **completed** only when every place was reached in order and
every :class:`Targets` figure holds (each printed as ok / MISSED).
:func:`write_report` writes them as ``result.json`` (strict JSON: a figure
that cannot be measured is null) and draws ``result.png`` (the verdict and
summary wrapped above; top view of taught and followed paths with the
places, where each was reached and each leg's direction; IDF with tau,
heading and cross-track error over time, with the places and turn-rounds).

Units: metres, seconds, degrees in the report; arrays are time-ordered.
"""
import json
import math
from dataclasses import asdict, dataclass, field
from typing import Dict, List, Optional

import numpy as np

from .leg_tracking import itinerary_legs, network_places, place_visits, track_legs
from .route_geometry import Polyline, path_length


@dataclass(frozen=True)
class Targets:
    """What a repeat must achieve to count as completed (issue 19's targets for every scenario family).

    ``reach_m``: a place is reached when the chair's true position passes (or stops) within it of the
    place's taught position; the cross-track max may be the start offset where that is larger.
    """
    reach_m: float = 0.5
    cross_track_mean_m: float = 0.10
    cross_track_p95_m: float = 0.25
    cross_track_max_m: float = 0.40
    final_distance_m: float = 0.30

    def check(self):
        for name, value in asdict(self).items():
            if not (isinstance(value, (int, float)) and value > 0 and math.isfinite(value)):
                raise ValueError(f"Targets.{name} must be a finite number > 0, got {value!r}")
        return self


TARGETS = Targets()


@dataclass
class Track:
    """Ground truth samples: time [s], x [m], y [m], yaw [rad], linear speed [m/s]."""
    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    yaw: np.ndarray
    v: np.ndarray

    @classmethod
    def from_rows(cls, rows):
        a = np.asarray(rows, dtype=float).reshape(-1, 5)
        return cls(*a.T)

    def __len__(self):
        return len(self.t)


@dataclass
class RepeatResult:
    """A repeat's outcome; a figure that cannot be measured (no track) is None.

    ``places``: one entry per itinerary place (:func:`rosstuhl_sim.leg_tracking.place_visits`), judged on
    ground truth; ``places_reached``: their names, reached in order; ``server_places_reached``: what the
    FollowRoute server said it passed (places on the way included).
    """
    success: bool                      # what the FollowRoute server said
    reason: str
    completed: bool                    # every place reached in order and every target holds
    itinerary: List[str]
    places_reached: List[str]
    duration_s: float
    distance_m: float
    cross_track_mean_m: Optional[float]
    cross_track_p95_m: Optional[float]
    cross_track_max_m: Optional[float]
    heading_error_mean_deg: Optional[float]
    heading_error_p95_deg: Optional[float]
    heading_error_max_deg: Optional[float]
    final_distance_m: Optional[float]  # from the chair's true position at the end to the last place
    start_offset_m: Optional[float] = None   # cross-track error at the first sample
    # The itinerary's length on the taught paths [m] and how much of it the chair drove before the goal ended
    # (ground truth, :meth:`LegTracker.progress_m`): a long haul's autonomy rate is their ratio over its runs
    asked_m: float = 0.0
    driven_m: float = 0.0
    places: List[Dict] = field(default_factory=list)
    server_places_reached: List[str] = field(default_factory=list)
    legs: List[Dict] = field(default_factory=list)
    targets: Dict[str, bool] = field(default_factory=dict)
    extra: Dict = field(default_factory=dict)

    def summary(self):
        verdict = "COMPLETED" if self.completed else "NOT COMPLETED"
        missed = [name for name, ok in self.targets.items() if not ok]
        return (f"{verdict}: {len(self.places_reached)}/{len(self.itinerary)} places, {self.distance_m:.1f} m in "
                f"{self.duration_s:.0f} s, cross-track mean {_m(self.cross_track_mean_m)} / p95 "
                f"{_m(self.cross_track_p95_m)} / max {_m(self.cross_track_max_m)}, final distance "
                f"{_m(self.final_distance_m)} ({self.reason})" +
                (f"; {len(missed)} target{'s' * (len(missed) > 1)} missed" if missed else ""))


def _m(value):
    return "n/a" if value is None else f"{value:.2f} m"


def _moving_samples(track, step=0.05):
    """Indexes of samples at least ``step`` metres of travel apart (standing still counts once)."""
    keep, last = [], None
    for i in range(len(track)):
        if last is None or math.hypot(track.x[i] - track.x[last], track.y[i] - track.y[last]) >= step:
            keep.append(i)
            last = i
    return np.asarray(keep, dtype=int)


def follow_legs(taught: Polyline, places_xy, track: Track, itinerary, reach_m=TARGETS.reach_m, others=()):
    """The closed :class:`~rosstuhl_sim.leg_tracking.LegTracker` of a recorded track (``others``: a network's
    further taught routes, see :func:`rosstuhl_sim.leg_tracking.itinerary_legs`)."""
    legs = itinerary_legs(taught, places_xy, itinerary, others)
    return track_legs(legs, network_places(places_xy, others), track.t, track.x, track.y, reach_m=reach_m)


def heading_errors(track: Track, direction, min_speed=0.1):
    """(M,) |heading error| [rad] of the samples driven forwards at >= ``min_speed``, to ``direction``
    ((N,) [rad], the driving direction of the leg being driven at each sample)."""
    d = np.asarray(direction, dtype=float)
    keep = (track.v >= min_speed) & np.isfinite(d)
    return np.abs(np.remainder(track.yaw[keep] - d[keep] + math.pi, 2 * math.pi) - math.pi)


def _stats(values):
    """(mean, p95, max) of an array, or three None when it is empty."""
    values = np.asarray(values, dtype=float)
    values = values[np.isfinite(values)]
    if values.size == 0:
        return None, None, None
    return float(np.mean(values)), float(np.percentile(values, 95)), float(np.max(values))


def _judge(r: RepeatResult, targets: Targets):
    """The targets as printed (name -> holds); a figure that is None misses its target."""
    def le(value, bound):
        return value is not None and value <= bound + 1e-9
    allowed = max(targets.cross_track_max_m, r.start_offset_m or 0.0)
    widened = allowed > targets.cross_track_max_m
    max_name = f"cross-track max <= {allowed:.2f} m" + (" (the start offset)" if widened else "")
    return {f"every place reached in order, within {targets.reach_m} m": all(p["reached"] for p in r.places),
            "the route server reported success": r.success,
            f"cross-track mean <= {targets.cross_track_mean_m} m": le(r.cross_track_mean_m, targets.cross_track_mean_m),
            f"cross-track p95 <= {targets.cross_track_p95_m} m": le(r.cross_track_p95_m, targets.cross_track_p95_m),
            max_name: le(r.cross_track_max_m, allowed),
            f"final distance <= {targets.final_distance_m} m": le(r.final_distance_m, targets.final_distance_m)}


def measure(taught: Polyline, places_xy: Dict[str, tuple], track: Track, itinerary, success, reason,
            places_reached, extra=None, end_time=None, targets: Targets = TARGETS, others=()):
    """The :class:`RepeatResult` of one repeat (see the module docstring).

    ``places_xy``: each place's taught position, in the order they were marked; ``places_reached``:
    what the server said (kept as ``server_places_reached``).  ``end_time`` [s, the track's clock]: when
    the server reported the end; the final distance is the chair's there (default: the track's last
    sample).  Completed: every itinerary place reached in order and every one of ``targets`` holds.
    ``others``: a network's further taught routes ((Polyline, places_xy) each); ``itinerary`` then names
    every place on the way (:meth:`rosstuhl_sim.sim_scenario.Scenario.steps`).
    """
    targets.check()
    tracker = follow_legs(taught, places_xy, track, itinerary, targets.reach_m, others) if len(track) else None
    legs = itinerary_legs(taught, places_xy, itinerary, others)
    lateral = np.abs(np.asarray(tracker.lateral if tracker else [], dtype=float))
    mean, p95, xmax = _stats(lateral[_moving_samples(track)] if len(track) else [])
    he = np.degrees(heading_errors(track, tracker.direction)) if tracker else []
    he_mean, he_p95, he_max = _stats(he)
    final = None
    if len(track):
        k = len(track) - 1 if end_time is None else int(np.clip(np.searchsorted(track.t, end_time), 0, len(track) - 1))
        last = network_places(places_xy, others)[itinerary[-1]]
        final = math.hypot(track.x[k] - last[0], track.y[k] - last[1])
    visits = place_visits(tracker, t0=track.t[0]) if tracker else \
        [{"place": p, "order": i + 1, "reached": False, "t_s": None, "distance_m": None, "x": None, "y": None,
          "turn_round": False} for i, p in enumerate(itinerary)]
    r = RepeatResult(success=bool(success), reason=str(reason), completed=False, itinerary=list(itinerary),
                     places_reached=tracker.reached() if tracker else [],
                     duration_s=float(track.t[-1] - track.t[0]) if len(track) else 0.0,
                     distance_m=path_length(np.stack([track.x, track.y], axis=1)) if len(track) else 0.0,
                     cross_track_mean_m=mean, cross_track_p95_m=p95, cross_track_max_m=xmax,
                     heading_error_mean_deg=he_mean, heading_error_p95_deg=he_p95, heading_error_max_deg=he_max,
                     final_distance_m=final, start_offset_m=float(lateral[0]) if len(lateral) else None,
                     places=visits, server_places_reached=list(places_reached), extra=dict(extra or {}),
                     legs=[{"from": leg.start, "to": leg.end, "along_taught": leg.along_taught,
                            "length_m": round(leg.length, 2)} for leg in legs],
                     asked_m=round(sum(leg.length for leg in legs), 3),
                     driven_m=round(tracker.progress_m(), 3) if tracker else 0.0)
    r.targets = _judge(r, targets)
    r.completed = all(r.targets.values())
    return r


def strict_json(value):
    """``value`` with every float that is not finite (NaN, +-inf) as None, numpy scalars as Python ones:
    what ``json.dumps(..., allow_nan=False)`` accepts."""
    if isinstance(value, dict):
        return {str(k): strict_json(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [strict_json(v) for v in value]
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def write_report(folder, result: RepeatResult, taught: Polyline, places_xy, track: Track, hypotheses=None,
                 title="ROSStuhl teach and repeat in simulation", tau=None, others=()):
    """Write ``result.json`` (strict JSON: a figure that is not finite is null), ``result.png``,
    ``ground_truth.csv`` (the track measured) and ``hypotheses.csv`` into ``folder``; returns the paths
    of the first two.

    ``hypotheses``: rows (t [s], snapshot index, heading [rad], idf, reverse 0/1[, experience]), may be
    empty; ``tau``:
    the failure threshold drawn on the IDF plot (default: ``result.extra["tau"]`` where there is one);
    ``others``: a network's further taught routes, as :func:`measure` takes them.
    """
    import os
    os.makedirs(folder, exist_ok=True)
    json_path = os.path.join(folder, "result.json")
    with open(json_path + ".part", "w") as f:
        f.write(json.dumps(strict_json(asdict(result)), indent=2, sort_keys=True, allow_nan=False))
        f.write("\n")
    os.replace(json_path + ".part", json_path)
    # The ground truth it was measured on, to measure again (t [s], x [m], y [m], yaw [rad], v [m/s]).
    np.savetxt(os.path.join(folder, "ground_truth.csv"), np.stack([track.t, track.x, track.y, track.yaw, track.v],
                                                                  axis=1).reshape(-1, 5),
               delimiter=",", fmt="%.4f", header="t,x,y,yaw,v", comments="")
    # And the localizer's hypotheses beside it: where the chair thought it was (why a route ended where it did).
    # Rows (t, index, heading, idf, reverse[, experience]): the experience is 0 where a row has none.
    rows = np.asarray([tuple(r[:6]) + (0,) * (6 - len(r[:6])) for r in hypotheses or []], dtype=float).reshape(-1, 6)
    np.savetxt(os.path.join(folder, "hypotheses.csv"), rows, delimiter=",",
               fmt=["%.4f", "%d", "%.4f", "%.3f", "%d", "%d"], header="t,snapshot,heading,idf,reverse,experience",
               comments="")
    png_path = os.path.join(folder, "result.png")
    tau = result.extra.get("tau") if tau is None else tau
    tracker = follow_legs(taught, places_xy, track, result.itinerary, others=others) if len(track) else None
    _plot(png_path, result, [taught] + [o[0] for o in others], network_places(places_xy, others), track, tracker,
          hypotheses, title, tau)
    return json_path, png_path


def _title(fig, result, title, width=120):
    """The verdict in large letters (red when not completed), then the title and summary wrapped to the
    figure's width; returns the figure fraction the text takes from the top."""
    import textwrap
    colour = "tab:green" if result.completed else "tab:red"
    fig.text(0.5, 0.99, "COMPLETED" if result.completed else "NOT COMPLETED", ha="center", va="top",
             fontsize=18, weight="bold", color=colour)
    missed = [name for name, ok in result.targets.items() if not ok]
    text = "\n".join(textwrap.fill(line, width) for line in
                     [title, result.summary()] + ([f"missed: {'; '.join(missed)}"] if missed else []))
    fig.text(0.5, 0.955, text, ha="center", va="top", fontsize=9, color="black" if result.completed else colour)
    return 0.055 + 0.0125 * (text.count("\n") + 1)


def _top_view(ax, fig, result, paths, places_xy, track, tracker):
    for k, path in enumerate(paths):      # a network's routes, one colour
        ax.plot(path.points[:, 0], path.points[:, 1], color="0.55", lw=6, alpha=0.5,
                label="taught (ground truth)" if k == 0 else None)
    taught = Polyline(np.vstack([p.points for p in paths]))
    if tracker is not None:
        xt = np.abs(np.asarray(tracker.lateral))
        sc = ax.scatter(track.x, track.y, c=xt, s=3, cmap="viridis", vmin=0, vmax=max(0.5, float(np.nanmax(xt))),
                        label="followed (ground truth)")
        fig.colorbar(sc, ax=ax, fraction=0.03, pad=0.01, label="cross-track error to the leg driven [m]")
        ax.plot(track.x[0], track.y[0], "o", color="tab:red", ms=8, label="repeat start")
        ax.plot(track.x[-1], track.y[-1], "s", color="tab:red", ms=8, label="repeat end")
        _leg_arrows(ax, tracker.legs, aside=max(0.8, 0.03 * float(np.ptp(taught.points, axis=0).max())))
    for name, (x, y) in places_xy.items():
        ax.plot(x, y, "k^", ms=10)
        ax.annotate(name, (x, y), textcoords="offset points", xytext=(6, 6), fontsize=13, weight="bold")
    visits = {}
    x0, x1 = float(np.min(taught.points[:, 0])), float(np.max(taught.points[:, 0]))
    for p in result.places:
        if p["x"] is None:
            continue
        visits[p["place"]] = visits.get(p["place"], -1) + 1     # a place visited again: its label below
        ax.plot(p["x"], p["y"], "o" if p["reached"] else "X", ms=9, mfc="none" if p["reached"] else "tab:red",
                mec="tab:green" if p["reached"] else "tab:red", mew=2)
        left = p["x"] > x0 + 0.65 * (x1 - x0)    # near the right edge: the label to the left, not off the image
        ax.annotate(f"{p['order']}: {p['place']} {p['t_s']:.0f} s {p['distance_m']:.2f} m"
                    + (" turned round" if p["turn_round"] else ""), (p["x"], p["y"]), textcoords="offset points",
                    xytext=(-8 if left else 8, -14 - 11 * visits[p["place"]]), fontsize=8,
                    ha="right" if left else "left",
                    color="tab:orange" if p["turn_round"] else ("tab:green" if p["reached"] else "tab:red"))
    ax.plot([], [], "o", mfc="none", mec="tab:green", mew=2, label="place reached (k: name, time, distance)")
    ax.plot([], [], "X", color="tab:red", label="place missed")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(alpha=0.3)
    ax.legend(loc="best", fontsize=8)


def _leg_arrows(ax, legs, aside=0.8):
    """An arrow per leg at its middle, ``aside`` [m] to the left of its driving direction (legs driven both
    ways do not overlap), labelled "k: A->B"."""
    colours = ["tab:blue", "tab:purple", "tab:brown", "tab:pink", "tab:cyan", "tab:olive"]
    for k, leg in enumerate(legs):
        x, y, yaw = leg.path.at(leg.length / 2)
        lx, ly = x - aside * math.sin(yaw), y + aside * math.cos(yaw)
        c = colours[k % len(colours)]
        ax.annotate("", xy=(lx + 0.6 * math.cos(yaw), ly + 0.6 * math.sin(yaw)),
                    xytext=(lx - 0.6 * math.cos(yaw), ly - 0.6 * math.sin(yaw)),
                    arrowprops=dict(arrowstyle="-|>", color=c, lw=2))
        ax.annotate(f"{k + 1}: {leg.start}->{leg.end}" + ("" if leg.along_taught else " (reversed)"),
                    (lx, ly), textcoords="offset points", xytext=(0, 8), fontsize=8, color=c, ha="center")


def _time_marks(axes, result, label_ax):
    """Dotted lines when each place was reached (green) or missed (red), orange where the chair turned round."""
    for p in result.places:
        if p["t_s"] is None:
            continue
        colour = "tab:orange" if p["turn_round"] else ("tab:green" if p["reached"] else "tab:red")
        for ax in axes:
            ax.axvline(p["t_s"], color=colour, ls=":" if not p["turn_round"] else "--", lw=1.2)
        label_ax.annotate(p["place"] + (" (turn)" if p["turn_round"] else ""), (p["t_s"], 1.0),
                          xycoords=("data", "axes fraction"), xytext=(2, -10), textcoords="offset points",
                          fontsize=8, color=colour)


def _plot(path, result, paths, places_xy, track, tracker, hypotheses, title, tau):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig = plt.figure(figsize=(11, 12), dpi=100)
    head = _title(fig, result, title)
    top = fig.add_axes([0.09, 0.46, 0.86, 1.0 - head - 0.49])
    _top_view(top, fig, result, paths, places_xy, track, tracker)
    middle = fig.add_axes([0.10, 0.24, 0.78, 0.17])
    bottom = fig.add_axes([0.10, 0.05, 0.78, 0.15], sharex=middle)
    t0 = track.t[0] if len(track) else 0.0
    if hypotheses is not None and len(hypotheses):
        h = np.asarray(hypotheses, dtype=float)
        middle.plot(h[:, 0] - t0, h[:, 3], color="tab:blue", lw=1)
        middle.set_ylabel("IDF of the\nhypothesis", color="tab:blue")
        right = middle.twinx()
        # The heading the chair steers by: on reversed legs the snapshot looks backwards.
        rev = h[:, 4] if h.shape[1] > 4 else np.zeros(len(h))
        steer = np.degrees(np.remainder(h[:, 2] + np.pi * rev + np.pi, 2 * np.pi) - np.pi)
        right.plot(h[:, 0] - t0, steer, color="tab:orange", lw=0.6, alpha=0.7)
        right.set_ylabel("steering\nheading [deg]", color="tab:orange")
    if tau is not None and math.isfinite(tau):
        middle.axhline(tau, color="tab:red", ls="--", lw=1.5, label=f"tau {tau:.4g} (failure above it)")
        middle.legend(loc="lower right", fontsize=8)
    middle.grid(alpha=0.3)
    if tracker is not None:
        bottom.plot(track.t - t0, tracker.lateral, color="tab:green", lw=1)
    bottom.axhline(0, color="0.5", lw=0.5)
    bottom.set_ylabel("cross-track [m] to the\nleg driven (+ = left)")
    bottom.set_xlabel("time since the goal was sent [s]; dotted: a place reached (red: missed), dashed: turned round")
    bottom.grid(alpha=0.3)
    _time_marks([middle, bottom], result, middle)
    fig.savefig(path)
    plt.close(fig)
