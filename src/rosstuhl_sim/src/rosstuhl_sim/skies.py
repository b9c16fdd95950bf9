"""The sky photographs of the simulated world (blender-data's HDRIs) and the light they cast.

Used by the renderer (the sky behind everything, the sun's direction and
colour) and by the world's ground textures (:mod:`rosstuhl_sim.sim_world`
cuts real grass and paving from them), so neither imports the other for it.
"""
import functools
import math
import os

import numpy as np

from .errors import SimError

__all__ = ["RendererUnavailable", "SKY_DIR", "OUTDOOR_SKIES", "sky_names", "load_sky"]


def _find_sky_dir():
    """$OMNICAM_SKY_DIR, else blender-data's folder (unversioned on Debian 12, maybe versioned elsewhere)."""
    if os.environ.get("OMNICAM_SKY_DIR"):
        return os.environ["OMNICAM_SKY_DIR"]
    import glob
    for pattern in ("/usr/share/blender/datafiles/studiolights/world",
                    "/usr/share/blender/*/datafiles/studiolights/world"):
        found = sorted(glob.glob(pattern))
        if found:
            return found[-1]
    return "/usr/share/blender/datafiles/studiolights/world"


SKY_DIR = _find_sky_dir()
# OpenCV decodes .exr only with this set; set it before anything imports cv2's EXR codec.
os.environ.setdefault("OPENCV_IO_ENABLE_OPENEXR", "1")
# Sky photographs that show an outdoor scene (blender-data also has "interior" and "studio").
OUTDOOR_SKIES = ("city", "forest", "night", "sunrise", "sunset")


class RendererUnavailable(SimError, RuntimeError):
    """Headless OpenGL (moderngl + glcontext + EGL) or the sky data are not available here."""


def sky_names():
    """Names of the sky photographs available in :data:`SKY_DIR` (sorted)."""
    if not os.path.isdir(SKY_DIR):
        return []
    return sorted(f[:-4] for f in os.listdir(SKY_DIR) if f.endswith(".exr"))


@functools.lru_cache(maxsize=8)
def load_sky(name):
    """A tone-mapped sky and the light it casts.

    Returns
    -------
    sky : (H, W, 3) uint8 RGB equirectangular image, row 0 the zenith,
        column u at azimuth ``pi - 2 pi (u + 0.5) / W`` (world frame, CCW from +x)
    sun : (3,) unit vector towards the brightest region (world frame)
    sun_rgb, ambient_rgb : (3,) float light colours (about 0..1)
    """
    path = os.path.join(SKY_DIR, f"{name}.exr")
    if not os.path.isfile(path):
        have = ", ".join(sky_names()) or f"none: is blender-data installed? ({SKY_DIR})"
        raise RendererUnavailable(f"sky {name!r}: no file {path} (available: {have})")
    os.environ.setdefault("OPENCV_IO_ENABLE_OPENEXR", "1")
    import cv2
    hdr = cv2.imread(path, cv2.IMREAD_UNCHANGED)
    if hdr is None:
        raise RendererUnavailable(f"sky {name!r}: OpenCV cannot read {path} (OPENCV_IO_ENABLE_OPENEXR=1 must be "
                                  "set before cv2 is first imported)")
    rgb = np.clip(hdr[..., ::-1].astype(np.float64), 0, None)
    H, W = rgb.shape[:2]
    lum = rgb @ np.array([0.2126, 0.7152, 0.0722])
    upper = lum[: H // 2]
    # Exposure from the bright sky, but bounded so that night stays dark.
    key = np.percentile(upper, 60)
    k = 0.6 / max(key, 0.35)
    mapped = (k * rgb) / (1.0 + k * rgb)
    sky = np.clip(255.0 * mapped ** (1 / 2.2) * 1.15, 0, 255).astype(np.uint8)
    # The sun: brightest blurred pixel above the horizon.
    blur = cv2.GaussianBlur(upper.astype(np.float32), (0, 0), 4)
    r, c = np.unravel_index(np.argmax(blur), blur.shape)
    el = math.pi / 2 - (r + 0.5) / H * math.pi
    az = math.pi - 2 * math.pi * (c + 0.5) / W
    sun = np.array([math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el)])
    strength = float(np.clip(np.log10(max(blur.max(), 1e-6) / max(np.median(upper), 1e-6)) / 3.0, 0.0, 1.0))
    mean_rgb = mapped[: H // 2].reshape(-1, 3).mean(axis=0) ** (1 / 2.2)
    level = float(np.clip(mean_rgb.mean() / 0.55, 0.25, 1.0))
    colour = mean_rgb / max(mean_rgb.mean(), 1e-6)
    ambient = level * (0.55 + 0.45 * colour) * 0.75
    sun_rgb = level * strength * 0.6 * np.ones(3)
    sky.setflags(write=False)
    return sky, sun, sun_rgb, ambient
