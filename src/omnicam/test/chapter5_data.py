"""A small synthetic 'sim_memory offsets' folder for the 5.7 experiment tests (numpy only, no renderer).

A straight route along +x between two rows of textured posts (cylinders)
on a textured ground under a sky with clouds at infinity; each view is the
camera image of a calibrated model (``model.directions`` per pixel, ray
cast in the plane), so views beside the route see the posts from another
place (parallax) as the renderer's would.  Folders as sim_memory offsets
writes them: ``route``, ``left0.2``, ``right0.8`` (PNGs, ``odometry.csv``
with the true poses, ``camera.yaml``).
"""
import os
import shutil

import cv2
import numpy as np

from omnicam import models

from evaluation_data import write_memory

DATA = os.path.join(os.path.dirname(__file__), "data")
SCARAMUZZA = os.path.join(DATA, "synthetic_scaramuzza.yaml")
CAMERA_HEIGHT = 1.0


def _posts(seed, length):
    rng = np.random.default_rng(seed)
    n = int(length * 2) + 8
    x = rng.uniform(-3, length + 3, n)
    y = np.where(np.arange(n) % 2 == 0, 1, -1) * rng.uniform(1.2, 4.0, n)
    return dict(x=x, y=y, r=rng.uniform(0.1, 0.35, n), h=rng.uniform(1.5, 4.0, n), grey=rng.uniform(40, 220, n),
                freq=rng.uniform(2, 8, n))


def view(model, posts, x, y, yaw):
    """The (H, W) uint8 camera image at (x, y) [m] heading `yaw` [rad] (REP 103: left of +x is +y)."""
    u, v = np.meshgrid(np.arange(model.width, dtype=float), np.arange(model.height, dtype=float))
    az, el, valid = model.directions(u, v)
    world = az + yaw                                     # azimuth counter-clockwise from the heading
    img = 200 + 25 * np.sin(3 * world + 1.0) * np.cos(2 * world) + 30 * np.nan_to_num(el)   # sky, at infinity
    with np.errstate(invalid="ignore", divide="ignore"):
        ground = el < 0
        d = CAMERA_HEIGHT / np.tan(-np.where(ground, el, -1.0))
        gx, gy = x + d * np.cos(world), y + d * np.sin(world)
        img = np.where(ground, 100 + 35 * np.sin(2.7 * gx) * np.cos(3.1 * gy), img)
        nearest = np.full(el.shape, np.inf)
        for px, py, r, h, grey, freq in zip(*(posts[k] for k in ("x", "y", "r", "h", "grey", "freq"))):
            dist = np.hypot(px - x, py - y)
            off = np.angle(np.exp(1j * (world - np.arctan2(py - y, px - x))))
            z = CAMERA_HEIGHT + dist * np.tan(np.nan_to_num(el))
            hit = (np.abs(off) < np.arcsin(min(1.0, r / dist))) & (z >= 0) & (z <= h) & (dist < nearest)
            img = np.where(hit, grey + 30 * np.sin(freq * z + off * 8), img)
            nearest = np.where(hit, dist, nearest)
    img = np.where(valid, img, 0)
    return np.clip(img, 0, 255).astype(np.uint8)


def offsets_folder(folder, calibration=SCARAMUZZA, n=12, offsets=(0.2, -0.8), yaw_noise_deg=20.0, seed=3):
    """Write route/ and one folder per REP 103 offset (left0.2, right0.8) with `n` views 0.5 m apart."""
    model = models.load_calibration(calibration)
    posts = _posts(seed, 0.5 * (n - 1))
    rng = np.random.default_rng(seed + 1)
    for off in (0.0,) + tuple(offsets):
        name = "route" if off == 0 else f"{'left' if off > 0 else 'right'}{abs(off):.1f}"
        xs = 0.5 * np.arange(n)
        yaws = np.radians(rng.uniform(-yaw_noise_deg, yaw_noise_deg, n)) if off else np.zeros(n)
        images = [cv2.cvtColor(view(model, posts, x, off, yaw), cv2.COLOR_GRAY2BGR) for x, yaw in zip(xs, yaws)]
        write_memory(os.path.join(str(folder), name), images, np.stack([xs, np.full(n, off)], 1))
        shutil.copy(calibration, os.path.join(str(folder), name, "camera.yaml"))
    return str(folder)
