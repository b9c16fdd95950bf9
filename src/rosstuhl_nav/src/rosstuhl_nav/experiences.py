"""Multi-experience memories: other teachings of a plan's segments beside its own (VT&R3's multi-experience
localization).

A route taught again under another appearance (dusk, night, another
season) is a memory of its own with the same places; the planner lists
its segments as *experiences* of the plan's segments
(:func:`rosstuhl_nav.planner.experiences_of`).  The image aligner loads
each experience's snapshots beside the plan's and compares every current
view with the window in each experience too:

- :func:`experience_mapping` lines an experience up with its segment of
  the plan: each plan snapshot of the segment gets the experience snapshot
  at the same fraction of the segment's odometry travel (each teaching's
  own odometry, so a different scale or a slightly longer drive does not
  shift it); without odometry, the same fraction of the snapshot count.
- :func:`best_experience` takes, per view, the experience whose best IDF
  over the window is lowest (ties: the plan's own memory, then the
  earlier experience) and reports the window's IDFs, headings and
  off-route directions from it, so one view's numbers come from one
  teaching (the lost detector's contrast compares like with like); the
  entries of the window that experience does not cover keep the plan's.

Experience numbers: 0 is the plan's own memory; ``k >= 1`` the k-th
experience of the load (``MemoryLayout.experiences[k - 1]``).  This
module needs no ROS.
"""
from dataclasses import dataclass
from typing import List, Sequence

import numpy as np


@dataclass
class Experience:
    """One experience of one segment of the loaded plan."""
    number: int            # >= 1: its number in the load (experience 0 is the plan's own memory)
    name: str              # the memory it comes from (experiences of one memory compete as one)
    segment: int           # the plan's segment it is an experience of
    memory: object         # its snapshots: a rosstuhl_nav.image_aligner.SyntheticMemory of that one segment
    lo: int                # the plan snapshots lo..hi (inclusive) it covers
    hi: int
    mapping: np.ndarray    # (hi - lo + 1,) int: the experience snapshot of each plan snapshot lo..hi

    def covers(self, indexes):
        """(K,) bool: which plan snapshot ``indexes`` this experience covers."""
        indexes = np.asarray(indexes)
        return (indexes >= self.lo) & (indexes <= self.hi)

    def snapshots_of(self, indexes):
        """The experience snapshot of each plan snapshot in ``indexes`` (all covered)."""
        return self.mapping[np.asarray(indexes, dtype=np.int64) - self.lo]


def segment_span(segment_starts, size, segment):
    """(ref, lo, hi) of ``segment`` in a plan of ``size`` snapshots with first indexes ``segment_starts``.

    ``lo .. hi`` are the snapshots that belong to it (inclusive); ``ref`` is
    where it starts along the route: its first place, which is the previous
    segment's last snapshot where two segments share their junction (the
    aligner keeps it once), so ``ref = lo - 1`` for every segment but the
    first.
    """
    starts = [int(s) for s in segment_starts] or [0]
    if not 0 <= segment < len(starts):
        raise ValueError(f"segment {segment} of a plan of {len(starts)} segments")
    lo = starts[segment]
    hi = (starts[segment + 1] if segment + 1 < len(starts) else int(size)) - 1
    if hi < lo:
        raise ValueError(f"segment {segment} holds no snapshots (starts {starts}, size {size})")
    return (lo - 1 if segment > 0 else lo), lo, hi


def fractions(travel, ref, indexes):
    """Where ``indexes`` lie along the span from ``ref`` to ``indexes[-1]``: 0 at ``ref``, 1 at the last.

    ``travel``: (N,) [m] distance along the memory to each snapshot, or
    empty (unknown): then snapshot counts instead.  A span of no length
    (a one-snapshot segment, a chair that stood) gives 0 everywhere but 1 at
    the last snapshot.
    """
    indexes = np.asarray(indexes, dtype=np.int64)
    travel = np.asarray(travel, dtype=float)
    if len(travel):
        along = travel[indexes] - travel[ref]
    else:
        along = (indexes - ref).astype(float)
    total = along[-1]
    if not total > 0:
        out = np.zeros(len(indexes))
        out[-1] = 1.0
        return out
    return np.clip(along / total, 0.0, 1.0)


def match_fractions(plan, experience):
    """(len(plan),) int: for each plan fraction the experience snapshot of the nearest fraction (ties: earlier).

    Both arrays non-decreasing in [0, 1].
    """
    plan, experience = np.asarray(plan, dtype=float), np.asarray(experience, dtype=float)
    right = np.clip(np.searchsorted(experience, plan, side="left"), 0, len(experience) - 1)
    left = np.clip(right - 1, 0, len(experience) - 1)
    take_left = np.abs(plan - experience[left]) <= np.abs(experience[right] - plan)
    return np.where(take_left, left, right).astype(np.int64)


def experience_mapping(plan_travel, segment_starts, size, segment, experience_travel, experience_size):
    """(lo, hi, mapping): the plan snapshots lo..hi of ``segment`` and the experience snapshot of each.

    ``plan_travel`` / ``experience_travel``: (N,) [m] along each memory
    (:meth:`SyntheticMemory.travel`; empty when unknown, then snapshot
    counts).  The experience is one segment in travel order (its first
    snapshot at the segment's first place, its last at the second place);
    travel known for only one of the two uses counts for both.
    """
    ref, lo, hi = segment_span(segment_starts, size, segment)
    if experience_size < 1:
        raise ValueError("an experience without snapshots")
    known = len(plan_travel) > 0 and len(experience_travel) > 0
    plan_f = fractions(plan_travel if known else [], ref, np.arange(ref, hi + 1))
    exp_f = fractions(experience_travel if known else [], 0, np.arange(experience_size))
    mapping = match_fractions(plan_f, exp_f)
    return lo, hi, mapping[lo - ref:]


@dataclass
class Comparison:
    """One experience's answer to a view: the window entries it covers and its numbers for them."""
    number: int            # its experience number (>= 1)
    name: str              # its memory (experiences of one memory compete together)
    entries: np.ndarray    # (M,) int: positions in the window's arrays
    idfs: np.ndarray       # (M,) float
    headings: np.ndarray   # (M,) float [rad]
    offsets: np.ndarray    # (M,) float Tx, or empty where off-route is off


def best_experience(idfs, headings, offsets, comparisons: Sequence[Comparison]):
    """The window's numbers from the experience that matches the view best.

    Parameters
    ----------
    idfs, headings, offsets : (K,) arrays of the plan's own memory (``offsets`` may be empty)
    comparisons : the experiences' :class:`Comparison` of the same view

    Returns
    -------
    (idfs, headings, offsets, experiences): the arrays with the winner's
    entries in place of the plan's, and (K,) int the experience number each
    entry comes from (0: the plan's own).  The winner is the memory whose
    lowest IDF over the entries it covers is lowest; the plan's own memory
    wins ties, then the memory of the lower experience number.
    """
    idfs, headings = np.array(idfs, dtype=float), np.array(headings, dtype=float)
    offsets = np.array(offsets, dtype=float)
    numbers = np.zeros(len(idfs), dtype=np.int64)
    best = float(np.min(idfs)) if len(idfs) else np.inf
    groups = {}
    for c in comparisons:
        if len(c.entries):
            groups.setdefault(c.name, []).append(c)
    winner: List[Comparison] = []
    for name in sorted(groups, key=lambda n: min(c.number for c in groups[n])):
        low = min(float(np.min(c.idfs)) for c in groups[name])
        if low < best:
            best, winner = low, groups[name]
    for c in winner:
        idfs[c.entries], headings[c.entries], numbers[c.entries] = c.idfs, c.headings, c.number
        if len(offsets) and len(c.offsets):
            offsets[c.entries] = c.offsets
    return idfs, headings, offsets, numbers
