"""The Remote: what a user interface may ask of ROSStuhl, without ROS (dissertation 3.2.2).

The command-line remote, the UDP proxy and the Kivy GUI hold a
:class:`Remote` and nothing else of the system, so each is tested against a
fake Remote, and :class:`rosstuhl_gui.ros_remote.RosRemote` is the one
implementation that talks to the real nodes (actionlib, rospy).

Every method takes a ``timeout`` in seconds (``None``: the Remote's
default) and raises :class:`RemoteError` naming what failed: the server or
service that did not answer, the goal that was rejected, the planner's
message.  Callbacks (``on_progress``, ``on_done``) arrive on a thread of the
Remote, never on the caller's: a GUI must hand them to its own loop.
"""
import abc
import threading
from dataclasses import dataclass
from typing import Callable, List, Optional, Tuple

from .errors import RosstuhlGuiError
from .preflight_gate import Gate, Preflight, PreflightCheck, repeat_gate

__all__ = ["RemoteError", "MemorySummary", "Leg", "PlanPreview", "Progress", "FollowResult",
           "ChairStatus", "TeachResult", "TeachState", "Views", "Remote", "SNAPSHOT_DISTANCE_M",
           "Preflight", "PreflightCheck", "Gate"]

#: The recorder keeps a snapshot every 0.5 m of travel and also after every
#: 15 deg of turning (docs/navigation.md), so snapshots lie at most 0.5 m
#: apart: the route length shown before a start, estimated from the snapshot
#: count, is an upper bound that overestimates curvy routes.
SNAPSHOT_DISTANCE_M = 0.5


class RemoteError(RosstuhlGuiError):
    """An operation of a Remote that failed; ``str()`` is one line naming what failed."""

    def __init__(self, operation, reason):
        super().__init__(f"{operation}: {reason}")
        self.operation = operation
        self.reason = reason


@dataclass(frozen=True)
class MemorySummary:
    """One visual memory (a demonstration session) as the indexer lists it."""
    name: str
    snapshot_count: int
    places: Tuple[str, ...]           # in the order they were visited


@dataclass(frozen=True)
class Leg:
    """One segment of a plan: ``memory``'s snapshots between two places."""
    from_place: str
    to_place: str
    memory: str
    reverse: bool                     # travelled from the demonstration's end back to its start
    snapshot_count: int               # snapshots of this segment, both ends included


@dataclass(frozen=True)
class PlanPreview:
    """What following an itinerary would do, before it starts."""
    itinerary: Tuple[str, ...]
    places: Tuple[str, ...]           # every place passed, itinerary places and those between them
    legs: Tuple[Leg, ...]             # legs[i] goes from places[i] to places[i + 1]
    snapshot_count: int               # snapshots of the synthetic memory (junctions counted once)

    @property
    def reversed_legs(self):
        return tuple(i for i, leg in enumerate(self.legs) if leg.reverse)

    @property
    def length_m(self):
        """Route length estimated from the snapshot spacing [m]: an upper bound (turns add snapshots)."""
        return max(0, self.snapshot_count - 1) * SNAPSHOT_DISTANCE_M


def itinerary_reached(reached, itinerary):
    """The itinerary's places among ``reached`` (every place of the plan passed so far), in itinerary order.

    The plan passes places between the itinerary's (and one place may be passed twice on a loop): only
    an itinerary place reached after the ones before it counts, so a counter of them reads "2 of 3",
    never "6 of 5".
    """
    out = []
    for place in reached:
        if len(out) < len(itinerary) and place == itinerary[len(out)]:
            out.append(place)
    return out


@dataclass(frozen=True)
class Progress:
    """Feedback while a route is followed."""
    places: Tuple[str, ...]           # the itinerary's places, in order (the plan's where it is not known)
    places_reached: Tuple[str, ...]   # those reached so far, in order (:func:`itinerary_reached`)
    snapshot_index: int               # -1: not localized yet
    heading: float                    # [rad], + = left (CCW)
    idf: float                        # image difference of the matched snapshot (lower = more similar)
    lost: str = ""                    # the localizer's status line ("localized", "lost: slowing (...)", ...)

    @property
    def total(self):
        return len(self.places)

    @property
    def lost_line(self):
        """What the Following screen shows while the localizer doubts (slowing or lost), else ""."""
        return "" if self.lost in ("", "localized") else self.lost

    @property
    def current_place(self):
        """The place driven to now (None once all are reached)."""
        n = len(self.places_reached)
        return self.places[n] if n < len(self.places) else None


@dataclass(frozen=True)
class FollowResult:
    success: bool
    reason: str                       # "reached C", "cancelled", "planner error: ...", ...
    places_reached: Tuple[str, ...]


@dataclass(frozen=True)
class ChairStatus:
    battery_percentage: int           # -1: not reported yet
    gear: int                         # 0: not known yet
    autonomous: bool
    can_connected: bool
    stopped: bool
    age_s: float                      # seconds since the chair's status was heard


@dataclass(frozen=True)
class TeachResult:
    session: str
    snapshot_count: int
    places: Tuple[str, ...]


@dataclass(frozen=True)
class TeachState:
    """A running demonstration: its session, the places chosen for it and those marked so far.

    The driver chooses the places up front or as they go (dissertation 3.2.2);
    marking the last chosen place ends the demonstration (:meth:`Remote.mark_place`).
    """
    session: str
    chosen: Tuple[str, ...]           # every chosen place in route order, the marked ones first
    marked: Tuple[str, ...]
    ends_at_last: bool = True         # places were chosen: the last one's mark ends it (else stop_teach)

    @property
    def remaining(self):
        return self.chosen[len(self.marked):]

    @property
    def next_place(self):
        """The place driven to now (None: none chosen beyond the marked ones)."""
        rest = self.remaining
        return rest[0] if rest else None

    @property
    def next_is_last(self):
        """Marking the next place ends the demonstration (the last of two or more chosen)."""
        return self.ends_at_last and len(self.remaining) == 1 and len(self.chosen) >= 2


@dataclass(frozen=True)
class Views:
    """The live picture: the current panorama and the matched snapshot (grey uint8 arrays or None)."""
    current: object = None
    snapshot: object = None
    heading: float = 0.0              # [rad], + = left


class Remote(abc.ABC):
    """The ROS-free interface of ROSStuhl for user interfaces.

    Parameters
    ----------
    timeout : float
        Default timeout of every call [s].
    """

    def __init__(self, timeout=10.0):
        self.timeout = float(timeout)
        self._teach: Optional[TeachState] = None

    def _timeout(self, timeout):
        return self.timeout if timeout is None else float(timeout)

    # --- memories and plans -------------------------------------------------
    @abc.abstractmethod
    def memories(self, rescan=False, timeout=None) -> List[MemorySummary]:
        """The visual memories in the storage."""

    def places(self, rescan=False, timeout=None) -> List[str]:
        """Every known place name, sorted (``rescan``: the indexer reads the storage first)."""
        return sorted({p for m in self.memories(rescan=rescan, timeout=timeout) for p in m.places})

    @abc.abstractmethod
    def plan(self, itinerary, timeout=None) -> PlanPreview:
        """Plan ``itinerary`` (place names in order) without moving; RemoteError with the planner's message."""

    # --- following ------------------------------------------------------------
    def start_follow(self, itinerary, on_progress: Optional[Callable[[Progress], None]] = None,
                     on_done: Optional[Callable[[FollowResult], None]] = None, timeout=None) -> PlanPreview:
        """Start following ``itinerary``; returns once the goal is accepted (with its plan).

        Raises RemoteError when a preflight check fails (:meth:`repeat_gate`,
        nothing is sent then), the server is missing, the plan fails or a goal
        of this Remote is already running.
        """
        gate = self.repeat_gate()
        if not gate.allowed:
            raise RemoteError("follow", gate.text)
        return self._start_follow(itinerary, on_progress, on_done, timeout)

    @abc.abstractmethod
    def _start_follow(self, itinerary, on_progress, on_done, timeout) -> PlanPreview:
        """start_follow once the preflight allows it."""

    # --- preflight ------------------------------------------------------------
    def preflight(self) -> Optional[Preflight]:
        """The latest preflight report (None: no preflight heard, or a Remote that cannot hear one)."""
        return None

    def repeat_gate(self) -> Gate:
        """Whether a repeat may start now, and why (rosstuhl_gui.preflight_gate.repeat_gate)."""
        return repeat_gate(self.preflight())

    @abc.abstractmethod
    def cancel(self, timeout=None) -> Optional[FollowResult]:
        """Cancel the route being followed (this Remote's goal, else any goal on the server).

        Returns when the server has ended the goal (it publishes the stop at
        every end), with this Remote's result, or None when none was running.
        """

    @abc.abstractmethod
    def is_following(self) -> bool:
        """True while a goal of this Remote runs."""

    @abc.abstractmethod
    def wait(self, timeout=None) -> Optional[FollowResult]:
        """The result of this Remote's last goal, waiting up to ``timeout`` (None: not ended yet)."""

    def progress(self) -> Optional[Progress]:
        """The latest feedback of the running goal (None before the first)."""
        return None

    def current_route(self) -> Optional[Progress]:
        """The route the system follows now, whoever started it (None when idle).

        A GUI shows it, so a route started by another remote or a script is
        visible and its STOP works (:meth:`cancel` cancels any goal).
        """
        if not self.is_following():
            return None
        return self.progress()

    def follow(self, itinerary, on_progress=None, timeout=None) -> FollowResult:
        """Follow ``itinerary`` to its end (blocking); ``timeout`` bounds the start only."""
        self.start_follow(itinerary, on_progress=on_progress, timeout=timeout)
        while True:
            result = self.wait(0.1)
            if result is not None:
                return result

    def take_notices(self) -> List[str]:
        """One-line notices about the chair since the last call (e.g. the driver took over), oldest first."""
        return []

    def views(self) -> Views:
        """The live picture; a Remote without one returns empty Views."""
        return Views()

    # --- teaching -------------------------------------------------------------
    @abc.abstractmethod
    def _start_recording(self, prefix, timeout) -> str:
        """Start a session; returns its name."""

    @abc.abstractmethod
    def _mark_place(self, place, timeout):
        """Mark ``place`` in the running session."""

    @abc.abstractmethod
    def _stop_recording(self, timeout) -> Tuple[str, int]:
        """Stop the session; returns (session, snapshot count)."""

    def start_teach(self, prefix="", places=(), timeout=None) -> str:
        """Start a demonstration session; returns its name.

        ``places``: the places chosen up front, in route order (more may be
        chosen as the chair goes: :meth:`choose_places`).  Without any, the
        demonstration runs until :meth:`stop_teach`.
        """
        places = self._clean(places)
        name = self._start_recording(prefix, self._timeout(timeout))
        self._teach = TeachState(name, places, (), bool(places))
        return name

    @staticmethod
    def _clean(places):
        out = tuple(str(p).strip() for p in places)
        if any(not p for p in out):
            raise RemoteError("choose places", "empty place name")
        return out

    def teach_state(self) -> Optional[TeachState]:
        """The running demonstration (None when none runs)."""
        return self._teach

    def choose_places(self, places):
        """Replace the places not yet marked by ``places`` (in route order); the marked ones stay."""
        t = self._teach
        if t is None:
            raise RemoteError("choose places", "not teaching: start a demonstration first")
        self._teach = TeachState(t.session, t.marked + self._clean(places), t.marked, True)

    def mark_place(self, place=None, timeout=None) -> Optional[TeachResult]:
        """The chair is at ``place`` now (None: the next chosen place).

        A place that is not the next chosen one is marked and inserted before
        it.  When the last chosen place is marked the demonstration ends by
        itself (dissertation 3.2.2): the session is stopped and its
        TeachResult returned; otherwise None.
        """
        t = self._teach
        if place is None:
            place = t.next_place if t is not None else None
            if place is None:
                raise RemoteError("mark place", "no place chosen to mark next")
        place = str(place).strip()
        if not place:
            raise RemoteError("mark place", "empty place name")
        self._mark_place(place, self._timeout(timeout))
        if t is None:                        # a session this Remote did not start (e.g. the CLI restarted)
            return None
        last = t.next_is_last and t.next_place == place
        rest = t.remaining[1:] if t.next_place == place else t.remaining
        self._teach = TeachState(t.session, t.marked + (place,) + rest, t.marked + (place,), t.ends_at_last)
        if not last:                         # one chosen place is where the route starts, not a route
            return None
        return self.stop_teach(max(self._timeout(timeout), 60.0))

    def stop_teach(self, timeout=None) -> TeachResult:
        """Stop the session: the recorder filters it into snapshots."""
        session, count = self._stop_recording(self._timeout(timeout))
        places = self._teach.marked if self._teach is not None else ()
        self._teach = None
        return TeachResult(session, count, places)

    def teach(self, places, prefix="", at_place: Callable[[str], bool] = lambda place: True,
              timeout=None) -> TeachResult:
        """A whole demonstration: start, ``at_place(p)`` returns when the chair is at p, mark, ..., stop.

        It ends at the last place by itself; ``at_place`` returning False ends
        it early (it is still stopped and kept).  The session is stopped
        whatever happens.
        """
        places = list(places)
        self.start_teach(prefix, places, timeout)
        result = None
        try:
            for p in places:
                if not at_place(p):
                    break
                result = self.mark_place(p, timeout)
        finally:
            if result is None:
                result = self.stop_teach(timeout)
        return result

    # --- the chair --------------------------------------------------------------
    @abc.abstractmethod
    def status(self, timeout=None) -> ChairStatus:
        """The chair's latest status (waits up to ``timeout`` for the first)."""

    def close(self):
        """Release what the Remote holds (subscriptions, sockets)."""


class ResultBox:
    """One goal's end, set once from a Remote's thread and awaited by others."""

    def __init__(self):
        self._event = threading.Event()
        self.result: Optional[FollowResult] = None

    def set(self, result):
        if not self._event.is_set():
            self.result = result
            self._event.set()

    def wait(self, timeout):
        self._event.wait(timeout)
        return self.result

    @property
    def done(self):
        return self._event.is_set()


def plan_preview(itinerary, places, legs):
    """A PlanPreview whose snapshot count counts each junction between legs once."""
    count = sum(leg.snapshot_count for leg in legs) - max(0, len(legs) - 1)
    return PlanPreview(tuple(itinerary), tuple(places), tuple(legs), max(0, count))
