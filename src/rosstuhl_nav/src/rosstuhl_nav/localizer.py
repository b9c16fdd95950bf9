"""Localizer core: hypothesis, window, places reached and failure detection (3.2.3, 4.1).

Per aligner result (the VCA of one current view against the snapshots of
the window) the hypothesis is the snapshot of minimum IDF (equation 4.1),
changed only after ``min_travel`` metres of odometry since the last
change.  The window is recentred on it.  Failure detection is the lost
detector's (:mod:`rosstuhl_nav.lost_detector`): per result the window's
contrast, whether its minimum agrees with odometry, whether the view is
stale, and whether the best IDF is above ``tau`` (equation 4.2's evidence,
which alone only slows the chair down); doubtful results slow the chair,
then stop it, and a doubt longer than ``failure_time`` is a failure.  With
``relocalize`` on, the window first widens to the whole memory (global
localization) while the IDF is above tau, and the hypothesis jumps to the
global minimum as soon as it is below tau again.

Beyond the dissertation, the hypothesis may not run ahead of the chair:
it advances by at most ``1 + max_advance_per_m * travel`` snapshots per
change (``travel`` = odometry metres since the last change).  Without
that bound a view that happens to match a snapshot a few metres ahead
moves the hypothesis there, the last place is "reached" early and the
chair stops short of it.

The odometry gate (``gate``, on by default) is what cures that failure:
where the memory's travel distances are known (the snapshots' odometry,
:meth:`SyntheticMemory.travel`), a new hypothesis must lie within
``gate + gate_per_m * travel`` metres of where odometry puts the chair
along the memory.  That position (:attr:`Localizer.along`) moves with
every metre of odometry, and each change of the hypothesis pulls it
``gate_gain`` of the way towards the new snapshot's distance: a snapshot
is a match anywhere within about half a spacing of it (in lockstep runs
the hypothesis changed a whole spacing, 0.5 m, early as often as not),
so taking the new snapshot's distance as the chair's (``gate_gain`` 1,
the first gate) put the gate's centre up to a spacing ahead, left the
true snapshot behind outside a 0.6 m gate and pushed the hypothesis on,
change by change, until the route ended 2.6 - 3.6 m short (the short
scenario, 2026-12-24).  A view that matches a snapshot 1.5 m behind, as in the
turn above, is then no candidate.  The current hypothesis stays a
candidate too: pushing a lagging hypothesis on by the distance driven (the
first version did) let a chair that had lost the route in a turn march
its hypothesis to the last place and report success 3 m from it.  The
gate applies on top of the bounds above; when it would leave no snapshot
of the window (the chair has driven past the window, e.g. while views came
late), they apply alone.

Segments (the plan's legs) are known from the aligner's layout.  The
hypothesis never goes back into an earlier segment, and where the next
segment is travelled the other way round (a reversed leg) it moves on to
that segment's first snapshot as soon as it reaches the junction: the
junction snapshot matches the chair there best, so without the step the
chair would drive on past the end of the leg instead of turning round.

tau may differ per segment (each memory's own calibrated tau,
:mod:`rosstuhl_nav.memory_tau`).  With a runtime cascade (TVCC, 4.2;
run by the image aligner, :mod:`rosstuhl_nav.aligner_cascade`) the
aligner's result holds stage 0 and each deeper stage's IDFs and headings
for the same snapshots: when stage 0's best candidate is above tau, the
first deeper stage whose best IDF over the same candidates is <= its own
tau gives the match; the localization is above tau (and counts towards a
failure) only when no stage accepts.

Multi-experience memories (:mod:`rosstuhl_nav.experiences`): the aligner
compares each view with other teachings of the segments too and reports
the window from the experience that matched best, with each entry's
experience number.  The localizer needs no other rule: the hypothesis,
the gates and the junctions work on the plan's snapshot indexes as
before; only tau is the experience's own (each memory keeps its tau), and
the hypothesis says which experience it came from.
"""
import bisect
import collections
import dataclasses
import math
import threading
from dataclasses import dataclass, field
from typing import List, Optional, Tuple

import numpy as np

from .errors import ServiceUnavailable
from .lost_detector import Evidence, LostDetector, LostParams, StaleView, Verdict, contrast


@dataclass
class LocalizerParams:
    half_window: int = 5         # snapshots each side of the hypothesis
    min_travel: float = 0.2      # [m] odometry travel before the hypothesis may change
    tau: float = math.inf        # IDF threshold of equation 4.2
    failure_time: float = 3.0    # [s] above tau for longer than this = failure
    relocalize: bool = False     # widen to the whole memory while above tau
    max_advance_per_m: float = 4.0   # snapshots per metre of travel the hypothesis may advance (inf: no bound)
    gate: float = 0.6            # [m] odometry gate half-width (inf: off); 1.0 let a view 0.9 m ahead end a route
    gate_per_m: float = 0.1      # [m/m] gate growth per metre of travel since the last change (odometry drift)
    gate_gain: float = 0.5       # how far a change pulls odometry's position along the memory to the new snapshot
    end_m: float = 0.15          # [m] the last place counts once odometry's position is this near it (inf: off)
    lost: LostParams = field(default_factory=LostParams)   # slow down, stop, fail (its abort_after: failure_time)

    def check(self):
        if int(self.half_window) < 0:
            raise ValueError(f"half_window must be >= 0, got {self.half_window}")
        if not self.min_travel >= 0:
            raise ValueError(f"min_travel must be >= 0 m, got {self.min_travel}")
        if not self.failure_time >= 0:
            raise ValueError(f"failure_time must be >= 0 s, got {self.failure_time}")
        if not self.tau > 0:
            raise ValueError(f"tau must be > 0 (inf disables failure detection), got {self.tau}")
        if not self.max_advance_per_m > 0:
            raise ValueError(f"max_advance_per_m must be > 0 (inf: no bound), got {self.max_advance_per_m}")
        if not self.gate > 0:
            raise ValueError(f"gate must be > 0 m (inf: off), got {self.gate}")
        if not self.gate_per_m >= 0:
            raise ValueError(f"gate_per_m must be >= 0, got {self.gate_per_m}")
        if not self.end_m >= 0:
            raise ValueError(f"end_m must be >= 0 m (inf: off), got {self.end_m}")
        if not 0 < self.gate_gain <= 1:
            raise ValueError(f"gate_gain must be in (0, 1] (1: odometry's position restarts at each new "
                             f"hypothesis), got {self.gate_gain}")
        self.detector_params().check()
        return self

    def detector_params(self):
        """The lost detector's parameters: ``lost`` with ``failure_time`` as its abort_after."""
        return dataclasses.replace(self.lost, abort_after=self.failure_time)


@dataclass(frozen=True)
class LocalizerNodeParams:
    """The localizer node's parameters: ``~<field>`` each, section ``localizer`` of config/navigation.yaml.

    The hypothesis logic's fields take :class:`LocalizerParams`' defaults (one
    default per parameter); ``inf`` is "off" for ``tau``, ``gate`` and
    ``max_advance_per_m``.  Which tau runs is :func:`failure_threshold`'s choice.
    """
    half_window: int = LocalizerParams.half_window
    min_travel: float = LocalizerParams.min_travel
    tau: float = math.inf         # one tau for every memory; inf: not set
    tau_file: str = ""            # a tau file of `omnicam evaluate calibrate`: one tau for every memory
    memory_tau: bool = True       # without tau / tau_file / cascade_file: each memory's own tau
    cascade_file: str = ""        # a runtime cascade of `omnicam evaluate cascade`; "": one stage
    failure_time: float = LocalizerParams.failure_time
    relocalize: bool = LocalizerParams.relocalize
    max_advance_per_m: float = LocalizerParams.max_advance_per_m
    gate: float = LocalizerParams.gate
    gate_per_m: float = LocalizerParams.gate_per_m
    gate_gain: float = LocalizerParams.gate_gain
    end_m: float = LocalizerParams.end_m
    # Lost detection (rosstuhl_nav.lost_detector.LostParams; docs/navigation.md, "When the chair is lost").
    lost_contrast: float = LostParams.contrast_lost
    lost_contrast_off: float = LostParams.contrast_off
    lost_off_m: float = LostParams.off_m
    lost_min_window: int = LostParams.min_window
    lost_stale_travel: float = LostParams.stale_travel
    lost_slow_scale: float = LostParams.slow_scale
    lost_stop_after: float = LostParams.stop_after
    lost_stop_frames: int = LostParams.stop_frames
    lost_recover_frames: int = LostParams.recover_frames
    lost_recover_margin: float = LostParams.recover_margin
    lost_baseline_results: int = LostParams.baseline_results
    lost_baseline_percentile: float = LostParams.baseline_percentile
    lost_rise_margin: float = LostParams.rise_margin
    lost_rise_frames: int = LostParams.rise_frames
    lost_tau_stops: bool = LostParams.tau_stops

    def core(self, tau=math.inf):
        """The :class:`LocalizerParams` of these parameters with failure threshold ``tau`` (checked)."""
        lost = LostParams(contrast_lost=self.lost_contrast, contrast_off=self.lost_contrast_off,
                          off_m=self.lost_off_m, min_window=self.lost_min_window,
                          stale_travel=self.lost_stale_travel, slow_scale=self.lost_slow_scale,
                          stop_after=self.lost_stop_after, stop_frames=self.lost_stop_frames,
                          recover_frames=self.lost_recover_frames, recover_margin=self.lost_recover_margin,
                          baseline_results=self.lost_baseline_results,
                          baseline_percentile=self.lost_baseline_percentile, rise_margin=self.lost_rise_margin,
                          rise_frames=self.lost_rise_frames, tau_stops=self.lost_tau_stops)
        return LocalizerParams(half_window=self.half_window, min_travel=self.min_travel, tau=tau,
                               failure_time=self.failure_time, relocalize=self.relocalize,
                               max_advance_per_m=self.max_advance_per_m, gate=self.gate,
                               gate_per_m=self.gate_per_m, gate_gain=self.gate_gain,
                               end_m=self.end_m, lost=lost).check()

    def check(self):
        if not self.tau > 0:
            raise ValueError(f"~tau must be > 0 (inf: not set), got {self.tau}")
        self.core()
        return self


@dataclass(frozen=True)
class FailureThreshold:
    """Which tau the localizer runs with, and the line that says so."""
    tau: Optional[float]     # one tau for every memory; None: each memory's own or off
    per_memory: bool         # each memory's own tau (snapshots/<memory>.tau.yaml)
    line: str


def failure_threshold(params, cascade_taus=(), pipeline=None, idf=None):
    """The order of docs/navigation.md ("Which tau"): ~tau_file, ~tau, the cascade's stage 0, each memory's own.

    ``cascade_taus``: the taus of the runtime cascade's stages (empty without one).
    Raises ValueError (omnicam.cascade.TauFileError) for a bad tau file.
    """
    if params.tau_file or math.isfinite(params.tau):
        tau = resolve_tau(params.tau, params.tau_file, pipeline, idf)
        source = params.tau_file or "~tau"
    elif len(cascade_taus):
        tau, source = cascade_taus[0], f"stage 0 of {params.cascade_file}"
    elif params.memory_tau:
        return FailureThreshold(None, True,
                                "failure detection with each memory's own tau (snapshots/<memory>.tau.yaml)")
    else:
        return FailureThreshold(None, False, "failure detection off (~memory_tau false and no ~tau / ~tau_file)")
    return FailureThreshold(tau, False, f"failure detection with tau {tau:.6g} from {source}")


@dataclass
class Hypothesis:
    index: int
    heading: float
    idf: float
    reverse: bool
    localized: bool
    offset: float = math.nan     # off-route direction Tx to that snapshot (NaN: not computed)
    experience: int = 0          # the experience its numbers come from (0: the plan's own memory)


@dataclass
class Update:
    """What one aligner result changed."""
    hypothesis: Optional[Hypothesis] = None
    window: Optional[Tuple[int, int]] = None     # new aligner window [start, end), or None
    places_reached: List[str] = field(default_factory=list)
    new_places: List[str] = field(default_factory=list)
    failure: Optional[str] = None                 # reason, set once when the detector fires
    failure_idf: float = math.nan                 # the best IDF then
    failure_duration: float = 0.0                 # how long it had been doubtful [s]
    stage: str = ""                               # the deeper cascade stage that gave the match, if one did
    verdict: Optional[Verdict] = None             # the lost detector's answer (speed scale, status line)


class Localizer:
    """Feed it odometry (:meth:`on_odometry`) and aligner results (:meth:`on_result`)."""

    def __init__(self, params=None):
        self.params = (params or LocalizerParams()).check()
        self.set_memory(0, [], [])

    def set_memory(self, size, places, place_indexes, segment_starts=(), segment_reverse=(), travel=(),
                   segment_taus=(), experience_taus=(), segment_memories=()):
        """A new synthetic memory: forget everything.

        ``segment_starts`` (first index of each segment) and ``segment_reverse``
        may be empty (one segment).  ``travel`` ((size,) [m], non-decreasing:
        the odometry distance along the memory to each snapshot) may be empty:
        the odometry gate is off then.  ``segment_taus`` (one per segment: the
        calibrated tau of its memory, ``inf`` = no detection there) replace
        ``params.tau`` when given.  ``experience_taus`` (one per experience of the
        load, number k at ``k - 1``: its memory's own tau) apply to the entries of
        a result that come from that experience, where ``segment_taus`` are given.  ``segment_memories`` (one
        name per segment, may be empty): which memory each segment comes from (a route network's junctions).
        """
        if segment_memories and len(segment_memories) != max(1, len(segment_starts)):
            raise ValueError(f"segment_memories: need one name per segment, got {list(segment_memories)}")
        if len(places) != len(place_indexes):
            raise ValueError("places and place_indexes differ in length")
        if len(segment_starts) != len(segment_reverse):
            raise ValueError("segment_starts and segment_reverse differ in length")
        travel = np.asarray(travel, dtype=float)
        if len(travel) and len(travel) != int(size):
            raise ValueError(f"travel holds {len(travel)} distances for {int(size)} snapshots")
        if not np.isfinite(travel).all():
            raise ValueError(f"travel holds distances that are not finite: {travel.tolist()}")
        if (np.diff(travel) < 0).any():
            raise ValueError(f"travel decreases: {travel.tolist()} [m]")
        self.travel = travel
        steps = np.diff(travel)
        steps = steps[steps > 0]
        # Half the memory's typical spacing: how far odometry's position leads (_odometry_at_the_end).  The
        # median, not the last spacing: a teaching ends with a snapshot where the chair stopped, often a few
        # centimetres after the one before (0.03 m on tight_s_bend).
        self._lead = 0.5 * float(np.median(steps)) if len(steps) else 0.0
        if segment_taus and (len(segment_taus) != max(1, len(segment_starts)) or
                             any(math.isnan(t) for t in segment_taus)):
            raise ValueError(f"segment_taus: need one number per segment, got {list(segment_taus)}")
        self.segment_taus = [float(t) for t in segment_taus]
        if any(math.isnan(t) for t in experience_taus):
            raise ValueError(f"experience_taus: need numbers, got {list(experience_taus)}")
        self.experience_taus = [float(t) for t in experience_taus]
        self.segment_starts = [int(i) for i in segment_starts] or [0]
        self.segment_reverse = [bool(r) for r in segment_reverse] or [False]
        self.segment_memories = [str(m) for m in segment_memories]
        self.size = int(size)
        self.places = list(places)
        self.place_indexes = [int(i) for i in place_indexes]
        self.hypothesis = None
        self.reached = 0             # how many places (a prefix) are reached
        self._travel = 0.0           # since the last change
        self.along = None            # [m] odometry's position along the memory (the gate's centre); None: unknown
        self._last_xy = None
        self._odometry_m = 0.0       # total odometry travel (the stale-view rule)
        self.detector = LostDetector(self.params.detector_params())
        self.stale = StaleView(self.params.lost.stale_travel)
        self.failed = False
        self.global_search = False

    def tau_at(self, index, experience=0):
        """The failure threshold at snapshot ``index`` compared in ``experience``: that experience's memory's
        tau, else its segment's, else ``params.tau`` (one tau for every memory)."""
        if not self.segment_taus:
            return self.params.tau
        if 0 < experience <= len(self.experience_taus):
            return self.experience_taus[experience - 1]
        return self.segment_taus[self._segment_of(index)]

    def _segment_of(self, index):
        return max(0, bisect.bisect_right(self.segment_starts, index) - 1)

    def _turn_round(self, index):
        """The next segment's first index if ``index`` is the junction before a change of direction, or
        before another memory's segment (a route network's junction, where the next road may leave at an
        angle: its first snapshot, at the same spot, matches no better than the junction's, and the chair
        drove on 2.5 m past C on junctions.yaml before the views chose the next road, 2026-12-24)."""
        k = self._segment_of(index)
        if k + 1 < len(self.segment_starts):
            nxt = self.segment_starts[k + 1]
            change = self.segment_reverse[k + 1] != self.segment_reverse[k] or self._memory_changes(nxt)
            if index == nxt - 1 and change and nxt < self.size:
                return nxt
        return None

    def _memory_changes(self, index):
        """Snapshot ``index`` begins a segment of another memory than the one before (False where unknown)."""
        if len(self.segment_memories) < 2:
            return False
        k = self._segment_of(index)
        return k > 0 and self.segment_memories[k] != self.segment_memories[k - 1]

    def _in_gate(self, indexes):
        """Which ``indexes`` lie within the odometry gate around :attr:`along` (all of them where it is off)."""
        if not len(self.travel) or not math.isfinite(self.params.gate) or self.along is None:
            return np.ones(len(indexes), bool)
        return np.abs(self.travel[indexes] - self.along) <= self.params.gate + self.params.gate_per_m * self._travel

    def initial_window(self):
        return self._window_around(0)

    def _window_around(self, index):
        h = self.params.half_window
        return max(0, index - h), min(self.size, index + h + 1)

    def on_odometry(self, x, y):
        if self._last_xy is not None:
            step = math.hypot(x - self._last_xy[0], y - self._last_xy[1])
            self._travel += step
            self._odometry_m += step
            if self.along is not None:
                self.along += step
        self._last_xy = (x, y)

    def on_result(self, stamp, indexes, idfs, headings, reverse, offsets=(), stages=(), experiences=()):
        """One aligner result; ``stamp`` in seconds, arrays of one entry per window snapshot.

        ``offsets`` (the off-route direction Tx to each snapshot) may be empty;
        so may ``experiences`` (the experience each entry comes from; empty:
        all from the plan's own memory).
        ``stages`` (a runtime cascade, 4.2: :class:`rosstuhl_nav.aligner_cascade.StageResult`
        list, stage 1 first, arrays like ``idfs``) are asked in order when the
        best candidate is above tau: the first whose best IDF over the same
        candidates is <= its tau gives the match (its IDF and heading).

        The steps: the candidates (:meth:`_candidates`), the best match
        (:meth:`_match`, with the cascade), failure detection
        (:meth:`_detect_failure`), the advance (:meth:`_advance`, then
        :meth:`_junction`), the window and the places passed.

        Raises ValueError for arrays of different lengths, NaN IDFs or
        indexes outside the loaded memory (nothing is changed then).
        """
        update = Update(places_reached=self.places[: self.reached])
        view = self._checked_view(indexes, idfs, headings, reverse, offsets, experiences)
        if self.size == 0 or len(view.idfs) == 0 or self.failed:
            return update
        previous = self.hypothesis
        candidates = self._candidates(view, previous)
        view, best, above, update.stage = self._match(view, candidates, stages)
        verdict = self._detect_failure(stamp, view, best, above, update)
        self.hypothesis = self._advance(view, best, above, previous)
        self.hypothesis = dataclasses.replace(self._junction(view, self.hypothesis), localized=verdict.localized)
        update.hypothesis = self.hypothesis
        self.global_search = self.params.relocalize and above and not self.failed
        update.window = (0, self.size) if self.global_search else self._window_around(self.hypothesis.index)
        while self.reached < len(self.places) and self.hypothesis.index >= self.place_indexes[self.reached]:
            if self.reached == len(self.places) - 1 and not self._odometry_at_the_end():
                break
            update.new_places.append(self.places[self.reached])
            self.reached += 1
        update.places_reached = self.places[: self.reached]
        return update

    def _checked_view(self, indexes, idfs, headings, reverse, offsets, experiences=()):
        if not len(indexes) == len(idfs) == len(headings) == len(reverse):
            raise ValueError(f"aligner result arrays differ in length: {len(indexes)} indexes, {len(idfs)} idfs, "
                             f"{len(headings)} headings, {len(reverse)} reverse flags")
        idfs = np.asarray(idfs, dtype=float)
        offsets = np.asarray(offsets, dtype=float)
        if len(offsets) == 0:
            offsets = np.full(len(idfs), math.nan)
        elif len(offsets) != len(idfs):
            raise ValueError(f"aligner result has {len(offsets)} offsets for {len(idfs)} snapshots")
        if np.isnan(idfs).any():
            raise ValueError("aligner result holds NaN IDFs")
        if len(indexes) and (min(indexes) < 0 or max(indexes) >= self.size):
            raise ValueError(f"aligner result indexes outside the memory of {self.size} snapshots")
        return _View(np.asarray(indexes, dtype=np.int64), idfs, np.asarray(headings, dtype=float),
                     np.asarray(reverse, dtype=bool), offsets, self._checked_experiences(experiences, len(idfs)))

    def _checked_experiences(self, experiences, count):
        """(count,) int experience numbers of a result's entries; ValueError for a wrong length or number."""
        experiences = np.asarray(experiences, dtype=np.int64)
        if len(experiences) == 0:
            return np.zeros(count, dtype=np.int64)
        if len(experiences) != count:
            raise ValueError(f"aligner result has {len(experiences)} experience numbers for {count} snapshots")
        if experiences.min() < 0:
            raise ValueError(f"aligner result names experience {int(experiences.min())}: numbers are >= 0")
        return experiences

    def _candidates(self, view, previous):
        """The IDFs of the snapshots the hypothesis may move to (inf elsewhere).

        Not back into an earlier segment, not further ahead than the advance
        bound, and within the odometry gate where that leaves any (the
        current hypothesis then stays a candidate: the gate never pushes it
        on); all snapshots when the masks leave none or while searching globally.
        """
        if previous is None or self.global_search:
            return view.idfs
        idx = view.indexes
        allowed = idx >= self.segment_starts[self._segment_of(previous.index)]
        if math.isfinite(self.params.max_advance_per_m):
            allowed &= idx <= previous.index + 1 + int(self.params.max_advance_per_m * self._travel)
        gated = allowed & self._in_gate(idx)
        if gated.any():
            gated |= allowed & (idx == previous.index)
        candidates = np.where(gated if gated.any() else allowed, view.idfs, np.inf)
        return candidates if np.isfinite(candidates).any() else view.idfs

    def _match(self, view, candidates, stages):
        """(view, best entry, above tau, stage name): the minimum candidate, or a deeper cascade stage's match."""
        best = int(np.argmin(candidates))
        above = not view.idfs[best] <= view.tau(best, self.tau_at)
        if not above:
            return view, best, False, ""
        allowed = np.isfinite(candidates)
        for stage in stages:
            if len(stage.idfs) != len(view.idfs):
                raise ValueError(f"cascade stage {stage.name!r}: {len(stage.idfs)} IDFs for {len(view.idfs)} snapshots")
            masked = np.where(allowed, stage.idfs, np.inf)
            k = int(np.argmin(masked))
            if masked[k] <= stage.tau:   # this stage accepts: its snapshot, IDF and heading
                idfs, headings = view.idfs.copy(), view.headings.copy()
                idfs[k], headings[k] = stage.idfs[k], stage.headings[k]
                return dataclasses.replace(view, idfs=idfs, headings=headings), k, False, stage.name
        return view, best, True, ""

    def _detect_failure(self, stamp, view, best, above, update):
        """The lost detector's verdict on this result (:mod:`rosstuhl_nav.lost_detector`); a failure is said once."""
        evidence = Evidence(contrast=contrast(view.idfs, self.params.lost.min_window),
                            stale=self.stale.on_result(view.indexes, view.idfs, self._odometry_m), above_tau=above,
                            off_odometry=self._off_odometry(view),
                            best_idf=float(view.idfs.min()) if len(view.idfs) else math.nan)
        verdict = update.verdict = self.detector.on_evidence(stamp, evidence)
        if verdict.failure:
            self.failed = True
            best_idf, tau = float(view.idfs[best]), view.tau(best, self.tau_at)
            update.failure = f"{verdict.failure} (best IDF {best_idf:.4g}, tau {tau:.4g})"
            update.failure_idf, update.failure_duration = best_idf, verdict.doubt_s
        return verdict

    def _off_odometry(self, view):
        """The window's best snapshot lies over ``lost.off_m`` of travel from odometry's position.

        The best over the window from the hypothesis' segment on, not over earlier segments: after a turn
        round, the leg just driven holds the very snapshots of the reversed leg (the same memory the other
        way), with the same IDFs, at twice the distance driven since the junction; taking the first of two
        equal minima there put the best 1.5 m "off odometry" 0.75 m after every turn round (the default
        demo's false abort on its leg D -> C, 2026-12-24).  Odometry's position: the gate's
        (:attr:`along`); False without travel distances or a hypothesis, or while searching the whole memory.
        """
        if not len(self.travel) or self.hypothesis is None or self.along is None or self.global_search:
            return False
        here = view.indexes >= self.segment_starts[self._segment_of(self.hypothesis.index)]
        if not here.any():
            return False
        k = int(view.indexes[here][int(np.argmin(view.idfs[here]))])
        return abs(self.travel[k] - self.along) > self.params.lost.off_m

    def _advance(self, view, best, above, previous):
        """The new hypothesis: the match once min_travel is driven, else the old index with this view's numbers."""
        candidate = view.hypothesis(best, not above)
        restart = previous is None or (self.global_search and not above)
        if restart or (candidate.index != previous.index and self._travel >= self.params.min_travel):
            self._travel = 0.0
            self._pull_along(candidate.index, restart)
            return candidate
        k = view.entry(previous.index)   # keep the index; refresh heading and IDF where it was compared
        return view.hypothesis(k, not above) if k is not None else dataclasses.replace(previous, localized=not above)

    def _odometry_at_the_end(self):
        """Odometry's position, less its lead, is within ``end_m`` of the last place's snapshot (True where it
        is not known).

        The last place ends the route: one view that matched its snapshot early (a 3.9 m repeat of
        sim_remotes.test ended 0.86 m short, 2026-12-24) is not enough while odometry says the chair has
        metres to go; the hypothesis stays there and steers the chair on until odometry agrees.

        The lead: :attr:`along` runs about half a snapshot spacing ahead of the chair.  The hypothesis
        changes where two snapshots' views match equally well, half way between them, and each change pulls
        ``along`` towards the new snapshot; whatever ``gate_gain``, that settles at half a spacing ahead
        (recorded on tight_s_bend, 2026-12-24: along - ground truth median +0.30 m, spacing 0.52 m, while
        the hypothesis' own snapshot was +0.05 m).  Taken as it is, the lead ended one run in three up to
        0.45 m short of the last place; so half the memory's median spacing is taken off first.
        """
        return self._odometry_at(self.place_indexes[-1])

    def _odometry_at(self, index):
        """Odometry's position, less its lead, is within ``end_m`` of snapshot ``index`` (True where unknown)."""
        if self.along is None or not math.isfinite(self.params.end_m) or not len(self.travel):
            return True
        return self.along - self._lead >= self.travel[index] - self.params.end_m

    def _pull_along(self, index, restart):
        """Odometry's position along the memory after a change to snapshot ``index``: that snapshot's distance
        on a (re)start (the first hypothesis, a global match, a junction), else ``gate_gain`` of the way to it.

        A change to the last place's snapshot does not pull it: that is the change :meth:`_odometry_at_the_end`
        judges, on odometry alone.
        """
        if not len(self.travel):
            return
        target = float(self.travel[index])
        if restart or self.along is None:
            self.along = target
        elif not (self.place_indexes and index == self.place_indexes[-1]):
            self.along += self.params.gate_gain * (target - self.along)

    def _junction(self, view, h):
        """At the end of a leg before a reversed one or another memory's: on to the next segment's first
        snapshot; where the next segment is another memory's (a route network's junction), once odometry
        agrees that the chair is at the junction (:meth:`_odometry_at`, as for the last place).

        Why odometry there: a view matches the junction's snapshot up to a spacing early, and the turn starts
        at the jump.  Turning round on a dead end early only moves where the chair turns (within one memory:
        as before); at a T junction of a route network the next road leaves at a right angle, and a turn
        0.5 m early left the chair 0.5 m beside it (junctions.yaml, place B missed by 0.51 m; held, B at
        0.01 m; 2026-12-24, docs/performance.md).
        """
        turn = None if self.global_search else self._turn_round(h.index)
        if turn is None or (self._memory_changes(turn) and not self._odometry_at(h.index)):
            return h
        self._travel = 0.0
        self._pull_along(turn, True)
        k = view.entry(turn)
        if k is None:   # not in this window: until the next result, the junction's heading
            return Hypothesis(turn, h.heading, h.idf, self.segment_reverse[self._segment_of(turn)], h.localized,
                              experience=h.experience)
        return view.hypothesis(k, h.localized)


@dataclass(frozen=True)
class _View:
    """One aligner result's arrays, checked: one entry per window snapshot."""
    indexes: np.ndarray    # (n,) int64 memory indexes
    idfs: np.ndarray       # (n,) float
    headings: np.ndarray   # (n,) float [rad]
    reverse: np.ndarray    # (n,) bool
    offsets: np.ndarray    # (n,) float Tx, NaN where not computed
    experiences: np.ndarray = None   # (n,) int experience numbers (0: the plan's own memory)

    def tau(self, k, tau_at):
        """The tau of entry ``k`` (``tau_at(index, experience)``: :meth:`Localizer.tau_at`)."""
        return tau_at(int(self.indexes[k]), int(self.experiences[k]))

    def entry(self, index):
        """The entry of memory snapshot ``index``, or None when the window did not hold it."""
        where = np.flatnonzero(self.indexes == index)
        return int(where[0]) if len(where) else None

    def hypothesis(self, k, localized):
        return Hypothesis(int(self.indexes[k]), float(self.headings[k]), float(self.idfs[k]), bool(self.reverse[k]),
                          localized, float(self.offsets[k]), int(self.experiences[k]))


# -- the node's logic: tau, layouts, odometry, results, the aligner window ---------------------------
def resolve_tau(tau, tau_file="", pipeline=None, idf=None):
    """The failure threshold to run with [IDF units]; ``math.inf`` switches failure detection off.

    ``tau_file`` (calibrated by ``omnicam evaluate calibrate``, docs/evaluation.md)
    overrides ``tau`` and must match ``pipeline`` and ``idf``
    (:func:`omnicam.cascade.load_tau_file`, which raises
    :class:`omnicam.cascade.TauFileError`); ``inf`` means off.
    """
    if tau_file:
        from omnicam.cascade import load_tau_file
        tau = load_tau_file(tau_file, pipeline, idf)
    return tau


def hypothesis_msg(header, h):
    """:class:`Hypothesis` -> rosstuhl_nav/Hypothesis with the aligned view's ``header``."""
    from rosstuhl_nav.msg import Hypothesis as HypothesisMsg
    return HypothesisMsg(header=header, index=h.index, heading=h.heading, idf=h.idf, reverse=h.reverse,
                         localized=h.localized, offset=h.offset, experience=h.experience)


def places_msg(stamp, places):
    """rosstuhl_nav/PlacesReached of the load ``stamp`` (its places reached so far, in travel order)."""
    from rosstuhl_nav.msg import PlacesReached
    msg = PlacesReached(places=list(places))
    if stamp is not None:
        msg.header.stamp = stamp
    return msg


def failure_msg(stamp, update):
    """rosstuhl_nav/LocalizationFailure of an :class:`Update` whose ``failure`` is set."""
    from rosstuhl_nav.msg import LocalizationFailure
    msg = LocalizationFailure(reason=update.failure, idf=update.failure_idf, duration=update.failure_duration)
    if stamp is not None:
        msg.header.stamp = stamp
    return msg


class LocalizerRunner:
    """The localizer node without ROS: feeds the core and asks the aligner for each new window.

    Parameters
    ----------
    core : Localizer
    publish_hypothesis : callable (header of the aligned view, Hypothesis) -> None
    publish_places : callable (load stamp, list of places reached) -> None
    publish_failure : callable (load stamp, Update) -> None
    set_window : callable (start, end) -> bool
        The aligner's window service; True when it was set.  May raise
        :class:`rosstuhl_nav.errors.ServiceUnavailable`.
    log : callable (text) -> None
        Warnings; they may come per view (the node throttles them).
    publish_verdict : callable (Verdict) -> None
        The lost detector's answer to each result (speed scale, status line).

    A window is asked for only when it differs from the last one the
    aligner accepted, so a hypothesis that stays costs no service call; a
    refused or failed call is tried again with the next result.  The load
    stamp comes with each layout and identifies the load in what is
    published (None before the first layout).
    """

    def __init__(self, core, publish_hypothesis, publish_places, publish_failure, set_window, log=lambda text: None,
                 publish_verdict=lambda verdict: None):
        self.core = core
        self.publish_verdict = publish_verdict
        self.publish_hypothesis, self.publish_places = publish_hypothesis, publish_places
        self.publish_failure = publish_failure
        self.set_window, self.log = set_window, log
        self.lock = threading.Lock()
        self.stamp = None     # the layout's (load's) stamp
        self.window = None    # the last window the aligner accepted
        self.accepted = collections.Counter()   # deeper cascade stage name -> views it gave the match of
        self.steered = collections.Counter()    # experience number -> hypotheses it gave (0: the plan's own)
        self.searching = False  # the core searched the whole memory after the last result (logged on change)

    def _request_window(self, window):
        if window is None or window == self.window:
            return
        try:
            if self.set_window(window[0], window[1]):
                self.window = window
        except ServiceUnavailable as exc:
            self.log(f"cannot set the aligner window: {exc}")

    def on_layout(self, stamp, size, places, place_indexes, segment_starts=(), segment_reverse=(), travel=(),
                  segment_taus=(), experience_taus=(), segment_memories=()):
        """A MemoryLayout: a new memory (size 0: none); no place reached yet.

        ``segment_taus``: each segment's memory's own tau (:func:`rosstuhl_nav.memory_tau.memory_taus`);
        ``experience_taus``: each experience's (multi-experience memories); ``segment_memories``: each
        segment's memory name.
        """
        with self.lock:
            if self.accepted:
                self.log(f"views matched by the deeper cascade stages: {dict(self.accepted)}")
                self.accepted.clear()
            if set(self.steered) - {0}:
                self.log(f"hypotheses by experience (0: the plan's own memory): {dict(sorted(self.steered.items()))}")
            self.steered.clear()
            self.core.set_memory(size, list(places), list(place_indexes), list(segment_starts),
                                 list(segment_reverse), list(travel), list(segment_taus), list(experience_taus),
                                 list(segment_memories))
            self.stamp = stamp
            self.window = None
            window = self.core.initial_window() if size else None
        self.publish_places(stamp, [])
        self._request_window(window)

    def _note_search(self, update):
        """Log when the global search (``relocalize`` while above tau) starts and ends."""
        if self.core.global_search == self.searching:
            return
        self.searching = self.core.global_search
        if self.searching:
            self.log(f"lost: relocalizing against the whole memory of {self.core.size} snapshots (the aligner "
                     "searches memories over its ~global_index_above coarse to fine)")
        elif update.hypothesis is not None:
            self.log(f"relocalized: snapshot {update.hypothesis.index}, IDF {update.hypothesis.idf:.3g}")

    def on_odometry(self, x, y):
        with self.lock:
            self.core.on_odometry(x, y)

    def on_result(self, header, stamp, indexes, idfs, headings, reverse, offsets=(), stages=(), experiences=()):
        """An AlignerResult; ``stamp`` [s] its header's, ``header`` passed on with the hypothesis.

        ``stages``: a runtime cascade's deeper stages for this view (:meth:`Localizer.on_result`);
        ``experiences``: each entry's experience number (may be empty).
        """
        with self.lock:
            try:
                update = self.core.on_result(stamp, indexes, idfs, headings, reverse, offsets, stages=stages,
                                             experiences=experiences)
            except ValueError as exc:   # e.g. a result for a memory no longer loaded
                self.log(f"ignored an aligner result: {exc}")
                return
            load_stamp = self.stamp
            if update.stage:
                self.accepted[update.stage] += 1
            if update.hypothesis is not None:
                self.steered[update.hypothesis.experience] += 1
            self._note_search(update)
        if update.verdict is not None:   # before the hypothesis: the controller has the scale to drive it with
            self.publish_verdict(update.verdict)
        if update.hypothesis is not None:
            self.publish_hypothesis(header, update.hypothesis)
        if update.new_places:
            self.publish_places(load_stamp, update.places_reached)
        if update.failure:
            self.publish_failure(load_stamp, update)
        self._request_window(update.window)
