"""Each memory's own tau (memory_tau.py): calibrated on its taught views, found by the localizer, CLI."""
import math

import numpy as np
import pytest

from omnicam import vca
from omnicam.cascade import load_tau_file
from rosstuhl_nav import cli, memory_tau, synthetic
from rosstuhl_nav.storage import Storage

ROUTE = [(0, 0), (6, 0)]
WORLD = synthetic.World(7, avoid=synthetic.route(ROUTE)[:, :2])
FOREIGN = synthetic.World(8)
PIPELINE = []   # the panoramas are stored as they are compared (as in test_aligner)


def pano(world):
    return lambda x, y, yaw: world.panorama(x, y, yaw, width=72, height=24, el_min_deg=-40,
                                            el_max_deg=50).astype(np.uint8)


@pytest.fixture(scope="module")
def storage(tmp_path_factory):
    s = Storage(str(tmp_path_factory.mktemp("store")))
    synthetic.write_session(s, "taught", WORLD, synthetic.route(ROUTE, step=0.1), {0: "A", 60: "B"},
                            image_fn=pano(WORLD))
    return s


def test_the_taught_views_tau_accepts_a_redrive_and_rejects_another_world(storage):
    path, content = memory_tau.calibrate_session(storage, "taught", PIPELINE, "sad", margin=1.0)
    assert path == storage.root + "/snapshots/taught.tau.yaml"
    assert content["source"] == "taught-views" and content["cases"]["fp"] == 0 and content["memory"].endswith(
        "snapshots/taught.bag")
    tau = load_tau_file(path, PIPELINE, "sad")
    assert tau == content["tau"] > 0
    snaps = np.stack([pano(WORLD)(0.5 * k, 0, 0) for k in range(13)]).astype(np.float32)
    # A re-drive 0.2 m beside the route, between snapshots: every view's best match is below tau ...
    on = [vca.localize(pano(WORLD)(0.5 * k + 0.25, 0.2, 0.05).astype(np.float32), snaps, "sad")[0].min()
          for k in range(12)]
    # ... and views of another world are above it: the detector tells the two apart.
    off = [vca.localize(pano(FOREIGN)(0.5 * k, 0, 0).astype(np.float32), snaps, "sad")[0].min() for k in range(12)]
    assert max(on) <= tau < min(off), (max(on), tau, min(off))
    with_margin = memory_tau.calibrate_session(storage, "taught", PIPELINE, "sad")[1]
    assert with_margin["tau"] == pytest.approx(memory_tau.MARGIN * tau) and with_margin["margin"] == memory_tau.MARGIN
    # The default margin (2) trades detection for no false failures under other light: here most views
    # of another world are still above it (docs/navigation.md, "Failure detection").
    print("re-drive max", max(on), "tau", tau, "another world", sorted(off), "default-margin tau", with_margin["tau"])
    assert np.mean(np.array(off) > with_margin["tau"]) >= 0.75


def test_a_route_that_passes_its_start_again_gets_a_tau(tmp_path):
    # A loop back onto its first leg, 0.2 m beside it: the second pass matches the first best.  Counted as
    # aliasing, no tau had precision 1 (issue 19's false abort: tau under every correct match); counted
    # as the same place (odometry within SAME_PLACE_M), the taught views give a tau as on a plain route.
    loop = [(0, 0), (6, 0), (6, 4), (0, 4), (0, 0.2), (3, 0.2)]
    world = synthetic.World(9, avoid=synthetic.route(loop)[:, :2])
    s = Storage(str(tmp_path))
    poses = synthetic.route(loop, step=0.1)
    synthetic.write_session(s, "loop", world, poses, {0: "A", len(poses) - 1: "B"}, image_fn=pano(world))
    path, content = memory_tau.calibrate_session(s, "loop", PIPELINE, "sad", margin=1.0)
    assert content["tau"] > 0 and content["cases"]["fp"] == 0 and content["recall"] == 1.0
    from omnicam.evaluation.calibrate import calibrate_taught
    from rosstuhl_nav.image_aligner import read_snapshots
    from omnicam.image_msg import from_image_msg
    views = np.stack([from_image_msg(img) for _, img, _ in read_snapshots(s.bag_path("snapshots", "loop"))])
    D, _ = vca.localize_matrix(views.astype(np.float32), views.astype(np.float32), "sad")
    assert not calibrate_taught(D, memory_tau.EPSILON).possible        # what the old rule said


def drifting_odometry(poses, deg_per_m):
    """The odometry of a chair whose wheels turn its heading ``deg_per_m`` to the left per metre driven:
    each true step turned by the error gathered half way along it."""
    travel = np.r_[0.0, np.cumsum(np.hypot(*np.diff(poses[:, :2], axis=0).T))]
    error = np.radians(deg_per_m) * travel
    mid = (error[1:] + error[:-1]) / 2
    d = np.diff(poses[:, :2], axis=0)
    dxy = np.c_[np.cos(mid) * d[:, 0] - np.sin(mid) * d[:, 1], np.sin(mid) * d[:, 0] + np.cos(mid) * d[:, 1]]
    return np.c_[np.vstack([poses[:1, :2], poses[0, :2] + np.cumsum(dxy, axis=0)]), poses[:, 2] + error]


def test_a_loop_taught_with_drifting_wheels_gets_a_tau_from_the_imus_heading(tmp_path):
    # A 48 m loop, its odometry turned 1.2 deg per metre by unequal wheels (the simulated chair's seed 0
    # differs by 2.3 % in radius): the second pass lies 5.8 m from the first in odometry, beyond
    # 1 m + 5 % of the 48 m between.  Turned by the IMU's heading, the steps put it back beside the first.
    loop = [(0, 0), (12, 0), (12, 12), (0, 12), (0, 0.2), (4, 0.2)]
    world = synthetic.World(9, avoid=synthetic.route(loop)[:, :2])
    poses = synthetic.route(loop, step=0.1)
    odometry = drifting_odometry(poses, 1.2)
    places = {0: "A", len(poses) - 1: "B"}
    wheels, with_imu = Storage(str(tmp_path / "wheels")), Storage(str(tmp_path / "imu"))
    synthetic.write_session(wheels, "loop", world, poses, places, image_fn=pano(world), odometry=odometry)
    synthetic.write_session(with_imu, "loop", world, poses, places, image_fn=pano(world), odometry=odometry,
                            imu_yaw=poses[:, 2] + 0.7)   # the IMU's heading has its own zero
    with pytest.raises(memory_tau.MemoryTauError, match="no tau gives precision 1"):
        memory_tau.calibrate_session(wheels, "loop", PIPELINE, "sad", margin=1.0)
    _, content = memory_tau.calibrate_session(with_imu, "loop", PIPELINE, "sad", margin=1.0)
    assert content["tau"] > 0 and content["cases"]["fp"] == 0


def test_imu_corrected_positions_keep_each_step_and_take_the_imus_turns():
    poses = synthetic.route([(0, 0), (4, 0), (4, 4), (0, 4), (0, 0)], step=0.5)
    odometry = drifting_odometry(poses, 3.0)
    quat = np.array([synthetic.quaternion_from_yaw(y) for y in odometry[:, 2]])
    odom_poses = np.c_[odometry[:, :2], np.zeros(len(poses)), quat]
    fixed = memory_tau.imu_corrected(odom_poses, poses[:, 2] - 1.0)
    assert np.abs(fixed - poses[:, :2]).max() < 1e-9 and np.abs(odometry[:, :2] - poses[:, :2]).max() > 1.5
    # No IMU (or a gap in it), or an unknown pose: the odometry as it is.
    for imu in (np.full(len(poses), np.nan), np.r_[poses[:-1, 2], np.nan]):
        assert np.array_equal(memory_tau.imu_corrected(odom_poses, imu), odometry[:, :2])
    nan_pose = odom_poses.copy()
    nan_pose[3] = np.nan
    assert np.array_equal(memory_tau.imu_corrected(nan_pose, poses[:, 2]), nan_pose[:, :2], equal_nan=True)


def test_same_place_is_odometry_within_the_radius():
    xy = np.array([[0, 0], [0.9, 0], [5, 5], [np.nan, np.nan]])
    near = memory_tau.same_place(xy, per_m=0.0)
    assert near[0, 1] and near[1, 0] and not near[0, 2] and not near[3].any() and not near[:, 3].any()


def test_same_place_allows_for_the_odometry_drift_of_a_loop():
    # A 40 m square loop whose odometry comes back 2.4 m beside its start (6 % of the way: 1 m + 5 % of
    # 40 m = 3 m allowed): its start and end are the same place, its neighbours 0.5 m and 2 m along not.
    side = np.arange(0, 10, 0.5)
    xy = np.concatenate([np.c_[side, 0 * side], np.c_[10 + 0 * side, side], np.c_[10 - side, 10 + 0 * side],
                         np.c_[0 * side + 0.6, 10 - side], [[2.4, 0.0]]])
    near = memory_tau.same_place(xy)
    assert near[0, -1] and near[-1, 0] and near[0, 1] and not near[0, 4] and not near[2, 12]
    assert not memory_tau.same_place(xy, per_m=0.0)[0, -1]    # the old rule: an aliased place


def test_the_localizer_finds_each_memorys_tau_or_says_why_not(storage, tmp_path):
    memory_tau.calibrate_session(storage, "taught", PIPELINE, "sad")
    taus, notes = memory_tau.memory_taus(storage, ["taught", "other", "taught"], PIPELINE, "sad")
    assert taus[0] == taus[2] == load_tau_file(memory_tau.tau_path(storage, "taught")) and taus[1] == math.inf
    assert len(notes) == 2 and "taught: tau" in notes[0] and "other: no tau file" in notes[1]
    assert "memory calibrate other" in notes[1]
    # Made for another pipeline: no detection there, and the note names the file and the key.
    taus, notes = memory_tau.memory_taus(storage, ["taught"], [{"Grayscale": None}], "sad")
    assert taus == [math.inf] and "taught.tau.yaml: calibrated for pipeline" in notes[0]
    taus, notes = memory_tau.memory_taus(storage, ["taught"], PIPELINE, "pld")
    assert taus == [math.inf] and "calibrated for IDF 'sad'" in notes[0]


def test_memory_calibrate_cli(storage, tmp_path, capsys):
    (tmp_path / "p.yaml").write_text("pipeline: []\nidf: sad\n")
    assert cli.main(["--storage", storage.root, "calibrate", "--pipeline", str(tmp_path / "p.yaml"), "taught"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("taught: tau ") and "taught.tau.yaml" in out
    for argv, message in [
        (["taught", "ghost"], "session 'ghost': no snapshots bag"),
        (["--margin", "0", "taught"], "margin must be a finite number > 0"),
    ]:
        assert cli.main(["--storage", storage.root, "calibrate", "--pipeline", str(tmp_path / "p.yaml")] + argv) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and message in err, err
    for text, message in [("pipeline: []\nidf: ncc\n", "p.yaml: idf: unknown IDF 'ncc'"),
                          ("pipeline: []\nidf: sad\nthreshold: 3\n", "p.yaml: unknown key 'threshold'"),
                          ("[1, 2]\n", "p.yaml: expected a mapping")]:
        (tmp_path / "p.yaml").write_text(text)
        assert cli.main(["--storage", storage.root, "calibrate", "--pipeline", str(tmp_path / "p.yaml"), "taught"]) == 2
        assert message in capsys.readouterr().err
