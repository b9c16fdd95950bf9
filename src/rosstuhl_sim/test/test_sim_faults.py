"""Injected failures (rosstuhl_sim.sim_faults): kidnap poses and camera faults."""
import numpy as np
import pytest

from rosstuhl_sim.sim_faults import CameraFault, FaultError, kidnap_pose, route_distance

STRAIGHT = np.stack([np.linspace(0, 10, 41), np.zeros(41)], axis=1)
# Out and back 4 m apart: the side between the legs is only 4 m from the other one.
U = np.concatenate([STRAIGHT, np.stack([np.linspace(10, 0, 41), np.full(41, 4.0)], axis=1)])


@pytest.mark.parametrize("route, at, distance", [
    (STRAIGHT, (5.0, 0.1), 3.0), (STRAIGHT, (5.0, 0.0), 10.0), (STRAIGHT, (0.0, 0.0), 5.0),
    (U, (5.0, 0.0), 3.0),    # between the legs, 3 m from one leg is 1 m from the other: the outer side
    (U, (5.0, 0.0), 5.0),    # between the legs is 4 m wide: the outer side
])
def test_the_kidnap_pose_is_at_least_the_distance_from_every_point_of_the_route(route, at, distance):
    x, y, yaw = kidnap_pose(route, *at, distance, np.random.default_rng(0))
    assert route_distance(route, x, y) >= distance - 1e-6
    assert route_distance(route, x, y) <= 2 * distance + 1e-6
    assert -np.pi <= yaw <= np.pi


@pytest.mark.parametrize("route, distance", [(STRAIGHT[:1], 3.0), (STRAIGHT, 0.0), (STRAIGHT, -1.0)])
def test_a_kidnap_needs_a_route_and_a_distance(route, distance):
    with pytest.raises(ValueError, match="kidnap needs"):
        kidnap_pose(route, 0, 0, distance, np.random.default_rng(0))


def test_camera_faults_cover_uniform_freeze_and_none():
    rng = np.random.default_rng(1)
    a, b = (rng.integers(0, 255, (4, 5, 3), dtype=np.uint8) for _ in range(2))
    f = CameraFault()
    assert f.apply(a) is a
    f.set("cover")
    assert not f.apply(a).any() and f.apply(a).shape == a.shape
    f.set(" uniform\n")
    assert (f.apply(a) == 128).all()
    f.set("freeze")
    assert (f.apply(a) == a).all() and (f.apply(b) == a).all()   # the first image after the fault, repeated
    f.set("none")
    assert f.apply(b) is b
    f.set("freeze")
    assert (f.apply(b) == b).all()                                # frozen afresh


def test_an_unknown_fault_is_refused_and_changes_nothing():
    f = CameraFault()
    f.set("cover")
    with pytest.raises(FaultError, match="'fog' is not one of none, cover, uniform, freeze"):
        f.set("fog")
    assert f.mode == "cover"
