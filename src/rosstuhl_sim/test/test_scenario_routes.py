"""Scenarios with several taught routes (``routes:``): junctions, the itinerary across them, the report (no ROS)."""
import math

import numpy as np
import pytest

from rosstuhl_sim import sim_demo
from rosstuhl_sim.route_geometry import Polyline
from rosstuhl_sim.sim_report import Track, measure
from rosstuhl_sim.sim_scenario import ScenarioError, parse_scenario


def network(**repeat):
    """A main road A-J-B (east) and a branch J-C going north from J (a T junction)."""
    return {"route": {"legs": [{"place": "A"}, {"straight": 5.0}, {"place": "J"}, {"straight": 5.0}, {"place": "B"}]},
            "routes": [{"name": "branch", "start": [5.0, 0.0, 90.0],
                        "legs": [{"place": "J"}, {"straight": 4.0}, {"place": "C"}]}],
            "repeat": {"itinerary": ["A", "C"], **repeat}}


def test_a_network_loads_and_its_itinerary_passes_the_junction():
    sc = parse_scenario(network(), source="net.yaml")
    assert [r.name for r in sc.all_routes()] == ["", "branch"] and sc.length == pytest.approx(14.0)
    assert sc.itinerary == ["A", "C"] and sc.steps() == ["A", "J", "C"]
    assert sc.start_pose() == (pytest.approx(0.0), pytest.approx(0.0), pytest.approx(0.0))
    back = parse_scenario(network(itinerary=["C", "B"]), source="net.yaml")
    assert back.steps() == ["C", "J", "B"]
    x, y, yaw = back.start_pose()                  # at C, facing back down the branch (south)
    assert (x, y, math.remainder(yaw, 2 * math.pi)) == (pytest.approx(5.0), pytest.approx(4.0),
                                                        pytest.approx(-math.pi / 2))


def test_a_single_route_keeps_its_teach_key_and_its_itinerary():
    one = {"route": network()["route"], "repeat": {"itinerary": ["A", "B"]}}
    sc = parse_scenario(one)
    assert sc.routes == [] and sc.steps() == ["A", "B"]
    with_routes = parse_scenario(network(itinerary=["A", "B"]))
    assert sc.teach_key() != with_routes.teach_key()           # the further routes are part of the memory
    moved = network(itinerary=["A", "B"])
    moved["routes"][0]["legs"][1] = {"straight": 4.5}
    assert parse_scenario(moved).teach_key() != with_routes.teach_key()


def test_the_world_is_generated_around_every_route():
    params = sim_demo.camera_params(parse_scenario(network()))
    assert len(params["paths"]) == 2 and params["paths"][1][0] == [5.0, 0.0] and params["paths"][1][-1] == [5.0, 4.0]


def _bad(change):
    data = network()
    change(data)
    return data


@pytest.mark.parametrize("change, message", [
    (lambda d: d["routes"][0].__setitem__("start", [5.4, 0.0, 90.0]),
     r"^net.yaml: routes: branch: place 'J' lies 0.40 m from where the scenario's route has it; "
     r"a junction .* within 0.3 m: check the start and the legs before it"),
    (lambda d: d["routes"].append({"name": "again", "start": [0.0, 0.0, 0.0],
                                   "legs": [{"place": "A"}, {"arc": {"radius": 5.0, "angle": 90}}, {"place": "J"}]}),
     r"^net.yaml: routes: again: place 'J' lies"),
    (lambda d: d["routes"][0].pop("name"), r"^net.yaml: routes\[0\].name: 1 to 60 letters"),
    (lambda d: d["routes"][0].__setitem__("name", "a b"), r"routes\[0\].name: 1 to 60 letters.*got 'a b'"),
    (lambda d: d["routes"].append(dict(d["routes"][0])), r"routes\[1\].name: route 'branch' appears twice"),
    (lambda d: d["routes"][0].__setitem__("colour", 1), r"routes\[0\]: unknown key\(s\) 'colour'"),
    (lambda d: d["routes"][0]["legs"].__setitem__(1, {"straight": -1}),
     r"^net.yaml: routes: branch: leg 2: straight must be > 0"),
    (lambda d: d["routes"][0]["legs"].__setitem__(1, {"straight": 9995.0}), r"routes: branch: leg 2: .*at most"),
    (lambda d: d.__setitem__("routes", []), r"routes must be a list of 1 to 50 routes"),
    (lambda d: d.__setitem__("routes", [d["routes"][0]] * 51), r"routes must be a list of 1 to 50 routes"),
    (lambda d: d["routes"].__setitem__(0, "branch"), r"routes\[0\]: a route is a mapping"),
    (lambda d: d["repeat"].__setitem__("itinerary", ["A", "Z"]), r"unknown place\(s\) 'Z'"),
    (lambda d: d["repeat"].__setitem__("itinerary", ["A", "A"]), r"repeat.itinerary: place 'A' twice in a row"),
    (lambda d: d["routes"].append({"name": "island", "start": [50.0, 50.0, 0.0],
                                   "legs": [{"place": "X"}, {"straight": 2.0}, {"place": "Y"}]})
     or d["repeat"].__setitem__("itinerary", ["A", "X"]),
     r"^net.yaml: repeat.itinerary: no chain of routes joins 'A' to 'X'$"),
])
def test_bad_networks_name_file_route_and_key(change, message):
    with pytest.raises(ScenarioError, match=message):
        parse_scenario(_bad(change), source="net.yaml")


def test_two_roads_between_the_same_two_places_are_refused():
    data = network()
    data["routes"].append({"name": "bypass", "start": [5.0, 0.0, 0.0],          # J -> C round a half circle
                           "legs": [{"place": "J"}, {"arc": {"radius": 2.0, "angle": 180}}, {"place": "C"}]})
    with pytest.raises(ScenarioError, match=r"^net.yaml: routes: bypass: places 'J' and 'C' follow each other here "
                                            r"and in route branch: the planner would take one road as an "
                                            r"experience of the other"):
        parse_scenario(data, source="net.yaml")
    data["routes"][1]["legs"].insert(2, {"place": "K"})                        # a place between: two roads
    assert parse_scenario(data, source="net.yaml").steps() == ["A", "J", "C"]


def _teaching_of(sc):
    """The teach.json of an ideal teaching of ``sc``: every route driven exactly, places where they lie."""
    def taught(r):
        pts = r.route.points.tolist()
        return pts, {p: list(r.route.at(s)[:2]) for p, s in r.route.places}
    main, *others = sc.all_routes()
    xy, places = taught(main)
    t = sim_demo.Teaching("k", "main", 10, xy, places)
    for r in others:
        xy, places = taught(r)
        t.routes.append({"name": r.name, "session": r.name, "snapshots": 8, "taught_xy": xy, "places_xy": places})
    return t


def test_a_repeat_across_two_memories_is_measured_leg_by_leg_on_each(tmp_path):
    sc = parse_scenario(network(itinerary=["A", "C", "B"]))
    teaching = _teaching_of(sc)
    teaching.save(str(tmp_path / "teach.json"))
    teaching = sim_demo.Teaching.load(str(tmp_path / "teach.json"))
    # A -> J east, J -> C north, C -> J south, J -> B east: 0.05 m left of each leg.
    pts = [(x, 0.05) for x in np.arange(0, 5, 0.05)] + [(4.95, y) for y in np.arange(0, 4, 0.05)] + \
          [(5.05, y) for y in np.arange(4, 0, -0.05)] + [(x, 0.05) for x in np.arange(5, 10.01, 0.05)]
    xy = np.asarray(pts)
    track = Track(np.arange(len(xy)) * 0.1, xy[:, 0], xy[:, 1], np.zeros(len(xy)), np.zeros(len(xy)))
    others = teaching.others()
    r = measure(Polyline(np.asarray(teaching.taught_xy)), teaching.places_xy, track, sc.steps(), True, "reached",
                sc.steps(), others=others)
    assert r.itinerary == ["A", "J", "C", "J", "B"] and r.places_reached == r.itinerary
    assert [(leg["from"], leg["to"], leg["along_taught"]) for leg in r.legs] == \
        [("A", "J", True), ("J", "C", True), ("C", "J", False), ("J", "B", True)]
    assert r.cross_track_p95_m == pytest.approx(0.05, abs=0.01) and r.cross_track_max_m < 0.1
    assert r.asked_m == pytest.approx(18.0) and r.driven_m == pytest.approx(18.0, abs=0.1)
    # Stopped (aborted) half way up the branch: half the asked distance was driven without an abort.
    half = 100 + 40                                   # A -> J, then 2 m up the branch
    cut = Track(track.t[:half], track.x[:half], track.y[:half], track.yaw[:half], track.v[:half])
    r = measure(Polyline(np.asarray(teaching.taught_xy)), teaching.places_xy, cut, sc.steps(), False,
                "localization failure", ["A", "J"], others=others)
    assert r.places_reached == ["A", "J"] and r.driven_m == pytest.approx(7.0, abs=0.1)


def test_a_bad_route_in_teach_json_is_named(tmp_path):
    t = sim_demo.Teaching("k", "s1", 12, [[0, 0], [1, 0]], {"A": [0, 0]}, 3.5, "now",
                          routes=[{"name": "branch", "session": "s2", "snapshots": 3, "taught_xy": [[0, 0]],
                                   "places_xy": {}}])
    t.save(str(tmp_path / "teach.json"))
    with pytest.raises(sim_demo.DemoError, match=r"teach.json: routes\[0\]: must be \{name, session"):
        sim_demo.Teaching.load(str(tmp_path / "teach.json"))


def test_experiences_and_faults_take_a_single_route():
    sc = parse_scenario(network(), source="net.yaml")
    args = sim_demo.parse_args(["--experience", "{gain: 0.5}"])
    with pytest.raises(sim_demo.DemoError, match=r"^--experience takes a single-route scenario; net.yaml has 2 routes"):
        sim_demo.apply_overrides(sc, args)
    with pytest.raises(sim_demo.DemoError, match=r"^--fault takes a single-route scenario"):
        sim_demo.apply_overrides(sc, sim_demo.parse_args(["--fault", "cover"]))


def test_roads_that_meet_in_line_taught_the_other_way_round_are_no_turn_round():
    """main A -> J east, east_road taught K -> M -> J west: A J K changes direction at J, straight on."""
    data = {"route": {"legs": [{"place": "A"}, {"straight": 6.0}, {"place": "J"}]},
            "routes": [{"name": "east_road", "start": [12.0, 0.0, 180.0],
                        "legs": [{"place": "K"}, {"straight": 6.0}, {"place": "J"}]}],
            "repeat": {"itinerary": ["A", "J", "K", "J", "A"]}}
    sc = parse_scenario(data)
    t = _teaching_of(sc)
    x = np.r_[np.arange(0, 12, 0.05), np.arange(12, -0.01, -0.05)]
    track = Track(np.arange(len(x)) * 0.1, x, np.full(len(x), 0.05), np.zeros(len(x)), np.zeros(len(x)))
    r = measure(Polyline(np.asarray(t.taught_xy)), t.places_xy, track, sc.steps(), True, "reached A", [],
                others=t.others())
    assert [leg["along_taught"] for leg in r.legs] == [True, False, True, False]
    assert [p["turn_round"] for p in r.places] == [False, False, True, False, False]    # at K only
    assert r.places_reached == ["A", "J", "K", "J", "A"]
