"""Depth images from the renderer held to a wall at a known distance; the 5.5.1 sky-blob correction; and
``sim_memory offsets --depth / --min-obstacle-distance`` on a small rendered route."""

import csv
import dataclasses
import json
import math
import os
import re
import sys

import numpy as np
import pytest
import yaml

from omnicam import models
from omnicam.memory_folder import load_depth, snapshot_files
from rosstuhl_sim import evaluation_memories
from rosstuhl_sim.depth_images import fill_sky_blobs, nearest_obstacle
from rosstuhl_sim.sim_memory import main
from rosstuhl_sim.sim_render import OmniRenderer, direction_table
from rosstuhl_sim.sim_world import SimWorld, make_textures

CONFIG = os.path.join(os.path.dirname(__file__), "..", "config")
HEIGHT = 1.3
WALL = 3.0   # [m] the wall's face: the plane x = WALL, |y| < 10, 0 < z < 6
CUBE = 128


def small_fisheye(k=4):
    """rosstuhl_sim's fisheye at 1/k of its size (the same 214 deg)."""
    m = models.load_calibration(os.path.join(CONFIG, "sim_fisheye.yaml"))
    w = m.width // k
    return dataclasses.replace(m, width=w, height=w, pole=((w - 1) / 2, (w - 1) / 2), radius=m.radius / k,
                               border_radius=m.border_radius / k)


@pytest.fixture(scope="module")
def wall_world():
    w = SimWorld(textures=make_textures(0, size=64, photos=False))  # small textures: quick to make
    w.add_ground((-60.0, -60.0, 60.0, 60.0))
    w.add_wall(WALL + 0.1, 0.0, 20.0, 0.2, 6.0, math.pi / 2)  # 0.2 m thick, its near face at x = WALL
    return w


@pytest.mark.parametrize("model", [small_fisheye(), models.load_calibration(os.path.join(CONFIG,
                                                                                         "sim_scaramuzza.yaml"))],
                         ids=["naive-160px", "scaramuzza-640px"])
def test_depth_is_the_metric_ray_distance_to_a_wall_and_the_ground(wall_world, model):
    with OmniRenderer(wall_world, model, camera_height=HEIGHT, cube_size=CUBE) as r:
        image, depth, obstacle = r.render_depth(0.0, 0.0, 0.0)
        assert np.array_equal(image, r.render(0.0, 0.0, 0.0))  # depth leaves the image as it was
    assert depth.dtype == np.float32 and depth.shape == (model.height, model.width)
    table = direction_table(model)
    d, ring = table[..., :3], table[..., 3] > 0.5
    np.testing.assert_array_equal(np.isnan(depth), ~ring)
    # Where each pixel's own ray meets the wall's face and the ground [m].
    t_wall = np.where(d[..., 0] > 1e-6, WALL / np.maximum(d[..., 0], 1e-6), np.inf)
    hit = t_wall[..., None] * d[..., 1:]
    on_wall = ring & np.isfinite(t_wall) & (np.abs(hit[..., 0]) < 9.5) & (hit[..., 1] > -HEIGHT + 0.1) & \
        (hit[..., 1] < 6.0 - HEIGHT - 0.1)
    t_ground = np.where(d[..., 2] < -1e-6, HEIGHT / np.maximum(-d[..., 2], 1e-6), np.inf)
    # The lens pass takes the nearest cube texel: its direction is off by up to ~0.71 texel, which moves the hit
    # along a surface seen at incidence i by about range * tan(i) * that angle.
    texel = (math.pi / 2) / CUBE * 0.75
    for surface, t, cos_i in ((on_wall, t_wall, d[..., 0]), (None, t_ground, -d[..., 2])):
        if surface is None:  # the ground, in front of the wall and well away from its foot
            surface = ring & np.isfinite(t_ground) & (t_ground < 0.8 * t_wall) & (cos_i > 0.2)
        bound = 0.01 + t * np.tan(np.arccos(np.clip(cos_i, 1e-3, 1))) * texel * 1.5 + t * texel ** 2
        with np.errstate(invalid="ignore"):   # inf - inf off the surface
            inner = surface & (np.abs(depth - t) <= bound)
        assert surface.sum() > 200 and inner.sum() >= 0.995 * surface.sum(), (surface.sum(), inner.sum())
    # Straight ahead on the horizon the wall is exactly WALL away.
    front = np.nanargmin(np.where(on_wall, np.abs(d[..., 1]) + np.abs(d[..., 2]), np.nan))
    assert abs(depth.flat[front] - WALL) < 0.01
    assert obstacle[on_wall].mean() > 0.99 and not obstacle[~ring].any()
    assert not obstacle[ring & (t_ground < 0.8 * t_wall) & (-d[..., 2] > 0.2)].any()  # the ground is no obstacle
    # Above the wall, nothing: the sky.
    sky = ring & (d[..., 2] > 0.9)
    assert sky.any() and np.isposinf(depth[sky]).all()
    assert abs(nearest_obstacle(depth, obstacle) - WALL) < 0.02


def test_fill_sky_blobs_fills_small_blobs_with_the_median_around_and_keeps_the_sky():
    depth = np.full((40, 40), 5.0, np.float32)
    depth[:, 20:] = 7.0
    depth[:12, :] = np.inf            # open sky: 12 rows, survives the 3 x 3 opening
    depth[25, 5] = np.inf             # a one-pixel blob in the 5 m region
    depth[30:32, 30:32] = np.inf      # a 2 x 2 blob in the 7 m region
    depth[35:38, 10] = np.inf         # a thin vertical line (1 px wide): removed by the opening
    depth[-1, :] = np.nan             # outside the ring: never changed
    filled, blob = fill_sky_blobs(depth)
    assert blob.sum() == 1 + 4 + 3 and blob[25, 5] and blob[30:32, 30:32].all() and blob[35:38, 10].all()
    assert filled[25, 5] == 5.0 and np.all(filled[30:32, 30:32] == 7.0) and np.all(filled[35:38, 10] == 5.0)
    assert np.isposinf(filled[:12]).all() and np.isnan(filled[-1]).all()
    untouched = ~blob & np.isfinite(depth)
    np.testing.assert_array_equal(filled[untouched], depth[untouched])
    edge = np.full((9, 9), 2.0, np.float32)
    edge[4, 3:5] = np.inf
    edge[4, 4] = 4.0                  # median of a window that mixes two depths
    edge[4, 3] = np.inf
    assert fill_sky_blobs(edge)[0][4, 3] == 2.0
    with pytest.raises(ValueError, match="max_window"):
        fill_sky_blobs(depth, max_window=4)
    with pytest.raises(ValueError, match=r"\(H, W\)"):
        fill_sky_blobs(np.zeros((2, 2, 2)))


def test_nearest_obstacle_counts_objects_in_the_field_of_view_only():
    depth = np.array([[0.5, 2.0], [np.inf, np.nan]], np.float32)
    obstacle = np.array([[False, True], [True, True]])  # 0.5 m is the ground
    assert nearest_obstacle(depth, obstacle) == 2.0
    assert nearest_obstacle(depth, np.zeros((2, 2), bool)) == math.inf
    with pytest.raises(ValueError):
        nearest_obstacle(depth, obstacle[0])


# --- sim_memory offsets on a small route -----------------------------------------------------------------------

class Run:
    """What one in-process ``sim_memory`` call returned and printed."""

    def __init__(self, capsys, *args):
        try:
            self.returncode = main(list(args))
        except SystemExit as e:   # argparse's own errors
            self.returncode = e.code
        self.stdout, self.stderr = capsys.readouterr()


@pytest.fixture(scope="module")
def small_calib(tmp_path_factory):
    path = tmp_path_factory.mktemp("calib") / "small.yaml"
    with open(path, "w") as f:
        yaml.safe_dump(small_fisheye(k=5).to_dict(), f)
    return str(path)


ROUTE = ["--length", "2", "--spacing", "0.5", "--offset", "0.4", "--seed", "5", "-q"]


@pytest.fixture(scope="module")
def with_depth(tmp_path_factory, small_calib):
    out = str(tmp_path_factory.mktemp("depth") / "mem")
    with pytest.MonkeyPatch.context() as mp:
        import io
        mp.setattr(sys, "stdout", io.StringIO())
        rc = main(["offsets", out, "--calib", small_calib, "--depth", "--depth-fill-sky-blobs", *ROUTE])
        stdout = sys.stdout.getvalue()
    assert rc == 0
    return json.loads(stdout)


def read_csv(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def test_offsets_depth_writes_a_corrected_depth_image_beside_each_view(with_depth, small_calib):
    assert sorted(with_depth) == ["left0.4", "right0.4", "route"]
    size = small_fisheye(k=5).height
    for folder in with_depth.values():
        snaps = snapshot_files(folder)
        assert len(snaps) == 5   # depth images are no snapshots
        rows = read_csv(os.path.join(folder, "depth.csv"))
        assert [r["file"] for r in rows] == [os.path.basename(s) for s in snaps]
        for s, row in zip(snaps, rows):
            depth = load_depth(s, shape=(size, size))
            assert np.isnan(depth).any() and np.isposinf(depth).any() and (depth[np.isfinite(depth)] > 0).all()
            # Unfilled, each of these views has 120-190 small-blob pixels (measured); filled, none is left.
            assert not fill_sky_blobs(depth)[1].any()
            assert float(row["nearest_obstacle_m"]) >= float(np.nanmin(depth[np.isfinite(depth)])) - 1e-3
            assert 0.5 < float(row["nearest_obstacle_m"]) < 100   # the objects keep >= 1.2 m from the path


def test_min_obstacle_distance_drops_exactly_the_views_with_a_nearer_object(with_depth, small_calib, tmp_path,
                                                                            capsys):
    nearest = {(name, r["file"]): float(r["nearest_obstacle_m"]) for name, folder in with_depth.items()
               for r in read_csv(os.path.join(folder, "depth.csv"))}
    values = sorted(set(nearest.values()))
    assert len(values) >= 3
    threshold = round((values[len(values) // 2 - 1] + values[len(values) // 2]) / 2, 4)
    p = Run(capsys, "simulate", str(tmp_path / "mem"), "--calib", small_calib, "--min-obstacle-distance",
            str(threshold), *ROUTE)
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    dropped_total = 0
    for name, folder in out.items():
        poses = {r["file"]: (float(r["x"]), float(r["y"])) for r in read_csv(os.path.join(with_depth[name],
                                                                                          "odometry.csv"))}
        keep = [f for f in sorted(poses) if nearest[(name, f)] >= threshold]
        drop = [f for f in sorted(poses) if nearest[(name, f)] < threshold]
        kept = [(float(r["x"]), float(r["y"])) for r in read_csv(os.path.join(folder, "odometry.csv"))]
        assert kept == [poses[f] for f in keep]
        assert len(snapshot_files(folder)) == len(keep)
        assert not any(n.endswith(".depth.npy") for n in os.listdir(folder))  # no --depth: none stored
        if drop:
            rows = read_csv(os.path.join(folder, "dropped_views.csv"))
            assert [(float(r["x"]), float(r["y"])) for r in rows] == [poses[f] for f in drop]
            assert [float(r["nearest_obstacle_m"]) for r in rows] == pytest.approx(
                [nearest[(name, f)] for f in drop], abs=2e-4)
            assert f"{name}: dropped {len(drop)} of 5 views with an object closer than {threshold} m" in p.stderr
        else:
            assert not os.path.exists(os.path.join(folder, "dropped_views.csv"))
        dropped_total += len(drop)
    assert 0 < dropped_total < len(nearest)


@pytest.mark.parametrize("args, message", [
    (["--depth-fill-sky-blobs"], r"--depth-fill-sky-blobs corrects the depth images: give --depth as well"),
    (["--min-obstacle-distance", "0"], r"--min-obstacle-distance: must be a distance > 0 m, got 0.0"),
    (["--min-obstacle-distance", "-1"], r"--min-obstacle-distance: must be a distance > 0 m"),
    (["--min-obstacle-distance", "nan"], r"--min-obstacle-distance"),
    (["--min-obstacle-distance", "1000", "--offset", "0.4", "--length", "0.5"],
     r"--min-obstacle-distance 1000.0: every view of route has an object closer \(nearest \d+\.\d\d m\); lower it"),
])
def test_bad_depth_options_are_one_line_errors(args, message, small_calib, tmp_path, capsys):
    p = Run(capsys, "offsets", str(tmp_path / "mem"), "--calib", small_calib, "-q", *args)
    assert p.returncode == 2
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("sim_memory "), p.stderr
    assert re.search(message, lines[0]), lines[0]


def test_render_memories_checks_depth_options_before_rendering(tmp_path):
    with pytest.raises(evaluation_memories.UserError, match="give --depth"):
        evaluation_memories.render_memories(str(tmp_path), "/nonexistent.yaml", fill_sky_blobs=True)
