"""Route-following server core: the FollowRoute action without ROS (3.2.2).

:class:`RouteFollowing` is one goal as a state machine: it is fed what
happens (plan answer, memory loaded, places reached, hypotheses, odometry,
chair status, the velocity controller's faults, localization failure, cancel) and :meth:`RouteFollowing.outcome`
is asked after each event; the first outcome ends the goal.  It also
watches the goal: no progress along the memory for ``no_progress_s`` or a
chair that turns on the spot (``max_turn_in_place`` of turning with less
than ``min_travel_m`` of travel) ends it, and success needs the hypothesis
to have settled on the last snapshot (``settle_count`` hypotheses in a
row on it, or on one within ``settle_m`` of travel before it), not only
the last place to have been passed once.

:class:`FollowRouteRunner` runs goals one after the other with the calls
it is given (plan, load, unload, feedback, clock, sleep): it plans and
loads beside its loop so that a cancel is honoured at once, and always
unloads what it loaded.  :meth:`FollowRouteRunner.stop_requested` is the
server's stop source (``stop/route_following``), which the node publishes
at a fixed rate (the stop multiplexer treats a silent source as a stop):

* true while a goal is planned and loaded (nothing may drive the chair
  on the way to a route that is not ready);
* false while the goal is followed;
* true for ``stop_after_s`` (1 s) after a goal ended, however it ended,
  so the chair comes to a standstill at once whatever was commanded last;
* false while no goal runs: the server has nothing to stop then, and a
  driver teaching a route or using teleop must be able to move the chair
  with the navigation system running.

Times are seconds of one monotonic clock passed in; nothing here reads a
clock or does I/O of its own.
"""
import math
import threading
from dataclasses import dataclass, field
from typing import Callable, List, Optional, Sequence

from .errors import ServiceUnavailable


@dataclass
class Outcome:
    success: bool
    reason: str
    places_reached: List[str] = field(default_factory=list)


@dataclass
class Feedback:
    places_reached: List[str]
    snapshot_index: int
    heading: float
    idf: float


@dataclass
class WatchdogParams:
    """When a goal that is not getting anywhere is ended (all positive; inf switches a check off)."""
    no_progress_s: float = 30.0            # [s] the hypothesis index has not advanced for this long
    max_turn_in_place_deg: float = 360.0   # [deg] of turning ...
    min_travel_m: float = 1.0              # [m] ... with less travel than this since the last progress
    settle_count: int = 3                  # hypotheses in a row on the last snapshot before success
    # [m] a snapshot this close before the last (odometry travel) counts as the last: the recorder's final
    # snapshot, taken where the driver stopped, can lie a few cm after the one before it, and the
    # hypotheses then alternate between the two while the chair drives on at the end speed.
    settle_m: float = 0.15

    def check(self):
        for name in ("no_progress_s", "max_turn_in_place_deg", "min_travel_m"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and not math.isnan(value) and value > 0):
                raise ValueError(f"route following watchdog parameter {name} must be > 0, got {value!r}")
        if not (isinstance(self.settle_count, int) and self.settle_count >= 1):
            raise ValueError(f"settle_count must be an integer >= 1, got {self.settle_count!r}")
        if not (isinstance(self.settle_m, (int, float)) and 0 <= self.settle_m < math.inf):
            raise ValueError(f"route following watchdog parameter settle_m must be >= 0 and finite, "
                             f"got {self.settle_m!r}")
        return self

    @property
    def max_turn_in_place(self):
        """``max_turn_in_place_deg`` in radians."""
        return math.radians(self.max_turn_in_place_deg)


@dataclass(frozen=True)
class RouteFollowingServerNodeParams:
    """The route_following_server node's parameters: ``~<field>``, section ``route_following_server``."""
    service_timeout: float = 10.0      # [s] waiting for the planner's and aligner's services
    no_progress_s: float = WatchdogParams.no_progress_s
    max_turn_in_place_deg: float = WatchdogParams.max_turn_in_place_deg
    min_travel_m: float = WatchdogParams.min_travel_m
    settle_count: int = WatchdogParams.settle_count
    settle_m: float = WatchdogParams.settle_m
    require_autonomous_mode: bool = True   # refuse goals while the chair's autonomous mode is off
    stop_after_s: float = 1.0          # [s] stop/route_following stays true this long after a goal
    stop_rate: float = 20.0            # [Hz] of stop/route_following (a silent source is a stop)

    def watchdog(self):
        return WatchdogParams(no_progress_s=self.no_progress_s, max_turn_in_place_deg=self.max_turn_in_place_deg,
                              min_travel_m=self.min_travel_m, settle_count=self.settle_count,
                              settle_m=self.settle_m).check()

    def check(self):
        for name in ("service_timeout", "stop_rate"):
            if not (0 < getattr(self, name) < math.inf):
                raise ValueError(f"~{name} must be positive and finite, got {getattr(self, name)}")
        if not 0 <= self.stop_after_s < math.inf:
            raise ValueError(f"~stop_after_s must be >= 0 and finite, got {self.stop_after_s}")
        self.watchdog()
        return self


class RouteFollowing:
    """State of one goal.

    Parameters
    ----------
    itinerary : list of str
    require_autonomous : bool
        Abort when the chair reports that autonomous mode is off (XenoStatus).
    watchdog : WatchdogParams or None
    memory_size : int
        Not known before the load; set by :meth:`on_loaded`.
    """

    def __init__(self, itinerary, require_autonomous=True, watchdog=None):
        self.itinerary = list(itinerary)
        self.require_autonomous = require_autonomous
        self.watchdog = (watchdog or WatchdogParams()).check()
        self.places = []          # the plan's places, in travel order
        self.load_stamp = None
        self.memory_size = 0
        self.reached = []
        self.hypothesis = None    # (index, heading, idf)
        self._outcome = None
        self._early = {}          # load stamp -> places, heard before the load's answer came back
        self._layouts = {}        # load stamp -> travel [m] to each snapshot, heard before the load's answer
        self.travel = []          # [m] odometry travel to each snapshot of this goal's memory (empty: unknown)
        self._settled = 0         # hypotheses in a row on the last snapshot
        self._progress = None     # (time, best index) of the last advance
        self._turn = 0.0          # |turning| [rad] since the last advance
        self._travel = 0.0        # travel [m] since the last advance
        self._pose = None         # last odometry (x, y, yaw)

    def _end(self, success, reason):
        if self._outcome is None:
            self._outcome = Outcome(success, reason, list(self.reached))
        return self._outcome

    def outcome(self):
        return self._outcome

    def on_plan(self, success, message, places):
        if not success:
            return self._end(False, f"planner error: {message}")
        self.places = list(places)
        return None

    def on_loaded(self, success, message, stamp, size=0, now=None):
        """The aligner's load answer; ``size`` snapshots, ``now`` starts the watchdog."""
        if not success:
            return self._end(False, f"image aligner could not load the plan: {message}")
        self.load_stamp = stamp
        self.memory_size = int(size)
        if now is not None:
            self._progress = (now, -1)
        if stamp in self._layouts:
            self.travel = self._layouts.pop(stamp)
        if stamp in self._early:
            return self.on_places_reached(stamp, self._early.pop(stamp))
        return None

    def _all_places_reached(self):
        return bool(self.places) and len(self.reached) >= len(self.places)

    def _check_success(self):
        # The localizer passes the last place when the hypothesis first reaches
        # its snapshot; the chair is there only once the hypothesis stays.
        if self._all_places_reached() and (self.memory_size <= 0 or self._settled >= self.watchdog.settle_count):
            return self._end(True, f"reached {self.places[-1]}")
        return None

    def on_places_reached(self, stamp, places):
        """A PlacesReached message; ignored unless it belongs to this goal's load.

        The localizer may answer the aligner's new layout before the load
        service's reply reaches us, so messages heard before it are kept.
        """
        if self.load_stamp is None and not self._outcome:
            self._early[stamp] = list(places)
            return None
        if stamp != self.load_stamp or self._outcome:
            return None
        self.reached = list(places)
        return self._check_success()

    def on_layout(self, stamp, travel):
        """The aligner's MemoryLayout: ``travel`` [m] along the memory to each snapshot.

        Kept for this goal's load only; like the places, a layout may be
        heard before the load's answer.
        """
        if self.load_stamp is None and not self._outcome:
            self._layouts[stamp] = list(travel)
        elif stamp == self.load_stamp:
            self.travel = list(travel)

    def _at_end(self, index):
        """Whether snapshot ``index`` counts as the last for settling (see WatchdogParams.settle_m)."""
        last = self.memory_size - 1
        if self.memory_size <= 0 or index < 0 or index > last:
            return False
        if index == last:
            return True
        if len(self.travel) != self.memory_size:
            return False
        return self.travel[last] - self.travel[index] <= self.watchdog.settle_m

    def on_hypothesis(self, index, heading, idf, now=None):
        self.hypothesis = (index, heading, idf)
        if self._at_end(index):
            self._settled += 1
        else:
            self._settled = 0
        if now is not None and self._progress is not None and index > self._progress[1]:
            self._progress = (now, index)
            self._turn = self._travel = 0.0
        if self._outcome is None:
            return self._check_success()
        return self._outcome

    def on_odometry(self, x, y, yaw):
        """Odometry pose [m, m, rad]: how far the chair turned and travelled since the last advance."""
        if self._pose is not None:
            px, py, pyaw = self._pose
            self._travel += math.hypot(x - px, y - py)
            self._turn += abs(math.remainder(yaw - pyaw, 2 * math.pi))
        self._pose = (x, y, yaw)

    def on_tick(self, now):
        """The watchdog, called at the loop's rate while the goal runs."""
        if self._outcome is not None or self._progress is None:
            return self._outcome
        w = self.watchdog
        since, index = self._progress
        if now - since > w.no_progress_s:
            where = "before the first snapshot" if index < 0 else f"at snapshot {index} of {self.memory_size}"
            return self._end(False, f"no progress: {where} for {now - since:.0f} s")
        if self._turn > w.max_turn_in_place and self._travel < w.min_travel_m:
            return self._end(False, f"turning on the spot: {math.degrees(self._turn):.0f} deg with "
                                    f"{self._travel:.2f} m of travel since snapshot {index}")
        return None

    def feedback(self):
        index, heading, idf = self.hypothesis or (-1, 0.0, 0.0)
        return Feedback(list(self.reached), index, heading, idf)

    def on_status(self, autonomous_mode_enabled):
        if self.require_autonomous and not autonomous_mode_enabled:
            return self._end(False, "the chair left autonomous mode")
        return None

    def on_drive_fault(self, status):
        """The velocity controller's status (``ok`` or the fault that stopped the chair).

        Its faults hold the chair until the command is zero, which a followed
        route never sends: without this the goal stood until ``no_progress_s``
        and then blamed the route.
        """
        if status and status != "ok":
            return self._end(False, f"the velocity controller stopped the chair: {status}")
        return None

    def on_failure(self, reason):
        if self.load_stamp is None:
            return None
        return self._end(False, reason or "localization failure")

    def on_cancel(self):
        return self._end(False, "cancelled")

    def on_error(self, reason):
        """Anything else that ends the goal (e.g. a service that did not answer)."""
        return self._end(False, reason)

    def on_shutdown(self):
        return self._end(False, "the server shut down")


@dataclass
class PlanAnswer:
    success: bool
    message: str
    segments: Sequence
    places: List[str]
    experiences: Sequence = ()      # other experiences of the segments (passed on to the load as they are)
    experience_of: Sequence = ()    # the segment index of each


@dataclass
class LoadAnswer:
    success: bool
    message: str
    stamp: object
    size: int


class FollowRouteRunner:
    """Runs FollowRoute goals one at a time with the calls it is given.

    Parameters
    ----------
    plan : callable (itinerary) -> PlanAnswer
    load : callable (segments, places, experiences, experience_of) -> LoadAnswer
    unload : callable () -> None
        Empty the aligner.  May be called while a load is still running
        (the aligner aborts it); it is called again if that load succeeds late.
    publish_feedback : callable (Feedback) -> None
    clock : callable () -> float
        Monotonic seconds.
    sleep : callable (seconds) -> None
    require_autonomous : bool
    watchdog : WatchdogParams or None
    period : float
        Loop period [s]: a cancel ends the goal within one period.
    stop_after_s : float
        How long the stop source stays true after a goal ended [s].
    log : callable (str) -> None

    All four call arguments may raise :class:`ServiceUnavailable`.
    """

    def __init__(self, plan, load, unload, publish_feedback, clock, sleep, require_autonomous=True,
                 watchdog=None, period=0.02, stop_after_s=1.0, log=lambda message: None):
        self._plan, self._load, self._unload = plan, load, unload
        self._publish_feedback = publish_feedback
        self.clock, self.sleep = clock, sleep
        self.require_autonomous = require_autonomous
        self.watchdog = (watchdog or WatchdogParams()).check()
        self.period = float(period)
        self.stop_after_s = float(stop_after_s)
        self.log = log
        self._ended_at = None   # clock time the last goal ended
        self.lock = threading.Lock()
        self.goal: Optional[RouteFollowing] = None
        self._cleanup: Optional[threading.Thread] = None

    # -- events from the node's subscribers (any thread) --------------------------------------------
    def _with_goal(self, fn):
        with self.lock:
            if self.goal is not None:
                fn(self.goal)

    def on_places_reached(self, stamp, places):
        self._with_goal(lambda g: g.on_places_reached(stamp, list(places)))

    def on_layout(self, stamp, travel):
        self._with_goal(lambda g: g.on_layout(stamp, list(travel)))

    def on_hypothesis(self, index, heading, idf):
        now = self.clock()
        self._with_goal(lambda g: g.on_hypothesis(index, heading, idf, now))

    def on_failure(self, stamp, reason):
        self._with_goal(lambda g: g.on_failure(reason) if stamp == g.load_stamp else None)

    def on_status(self, autonomous_mode_enabled):
        self._with_goal(lambda g: g.on_status(autonomous_mode_enabled))

    def on_drive_status(self, status):
        self._with_goal(lambda g: g.on_drive_fault(status))

    def on_odometry(self, x, y, yaw):
        self._with_goal(lambda g: g.on_odometry(x, y, yaw))

    def stop_requested(self):
        """The stop source now (see the module docstring)."""
        now = self.clock()
        with self.lock:
            g = self.goal
            if g is not None:
                return g.load_stamp is None or g.outcome() is not None
            return self._ended_at is not None and now - self._ended_at < self.stop_after_s

    # -- one goal ---------------------------------------------------------------------------------------
    def _prepare(self, rf, itinerary, loaded):
        """Plan and load (long: the aligner preprocesses every snapshot); runs beside the loop."""
        try:
            answer = self._plan(list(itinerary))
        except ServiceUnavailable as exc:
            with self.lock:
                rf.on_error(f"planner not available: {exc}")
            return
        with self.lock:
            if rf.on_plan(answer.success, answer.message, answer.places) is not None:
                return
        try:
            reply = self._load(answer.segments, answer.places, answer.experiences, answer.experience_of)
        except ServiceUnavailable as exc:
            with self.lock:
                rf.on_error(f"image aligner not available: {exc}")
            return
        with self.lock:
            if reply.success:
                loaded.set()
            ended = rf.outcome() is not None
            if not ended:
                rf.on_loaded(reply.success, reply.message, reply.stamp, reply.size, self.clock())
        if ended and reply.success:
            self._safe_unload()   # the goal ended while this load ran: do not leave it loaded

    def _safe_unload(self):
        try:
            self._unload()
        except ServiceUnavailable as exc:
            self.log(f"could not unload the aligner: {exc}")

    def execute(self, itinerary, preempt_requested: Callable[[], bool], shutdown: Callable[[], bool]) -> Outcome:
        """Follow one goal until it ends; returns its outcome (the chair is stopped by then)."""
        if self._cleanup is not None:
            self._cleanup.join()   # an earlier goal's late load must not unload this goal's memory
        rf = RouteFollowing(itinerary, self.require_autonomous, self.watchdog)
        loaded = threading.Event()
        with self.lock:
            self.goal = rf
        worker = threading.Thread(target=self._prepare, args=(rf, itinerary, loaded), daemon=True)
        worker.start()
        last_feedback = None
        try:
            while True:
                with self.lock:
                    if preempt_requested():
                        rf.on_cancel()
                    elif shutdown():
                        rf.on_shutdown()
                    rf.on_tick(self.clock())
                    outcome = rf.outcome()
                    fb = rf.feedback()
                if outcome is not None:
                    break
                key = (tuple(fb.places_reached), fb.snapshot_index, fb.heading, fb.idf)
                if key != last_feedback:
                    self._publish_feedback(fb)
                    last_feedback = key
                self.sleep(self.period)
        finally:
            with self.lock:
                self.goal = None
                self._ended_at = self.clock()   # stop_requested() is True for stop_after_s from here

        def cleanup():
            if worker.is_alive():
                self._safe_unload()     # aborts a load still in progress
                worker.join()           # a late load unloads itself
            elif loaded.is_set():
                self._safe_unload()
        self._cleanup = threading.Thread(target=cleanup, daemon=True)
        self._cleanup.start()
        return outcome
