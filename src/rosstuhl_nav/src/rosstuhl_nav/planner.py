"""Planner core: itinerary -> synthetic visual memory definition (dissertation 3.2.2).

An undirected graph whose nodes are places and whose edges are memory
segments between consecutive places, weighted by their snapshot count
(snapshots are at most 0.5 m apart, closer in turns, so the weight
grows with travel distance and turning).  Each leg of
the itinerary is a Dijkstra shortest path (networkx).

Multi-experience memories (VT&R3's multi-experience localization): a
route taught again, under another appearance, as a memory of its own with
the same place names gives a second segment between the same two places.
The cheapest segment is the plan's; every other segment between the same
two places, taught the same way round and with a snapshot count within
:data:`EXPERIENCE_RATIO` of it (a detour is no experience of the same
road), is an *experience* of it, up to ``max_experiences`` per segment
(:func:`experiences_of`).  The image aligner compares each view with
every experience too and steers by the best (docs/navigation.md).
"""
from dataclasses import dataclass, field
from typing import List, Tuple

import networkx as nx
from omnicam.text_files import one_line, short

from .errors import NavError


# Bounds of one plan (docs/navigation.md, planner): longer itineraries or plans are refused.
MAX_PLACES = 100
MAX_SNAPSHOTS = 0              # 0: no limit on the plan's snapshots (the image aligner refuses what RAM cannot hold)
MAX_EXPERIENCES = 3            # other experiences of one segment loaded beside it; 0: the plan's memories only
# An experience's snapshot count lies within this factor of the planned segment's (both ways): the same
# road taught again differs by a snapshot or two, a detour between the same places by far more.
EXPERIENCE_RATIO = 1.5


@dataclass(frozen=True)
class PlannerNodeParams:
    """The planner node's parameters: ``~<field>``, section ``planner`` of config/navigation.yaml."""
    index_timeout: float = 5.0          # [s] waiting for the indexer's service
    max_places: int = MAX_PLACES        # longer itineraries are refused
    max_snapshots: int = MAX_SNAPSHOTS  # > 0: plans needing more are refused; 0: no limit
    max_experiences: int = MAX_EXPERIENCES   # other experiences per segment (same places, same way); 0: none

    def check(self):
        if not 0 < self.index_timeout < float("inf"):
            raise ValueError(f"~index_timeout must be positive and finite, got {self.index_timeout}")
        if self.max_places < 1:
            raise ValueError(f"~max_places must be >= 1, got {self.max_places}")
        if self.max_snapshots < 0:
            raise ValueError(f"~max_snapshots must be >= 0 (0: no limit), got {self.max_snapshots}")
        if not 0 <= self.max_experiences <= 100:
            raise ValueError(f"~max_experiences must be in 0..100 (0: none), got {self.max_experiences}")
        return self


class PlanningError(NavError):
    """An itinerary that cannot be planned; the message says why, for the user."""


@dataclass
class PlannedSegment:
    memory: str
    start: int          # ns, time at the segment's first place in travel order... see ``reverse``
    end: int
    reverse: bool
    from_place: str
    to_place: str
    snapshot_count: int


@dataclass
class Plan:
    segments: List[PlannedSegment] = field(default_factory=list)
    places: List[str] = field(default_factory=list)
    # Other experiences of the segments: (index into ``segments``, the experience as a PlannedSegment of
    # its own memory between the same two places, travelled the same way round)
    experiences: List[Tuple[int, PlannedSegment]] = field(default_factory=list)

    @property
    def snapshot_count(self):
        return sum(s.snapshot_count for s in self.segments)


def build_graph(memories):
    """Graph of places; between two places the cheapest segment is the edge's, the others its ``segments``.

    Parameters
    ----------
    memories : iterable of :class:`rosstuhl_nav.indexer.IndexedMemory`

    Each edge holds ``segment`` (the cheapest: fewest snapshots, then memory
    name, then start time) and ``segments`` (every segment between its two
    places in that order, the cheapest first: the candidates of
    :func:`experiences_of`).
    """
    graph = nx.Graph()
    for memory in memories:
        for place, _ in memory.places:
            graph.add_node(place)
        for seg in memory.segments():
            a, b = seg.start_place, seg.end_place
            key = (seg.snapshot_count, seg.memory, seg.start)  # deterministic tie-break
            old = graph.get_edge_data(a, b)
            every = sorted((old["segments"] if old else []) + [(key, seg)], key=lambda ks: ks[0])
            graph.add_edge(a, b, weight=every[0][1].snapshot_count, segment=every[0][1], key=every[0][0],
                           segments=every)
    return graph


def experiences_of(graph, u, v, max_experiences=MAX_EXPERIENCES):
    """Other experiences of the planned segment from place ``u`` to ``v``: PlannedSegment list, best first.

    A candidate is another memory's segment between the same two places
    (``graph``'s edge ``segments``) taught the same way round as the
    planned one (so its views face the same way along the travel), with a
    snapshot count within :data:`EXPERIENCE_RATIO` of the planned one's; one
    per memory (its cheapest), at most ``max_experiences``.
    """
    edge = graph.edges[u, v]
    planned = edge["segment"]
    forward = planned.start_place == u
    out, memories = [], {planned.memory}
    for _, seg in edge["segments"]:
        if len(out) >= max_experiences:
            break
        if seg.memory in memories or (seg.start_place == u) != forward:
            continue
        ratio = seg.snapshot_count / max(planned.snapshot_count, 1)
        if not 1 / EXPERIENCE_RATIO <= ratio <= EXPERIENCE_RATIO:
            continue
        memories.add(seg.memory)
        out.append(PlannedSegment(seg.memory, seg.start, seg.end, not forward, u, v, seg.snapshot_count))
    return out


def plan(graph, itinerary, max_places=MAX_PLACES, max_snapshots=MAX_SNAPSHOTS, max_experiences=MAX_EXPERIENCES):
    """Plan a route through ``itinerary`` (list of place names).

    Each planned segment's other experiences (:func:`experiences_of`, at
    most ``max_experiences`` each) are in the plan's ``experiences``; they
    count towards no limit here (the image aligner checks its RAM).

    Returns a :class:`Plan`; raises :class:`PlanningError` for an empty or
    one-place itinerary, an unknown place, a place repeated back to back,
    or a leg with no path.  A segment is reversed when it is travelled from
    its demonstration's end place to its start place; start and end are
    always the demonstration times (start < end), as the aligner reads them.
    """
    if len(itinerary) > max_places:
        raise PlanningError(f"itinerary of {len(itinerary)} places: more than the limit of {max_places}")
    itinerary = [str(p).strip() for p in itinerary]
    if len(itinerary) == 0:
        raise PlanningError("empty itinerary: give at least two places")
    if len(itinerary) == 1:
        raise PlanningError(f"itinerary has only one place ({short(itinerary[0])}): give at least two")
    unknown = [p for p in itinerary if p not in graph]
    if unknown:
        # Cut: a place name comes from a goal and the message goes back into its status (1 MB names were echoed).
        known = one_line(", ".join(sorted(graph.nodes)) or "none")
        raise PlanningError(f"unknown place(s): {one_line(', '.join(map(repr, unknown)))} (known: {known})")
    for a, b in zip(itinerary, itinerary[1:]):
        if a == b:
            raise PlanningError(f"place {short(a)} is repeated back to back in the itinerary")
    result = Plan(places=[itinerary[0]])
    for a, b in zip(itinerary, itinerary[1:]):
        try:
            path = nx.dijkstra_path(graph, a, b, weight="weight")
        except nx.NetworkXNoPath:
            raise PlanningError(f"no route from {a!r} to {b!r}: no visual memory connects them") from None
        for u, v in zip(path, path[1:]):
            seg = graph.edges[u, v]["segment"]
            reverse = seg.start_place != u
            result.experiences += [(len(result.segments), e) for e in experiences_of(graph, u, v, max_experiences)]
            result.segments.append(PlannedSegment(seg.memory, seg.start, seg.end, reverse, u, v,
                                                  seg.snapshot_count))
            result.places.append(v)
        if max_snapshots and result.snapshot_count > max_snapshots:
            raise PlanningError(f"the plan needs more than {max_snapshots} snapshots (the limit) by "
                                f"{a!r} -> {b!r}: split the itinerary")
    return result


# -- the node's logic: the Plan service from the indexer's answer ------------------------------------
def memories_from_index(memories):
    """rosstuhl_nav/MemoryIndex messages (the Index answer) -> :class:`rosstuhl_nav.indexer.IndexedMemory` list."""
    from .indexer import IndexedMemory
    return [IndexedMemory.from_index(m.name, m.snapshot_count, m.places, [t.to_nsec() for t in m.place_stamps],
                                     m.place_indexes) for m in memories]


def segment_msgs(segments):
    """:class:`PlannedSegment` list -> rosstuhl_nav/MemorySegment messages (what LoadMemory takes)."""
    from rosstuhl_nav.msg import MemorySegment
    from .stamps import ns_to_time
    return [MemorySegment(s.memory, ns_to_time(s.start), ns_to_time(s.end), s.reverse) for s in segments]


@dataclass
class PlanReply:
    """The Plan.srv answer, and the plan's snapshot count for the log."""
    success: bool
    message: str
    segments: list = field(default_factory=list)      # MemorySegment messages
    places: List[str] = field(default_factory=list)
    snapshot_counts: List[int] = field(default_factory=list)   # per segment, both ends included
    experiences: list = field(default_factory=list)    # MemorySegment messages: other experiences of segments
    experience_of: List[int] = field(default_factory=list)    # the segment each experience belongs to

    @property
    def snapshot_count(self):
        return sum(self.snapshot_counts)


def answer_plan(index, itinerary, max_places=MAX_PLACES, max_snapshots=MAX_SNAPSHOTS,
                max_experiences=MAX_EXPERIENCES):
    """Plan.srv: ask ``index()`` (-> MemoryIndex messages; may raise
    :class:`rosstuhl_nav.errors.ServiceUnavailable`) and plan ``itinerary``.

    Every failure is an answer (success False, the message says why), never an exception.
    """
    from .errors import ServiceUnavailable
    try:
        memories = memories_from_index(index())
    except ServiceUnavailable as exc:
        return PlanReply(False, f"indexer not available: {exc}")
    try:
        result = plan(build_graph(memories), itinerary, max_places=max_places, max_snapshots=max_snapshots,
                      max_experiences=max_experiences)
    except PlanningError as exc:
        return PlanReply(False, str(exc))
    return PlanReply(True, "", segment_msgs(result.segments), result.places,
                     [s.snapshot_count for s in result.segments],
                     segment_msgs([e for _, e in result.experiences]), [i for i, _ in result.experiences])
