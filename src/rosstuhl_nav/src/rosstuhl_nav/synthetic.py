"""A seeded, procedurally textured world and demonstration sessions recorded in it.

For tests and demos without a chair or camera: :class:`World` renders
what an upward omnidirectional camera (naive equidistant model) sees at a
pose, and :func:`write_session` stores a demonstration along a path into a
:class:`~rosstuhl_nav.storage.Storage` the way the recorder does (raw
bag, places bag, spatially filtered snapshots bag).

The world is a ground plane with a noise texture, a few dozen striped
pillars (cylinders) of random size and grey level, and a far skyline; two
seeds give two unrelated worlds.
"""
import math

import numpy as np
from rosstuhl_base.quaternion import quaternion_from_yaw

from . import spatial_filter
from . import storage as st
from .stamps import ns_to_time

CAMERA_HEIGHT = 1.2     # [m] above the ground
OMNI_SIZE = 192         # [px] side of the rendered omnidirectional image
OMNI_FOV_DEG = 270.0    # full field of view of the naive model: the border ring is 45 deg below the horizon


class World:
    """A seeded world; :meth:`panorama` and :meth:`omni_image` render views in it.

    Parameters
    ----------
    seed : int
    avoid : (K, 2) array or None
        Points (e.g. a route) that pillars keep at least ``clearance`` metres away from.
    """

    def __init__(self, seed, n_pillars=70, extent=30.0, avoid=None, clearance=1.5):
        rng = np.random.default_rng(seed)
        centres, radii = [], []
        avoid = None if avoid is None else np.asarray(avoid, dtype=float).reshape(-1, 2)
        while len(centres) < n_pillars:
            c = rng.uniform(-extent, extent, size=2)
            r = rng.uniform(0.2, 1.2)
            if avoid is not None and np.min(np.hypot(*(avoid - c).T)) < r + clearance:
                continue
            centres.append(c)
            radii.append(r)
        self.centres = np.asarray(centres)
        self.radii = np.asarray(radii)
        self.heights = rng.uniform(1.5, 9.0, n_pillars)
        self.grey = rng.uniform(30, 220, n_pillars)
        self.stripes = rng.integers(2, 12, n_pillars)
        self.bands = rng.uniform(0.5, 3.0, n_pillars)
        # Skyline: elevation of far mountains [rad] as a Fourier series in azimuth.
        self.sky_k = np.arange(1, 9)
        self.sky_a = rng.normal(0, 0.06, 8) / self.sky_k
        self.sky_p = rng.uniform(0, 2 * np.pi, 8)
        self.ground_k = rng.normal(0, 1.5, size=(6, 2))
        self.ground_p = rng.uniform(0, 2 * np.pi, 6)
        self._omni_maps = None

    def panorama(self, x, y, yaw, width=360, height=120, el_min_deg=-60.0, el_max_deg=60.0):
        """Grey panorama seen from (x, y) heading ``yaw`` [rad].

        Column ``width / 2`` looks straight ahead and azimuth grows to the
        left (omnicam's convention, eq. 4.15): column j looks at
        ``yaw + 2 pi (width / 2 - j) / width``.  Row 0 is at ``el_max_deg``,
        the last row at ``el_min_deg``.

        Returns
        -------
        (height, width) float32 array in [0, 255].
        """
        az = yaw + 2 * np.pi * (width / 2 - np.arange(width)) / width          # (W,)
        el = np.radians(np.linspace(el_max_deg, el_min_deg, height))[:, None]    # (H, 1)
        d = np.stack([np.cos(az), np.sin(az)], axis=1)                          # (W, 2)
        # Ray-circle intersections in the plane: nearest pillar per column.
        rel = self.centres - (x, y)                                              # (P, 2)
        proj = d @ rel.T                                                         # (W, P)
        perp2 = np.sum(rel ** 2, axis=1)[None, :] - proj ** 2
        half = np.sqrt(np.maximum(self.radii[None, :] ** 2 - perp2, 0.0))
        hit = (perp2 < self.radii[None, :] ** 2) & (proj - half > 0.05)
        dist = np.where(hit, proj - half, np.inf)
        near = np.argmin(dist, axis=1)
        pd = dist[np.arange(width), near]                                        # (W,)
        # Where on the pillar's surface the ray lands, for the stripes.
        hx = x + d[:, 0] * np.where(np.isfinite(pd), pd, 0)
        hy = y + d[:, 1] * np.where(np.isfinite(pd), pd, 0)
        ang = np.arctan2(hy - self.centres[near, 1], hx - self.centres[near, 0])
        with np.errstate(divide="ignore", invalid="ignore"):
            top = np.arctan2(self.heights[near] - CAMERA_HEIGHT, pd)
            z = CAMERA_HEIGHT + np.tan(el) * pd[None, :]                         # (H, W)
        z = np.where(np.isfinite(z), z, 0.0)
        stripe = np.sign(np.sin(self.stripes[near] * ang))
        pillar = self.grey[near] + 25 * stripe + 15 * np.sin(self.bands[near] * z * 2 * np.pi)
        # Ground texture at the point the ray meets the ground (parallax);
        # beyond 50 m it is a flat grey (and no inf reaches np.sin).
        gd = np.where(el < -0.02, CAMERA_HEIGHT / np.tan(np.maximum(-el, 0.02)), 0.0)   # (H, 1)
        gx = x + gd * d[None, :, 0]
        gy = y + gd * d[None, :, 1]
        ground = 100 + sum(12 * np.sin(k[0] * gx + k[1] * gy + p) for k, p in zip(self.ground_k, self.ground_p))
        ground = np.where(gd > 0, ground, 100.0)
        skyline = 0.08 + sum(a * np.sin(k * az + p) for a, k, p in zip(self.sky_a, self.sky_k, self.sky_p))
        sky = np.where(el > skyline[None, :], 235.0 - 40 * el, 150.0 + 30 * np.sin(7 * az)[None, :])
        on_pillar = np.isfinite(pd)[None, :] & (el <= top[None, :]) & (el >= np.arctan2(-CAMERA_HEIGHT, pd)[None, :])
        img = np.where(el < 0, ground, sky)
        img = np.where(on_pillar, pillar, img)
        return np.clip(img, 0, 255).astype(np.float32)

    def omni_image(self, x, y, yaw, size=OMNI_SIZE, fov_deg=OMNI_FOV_DEG):
        """Upward omnidirectional view (naive equidistant model of :func:`omni_model` with ``fov_deg``).

        The zenith is at the pole; elevation falls linearly with the
        distance from it, reaching 90 - fov_deg / 2 deg (-45 deg by default;
        at most 270 deg) at the border radius.

        Returns
        -------
        (size, size) uint8 array.
        """
        import cv2
        pano_w, pano_h, el_max, el_min = 720, 240, 90.0, -45.0
        if not 0 < fov_deg <= 2 * (el_max - el_min):
            raise ValueError(f"fov_deg must be in (0, {2 * (el_max - el_min):g}], got {fov_deg}")
        if self._omni_maps is None or self._omni_maps[0] != (size, fov_deg):
            c = (size - 1) / 2.0
            v, u = np.mgrid[0:size, 0:size].astype(np.float32)
            dx, dy = u - c, v - c                       # image axes: x right, y down
            rho = np.hypot(dx, dy)
            el = 90.0 - rho / (size / 2.0) * (fov_deg / 2.0)
            # omnicam's layout (models.py): azimuth psi (+ = left) lies at
            # rho * (cos(psi + pi/2), sin(psi + pi/2)) from the pole.
            az = np.mod(np.arctan2(dy, dx) - np.pi / 2, 2 * np.pi)
            map_x = np.mod(pano_w / 2 - az / (2 * np.pi) * pano_w, pano_w).astype(np.float32)
            map_y = ((el_max - el) / (el_max - el_min) * (pano_h - 1)).astype(np.float32)
            map_y[rho > size / 2.0] = -10               # outside the ring: black
            self._omni_maps = ((size, fov_deg), map_x, map_y)
        pano = self.panorama(x, y, yaw, width=pano_w, height=pano_h, el_min_deg=el_min, el_max_deg=el_max)
        pano = np.hstack([pano, pano[:, :1]])           # wrap-around for bilinear sampling
        _, map_x, map_y = self._omni_maps
        out = cv2.remap(pano, map_x, map_y, cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT, borderValue=0)
        return np.clip(out, 0, 255).astype(np.uint8)


def omni_model(size=OMNI_SIZE, fov_deg=OMNI_FOV_DEG):
    """Fields of the OmniCameraInfo that describe :meth:`World.omni_image` (naive model)."""
    c = (size - 1) / 2.0
    version = "synthetic-1" if fov_deg == OMNI_FOV_DEG else f"synthetic-1-fov{fov_deg:g}"   # another camera
    return dict(model="ROSStuhl synthetic", version=version, optics="fisheye",
                fov=math.radians(fov_deg), pole=[c, c], radius=size / 2.0,
                border_radius=size / 2.0, orientation="upward", projection="naive", width=size, height=size,
                mount_yaw_deg=180.0)  # omni_image puts the front below the pole


def route(points, step=0.1):
    """Poses every ``step`` metres along a polyline.

    Parameters
    ----------
    points : (K, 2) corners of the polyline [m]

    Returns
    -------
    (M, 3) array of x, y, yaw (yaw along the path).
    """
    points = np.asarray(points, dtype=float)
    out = []
    for a, b in zip(points, points[1:]):
        n = max(int(round(np.hypot(*(b - a)) / step)), 1)
        yaw = math.atan2(b[1] - a[1], b[0] - a[0])
        for i in range(n):
            p = a + (b - a) * i / n
            out.append((p[0], p[1], yaw))
    out.append((points[-1][0], points[-1][1], out[-1][2] if out else 0.0))
    return np.asarray(out)


def write_session(storage, name, world, poses, places, t0=1000.0, rate=10.0, distance=0.5, image_fn=None,
                  camera=None, odometry=None, imu_yaw=None):
    """Record a demonstration along ``poses`` as the recorder would.

    Parameters
    ----------
    storage : Storage
    name : str
        Session (bag) name.
    world : World
    poses : (M, 3) array of x, y, yaw
    places : dict {pose index: place name}
        Marks written to the places bag at that pose's time.
    t0, rate : float
        Time of the first pose [s] and poses per second.
    image_fn : callable (x, y, yaw) -> (H, W) uint8, optional
        Instead of ``world.omni_image`` (e.g. tiny images for fast tests).
    camera : dict, optional
        The OmniCameraInfo fields written with each image (default :func:`omni_model`).
    odometry : (M, 3) array, optional
        The odometry's x, y, yaw at each pose (default: ``poses``, a perfect odometry); the
        images are rendered at ``poses``, so a drifting odometry can be recorded.
    imu_yaw : (M,) array, optional
        [rad] an ``imu/data`` orientation with this heading at each pose (default: no IMU).

    Returns
    -------
    int : snapshots written.
    """
    import rosbag
    from nav_msgs.msg import Odometry
    from sensor_msgs.msg import Image
    from std_msgs.msg import String
    from omnicam.msg import OmniCameraInfo
    from omnicam.image_msg import to_image_msg

    from sensor_msgs.msg import Imu

    storage.ensure()
    render = image_fn or world.omni_image
    model = omni_model() if camera is None else camera
    odometry = poses if odometry is None else odometry
    with rosbag.Bag(storage.bag_path(st.RAW, name), "w") as raw, \
            rosbag.Bag(storage.bag_path(st.PLACES, name), "w") as pl:
        for k, (x, y, yaw) in enumerate(poses):
            t = ns_to_time(int(round((t0 + k / rate) * 1e9)))
            odom = Odometry()
            odom.header.stamp = t
            odom.header.frame_id = "odom"
            ox, oy, oyaw = odometry[k]
            odom.pose.pose.position.x, odom.pose.pose.position.y = float(ox), float(oy)
            q = odom.pose.pose.orientation
            q.x, q.y, q.z, q.w = quaternion_from_yaw(oyaw)
            raw.write(st.ODOM_TOPIC, odom, t)
            if imu_yaw is not None:
                imu = Imu()
                imu.header.stamp = t
                q = imu.orientation
                q.x, q.y, q.z, q.w = quaternion_from_yaw(float(imu_yaw[k]))
                raw.write("imu/data", imu, t)
            img = to_image_msg(render(x, y, yaw), msg_class=Image)
            img.header.stamp = t
            raw.write(st.IMAGE_TOPIC, img, t)
            info = OmniCameraInfo(**model)
            info.header.stamp = t
            raw.write(st.INFO_TOPIC, info, t)
            if k in places:
                pl.write(st.PLACE_TOPIC, String(data=places[k]), t)
    return spatial_filter.filter_bag(storage.bag_path(st.RAW, name), storage.bag_path(st.SNAPSHOTS, name), distance)


def tiny_image(x, y, yaw):
    """An 8 x 8 image whose grey level encodes x in decimetres: for fast storage tests."""
    return np.full((8, 8), int(round(x * 10)) % 256, dtype=np.uint8)
