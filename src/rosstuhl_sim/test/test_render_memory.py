"""``sim_memory render``: a route rendered in the simulated world into a visual memory folder."""
import csv
import math
import os

import cv2
import numpy as np
import pytest
import yaml

from omnicam import models, unwrap, vca
from rosstuhl_sim import render_memory as rm
from rosstuhl_sim.sim_memory import main
from rosstuhl_nav.storage import Storage
from rosstuhl_nav.visual_memory_folder import import_memory

CAMERA = dict(projection="naive", model="small test camera", version="t", optics="fisheye", orientation="upward",
              width=160, height=160, pole=[79.5, 79.5], radius=79.0, border_radius=79.5, fov=3.735)


@pytest.fixture(scope="module")
def calib(tmp_path_factory):
    path = tmp_path_factory.mktemp("cam") / "small.yaml"
    path.write_text(yaml.safe_dump(CAMERA))
    return str(path)


@pytest.fixture(scope="module")
def poses_csv(tmp_path_factory):
    path = tmp_path_factory.mktemp("poses") / "poses.csv"
    rows = ["x,y,yaw,place"] + [f"{0.5 * k},0.0,0.0,{'A' if k == 0 else ('B' if k == 6 else '')}" for k in range(7)]
    path.write_text("\n".join(rows) + "\n")
    return str(path)


@pytest.fixture(scope="module")
def rendered(tmp_path_factory, calib, poses_csv):
    """The same route on the route and 0.4 m to its left (with depth images), same world (seed 5)."""
    root = tmp_path_factory.mktemp("mem")
    out = {}
    for name, offset in (("on", 0.0), ("left", 0.4)):
        folder = str(root / name)
        rc = main(["render", "--poses", poses_csv, "--calib", calib, "--seed", "5", "--offset", str(offset),
                   "--cube-size", "96", "--quiet", folder] + (["--depth"] if name == "left" else []))
        assert rc == 0
        out[name] = folder
    return out


def test_depth_images_beside_the_snapshots_only_with_depth(rendered):
    from omnicam.memory_folder import load_depth, snapshot_files
    left = snapshot_files(rendered["left"])
    assert len(left) == 7 and all(load_depth(s) is None for s in snapshot_files(rendered["on"]))
    rows = read_rows(os.path.join(rendered["left"], "depth.csv"))
    assert [r["file"] for r in rows] == [os.path.basename(s) for s in left]
    from rosstuhl_sim.sim_render import direction_table
    table = direction_table(models.load_calibration(os.path.join(rendered["left"], "camera.yaml")))
    down = (table[..., 3] > 0.5) & (table[..., 2] < -0.1)     # rays that meet the ground 1.3 m below
    dz = -np.where(down, table[..., 2], -1.0)
    ground = 1.3 / dz
    # The nearest cube texel (96 px faces) moves a ray's hit on the ground by up to range * tan(incidence) * ~0.7 texel.
    slack = 0.01 + ground * np.sqrt(1 - dz ** 2) / dz * (math.pi / 2 / 96) * 0.75
    for s, row in zip(left, rows):
        depth = load_depth(s, shape=(160, 160))
        assert np.isposinf(depth).any() and np.isnan(depth).any()
        # Most downward rays see the ground at its distance; none sees anything beyond it.
        assert (np.abs(depth - ground)[down] < 0.05 * ground[down]).mean() > 0.5
        assert (depth[down] <= (ground + slack)[down]).all()
        assert 1.0 < float(row["nearest_obstacle_m"]) < 100


def read_rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def test_folder_has_the_toolbox_format_and_the_true_poses(rendered):
    on, left = rendered["on"], rendered["left"]
    names = sorted(f for f in os.listdir(on) if f.endswith(".png"))
    assert names == [f"{k:06d}.png" for k in range(7)]
    img = cv2.imread(os.path.join(on, names[0]), cv2.IMREAD_UNCHANGED)
    assert img.shape == (160, 160, 3)
    odo_on, odo_left = read_rows(os.path.join(on, "odometry.csv")), read_rows(os.path.join(left, "odometry.csv"))
    assert [r["file"] for r in odo_on] == names
    # Travelling along +x, 0.4 m to the left is +0.4 m in y.
    for a, b in zip(odo_on, odo_left):
        assert float(b["x"]) == pytest.approx(float(a["x"])) and float(b["y"]) == pytest.approx(0.4)
        assert float(a["qw"]) == pytest.approx(1.0)
    assert [(r["file"], r["place"]) for r in read_rows(os.path.join(on, "places.csv"))] == \
        [("000000.png", "A"), ("000006.png", "B")]
    cam = models.load_calibration(os.path.join(on, "camera.yaml"))
    assert (cam.width, cam.height, cam.mount_yaw_deg) == (160, 160, 0.0)
    info = yaml.safe_load(open(os.path.join(left, "render.yaml")))
    assert info["options"]["offset"] == 0.4 and info["appearance"]["sky"] == "city"
    assert info["world"]["seed"] == 5


def test_offset_memories_see_the_same_world(rendered, calib):
    """Beside the route the view is similar (VCA heading ~0), and unlike a view from another world."""
    cam = models.load_calibration(calib)

    def pano(folder, k):
        img = cv2.imread(os.path.join(folder, f"{k:06d}.png"), cv2.IMREAD_GRAYSCALE)
        return unwrap.unwrap(img, cam, 90)[0]
    a, b = pano(rendered["on"], 3), pano(rendered["left"], 3)
    shift, idf_near = vca.compare(b, a, "sad")
    assert abs(math.degrees(vca.heading_from_shift(shift, 90))) <= 8.0
    _, idf_far = vca.compare(pano(rendered["on"], 6), pano(rendered["on"], 0), "sad")
    assert idf_near < idf_far


def test_the_folder_imports_as_a_memory(rendered, tmp_path):
    storage = Storage(str(tmp_path / "store"))
    assert import_memory(rendered["left"], storage, "rendered") == 7


def test_generated_route_with_places_and_appearance(tmp_path, calib):
    folder = str(tmp_path / "r")
    assert main(["render", "--route", "0,0 1,0 1,1", "--step", "0.5", "--places", "A,B,C", "--calib", calib,
                 "--sky", "night", "--gain", "0.8", "--noise", "3", "--removed", "0.2", "--grey", "--cube-size", "64",
                 "--quiet", folder]) == 0
    names = sorted(f for f in os.listdir(folder) if f.endswith(".png"))
    assert len(names) == 5
    assert cv2.imread(os.path.join(folder, names[0]), cv2.IMREAD_UNCHANGED).ndim == 2
    assert [r["place"] for r in read_rows(os.path.join(folder, "places.csv"))] == ["A", "B", "C"]
    yaws = [2 * math.atan2(float(r["qz"]), float(r["qw"])) for r in read_rows(os.path.join(folder, "odometry.csv"))]
    assert yaws[0] == pytest.approx(0.0) and yaws[-1] == pytest.approx(math.pi / 2)


@pytest.mark.parametrize("args,message", [
    (["--route", "0,0 1"], "--route"),
    (["--route", "0,0 x,1"], "--route"),
    (["--poses", "nope.csv"], "no such poses file"),
    (["--route", "0,0 1,0", "--sky", "mars"], "sky 'mars'"),
    (["--route", "0,0 1,0", "--offset", "1.5"], "clearance"),
    (["--route", "0,0 1,0", "--gain", "0"], "gain"),
    (["--route", "0,0 1,0", "--calib", "missing.yaml"], "no such calibration"),
    (["--route", "0,0 1,0", "--places", "A,B,C,D"], "4 places for 3 poses"),
    # Refused before the world is built (issue 21.7's bad-input table: these started rendering).
    (["--route", "nan,0 1,1"], "--route: at most 2000 corners of finite numbers"),
    (["--route", "0,0 1e9,0"], "--route: 1e+09 m long, at most 10000 m"),
    (["--route", "0,0 5000,0 5000,5000 0,5000 0,0"], "at most 10000 m"),
    (["--route", "0,0 1,0", "--places", "A," + "x" * 100000], "--places: a place name has at most 200"),
])
def test_user_errors_are_one_line_and_exit_2(tmp_path, capsys, calib, args, message):
    if "--calib" not in args:
        args = args + ["--calib", calib]
    rc = main(["render", *args, "--step", "0.5", "--quiet", str(tmp_path / "out")])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and len(err.splitlines()) == 1 and message in err and err.startswith("sim_memory render: ")
    assert len(err) < 600 and not os.path.exists(tmp_path / "out")


def test_too_many_snapshots_are_refused_before_rendering(tmp_path, capsys, calib):
    rc = main(["render", "--route", "0,0 9000,0", "--step", "0.01", "--quiet", "--calib", calib, str(tmp_path)])
    assert rc == 2 and "more than 100000 snapshots" in capsys.readouterr().err


@pytest.mark.parametrize("args, message", [
    (["--cube-size", "0"], "argument --cube-size: must be in 16..4096, got 0"),
    (["--cube-size", "100000"], "argument --cube-size: must be in 16..4096"),
    (["--camera-height", "nan"], "argument --camera-height: must be a finite number"),
    (["--camera-height", "0"], "argument --camera-height: must be in 0.1..10"),
])
def test_option_ranges_are_usage_errors(tmp_path, capsys, args, message):
    with pytest.raises(SystemExit) as stop:
        main(["render", "--route", "0,0 1,0", *args, str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert stop.value.code == 2 and err.count("\n") == 1 and message in err, err


def test_bad_poses_files(tmp_path):
    bad = tmp_path / "bad.csv"
    for content, message in (("x,y,yaw\n1,2,3\n", "at least 2 poses"), ("1,2\n", "line 1"),
                             ("1,2,3\n1,a,3\n", "line 2: x, y, yaw must be numbers"),
                             ("1,2,nan\n1,2,3\n", "finite")):
        bad.write_text(content)
        with pytest.raises(Exception, match=message):
            rm.read_poses_csv(str(bad))


def test_refuses_a_folder_with_pngs(rendered, calib, capsys):
    assert main(["render", "--route", "0,0 1,0", "--calib", calib, "--quiet", rendered["on"]]) == 2
    assert "already holds PNG" in capsys.readouterr().err


def test_offsets_are_to_the_left_of_travel():
    p = rm.offset_poses(np.array([[0.0, 0.0, math.pi / 2]]), 0.8)
    np.testing.assert_allclose(p[0, :2], [-0.8, 0.0], atol=1e-12)
    assert rm.places_evenly(["A", "B"], 5) == {0: "A", 4: "B"}


def test_offsets_argument_error_is_one_line(tmp_path, capsys):
    """``sim_memory offsets`` (the evaluation toolbox's rendered memories): a bad spacing, one line, exit 2."""
    rc = main(["offsets", str(tmp_path / "sim"), "--calib", str(tmp_path / "cam.yaml"), "--spacing", "0"])
    err = capsys.readouterr().err
    assert rc == 2 and err.count("\n") == 1 and "--spacing" in err and err.startswith("sim_memory offsets: "), err
