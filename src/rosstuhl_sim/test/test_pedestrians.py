"""People walking through the simulated world: where they walk, and that the camera sees them there."""
import math

import numpy as np
import pytest

from rosstuhl_sim.pedestrians import MAX_WALKERS, Walker, WalkerMeshes, walkers_near
from rosstuhl_sim.sim_world import distance_to_polylines

PATH = np.array([[0.0, 0.0], [20.0, 0.0], [20.0, 15.0]])


def test_a_walker_goes_to_and_fro_along_its_segment_at_its_speed():
    w = Walker((0.0, 0.0), (4.0, 0.0), speed=2.0, phase=0.0)
    for t, x in ((0.0, 0.0), (1.0, 2.0), (2.0, 4.0), (3.0, 2.0), (4.0, 0.0), (5.0, 2.0)):
        assert w.position(t) == pytest.approx([x, 0.0])
    assert Walker((0.0, 0.0), (4.0, 0.0), speed=2.0, phase=1.5).position(0.0) == pytest.approx([3.0, 0.0])


def test_walkers_cross_the_path_or_walk_beside_it_and_are_seeded():
    walkers = walkers_near([PATH], 10, seed=4)
    assert len(walkers) == 10 and walkers == walkers_near([PATH], 10, seed=4)
    assert walkers != walkers_near([PATH], 10, seed=5)
    for k, w in enumerate(walkers):
        ends = np.array([w.a, w.b])
        mid = ends.mean(axis=0)
        assert np.hypot(*(ends[1] - ends[0])) == pytest.approx(8.0)
        assert 0.8 * 1.2 <= w.speed <= 1.2 * 1.2 and 1.55 <= w.height <= 1.9
        d = distance_to_polylines(mid[None], [PATH])[0]
        if k % 2 == 0:
            assert d < 0.01                   # a crossing walker's segment goes through a point of the path
        else:
            assert 1.15 < d < 2.55            # beside the path (a corner can bring the other leg nearer)


@pytest.mark.parametrize("count, error", [(-1, "0..64"), (MAX_WALKERS + 1, "0..64"), (2.5, "whole number")])
def test_bad_walker_counts_are_refused(count, error):
    with pytest.raises(ValueError, match=error):
        walkers_near([PATH], count)


def test_walkers_need_a_path_and_a_sane_speed():
    with pytest.raises(ValueError, match="need a path"):
        walkers_near([np.array([[1.0, 1.0]])], 2)
    with pytest.raises(ValueError, match="people_speed"):
        walkers_near([PATH], 2, speed=math.nan)
    assert walkers_near([], 0) == []


def test_people_step_aside_from_the_camera():
    meshes = WalkerMeshes([Walker((0.0, 0.0), (4.0, 0.0), 1.0, 0.0), Walker((0.0, 5.0), (4.0, 5.0), 1.0, 0.0)],
                          keep_off=1.0)
    xy = meshes.positions(1.0, eye_xy=(1.3, 0.0))       # the first walker 0.3 m in front of the camera
    assert xy[0] == pytest.approx([0.3, 0.0])
    assert xy[1] == pytest.approx([1.0, 5.0])           # the second is far: where it walks
    pos = meshes.arrays(1.0, eye_xy=(1.3, 0.0))["positions"]
    assert len(pos) == meshes.triangle_count
    assert pos[..., 2].min() == pytest.approx(0.0, abs=1e-6) and pos[..., 2].max() == pytest.approx(1.75, abs=1e-5)


# --- rendered -----------------------------------------------------------------------

@pytest.fixture(scope="module")
def renderer():
    import os

    from omnicam import models
    from rosstuhl_sim.sim_render import Appearance, OmniRenderer
    from rosstuhl_sim.sim_world import SimWorld
    config = os.path.join(os.path.dirname(__file__), "..", "config")
    world = SimWorld.generate(seed=3, paths=[PATH], clearance=6.0, margin=30.0)
    r = OmniRenderer(world, models.load_calibration(os.path.join(config, "sim_fisheye.yaml")), cube_size=128,
                     appearance=Appearance(people=6, seed=2))
    yield r
    r.close()


def test_the_camera_sees_each_near_walker_where_it_walks_at_the_images_time(renderer):
    """Depth along each near walker's bearing at chest height is its distance (minus its body's radius)."""
    from omnicam import unwrap
    from rosstuhl_sim.sim_render import Appearance
    eye = (8.0, 0.0)
    seen = 0
    for t in (0.0, 3.0, 7.0):
        _, depth, obstacle = renderer.render_depth(*eye, 0.0, t)
        xy = renderer.people.positions(t, eye)
        dpano, pm = unwrap.unwrap(np.nan_to_num(depth, nan=0.0, posinf=1e3), renderer.model, 360)
        for x, y in xy:
            dist = math.hypot(x - eye[0], y - eye[1])
            if dist > 6.0:
                continue
            az = math.degrees(math.atan2(y - eye[1], x - eye[0]))
            el = math.degrees(math.atan2(1.0 - renderer.camera_height, dist))     # chest: 1.0 m up
            col = int(round((180.0 - az) % 360.0 * 360 / 360.0)) % 360
            row = int(round((pm.max_fov_deg - el) / (pm.max_fov_deg - pm.min_fov_deg) * dpano.shape[0] - 0.5))
            if not 0 <= row < dpano.shape[0]:
                continue
            got = dpano[max(row - 1, 0):row + 2, (col - 1) % 360:(col - 1) % 360 + 3].min()
            assert dist - 0.35 < got < dist + 0.05, (t, (x, y), got, dist)
            seen += 1
    assert seen >= 2, "no walker came near enough to be seen: pick another seed"
    # Without people the same views have none of them.
    renderer.set_appearance(Appearance(seed=2))
    try:
        assert renderer.people is None
    finally:
        renderer.set_appearance(Appearance(people=6, seed=2))


def test_walkers_move_with_time_and_only_where_they_are(renderer):
    a = renderer.render(8.0, 0.0, 0.0, 0.0).astype(int)
    b = renderer.render(8.0, 0.0, 0.0, 0.0).astype(int)
    c = renderer.render(8.0, 0.0, 0.0, 2.0).astype(int)
    assert np.array_equal(a, b)                     # the same time: the same image (no noise)
    changed = np.abs(a - c).max(axis=-1) > 0
    assert 0.001 < changed.mean() < 0.3             # people moved; the world did not


def test_appearance_people_are_checked():
    from rosstuhl_sim.sim_render import Appearance
    for bad in (dict(people=-1), dict(people=65), dict(people=True), dict(people_speed=0.0),
                dict(people_speed=math.inf)):
        with pytest.raises(ValueError, match="people"):
            Appearance(**bad)
