"""Render a route in the simulated world into a visual memory folder (``sim_memory render``), without ROS.

For offline evaluations: the same route rendered beside itself (lateral
offsets), under other skies or exposure, with objects moved, gives memories
whose ground truth is known exactly.  The world is generated from the
*route* (``world_paths``, by default the un-offset poses' polyline) and a
seed, so memories rendered with the same route and seed but different
offsets or lighting see one and the same world.

Folder format: :mod:`rosstuhl_nav.visual_memory_folder` (PNG snapshots,
``odometry.csv`` with the camera's true pose, ``places.csv``,
``camera.yaml``), plus ``render.yaml``: the options it was rendered with;
with ``RenderOptions.depth`` also a depth image beside each snapshot
(``NNNNNN.depth.npy``, format in :mod:`omnicam.memory_folder`) and
``depth.csv`` (each snapshot's nearest object in view [m]).
"""
import csv
import dataclasses
import math
import os

import numpy as np
from rosstuhl_base.quaternion import quaternion_from_yaw

from rosstuhl_nav import visual_memory_folder as vmf

__all__ = ["RenderOptions", "read_poses_csv", "route_poses", "offset_poses", "places_evenly", "render_memory"]


@dataclasses.dataclass
class RenderOptions:
    """How a route is rendered (everything but the poses and the folder)."""

    calibration: str = ""        # camera YAML / OCamCalib file; "" = rosstuhl_sim's config/sim_fisheye.yaml
    seed: int = 0                # world seed
    clearance: float = 1.2       # [m] objects keep this far from the route
    offset: float = 0.0          # [m] lateral offset, + to the left of the direction of travel
    yaw_offset_deg: float = 0.0  # [deg] added to every pose's yaw (+ = counter-clockwise)
    camera_height: float = 1.3   # [m]
    cube_size: int = 256         # [px]
    grey: bool = False           # store 8-bit grey PNGs instead of BGR
    depth: bool = False          # also NNNNNN.depth.npy beside each snapshot and depth.csv (omnicam.memory_folder)
    period: float = 0.5          # [s] between snapshot stamps
    t0: float = 1000.0           # [s] stamp of the first snapshot


def read_poses_csv(path):
    """(N, 3) x, y, yaw [m, m, rad] and {index: place} from a CSV file.

    Rows ``x,y,yaw`` with an optional fourth column ``place`` (a name marks
    that pose as a place); a first row of column names (``x,y,yaw[,place]``)
    is allowed.  Errors name the file and line.
    """
    if not os.path.isfile(path):
        raise vmf.FolderError(f"{path}: no such poses file")
    poses, places = [], {}
    with open(path, newline="") as f:
        for line, row in enumerate(csv.reader(f), 1):
            row = [c.strip() for c in row]
            if not row or not any(row) or row[0].startswith("#"):
                continue
            if line == 1 and row[:3] == ["x", "y", "yaw"]:
                continue
            if len(row) < 3:
                raise vmf.FolderError(f"{path}, line {line}: expected x,y,yaw[,place], got {','.join(row)!r}")
            try:
                x, y, yaw = (float(v) for v in row[:3])
            except ValueError:
                raise vmf.FolderError(f"{path}, line {line}: x, y, yaw must be numbers, got {','.join(row[:3])!r}") \
                    from None
            if not all(math.isfinite(v) for v in (x, y, yaw)):
                raise vmf.FolderError(f"{path}, line {line}: x, y, yaw must be finite")
            if len(row) > 3 and row[3]:
                places[len(poses)] = row[3]
            poses.append((x, y, yaw))
    if len(poses) < 2:
        raise vmf.FolderError(f"{path}: needs at least 2 poses, has {len(poses)}")
    return np.array(poses), places


def route_poses(corners, step=0.5):
    """Poses every ``step`` metres along a polyline of corners (K, 2), yaw along each leg."""
    from rosstuhl_nav import synthetic
    corners = np.asarray(corners, dtype=float)
    if corners.ndim != 2 or corners.shape[1] != 2 or len(corners) < 2:
        raise vmf.FolderError(f"a route needs at least 2 corners x,y, got {corners.tolist()!r}")
    if not step > 0:
        raise vmf.FolderError(f"step must be > 0 m, got {step}")
    return synthetic.route(corners, step=step)


def offset_poses(poses, offset, yaw_offset=0.0):
    """Poses moved ``offset`` metres to their left (negative: right) and turned by ``yaw_offset`` [rad]."""
    poses = np.array(poses, dtype=float)
    poses[:, 0] -= offset * np.sin(poses[:, 2])
    poses[:, 1] += offset * np.cos(poses[:, 2])
    poses[:, 2] = np.angle(np.exp(1j * (poses[:, 2] + yaw_offset)))
    return poses


def places_evenly(names, count):
    """{index: name}: the names spread over ``count`` poses, the first at 0, the last at count - 1."""
    names = [n for n in names if n]
    if not names:
        return {}
    if len(names) > count:
        raise vmf.FolderError(f"{len(names)} places for {count} poses")
    if len(names) == 1:
        return {0: names[0]}
    return {int(round(i * (count - 1) / (len(names) - 1))): n for i, n in enumerate(names)}


def _default_calibration():
    from rosstuhl_sim import sim_render
    return os.path.join(sim_render.CONFIG_DIR, "sim_fisheye.yaml")


def render_memory(folder, poses, options=None, appearance=None, places=None, world_paths=None, progress=True):
    """Render snapshots at ``poses`` (offset by ``options.offset``) into a visual memory folder.

    Parameters
    ----------
    folder : str
        Created if needed; must not hold PNGs yet.
    poses : (N, 3) array of x, y, yaw [m, m, rad] on the route (before the offset)
    options : RenderOptions
    appearance : rosstuhl_sim.sim_render.Appearance
    places : dict {pose index: place name}
    world_paths : list of (K, 2) arrays, optional
        Paths the world is generated around (default: the poses' polyline).
    progress : bool
        A tqdm progress bar on stderr.

    Returns
    -------
    int : snapshots written.

    Raises
    ------
    FolderError, omnicam.models.CalibrationError, rosstuhl_sim.sim_render.RendererUnavailable
    """
    import cv2
    import yaml
    from omnicam import models
    from omnicam.memory_folder import depth_file
    from rosstuhl_sim.depth_images import nearest_obstacle
    from rosstuhl_sim.sim_render import Appearance, OmniRenderer, load_sky
    from rosstuhl_sim.sim_world import SimWorld
    options = options or RenderOptions()
    appearance = appearance or Appearance()
    places = dict(places or {})
    poses = np.asarray(poses, dtype=float)
    if poses.ndim != 2 or poses.shape[1] != 3 or len(poses) < 1:
        raise vmf.FolderError(f"poses must be an (N, 3) array of x, y, yaw, got shape {poses.shape}")
    for i in places:
        if not 0 <= i < len(poses):
            raise vmf.FolderError(f"place {places[i]!r} at pose {i}: there are only {len(poses)} poses")
    if abs(options.offset) >= options.clearance:
        raise vmf.FolderError(f"offset {options.offset} m reaches the objects: keep |offset| < clearance "
                              f"({options.clearance} m)")
    calib = options.calibration or _default_calibration()
    model = models.load_calibration(calib)
    load_sky(appearance.sky)  # an unknown sky fails before any work is done
    vmf.check_empty(folder)
    paths = world_paths if world_paths is not None else [poses[:, :2]]
    world = SimWorld.generate(seed=options.seed, paths=paths, clearance=options.clearance)
    shifted = offset_poses(poses, options.offset, math.radians(options.yaw_offset_deg))
    stamps = [int(round((options.t0 + k * options.period) * 1e9)) for k in range(len(poses))]
    renderer = OmniRenderer(world, model, camera_height=options.camera_height, cube_size=options.cube_size,
                            appearance=appearance)
    names, nearest = [], []
    try:
        it = range(len(shifted))
        if progress:
            from tqdm import tqdm
            it = tqdm(it, desc=f"rendering {os.path.basename(os.path.normpath(folder))}", unit="snapshot")
        for k in it:
            name = vmf.snapshot_name(k)
            if options.depth:
                img, depth, obstacle = renderer.render_depth(*shifted[k])
                np.save(depth_file(os.path.join(folder, name)), depth)
                nearest.append(nearest_obstacle(depth, obstacle))
            else:
                img = renderer.render(*shifted[k])
            if options.grey:
                img = cv2.cvtColor(img, cv2.COLOR_BGR2GRAY)
            if not cv2.imwrite(os.path.join(folder, name), img):
                raise vmf.FolderError(f"could not write {name} into {folder}")
            names.append(name)
    finally:
        renderer.close()
    if options.depth:
        with open(os.path.join(folder, "depth.csv"), "w") as f:
            f.write("file,nearest_obstacle_m\n" + "".join(f"{n},{d:.4f}\n" for n, d in zip(names, nearest)))
    with open(os.path.join(folder, "odometry.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(vmf.ODOMETRY_COLUMNS)
        for name, stamp, (x, y, yaw) in zip(names, stamps, shifted):
            w.writerow([name, vmf.format_stamp(stamp), repr(float(x)), repr(float(y)), "0.0",
                        *(repr(c) for c in quaternion_from_yaw(yaw))])
    if places:
        with open(os.path.join(folder, "places.csv"), "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(vmf.PLACES_COLUMNS)
            for i in sorted(places):
                w.writerow([names[i], vmf.format_stamp(stamps[i]), places[i]])
    vmf.write_camera(folder, model)
    with open(os.path.join(folder, "render.yaml"), "w") as f:
        yaml.safe_dump(dict(options=dataclasses.asdict(options), calibration_file=os.path.abspath(calib),
                            appearance=dataclasses.asdict(appearance), snapshots=len(names),
                            world=dict(seed=options.seed, clearance=options.clearance,
                                       paths=[np.asarray(p, float).round(4).tolist() for p in paths],
                                       objects=world.summary())), f, sort_keys=False)
    return len(names)
