"""A scenario's further routes (``routes:``): a network of routes taught as separate memories.

A scenario has one route (``route:``); the optional ``routes:`` key lists
more, each ``{name, start: [x, y, yaw_deg], legs: [...]}`` with the leg
syntax of :mod:`rosstuhl_sim.route_geometry`.  Each is taught as a memory
of its own, one after the other; they meet at **junctions**: places of the
same name, which must lie at the same spot (within :data:`JUNCTION_M`) in
every route that has them.  The planner joins memories by place names, so
this module also checks what would mislead it and finds the chain of
places an itinerary passes through (the legs the report measures):

* two routes with a segment between the same two places (consecutive
  places of each) are refused: the planner would take the longer as an
  *experience* of the shorter (the same road taught again) or never
  drive it (docs/navigation.md, "Multi-experience memories");
* successive itinerary places must be joined by some chain of routes.

No ROS.  Units: metres; yaw in degrees in the file, radians in a Polyline.
"""
import heapq
import math
import re
from dataclasses import dataclass
from typing import Dict, List, Tuple

from omnicam.text_files import short

from .errors import SimError
from .route_geometry import Polyline, RouteError, build_route

#: A junction's place lies within this of the same place in every other route [m].
JUNCTION_M = 0.3
MAX_ROUTES = 50
#: A route's name: a session name's characters (the recorder names the memory after it).
ROUTE_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,59}$")
ROUTE_KEYS = {"name", "start", "legs"}


class NetworkError(SimError, ValueError):
    """A network of routes that cannot be used; the message names the file, the route and the place."""


@dataclass
class NamedRoute:
    """One route of a scenario: its name (``""`` for the scenario's own ``route:``), spec and polyline."""
    name: str
    spec: dict
    route: Polyline

    def where(self, source):
        """The prefix of an error about this route: file and key."""
        return f"{source}: route" if not self.name else f"{source}: routes: {self.name}"

    @property
    def label(self):
        return "the scenario's route" if not self.name else f"route {self.name}"


def parse_routes(value, source, max_length, max_legs):
    """The :class:`NamedRoute` list of a ``routes:`` value (None: no further routes).

    ``max_length`` [m] and ``max_legs`` bound all of them together (the caller has used part of them on
    the scenario's own route and passes what is left).  Raises NetworkError naming ``source``, the route
    and the key.
    """
    if value is None:
        return []
    if not isinstance(value, list) or not 1 <= len(value) <= MAX_ROUTES:
        raise NetworkError(f"{source}: routes must be a list of 1 to {MAX_ROUTES} routes "
                           f"({{name, start, legs}} each), got {short(value)}")
    out, names = [], set()
    for k, spec in enumerate(value):
        where = f"{source}: routes[{k}]"
        if not isinstance(spec, dict):
            raise NetworkError(f"{where}: a route is a mapping {{name, start, legs}}, got {short(spec)}")
        unknown = sorted(str(key) for key in set(spec) - ROUTE_KEYS)
        if unknown:
            raise NetworkError(f"{where}: unknown key(s) {short(', '.join(unknown))}; known: name, start, legs")
        name = spec.get("name")
        if not isinstance(name, str) or not ROUTE_NAME.match(name):
            raise NetworkError(f"{where}.name: 1 to 60 letters, digits, '_', '-' or '.' (it names the memory), "
                               f"got {short(name)}")
        if name in names:
            raise NetworkError(f"{where}.name: route {name!r} appears twice")
        names.add(name)
        try:
            route = build_route({"start": spec.get("start", [0.0, 0.0, 0.0]), "legs": spec.get("legs")},
                                source=f"{source}: routes: {name}", max_length=max_length, max_legs=max_legs)
        except RouteError as exc:
            raise NetworkError(str(exc)) from None
        max_length -= route.length
        max_legs -= len(spec["legs"])
        out.append(NamedRoute(name, dict(spec), route))
    return out


def check_network(routes: List[NamedRoute], source):
    """Junctions at one spot, no two routes joining the same two places directly; NetworkError otherwise."""
    seen = {}        # place -> (route, x, y) of its first route
    for r in routes:
        for place, s in r.route.places:
            x, y, _ = r.route.at(s)
            if place not in seen:
                seen[place] = (r, x, y)
                continue
            first, fx, fy = seen[place]
            d = math.hypot(x - fx, y - fy)
            if d > JUNCTION_M:
                raise NetworkError(f"{r.where(source)}: place {place!r} lies {d:.2f} m from where "
                                   f"{first.label} has it; a junction (a place of two "
                                   f"routes) must be at one spot, within {JUNCTION_M} m: check the start and "
                                   f"the legs before it (straight, arc radius and angle)")
    pairs = {}
    for r in routes:
        names = [p for p, _ in r.route.places]
        for a, b in zip(names, names[1:]):
            key = frozenset((a, b))
            if key in pairs and pairs[key] is not r:
                raise NetworkError(f"{r.where(source)}: places {a!r} and {b!r} follow each other here and in "
                                   f"{pairs[key].label}: the planner would take one road "
                                   f"as an experience of the other; give one of them a place between")
            pairs[key] = r


def place_graph(routes: List[NamedRoute]) -> Dict[str, Dict[str, float]]:
    """{place: {neighbour: distance along the route [m]}}: consecutive places of each route."""
    graph = {}
    for r in routes:
        places = r.route.places
        for (a, sa), (b, sb) in zip(places, places[1:]):
            d = abs(sb - sa)
            graph.setdefault(a, {})[b] = min(d, graph.get(a, {}).get(b, math.inf))
            graph.setdefault(b, {})[a] = min(d, graph.get(b, {}).get(a, math.inf))
        for p, _ in places:
            graph.setdefault(p, {})
    return graph


def shortest_chain(graph, a, b):
    """The places from ``a`` to ``b`` (both included) along the routes, shortest first; None if none joins them.

    Dijkstra on route distance: the planner weighs segments by their snapshot count, about two a metre,
    so a network without near-ties between different ways gives the planner's chain too.
    """
    best, queue, back = {a: 0.0}, [(0.0, a)], {}
    while queue:
        d, p = heapq.heappop(queue)
        if p == b:
            chain = [b]
            while chain[-1] != a:
                chain.append(back[chain[-1]])
            return chain[::-1]
        if d > best[p]:
            continue
        for q, w in sorted(graph.get(p, {}).items()):
            if d + w < best.get(q, math.inf):
                best[q], back[q] = d + w, p
                heapq.heappush(queue, (d + w, q))
    return None


def expand_itinerary(routes: List[NamedRoute], itinerary, source="scenario"):
    """Every place the itinerary passes, in order: each step a pair of consecutive places of one route.

    Raises NetworkError naming ``source`` for successive places no chain of routes joins.
    """
    graph = place_graph(routes)
    out = [itinerary[0]]
    for a, b in zip(itinerary, itinerary[1:]):
        if a == b:
            raise NetworkError(f"{source}: repeat.itinerary: place {a!r} twice in a row")
        chain = shortest_chain(graph, a, b)
        if chain is None:
            raise NetworkError(f"{source}: repeat.itinerary: no chain of routes joins {a!r} to {b!r}")
        out += chain[1:]
    return out


def route_of_step(routes: List[NamedRoute], a, b) -> Tuple[NamedRoute, float, float]:
    """(route, arc length of ``a``, of ``b``) of the route where places ``a`` and ``b`` follow each other."""
    for r in routes:
        names = [p for p, _ in r.route.places]
        for i, p in enumerate(names):
            if p == a and b in names[max(i - 1, 0):i + 2]:
                return r, r.route.place(a), r.route.place(b)
    raise KeyError(f"no route has places {a!r} and {b!r} one after the other")
