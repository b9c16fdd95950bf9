"""Lost detection: slow down, stop, give up, from evidence that survives a change of appearance.

Equation 4.2 (best IDF above tau for longer than ``failure_time``) judges
a view by the size of its IDF.  Under another sky, gain or gamma every IDF
grows, so a tau calibrated on the taught views fires on good repeats; with
tau raised far enough not to, a kidnapped chair or a covered camera stays
below it.  This module judges a view by evidence that a change of
appearance leaves alone:

- **contrast**: the best IDF of the window over the window's median IDF.
  On the route one snapshot of the window (the one beside the chair)
  matches better than those metres away, whatever the light (every IDF of
  the window grows together); a view from somewhere else, from a covered
  lens or from another world is about as far from all of them (contrast
  near 1).  Under a night or sunset sky the whole curve flattens (contrast
  up to 0.97 on rendered views and in closed loop), so contrast alone
  is doubtful only above ``contrast_lost`` (0.98).
- **off odometry**: the window's best snapshot (over all of it, not only
  the odometry gate's candidates) lies more than ``off_m`` metres of
  memory travel from where odometry puts the chair.  Under another light
  the flattened curve still has its minimum in the right place (rendered
  views: never more than 1 snapshot off); for a view from elsewhere the
  minimum falls anywhere in the window.  Off odometry with a contrast
  above ``contrast_off`` (0.9) is doubtful.
- **stale**: the aligner's result is identical to the previous one while
  odometry says the chair moved (a frozen camera repeats its last image;
  a live one never gives the same IDFs twice once it moved
  ``stale_travel``).  It stays set while the results stay identical, so
  that a chair stopped by it does not drive on.
- **above tau** (the memory's own tau, equation 4.2's evidence): only
  slows the chair down (``tau_stops`` False, the default), because a tau
  calibrated under one light is no evidence under another.

A result that is stale, has a contrast above ``contrast_lost``, or is off
odometry with a contrast above ``contrast_off`` is *doubtful*.
The first doubtful result scales the speed down to ``slow_scale``; after
``stop_after`` seconds (view stamps) and ``stop_frames`` doubtful results
in a row the scale is 0 and the hypothesis is not localized (the
controller stops the chair); after ``abort_after`` seconds the detector
reports a failure (the goal is aborted).  ``recover_frames`` good results
in a row end the doubt (before the failure: a failure is final).  A
result above tau only, with good contrast, scales the speed to
``slow_scale`` for that result and nothing more.

Ending a doubt takes more than starting one (hysteresis): a result counts
towards the end only if it is not doubtful *and* its contrast is at most
``recover_margin`` above the baseline, the ``baseline_percentile``
(90th) percentile of the contrasts of the last ``baseline_results`` (32)
good results before the doubt began, i.e. the view looks about as distinct
as the route's views did before.  Until that many good results have been
seen (the first 4 s of a route, at 8 views/s, when the chair may still
be standing at its start) any good result ends a doubt.  Why: by day a
kidnapped chair's views have a contrast of 0.92 - 0.98 (0.4 - 0.72 on the
route just before), below ``contrast_lost``, so only "off odometry" marks
them, and their best snapshot falls anywhere in the window, within
``off_m`` of odometry's position about every second result: the doubt
ended and began again six times and the chair drove on for 10.9 s before
3 s of doubt in a row failed it (2026-12-24).  At night the route's own
contrast is about as high, so the baseline is too and any non-doubtful
result ends the doubt, as before.  Why a high percentile of 32 results
and not the median of 16: on a good repeat with 30 % of the objects moved
the contrast rose 0.14 above the median of the 16 results before it in 5 %
of the views (0.36 at most), and a repeat that began with 12 identical
views of the standing chair (0.56) had a baseline far below its moving
views; it aborted on a doubt it could no longer end.

No clock: every time is the stamp of the view the caller passes in.
"""
import collections
import math
from dataclasses import dataclass

import numpy as np

STATES = ("localized", "slowing", "stopped", "failed")


@dataclass(frozen=True)
class LostParams:
    """Parameters of :class:`LostDetector` (section ``localizer`` of config/navigation.yaml, ``lost_*``)."""

    contrast_lost: float = 0.98    # best / median IDF of the window above this: doubtful (inf: off)
    # ... above this while the best snapshot is off odometry: doubtful.  (Off for a while on 2026-12-24: it
    # aborted the default demo on a reversed leg, where the leg just driven held the same snapshots; the
    # localizer now takes the best from the hypothesis' segment on.)
    contrast_off: float = 0.9
    off_m: float = 1.5             # [m] memory travel between the best snapshot and odometry's: off odometry
    min_window: int = 4            # fewer snapshots compared: no contrast evidence
    # [m] odometry over which identical results mark a frozen view (inf: off).  Not 5 cm: at the start of a
    # noise-free simulated repeat the 2.5 deg/px LBP image did not change over 5 cm (one stale result).
    stale_travel: float = 0.25
    slow_scale: float = 0.4        # speed scale 0..1 while doubtful (or above tau)
    stop_after: float = 0.3        # [s] doubtful this long (view stamps): stop
    stop_frames: int = 2           # ... and at least this many doubtful results in a row
    abort_after: float = 3.0       # [s] doubtful this long: failure, the goal is aborted
    recover_frames: int = 2        # good results in a row that end a doubt
    # A result ends a doubt only with a contrast at most this above the baseline of the good results before it
    # (inf: any good result does, as before 2026-12-24).
    recover_margin: float = 0.15
    baseline_results: int = 32     # the good results (before a doubt) the baseline is taken over; fewer: no margin
    baseline_percentile: float = 90.0   # the baseline: this percentile of their contrasts (and best IDFs)
    # Off odometry is doubtful only where the window's best IDF also rose over (1 + this) x the baseline of the
    # good results' best IDFs (once known), and a doubt ends only on a result below that (inf: off, as before
    # 2026-12-24).  The best IDF is the median over the last rise_frames results: one view can spike.
    rise_margin: float = 0.2
    rise_frames: int = 3
    tau_stops: bool = False        # True: above tau is doubtful too (equation 4.2's evidence stops the chair)

    @classmethod
    def equation_4_2(cls, **kw):
        """The dissertation's rule alone: above tau stops the chair at once and fails after abort_after."""
        return cls(contrast_lost=math.inf, contrast_off=math.inf, stale_travel=math.inf, tau_stops=True,
                   stop_after=0.0, stop_frames=1, recover_frames=1, recover_margin=math.inf,
                   rise_margin=math.inf, **kw)

    def check(self):
        if not self.contrast_lost > 0:
            raise ValueError(f"lost_contrast must be > 0 (inf: off), got {self.contrast_lost}")
        if not self.contrast_off > 0:
            raise ValueError(f"lost_contrast_off must be > 0 (inf: off), got {self.contrast_off}")
        if not self.off_m > 0:
            raise ValueError(f"lost_off_m must be > 0 m, got {self.off_m}")
        if int(self.min_window) < 2:
            raise ValueError(f"lost_min_window must be >= 2 snapshots, got {self.min_window}")
        if not self.stale_travel > 0:
            raise ValueError(f"lost_stale_travel must be > 0 m (inf: off), got {self.stale_travel}")
        if not 0 <= self.slow_scale <= 1:
            raise ValueError(f"lost_slow_scale must be in [0, 1], got {self.slow_scale}")
        if not (math.isfinite(self.stop_after) and self.stop_after >= 0):
            raise ValueError(f"lost_stop_after must be a finite number >= 0 s, got {self.stop_after}")
        if not self.recover_margin >= 0:
            raise ValueError(f"lost_recover_margin must be >= 0 (inf: off), got {self.recover_margin}")
        if not self.rise_margin >= 0:
            raise ValueError(f"lost_rise_margin must be >= 0 (inf: off), got {self.rise_margin}")
        if int(self.rise_frames) < 1:
            raise ValueError(f"lost_rise_frames must be >= 1, got {self.rise_frames}")
        if int(self.baseline_results) < 1:
            raise ValueError(f"lost_baseline_results must be >= 1, got {self.baseline_results}")
        if not 0 <= self.baseline_percentile <= 100:
            raise ValueError(f"lost_baseline_percentile must be in [0, 100], got {self.baseline_percentile}")
        if int(self.stop_frames) < 1 or int(self.recover_frames) < 1:
            raise ValueError(f"lost_stop_frames and lost_recover_frames must be >= 1, got "
                             f"{self.stop_frames} and {self.recover_frames}")
        if not self.abort_after >= 0:   # below stop_after: the failure comes first (and stops the chair too)
            raise ValueError(f"failure_time must be >= 0 s, got {self.abort_after}")
        return self


@dataclass(frozen=True)
class Evidence:
    """What one aligner result says about being lost."""

    contrast: float = math.nan     # best / median IDF of the window (NaN: too few snapshots)
    stale: bool = False            # identical to the previous result while the chair moved
    above_tau: bool = False        # the best IDF is above the memory's tau
    off_odometry: bool = False     # the window's best snapshot is more than off_m from odometry's
    best_idf: float = math.nan     # the window's best IDF (NaN: not known; then it never counts as risen)


@dataclass(frozen=True)
class Verdict:
    """The detector's answer to one result."""

    state: str                     # one of STATES
    speed_scale: float             # 0..1, the controller's speed factor
    reason: str = ""               # why it doubts ("" when localized)
    doubt_s: float = 0.0           # [s] doubtful for this long
    failure: str = ""              # set once, on the result that makes it a failure

    @property
    def localized(self):
        return self.state in ("localized", "slowing")

    def line(self):
        """The one-line status the GUI shows ("localized", "lost: slowing (...)", ...)."""
        if self.state == "localized":
            return "localized" if self.speed_scale >= 1 else f"localized, slowing: {self.reason}"
        return f"lost: {self.state} ({self.reason}, {self.doubt_s:.1f} s)"


def contrast(idfs, min_window=LostParams.min_window):
    """Best over median of a window's IDFs ((n,) finite ones), NaN for fewer than ``min_window`` or a zero median."""
    idfs = np.asarray(idfs, dtype=float)
    idfs = idfs[np.isfinite(idfs)]
    if len(idfs) < int(min_window):
        return math.nan
    median = float(np.median(idfs))
    return float(idfs.min()) / median if median > 0 else math.nan


class StaleView:
    """Says whether aligner results repeat while the chair moves (a frozen camera); no clock.

    Two results are the same view when every snapshot both compared has
    the same IDF in both (at least ``min_common`` of them): a window
    recentred by one snapshot does not hide a frozen image.
    """

    def __init__(self, travel_m=LostParams.stale_travel, min_common=3):
        self.travel_m, self.min_common = travel_m, int(min_common)
        self._last = {}
        self._odometry_at_last = 0.0
        self.stale = False

    def on_result(self, indexes, idfs, odometry_m):
        """``odometry_m``: the chair's total odometry travel [m] now.  Returns the stale flag."""
        now = {int(i): float(d) for i, d in zip(indexes, idfs)}
        common = set(now) & set(self._last)
        same = len(common) >= self.min_common and all(now[i] == self._last[i] for i in common)
        moved = odometry_m - self._odometry_at_last > self.travel_m
        self.stale = same and (self.stale or moved)
        if not same:
            self._odometry_at_last = odometry_m
        self._last = now
        return self.stale


class LostDetector:
    """Per result: :meth:`on_evidence` (stamp [s], Evidence) -> :class:`Verdict`."""

    def __init__(self, params=None):
        self.params = (params or LostParams()).check()
        self.reset()

    def reset(self):
        self._since = None        # stamp of the first doubtful result of this doubt
        self._doubtful = 0        # doubtful results in a row
        self._good = 0            # good results in a row during a doubt
        self._reason = ""
        self._recent = collections.deque(maxlen=int(self.params.baseline_results))  # good contrasts, no doubt
        self._recover_below = math.inf   # a doubt ends only on contrasts up to this
        self._best_idfs = collections.deque(maxlen=int(self.params.baseline_results))  # their best IDFs
        self._risen_above = math.inf     # best IDFs above this have risen over the route's (inf: not known yet)
        self._last_best = collections.deque(maxlen=int(self.params.rise_frames))   # the last results' best IDFs
        self._best = math.nan            # their median: this result's best IDF as the rise rule sees it
        self.failed = False
        self.state = "localized"

    def _why(self, e):
        p = self.params
        if e.stale:
            return "the camera's view does not change while the chair moves"
        if math.isfinite(e.contrast) and e.contrast > p.contrast_lost:
            return f"no snapshot stands out: contrast {e.contrast:.2f} > {p.contrast_lost:g}"
        risen = not self._known_idf_baseline() or self._risen(e)
        if e.off_odometry and math.isfinite(e.contrast) and e.contrast > p.contrast_off and risen:
            return (f"the best snapshot is off odometry by over {p.off_m:g} m, contrast {e.contrast:.2f} > "
                    f"{p.contrast_off:g}" + (f", best IDF {self._best:.4g} > {self._risen_above:.4g}"
                                             if self._known_idf_baseline() else ""))
        if e.above_tau and p.tau_stops:
            return "best IDF above tau"
        return ""

    def on_evidence(self, stamp, e):
        p = self.params
        if self.failed:
            return Verdict("failed", 0.0, self._reason, self._doubt(stamp))
        if self._since is None:   # the route's best IDFs before any doubt: what "risen" is measured against
            self._risen_above = self._idf_baseline() * (1.0 + p.rise_margin)
        if math.isfinite(e.best_idf):
            self._last_best.append(e.best_idf)
        self._best = float(np.median(self._last_best)) if self._last_best else math.nan
        why = self._why(e)
        if why:
            self._doubtful += 1
            self._good = 0
            self._reason = why
            if self._since is None:
                self._since = stamp
                self._recover_below = self._baseline() + p.recover_margin
        elif self._since is not None:
            if e.contrast > self._recover_below or self._risen(e):
                self._good = 0           # not doubtful, but not like the route either: the doubt goes on
            else:
                self._good += 1
                self._doubtful = 0
            if self._good >= p.recover_frames:
                self._since, self._good = None, 0
        else:
            if math.isfinite(e.contrast):
                self._recent.append(e.contrast)
            if math.isfinite(e.best_idf):
                self._best_idfs.append(e.best_idf)
        if self._since is None:
            self.state = "localized"
            return Verdict("localized", p.slow_scale if e.above_tau else 1.0,
                           "best IDF above tau" if e.above_tau else "")
        return self._doubting(stamp)

    def _baseline(self):
        """The baseline_percentile of the last baseline_results good contrasts before this doubt; inf until that
        many were seen (then any good result ends it)."""
        if len(self._recent) < self._recent.maxlen:
            return math.inf
        return float(np.percentile(self._recent, self.params.baseline_percentile))

    def _idf_baseline(self):
        """The baseline_percentile of the last baseline_results good best IDFs; inf until that many were seen."""
        if len(self._best_idfs) < self._best_idfs.maxlen:
            return math.inf
        return float(np.percentile(self._best_idfs, self.params.baseline_percentile))

    def _known_idf_baseline(self):
        return math.isfinite(self._risen_above)

    def _risen(self, e):
        """The window's best IDF (median of the last rise_frames) rose over (1 + rise_margin) x the route's before
        (False while not known)."""
        return math.isfinite(e.best_idf) and self._best > self._risen_above

    def _doubt(self, stamp):
        return 0.0 if self._since is None else max(0.0, stamp - self._since)

    def _doubting(self, stamp):
        p = self.params
        doubt = self._doubt(stamp)
        if doubt > p.abort_after:
            self.failed, self.state = True, "failed"
            return Verdict("failed", 0.0, self._reason, doubt,
                           failure=f"localization failure: {self._reason} for {doubt:.1f} s")
        stopping = self.state == "stopped" or (doubt >= p.stop_after and self._doubtful >= p.stop_frames)
        self.state = "stopped" if stopping else "slowing"
        return Verdict(self.state, 0.0 if stopping else p.slow_scale, self._reason, doubt)
