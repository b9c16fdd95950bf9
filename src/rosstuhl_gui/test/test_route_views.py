"""route_views core: the aligner layout's snapshot poses (in the aligner's order), place positions, the driven path."""
import math

import numpy as np
import pytest

from rosstuhl_gui.route_views import DrivenPath, layout_poses, place_positions
from rosstuhl_nav import indexer, planner, synthetic
from rosstuhl_nav.image_aligner import AlignerLayout, layout_msg, load_synthetic_memory
from rosstuhl_nav.storage import Storage

CORNERS = [(0.0, 0.0), (5.0, 0.0), (8.0, 3.0)]


@pytest.fixture(scope="module")
def storage(tmp_path_factory):
    s = Storage(str(tmp_path_factory.mktemp("views")))
    poses = synthetic.route(CORNERS, step=0.1)
    synthetic.write_session(s, "taught", None, poses, {0: "A", 50: "B", len(poses) - 1: "C"},
                            image_fn=synthetic.tiny_image)
    return s


def plan(storage, itinerary):
    p = planner.plan(planner.build_graph(indexer.Indexer(storage).scan()[0]), itinerary)
    return p.segments, p.places


def snapshot_poses(storage, segments, places):
    """What route_views gets: the aligner's load, through its MemoryLayout message."""
    memory = load_synthetic_memory(storage, segments, list(places), lambda image, info: np.zeros((1, 1), np.uint8))
    msg = layout_msg(AlignerLayout(None, memory.size, memory.places, memory.place_indexes, memory.segment_starts,
                                   [], list(memory.travel()), [], poses=memory.poses))
    return layout_poses(msg.poses), list(msg.place_indexes)


def test_forward_plan_follows_the_taught_route(storage):
    segments, places = plan(storage, ["A", "B", "C"])
    poses, place_indexes = snapshot_poses(storage, segments, places)
    assert poses.shape[1] == 7 and np.all(np.isfinite(poses))
    xy = poses[:, :2]
    assert np.allclose(xy[0], CORNERS[0], atol=1e-6) and np.allclose(xy[-1], CORNERS[-1], atol=0.3)
    steps = np.hypot(*np.diff(xy, axis=0).T)
    # One snapshot per 0.5 m of travel (the recorder may add one at a turn and at the end).
    assert np.all(steps < 0.75) and abs(np.median(steps) - 0.5) < 0.05
    positions = place_positions(poses, place_indexes)
    assert [p is not None for p in positions] == [True, True, True]
    assert math.hypot(positions[1][0] - 5.0, positions[1][1]) < 0.3
    yaw = 2 * np.arctan2(poses[:, 5], poses[:, 6])
    assert abs(yaw[0]) < 1e-6 and abs(yaw[-1] - math.pi / 4) < 1e-6


def test_reversed_plan_lists_the_snapshots_backwards(storage):
    fwd, fwd_places = snapshot_poses(storage, *plan(storage, ["A", "C"]))     # A -> B -> C
    rev, rev_places = snapshot_poses(storage, *plan(storage, ["C", "A"]))     # C -> B -> A
    assert np.allclose(rev, fwd[::-1])
    assert rev_places == [len(rev) - 1 - i for i in reversed(fwd_places)]


def test_unknown_poses_stay_nan_rows():
    from geometry_msgs.msg import Pose
    unknown = Pose()
    unknown.position.x = float("nan")
    poses = layout_poses([Pose(), unknown])
    assert poses.shape == (2, 7) and np.isnan(poses[1, 0]) and place_positions(poses, [0, 1]) == [(0.0, 0.0), None]


def test_driven_path_thins_bounds_and_refuses_nan():
    d = DrivenPath(spacing=0.05, limit=10)
    kept = [d.add((0.03 * k, 0, 0, 0, 0, 0, 1)) for k in range(100)]    # every other one is 6 cm on
    assert sum(kept) == 50 and len(d.poses) == 10
    assert d.poses[-1][0] == pytest.approx(2.94)
    assert not d.add((float("nan"), 0, 0, 0, 0, 0, 1))
    d.clear()
    assert d.poses == []


def test_reversed_snapshots_are_shown_facing_the_driving_direction():
    pytest.importorskip("actionlib")
    from rosstuhl_gui.ros_remote import facing_forward
    snap = np.arange(12, dtype=np.uint8).reshape(1, 12)
    same, heading = facing_forward(snap, 0.3, False)
    assert same is snap and heading == 0.3
    rolled, heading = facing_forward(snap, math.pi - 0.1, True)
    assert list(rolled[0]) == [6, 7, 8, 9, 10, 11, 0, 1, 2, 3, 4, 5]
    assert heading == pytest.approx(-0.1)
