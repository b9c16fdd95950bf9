"""Route networks laid out as scenarios: a campus of about 1.2 km and a small one for tests.

``rosrun rosstuhl_sim route_network {campus,junctions} OUT.yaml`` writes a
scenario (docs/simulation.md, "Route networks") whose routes are plain
legs, so it loads, teaches and repeats like any other scenario; the
shipped ``campus.yaml`` and ``junctions.yaml`` are its output.

A :class:`RouteBuilder` follows the pose along its legs exactly (straight
lines and circular arcs, no sampling), so a route can start at, or end
on, a place of another route at the very spot: the junctions
(:mod:`rosstuhl_sim.scenario_routes` checks them again at load).

The campus (x east, y north, metres; S at the origin)::

        W -- ring_west --- N --- ring_east --- (ring: 200 x 120 m, corners of 6 m)
        |                  |avenue         |
  G2-G1-W ====== cross ==== C ==== cross == E - D1 - D2   (spur: out and back)
        |                  |               |
        +-- ring_west ---- S --- ring_east +

* a **loop**: ring_east (S, E, N) and ring_west (N, W, S), taught one after
  the other, close on each other at S and N, tangent (no turn there);
* **connecting roads**: the avenue (S, C, N) leaves S and joins N along 6 m
  arcs (tangent junctions); the cross street (E, C, W) meets the ring at T
  junctions at E and W and crosses the avenue at C (an X): changing road
  there is a quarter turn on the spot;
* **out-and-back** dead ends: the spur (E, D1, D2) and the west road (W,
  G1, G2), each leaving the ring along a 6 m arc.

No two routes join the same two places (the planner's multi-experience rule,
docs/navigation.md) and no two ways between two places are near-ties.

Which way round each road is taught matters where the tour turns a quarter at
a junction and changes direction there (the next memory driven against its
teaching when the one before was driven as taught, or the reverse): the
localizer's turn-round rule used to move on up to a snapshot spacing early,
and on junctions.yaml's A J C B J the turn at B began 0.5 m early, B was
missed by 0.51 m (2026-12-24).  At a junction of two memories it now moves
on once odometry is there (A J C B J passed 2 of 2 since), but that is
measured on one small network only, so the campus is taught so that its
tour never does that (``test_route_network.py``).
"""
import math
import sys
from dataclasses import dataclass, field
from typing import List

from .errors import SimUserError


@dataclass
class RouteBuilder:
    """One route's legs and the pose at the end of them: x, y [m], yaw [deg]."""
    name: str
    x: float
    y: float
    yaw: float
    legs: List[dict] = field(default_factory=list)
    start: List[float] = field(default_factory=list)

    def __post_init__(self):
        self.start = [round(self.x, 6), round(self.y, 6), round(self.yaw, 6)]

    def place(self, name):
        self.legs.append({"place": name})
        return self

    def straight(self, length):
        a = math.radians(self.yaw)
        self.x, self.y = self.x + length * math.cos(a), self.y + length * math.sin(a)
        self.legs.append({"straight": round(float(length), 6)})
        return self

    def arc(self, radius, angle):
        """``angle`` [deg], + = left (counter-clockwise)."""
        a, sign = math.radians(self.yaw), math.copysign(1.0, angle)
        cx, cy = self.x - sign * radius * math.sin(a), self.y + sign * radius * math.cos(a)
        b = a + math.radians(angle)
        self.x, self.y = cx + sign * radius * math.sin(b), cy - sign * radius * math.cos(b)
        self.yaw += angle
        self.legs.append({"arc": {"radius": round(float(radius), 6), "angle": round(float(angle), 6)}})
        return self

    def spec(self):
        return {"name": self.name, "start": list(self.start), "legs": list(self.legs)}


@dataclass(frozen=True)
class CampusParams:
    """The campus' size [m]: the ring's width (x) and height (y), its corner radius, the dead ends' length."""
    width: float = 200.0
    height: float = 120.0
    corner: float = 6.0
    dead_end: float = 120.0

    def check(self):
        if not (self.corner > 0 and self.width > 4 * self.corner and self.height > 4 * self.corner
                and self.dead_end > 2 * self.corner):
            raise ValueError(f"CampusParams: need corner > 0, width and height > 4 corner, dead_end > 2 corner; "
                             f"got {self}")
        return self


def campus_routes(p: CampusParams = CampusParams()):
    """The campus' RouteBuilders (module docstring), ring_east first (the scenario's own route)."""
    p.check()
    hw, hh, r = p.width / 2, p.height / 2, p.corner
    east = RouteBuilder("ring_east", 0.0, 0.0, 0.0).place("S").straight(hw - r).arc(r, 90).straight(hh - r) \
        .place("E").straight(hh - r).arc(r, 90).straight(hw - r).place("N")
    west = RouteBuilder("ring_west", 0.0, p.height, 180.0).place("N").straight(hw - r).arc(r, 90) \
        .straight(hh - r).place("W").straight(hh - r).arc(r, 90).straight(hw - r).place("S")
    avenue = RouteBuilder("avenue", 0.0, 0.0, 0.0).place("S").arc(r, 90).straight(hh - r).place("C") \
        .straight(hh - r).arc(r, 90).place("N")
    # Taught W -> E and G2 -> W: the tour then changes direction (a taught road driven the other way
    # round) only on dead ends and where roads meet in line, never where it turns a quarter (module doc).
    cross = RouteBuilder("cross", -hw, hh, 0.0).place("W").straight(hw + r).place("C").straight(hw - r) \
        .place("E")
    spur = RouteBuilder("spur", hw, hh, 90.0).place("E").arc(r, -90).straight(p.dead_end / 2).place("D1") \
        .straight(p.dead_end / 2).place("D2")
    west_road = RouteBuilder("west_road", -hw - r - p.dead_end, hh - r, 0.0).place("G2") \
        .straight(p.dead_end / 2).place("G1").straight(p.dead_end / 2).arc(r, 90).place("W")
    return [east, west, avenue, cross, spur, west_road]


#: The campus tour: round the loop, along the cross street, out to both dead ends and back (1789 m; its repeat
#: timeout 7200 simulated s: junctions.yaml drove 0.38 m/s on average, turns included).
CAMPUS_ITINERARY = ["S", "E", "N", "W", "S", "C", "E", "D1", "D2", "D1", "E", "C", "W", "G1", "G2", "G1", "W",
                    "N", "C", "S"]


def junction_routes():
    """The small network for tests (about 60 m): a main road A-J-B, a branch J-C at a T (a quarter turn on
    the spot at J), and a link C-B that closes a loop J-C-B-J, meeting the main road at another T at B."""
    main = RouteBuilder("main", 0.0, 0.0, 0.0).place("A").straight(15.0).place("J").straight(12.0).place("B")
    branch = RouteBuilder("branch", 15.0, 0.0, 90.0).place("J").straight(12.0).place("C")
    link = RouteBuilder("link", 15.0, 12.0, 0.0).place("C").straight(6.0).arc(6.0, -90).straight(6.0).place("B")
    return [main, branch, link]


def scenario(name, builders, itinerary, world_seed, timeout):
    """The scenario mapping of a network: the first builder is the scenario's ``route``, the others its
    ``routes``."""
    first = builders[0].spec()
    return {"name": name, "world_seed": world_seed,
            "route": {"start": first["start"], "legs": first["legs"]},
            "routes": [b.spec() for b in builders[1:]],
            "teach": {"speed": 0.5, "lookahead": 1.0},
            "repeat": {"itinerary": list(itinerary), "start_offset": 0.2, "start_yaw_deg": 5.0,
                       "appearance": {"gain": 0.9}, "timeout": float(timeout)},
            "camera": {"calibration": "sim_fisheye.yaml", "height": 1.3, "rate": 8.0},
            "teach_appearance": {}}


HEADERS = {
    "campus": "# A campus network of about 1.2 km in six routes, each taught as a memory of its own (issue 20.3;\n"
              "# docs/simulation.md, \"Route networks\"): a loop (ring_east + ring_west), an avenue and a cross\n"
              "# street (T junctions at E and W, an X at C), two out-and-back dead ends (spur, west_road).\n"
              "# Written by `rosrun rosstuhl_sim route_network campus FILE`; edit the generator, not this file.\n",
    "junctions": "# A small route network for tests (issue 20.3): main road A-J-B, a branch J-C at a T junction,\n"
                 "# a link C-B closing a loop; three memories, about 60 m.  The repeat (48 m) turns a quarter on\n"
                 "# the spot at J and at C, each a change of memory.  Written by\n"
                 "# `rosrun rosstuhl_sim route_network junctions FILE`.\n",
}


def network(kind):
    """The scenario mapping of a shipped network: ``campus`` or ``junctions``."""
    if kind == "campus":
        return scenario("campus", campus_routes(), CAMPUS_ITINERARY, world_seed=31, timeout=7200.0)
    if kind == "junctions":
        return scenario("junctions", junction_routes(), ["A", "J", "C", "B"], world_seed=33, timeout=400.0)
    raise SimUserError(f"unknown network {kind!r}; known: campus, junctions")


def write(kind, path):
    """Write network ``kind`` as a scenario YAML to ``path``; returns the mapping."""
    import yaml
    data = network(kind)
    text = HEADERS[kind] + yaml.safe_dump(data, sort_keys=False, default_flow_style=None, width=110)
    try:
        with open(path, "w") as f:
            f.write(text)
    except OSError as exc:
        from omnicam.text_files import one_line     # a 100 KB name is cut, not echoed
        raise SimUserError(f"{one_line(path)}: cannot write ({exc.strerror})") from None
    return data


def main(argv=None):
    from omnicam.cli_args import OneLineParser
    p = OneLineParser(prog="route_network", description="Write a route network as a scenario YAML file "
                      "(docs/simulation.md, \"Route networks\").")
    p.add_argument("kind", choices=["campus", "junctions"], help="which network")
    p.add_argument("out", help="the scenario file to write")
    args = p.parse_args(argv)
    try:
        data = write(args.kind, args.out)
    except SimUserError as exc:
        print(f"route_network: {exc}", file=sys.stderr)
        return 2
    from .sim_scenario import parse_scenario
    sc = parse_scenario(data, source=args.out)
    print(f"route_network: wrote {args.out}: {len(sc.routes) + 1} routes, {sc.length:.0f} m of path")
    return 0
