"""Teach-and-repeat scenarios for the simulated chair (docs/simulation.md).

A scenario is one YAML file: the world's seed, the route (legs, see
:mod:`rosstuhl_sim.route_geometry`), how the scripted driver teaches it,
how it is repeated (itinerary, start offset and yaw, appearance, timeout)
and the camera.  :func:`load_scenario` checks every key and value and
names the file and key of anything wrong; :meth:`Scenario.teach_key`
identifies what a stored memory depends on, so a second run reuses the
memory taught in the first unless the world, route or teach settings changed.
An optional ``routes:`` key adds further routes, each taught as a memory of
its own, that meet at junctions (:mod:`rosstuhl_sim.scenario_routes`); the
repeat's itinerary may name places of any of them.
"""
import hashlib
import json
import math
import os
from dataclasses import dataclass, field
from typing import Dict, List

from omnicam.text_files import short

from .route_geometry import Polyline, RouteError, build_route
from .errors import SimError
from .scenario_routes import NamedRoute, NetworkError, check_network, expand_itinerary, parse_routes, route_of_step


class ScenarioError(SimError, ValueError):
    """A scenario file that cannot be used; the message names the file and key."""


KEYS = {"name", "world_seed", "route", "routes", "teach", "repeat", "camera", "teach_appearance"}
TEACH_KEYS = {"speed", "lookahead"}
REPEAT_KEYS = {"itinerary", "start_offset", "start_yaw_deg", "appearance", "timeout", "calibration"}
CAMERA_KEYS = {"calibration", "height", "rate"}


@dataclass
class Scenario:
    name: str
    world_seed: int
    route_spec: dict
    route: Polyline
    teach_speed: float = 0.5
    teach_lookahead: float = 1.0
    itinerary: List[str] = field(default_factory=list)
    start_offset: float = 0.0        # [m], + = left of the route
    start_yaw_deg: float = 0.0       # [deg], + = counter-clockwise
    appearance: Dict = field(default_factory=dict)
    teach_appearance: Dict = field(default_factory=dict)
    timeout: float = 300.0           # [s]
    calibration: str = "sim_fisheye.yaml"
    repeat_calibration: str = ""     # the repeat's camera where it is another (knowledge transfer); "": the same
    camera_height: float = 1.3       # [m]
    camera_rate: float = 8.0         # [frames/s]
    source: str = "scenario"
    routes: List[NamedRoute] = field(default_factory=list)    # the further routes (``routes:``), in order

    def all_routes(self):
        """Every route to teach, in teaching order: the scenario's own (name ``""``), then ``routes:``."""
        return [NamedRoute("", self.route_spec, self.route)] + list(self.routes)

    @property
    def length(self):
        """Total length of all routes [m]."""
        return sum(r.route.length for r in self.all_routes())

    def steps(self):
        """The itinerary as the report measures it, leg by leg: with further routes every place it passes
        on the way (:func:`scenario_routes.expand_itinerary`), each leg on one route; a single route's
        itinerary as it is (its legs are parts of the one route)."""
        if not self.routes:
            return list(self.itinerary)
        return expand_itinerary(self.all_routes(), self.itinerary, self.source)

    def itinerary_length(self):
        """[m] of the itinerary along the routes (leg by leg of :meth:`steps`): the distance a repeat asks for."""
        if not self.routes:
            s = [self.route.place(p) for p in self.itinerary]
            return float(sum(abs(b - a) for a, b in zip(s, s[1:])))
        steps = self.steps()
        return float(sum(abs(s1 - s0) for _, s0, s1 in (route_of_step(self.all_routes(), a, b)
                                                        for a, b in zip(steps, steps[1:]))))

    def teach_key(self, memory_settings=None):
        """Hash of what a taught memory depends on (world, routes, teach settings, camera, and the
        recorder's ``memory_settings``, e.g. its snapshot rule).  A single route's key is the same as
        before the ``routes:`` key existed."""
        what = {"memory": memory_settings or {}, "world_seed": self.world_seed, "route": self.route_spec,
                "speed": self.teach_speed, "lookahead": self.teach_lookahead,
                "calibration": os.path.basename(self.calibration), "height": self.camera_height,
                "appearance": self.teach_appearance}
        if self.routes:
            what["routes"] = [r.spec for r in self.routes]
        return hashlib.sha256(json.dumps(what, sort_keys=True).encode()).hexdigest()[:16]

    def start_pose(self):
        """(x, y, yaw) where the repeat starts: beside the first place, yawed."""
        if self.routes:
            steps = self.steps()
            route, s, s_next = route_of_step(self.all_routes(), steps[0], steps[1])
            route = route.route
        else:
            route = self.route
            s, s_next = route.place(self.itinerary[0]), route.place(self.itinerary[1])
        x, y, yaw = route.at(s)
        # A start on a reversed first leg faces the other way.
        if len(self.itinerary) > 1 and s_next < s:
            yaw += math.pi
        left = yaw + math.pi / 2
        return (x + self.start_offset * math.cos(left), y + self.start_offset * math.sin(left),
                yaw + math.radians(self.start_yaw_deg))


#: Bounds of a scenario, checked when it is loaded (before anything starts): a file or a route beyond
#: them is a mistake or hostile, never a test the simulator can run in a sensible time.
MAX_FILE_BYTES = 1 << 20
MAX_ROUTE_M = 10000.0
MAX_LEGS = 2000
MAX_START_OFFSET_M = 100.0   # [m] a repeat's start beside the route at most (far beyond any relocalization)
MAX_START_YAW_DEG = 360.0
MAX_TEXT = 200          # place names, sky names, file names [characters]


def check_appearance(look, where):
    """``look`` (a mapping) is a valid appearance: known fields, values in range, a sky that exists.

    Raises ScenarioError naming ``where`` and the field.
    """
    from .sim_camera import SimCameraError, parse_appearance
    from .sim_render import Appearance, sky_names
    try:
        appearance = parse_appearance(look, Appearance, source=where)
    except SimCameraError as exc:
        raise ScenarioError(str(exc)) from None
    skies = sky_names()
    if skies and appearance.sky not in skies:
        raise ScenarioError(f"{where}: sky: unknown sky {str(appearance.sky)[:MAX_TEXT]!r}; known: {', '.join(skies)}")
    return appearance


def _section(data, key, keys, source):
    value = data.get(key, {})
    if value is None:
        value = {}
    if not isinstance(value, dict):
        raise ScenarioError(f"{source}: {key} must be a mapping, got {type(value).__name__}")
    unknown = sorted(set(value) - keys)
    if unknown:
        raise ScenarioError(f"{source}: unknown key(s) {key}.{', '.join(unknown)}; known: {', '.join(sorted(keys))}")
    return value


def _number(section, key, default, source, prefix, lo=None, positive=False, bound=None):
    """A finite number ``section[key]``; ``bound``: its magnitude at most this."""
    value = section.get(key, default)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ScenarioError(f"{source}: {prefix}.{key} must be a finite number, got {short(value)}")
    if bound is not None and abs(value) > bound:
        raise ScenarioError(f"{source}: {prefix}.{key} must be within +-{bound:g}, got {value!r}")
    if positive and value <= 0:
        raise ScenarioError(f"{source}: {prefix}.{key} must be > 0, got {value!r}")
    if lo is not None and value < lo:
        raise ScenarioError(f"{source}: {prefix}.{key} must be >= {lo}, got {value!r}")
    return float(value)


def parse_scenario(data, source="scenario"):
    """A :class:`Scenario` from a mapping (the YAML file's content)."""
    if not isinstance(data, dict):
        raise ScenarioError(f"{source}: a scenario is a mapping, got {type(data).__name__}")
    unknown = sorted(set(data) - KEYS)
    if unknown:
        raise ScenarioError(f"{source}: unknown key(s) {', '.join(unknown)}; known: {', '.join(sorted(KEYS))}")
    try:
        route = build_route(data.get("route"), source=f"{source}: route", max_length=MAX_ROUTE_M, max_legs=MAX_LEGS)
    except RouteError as exc:
        raise ScenarioError(str(exc)) from None
    seed = data.get("world_seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ScenarioError(f"{source}: world_seed must be an integer >= 0, got {short(seed)}")
    teach = _section(data, "teach", TEACH_KEYS, source)
    repeat = _section(data, "repeat", REPEAT_KEYS, source)
    camera = _section(data, "camera", CAMERA_KEYS, source)
    routes = _further_routes(data, route, source)
    places = list(dict.fromkeys(n for r in [route] + [r.route for r in routes] for n, _ in r.places))
    itinerary = repeat.get("itinerary", [n for n, _ in route.places])
    if not isinstance(itinerary, list) or not 2 <= len(itinerary) <= MAX_LEGS \
            or not all(isinstance(p, str) for p in itinerary):
        raise ScenarioError(f"{source}: repeat.itinerary must be a list of at least two place names "
                            f"(at most {MAX_LEGS}), "
                            f"got {short(itinerary)}")
    missing = [p for p in itinerary if p not in places]
    if missing:
        raise ScenarioError(f"{source}: repeat.itinerary names unknown place(s) {short(', '.join(missing))}; "
                            f"the route's places are {short(', '.join(places))}")
    if routes:
        try:
            expand_itinerary([NamedRoute("", data["route"], route)] + routes, itinerary, source)
        except NetworkError as exc:
            raise ScenarioError(str(exc)) from None
    if route.length > MAX_ROUTE_M or len(data["route"].get("legs") or []) > MAX_LEGS:
        raise ScenarioError(f"{source}: route: {route.length:.0f} m in {len(data['route'].get('legs') or [])} legs; "
                            f"at most {MAX_ROUTE_M:.0f} m and {MAX_LEGS} legs")
    _check_place_names(route, f"{source}: route")
    if not isinstance(repeat.get("appearance", {}) or {}, dict):
        raise ScenarioError(f"{source}: repeat.appearance must be a mapping of appearance fields")
    check_appearance(repeat.get("appearance", {}) or {}, f"{source}: repeat.appearance")
    if not isinstance(data.get("teach_appearance", {}) or {}, dict):
        raise ScenarioError(f"{source}: teach_appearance must be a mapping of appearance fields")
    check_appearance(data.get("teach_appearance", {}) or {}, f"{source}: teach_appearance")
    calibration = camera.get("calibration", "sim_fisheye.yaml")
    if not isinstance(calibration, str) or not calibration or len(calibration) > 4096:
        raise ScenarioError(f"{source}: camera.calibration must be a file name, got {str(calibration)[:MAX_TEXT]!r}")
    repeat_calibration = repeat.get("calibration", "")
    if not isinstance(repeat_calibration, str) or len(repeat_calibration) > 4096:
        raise ScenarioError(f"{source}: repeat.calibration must be a file name, got "
                            f"{str(repeat_calibration)[:MAX_TEXT]!r}")
    name = data.get("name", os.path.splitext(os.path.basename(source))[0])
    if not isinstance(name, str) or not name or len(name) > MAX_TEXT:
        raise ScenarioError(f"{source}: name must be a string of 1 to {MAX_TEXT} characters, got {short(name)}")
    return Scenario(
        name=name,
        world_seed=seed, route_spec=data["route"], route=route,
        teach_speed=_number(teach, "speed", 0.5, source, "teach", positive=True),
        teach_lookahead=_number(teach, "lookahead", 1.0, source, "teach", positive=True),
        itinerary=list(itinerary),
        start_offset=_number(repeat, "start_offset", 0.0, source, "repeat", bound=MAX_START_OFFSET_M),
        start_yaw_deg=_number(repeat, "start_yaw_deg", 0.0, source, "repeat", bound=MAX_START_YAW_DEG),
        appearance=dict(repeat.get("appearance", {}) or {}),
        teach_appearance=dict(data.get("teach_appearance", {}) or {}),
        timeout=_number(repeat, "timeout", 300.0, source, "repeat", positive=True),
        calibration=calibration, repeat_calibration=repeat_calibration,
        camera_height=_number(camera, "height", 1.3, source, "camera", positive=True),
        camera_rate=_number(camera, "rate", 8.0, source, "camera", positive=True),
        source=source, routes=routes)


def _further_routes(data, route, source):
    """The ``routes:`` of a scenario, checked with its own route as a network; [] without the key."""
    if "routes" not in data:
        return []
    try:
        legs = len(data["route"].get("legs") or [])
        routes = parse_routes(data["routes"], source, MAX_ROUTE_M - route.length, MAX_LEGS - legs)
        for r in routes:
            _check_place_names(r.route, r.where(source))
        check_network([NamedRoute("", data["route"], route)] + routes, source)
    except NetworkError as exc:
        raise ScenarioError(str(exc)) from None
    return routes


def _check_place_names(route, where):
    long_names = [p for p, _ in route.places if len(p) > MAX_TEXT]
    if long_names:
        raise ScenarioError(f"{where}: a place name longer than {MAX_TEXT} characters: {long_names[0][:40]}...")


def load_scenario(path):
    """:func:`parse_scenario` of a YAML file; ScenarioError for a missing or unreadable one."""
    from omnicam.text_files import load_yaml      # a FIFO, a device, binary, too deep: one line, no hang
    return parse_scenario(load_yaml(path, MAX_FILE_BYTES, ScenarioError, "scenario"), source=path)
