"""``rosrun rosstuhl_sim sim_memory offsets``: memory folders rendered in the simulated world for evaluations.

A straight route of ``length`` m along +x through a :class:`rosstuhl_sim.sim_world.SimWorld`
(its path is paved), one view every ``spacing`` m (a snapshot per 0.5 m as
the recorder takes them), rendered by :class:`rosstuhl_sim.sim_render.OmniRenderer`
on the route and at each lateral offset (REP 103: > 0 left of the route),
optionally in a second appearance (another sky / light) as a repeat.  Each
memory is a folder in the toolbox format (docs/navigation.md): PNGs,
``odometry.csv`` with the simulator's true poses, ``camera.yaml``; with
``depth`` also a depth image beside each snapshot (``NNNNNN.depth.npy``,
format in :mod:`omnicam.memory_folder`) and ``depth.csv``, and with
``min_obstacle_distance`` the views too near an object left out
(``dropped_views.csv``; docs/evaluation.md, "Depth images of rendered memories").
"""

import os

import cv2
import numpy as np
import yaml

from omnicam import models
from .errors import SimUserError as UserError

__all__ = ["render_memories", "write_folder", "folder_name"]


def folder_name(offset, appearance=""):
    side = "route" if offset == 0 else f"{'left' if offset > 0 else 'right'}{abs(offset):.1f}"
    return side + (f"-{appearance}" if appearance else "")


def write_folder(folder, images, poses, model, depths=None, nearest=None, dropped=()):
    """Write one memory folder: NNNNNN.png, odometry.csv (x, y, yaw -> quaternion), camera.yaml.

    With ``depths`` (one (H, W) float32 array per image) also NNNNNN.depth.npy
    beside each snapshot (format: :mod:`omnicam.memory_folder`); with
    ``nearest`` (one distance [m] per image) ``depth.csv`` (file, nearest
    obstacle); ``dropped`` rows (x, y, yaw, nearest) go to ``dropped_views.csv``.
    """
    from omnicam.memory_folder import depth_file
    if os.path.exists(folder) and os.listdir(folder):
        raise UserError(f"{folder}: exists and is not empty; choose another output folder")
    os.makedirs(folder, exist_ok=True)
    names = [f"{i:06d}.png" for i in range(len(images))]
    with open(os.path.join(folder, "odometry.csv"), "w") as f:
        f.write("file,stamp,x,y,z,qx,qy,qz,qw\n")
        for i, (name, img, (x, y, yaw)) in enumerate(zip(names, images, poses)):
            if not cv2.imwrite(os.path.join(folder, name), img):
                raise UserError(f"{folder}: cannot write {name}")
            if depths is not None:
                np.save(depth_file(os.path.join(folder, name)), np.asarray(depths[i], np.float32))
            f.write(f"{name},{i * 1.0:.9f},{x:.6f},{y:.6f},0,0,0,{np.sin(yaw / 2):.9f},{np.cos(yaw / 2):.9f}\n")
    if nearest is not None:
        with open(os.path.join(folder, "depth.csv"), "w") as f:
            f.write("file,nearest_obstacle_m\n" + "".join(f"{n},{d:.4f}\n" for n, d in zip(names, nearest)))
    if dropped:
        with open(os.path.join(folder, "dropped_views.csv"), "w") as f:
            f.write("x,y,yaw,nearest_obstacle_m\n" + "".join(f"{x:.6f},{y:.6f},{yaw:.9f},{d:.4f}\n"
                                                             for x, y, yaw, d in dropped))
    with open(os.path.join(folder, "camera.yaml"), "w") as f:
        yaml.safe_dump(model.to_dict(), f, sort_keys=False)


def check_depth_options(depth, fill_sky_blobs, min_obstacle_distance):
    """UserError (one line, naming the option) for depth options that do not fit together."""
    if fill_sky_blobs and not depth:
        raise UserError("--depth-fill-sky-blobs corrects the depth images: give --depth as well")
    if min_obstacle_distance is not None and not (np.isfinite(min_obstacle_distance) and min_obstacle_distance > 0):
        raise UserError(f"--min-obstacle-distance: must be a distance > 0 m, got {min_obstacle_distance}")


def render_memories(out_dir, calibration, offsets=(0.2, 0.4, 0.8), length=15.0, spacing=0.5, seed=7,
                    sky="city", repeat_sky=None, yaw_noise_deg=0.0, cube_size=256, progress=True, depth=False,
                    fill_sky_blobs=False, min_obstacle_distance=None, log=None):
    """Render the route and the memories beside it; returns {folder name: path}.

    ``offsets`` are magnitudes: each gives a left (+) and a right (-) memory.
    ``yaw_noise_deg`` turns each view beside the route and of the repeat by a
    seeded random yaw (the VCA must undo it); the taught route looks along it.  ``repeat_sky`` adds a
    route repeat in another appearance.

    ``depth`` stores a depth image beside each snapshot and ``depth.csv``;
    ``fill_sky_blobs`` corrects them as 5.5.1 did
    (:func:`rosstuhl_sim.depth_images.fill_sky_blobs`).
    ``min_obstacle_distance`` [m] leaves out every view whose nearest object
    in the camera's field of view is closer
    (:func:`rosstuhl_sim.depth_images.nearest_obstacle`), listed in the
    folder's ``dropped_views.csv`` and, one line per folder, passed to ``log``.
    """
    from tqdm import tqdm
    from rosstuhl_sim import sim_render, sim_world
    if not (length > 0 and 0 < spacing <= length and length / spacing <= 10000):
        raise UserError(f"--length {length} / --spacing {spacing}: need 0 < spacing <= length, at most 10000 views")
    if any(not 0 < abs(o) <= 50 for o in offsets) or yaw_noise_deg < 0:
        raise UserError("offsets must be nonzero magnitudes up to 50 m, --yaw-noise >= 0")
    check_depth_options(depth, fill_sky_blobs, min_obstacle_distance)
    try:
        model = models.load_calibration(calibration)
    except (models.CalibrationError, OSError) as e:
        raise UserError(str(e)) from None
    xs = np.arange(0.0, length + 1e-9, spacing)
    path = np.array([[-20.0, 0.0], [length + 20.0, 0.0]])
    world = sim_world.SimWorld.generate(seed=seed, paths=[path])
    rng = np.random.default_rng(seed)
    jobs = [(0.0, sky, "")]
    for o in offsets:
        jobs += [(float(o), sky, ""), (-float(o), sky, "")]
    if repeat_sky:
        jobs.append((0.0, repeat_sky, repeat_sky))
    out = {}
    try:
        renderer = sim_render.OmniRenderer(world, model, cube_size=cube_size,
                                           appearance=sim_render.Appearance(sky=sky))
    except sim_render.RendererUnavailable as e:
        raise UserError(str(e)) from None
    view = _ViewRenderer(renderer, depth, fill_sky_blobs, min_obstacle_distance)
    with renderer, tqdm(total=len(jobs) * len(xs), desc="rendering", unit="view", disable=not progress) as bar:
        for offset, sky_name, tag in jobs:
            renderer.set_appearance(sim_render.Appearance(sky=sky_name))
            kept = dict(poses=[], images=[], depths=[], nearest=[])
            dropped = []
            for x in xs:
                yaw = (np.radians(rng.uniform(-yaw_noise_deg, yaw_noise_deg))
                       if yaw_noise_deg and (offset or tag) else 0.0)   # the taught route looks along it
                image, depth_image, near = view(x, offset, yaw)
                if near < view.min_obstacle_distance:
                    dropped.append((x, offset, yaw, near))
                else:
                    for key, value in zip(kept, ((x, offset, yaw), image, depth_image, near)):
                        kept[key].append(value)
                bar.update()
            name = folder_name(offset, tag)
            if not kept["images"]:
                raise UserError(f"--min-obstacle-distance {min_obstacle_distance}: every view of {name} has an "
                                f"object closer (nearest {min(d for *_, d in dropped):.2f} m); lower it")
            write_folder(os.path.join(out_dir, name), kept["images"], kept["poses"], model,
                         kept["depths"] if depth else None, kept["nearest"] if view.needs_depth else None, dropped)
            if dropped and log is not None:
                log(f"{name}: dropped {len(dropped)} of {len(xs)} views with an object closer than "
                    f"{min_obstacle_distance} m (nearest {min(d for *_, d in dropped):.2f} m; "
                    f"{name}/dropped_views.csv)")
            out[name] = os.path.join(out_dir, name)
    return out


class _ViewRenderer:
    """One view: image, depth image (or None) and nearest obstacle [m] (inf when depth is not rendered)."""

    def __init__(self, renderer, depth, fill_sky_blobs, min_obstacle_distance):
        self.renderer, self.depth, self.fill = renderer, depth, fill_sky_blobs
        self.min_obstacle_distance = -np.inf if min_obstacle_distance is None else float(min_obstacle_distance)
        self.needs_depth = depth or min_obstacle_distance is not None

    def __call__(self, x, y, yaw):
        from rosstuhl_sim import depth_images
        if not self.needs_depth:
            return self.renderer.render(x, y, yaw), None, np.inf
        image, depth, obstacle = self.renderer.render_depth(x, y, yaw)
        near = depth_images.nearest_obstacle(depth, obstacle)
        if self.fill:
            depth = depth_images.fill_sky_blobs(depth)[0]
        return image, (depth if self.depth else None), near
