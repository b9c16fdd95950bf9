"""The route network generator and the shipped networks (campus.yaml, junctions.yaml); no ROS."""
import math
import os

import numpy as np
import pytest
import yaml

from rosstuhl_sim import route_network
from rosstuhl_sim.errors import SimUserError
from rosstuhl_sim.route_geometry import build_route
from rosstuhl_sim.scenario_routes import place_graph, route_of_step
from rosstuhl_sim.sim_scenario import load_scenario

CONFIG = os.path.join(os.path.dirname(__file__), "..", "config", "scenarios")


@pytest.mark.parametrize("kind", ["campus", "junctions"])
def test_the_shipped_networks_are_the_generators_output(kind, tmp_path):
    path = str(tmp_path / f"{kind}.yaml")
    assert route_network.main([kind, path]) == 0
    with open(path) as f, open(os.path.join(CONFIG, f"{kind}.yaml")) as g:
        assert f.read() == g.read(), f"{kind}.yaml is stale: rosrun rosstuhl_sim route_network {kind} FILE"


def test_the_builder_ends_where_the_sampled_route_ends():
    b = route_network.RouteBuilder("r", 1.0, 2.0, 30.0).straight(3.0).arc(2.0, 120).arc(5.0, -200).straight(1.5)
    route = build_route({"start": b.start, "legs": b.legs}, step=0.01)
    x, y, yaw = route.at(route.length)
    assert (x, y) == (pytest.approx(b.x, abs=1e-6), pytest.approx(b.y, abs=1e-6))
    assert math.remainder(yaw - math.radians(b.yaw), 2 * math.pi) == pytest.approx(0.0, abs=0.02)


def _turn_deg(sc, a, j, b):
    """The heading change [deg] at place ``j`` driving a -> j -> b (each step on its own route)."""
    def heading(p, q, at_end):
        r, s0, s1 = route_of_step(sc.all_routes(), p, q)
        yaw = r.route.at(s1 if at_end else s0)[2] + (math.pi if s1 < s0 else 0.0)
        if at_end and s1 > s0:   # arriving: the direction of travel just before the place
            yaw = r.route.at(s1 - 0.05)[2]
        return yaw
    return abs(math.degrees(math.remainder(heading(j, b, False) - heading(a, j, True), 2 * math.pi)))


def _direction_changes_at_quarter_turns(sc):
    """The places where the tour turns a quarter and changes direction (taught way round -> against, or back)."""
    steps, out = sc.steps(), []
    for a, j, b in zip(steps, steps[1:], steps[2:]):
        (_, a0, a1), (_, b0, b1) = (route_of_step(sc.all_routes(), *step) for step in ((a, j), (j, b)))
        if 45 <= _turn_deg(sc, a, j, b) <= 135 and (a1 > a0) != (b1 > b0):
            out.append(j)
    return out


@pytest.mark.parametrize("kind", ["campus", "junctions"])
def test_no_tour_changes_direction_where_it_turns_a_quarter(kind):
    """Where the localizer's turn-round rule once started a quarter turn up to a snapshot spacing early
    (route_network's docstring; measured since on one junction only): the shipped tours avoid it."""
    assert _direction_changes_at_quarter_turns(load_scenario(os.path.join(CONFIG, f"{kind}.yaml"))) == []
    bad = load_scenario(os.path.join(CONFIG, "junctions.yaml"))
    bad.itinerary = ["A", "J", "C", "B", "J"]            # the first itinerary: back along the main road from B
    assert _direction_changes_at_quarter_turns(bad) == ["B"]


def test_the_campus_has_a_loop_an_out_and_back_and_t_and_x_junctions_in_over_a_km():
    sc = load_scenario(os.path.join(CONFIG, "campus.yaml"))
    assert sc.length >= 1000.0 and len(sc.routes) + 1 >= 5
    graph = place_graph(sc.all_routes())
    edges = sum(len(v) for v in graph.values()) // 2
    assert edges - len(graph) + 1 >= 2                    # independent cycles: the ring and the avenue's
    steps = sc.steps()
    assert steps == sc.itinerary                          # every place named: no planner ties to guess
    assert any(steps[i] == steps[i + 2] for i in range(len(steps) - 2))          # out and back (a dead end)
    meets = {p: sum(p in [n for n, _ in r.route.places] for r in sc.all_routes()) for p in graph}
    assert meets["C"] == 2 and len(graph["C"]) == 4       # an X: two roads cross at C
    turns = [_turn_deg(sc, *steps[i:i + 3]) for i in range(len(steps) - 2)]
    assert any(80 <= t <= 100 for t in turns)             # a quarter turn on the spot at a T or the X
    lengths = [abs(s1 - s0) for r, s0, s1 in (route_of_step(sc.all_routes(), a, b) for a, b in zip(steps, steps[1:]))]
    assert 1500 <= sum(lengths) <= 2000                   # one repeat of the campus' itinerary [m]


def test_the_small_network_turns_a_quarter_at_its_junctions():
    sc = load_scenario(os.path.join(CONFIG, "junctions.yaml"))
    assert 55 <= sc.length <= 100 and len(sc.routes) == 2
    steps = sc.steps()
    turns = [_turn_deg(sc, *steps[i:i + 3]) for i in range(len(steps) - 2)]
    assert turns == [pytest.approx(90.0, abs=3)] * 2
    routes = {r.name: r for r in sc.all_routes()}
    assert [route_of_step(sc.all_routes(), a, b)[0].name for a, b in zip(steps, steps[1:])] == \
        ["", "branch", "link"] and set(routes) == {"", "branch", "link"}


def test_campus_params_are_checked_and_the_world_paths_cover_every_route():
    with pytest.raises(ValueError, match="CampusParams"):
        route_network.campus_routes(route_network.CampusParams(width=10.0))
    from rosstuhl_sim.sim_demo import camera_params
    params = camera_params(load_scenario(os.path.join(CONFIG, "campus.yaml")))
    pts = np.concatenate([np.asarray(p) for p in params["paths"]])
    assert len(params["paths"]) == 6 and pts[:, 0].min() < -200 and pts[:, 0].max() > 220


def test_writing_where_it_cannot_is_one_line(tmp_path):
    with pytest.raises(SimUserError, match=r"/nowhere/x.yaml: cannot write"):
        route_network.write("campus", "/nowhere/x.yaml")
    with pytest.raises(SimUserError, match=r"unknown network 'park'"):
        route_network.network("park")
    route_network.write("junctions", str(tmp_path / "j.yaml"))
    assert yaml.safe_load(open(tmp_path / "j.yaml"))["routes"][0]["name"] == "branch"
