"""Route-following server core: one FollowRoute goal as a state machine (3.2.2).

The node feeds it what happens (plan answer, memory loaded, places
reached, hypotheses, chair status, localization failure, cancel) and asks
:meth:`RouteFollowing.outcome` after each event; the first outcome ends
the goal.  On every end the node stops the chair and unloads the aligner.
"""
from dataclasses import dataclass, field
from typing import List, Optional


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


class RouteFollowing:
    """State of one goal.

    Parameters
    ----------
    itinerary : list of str
    require_autonomous : bool
        Abort when the chair reports that autonomous mode is off (XenoStatus).
    """

    def __init__(self, itinerary, require_autonomous=True):
        self.itinerary = list(itinerary)
        self.require_autonomous = require_autonomous
        self.places = []          # the plan's places, in travel order
        self.load_stamp = None
        self.reached = []
        self.hypothesis = None    # (index, heading, idf)
        self._outcome = None
        self._early = {}          # load stamp -> places, heard before the load's answer came back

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

    def on_loaded(self, success, message, stamp):
        if not success:
            return self._end(False, f"image aligner could not load the plan: {message}")
        self.load_stamp = stamp
        if stamp in self._early:
            return self.on_places_reached(stamp, self._early.pop(stamp))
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
        if self.places and len(self.reached) >= len(self.places):
            return self._end(True, f"reached {self.places[-1]}")
        return None

    def on_hypothesis(self, index, heading, idf):
        self.hypothesis = (index, heading, idf)

    def feedback(self):
        index, heading, idf = self.hypothesis or (-1, 0.0, 0.0)
        return Feedback(list(self.reached), index, heading, idf)

    def on_status(self, autonomous_mode_enabled):
        if self.require_autonomous and not autonomous_mode_enabled:
            return self._end(False, "the chair left autonomous mode")
        return None

    def on_failure(self, reason):
        if self.load_stamp is None:
            return None
        return self._end(False, reason or "localization failure")

    def on_cancel(self):
        return self._end(False, "cancelled")
