"""The simulated camera's lens pass on the CPU: cube atlas + sky photograph -> camera image.

:class:`rosstuhl_sim.sim_render.OmniRenderer` draws the world into a cube
atlas (six faces side by side, ``(S, 6 S, 4)`` RGBA, alpha 0 where nothing
was drawn) and hands it here.  Per camera pixel a lookup table
(:func:`rosstuhl_sim.sim_render.lookup_table`: atlas (u, v) and sky (u, v),
fixed for one camera model) says where to sample; this module samples the
atlas bilinearly, fills the undrawn pixels from the sky photograph turned
by the chair's yaw, applies gain and gamma, adds sensor noise and blacks
out what lies outside the valid ring.

Why the CPU: on Mesa's llvmpipe the same pass as a fragment shader cost
about 40 ms of CPU per 640 x 640 frame, OpenCV's remap about a third of
that (docs/performance.md, "Simulated camera"), and the camera is the
largest CPU consumer of a simulated run.

No GL and no ROS here: arrays in, arrays out, testable on synthetic atlases.
"""
import math

import numpy as np

NOISE_FRAMES = 4  # the noise bank holds this many frames' worth of values; each frame starts at a random offset


def texel(coordinate, size):
    """The texel [px] a texture coordinate in [0, 1] samples along ``size`` texels: the pixel-centre
    convention of OpenGL's LINEAR filter (coordinate c samples texel c * size - 0.5)."""
    return coordinate * size - 0.5


def _cv2():
    import cv2
    return cv2


class LensPass:
    """Samples a cube atlas through one camera's lookup table.

    Parameters
    ----------
    lut : (H, W, 4) float32
        Per image pixel: atlas u (in [0, 1] over the six faces; < 0 outside the valid ring), atlas v, sky u at chair
        yaw 0, sky v (both in [0, 1]); texture coordinates as OpenGL samples them (v = 0 at the atlas' first row).
    cube_size : int
        Side S of one cube face [px]: the atlas is (S, 6 S).
    """

    def __init__(self, lut, cube_size):
        cv2 = _cv2()
        lut = np.asarray(lut, dtype=np.float32)
        if lut.ndim != 3 or lut.shape[2] != 4:
            raise ValueError(f"LensPass: the lookup table must be (H, W, 4), got {lut.shape}")
        S = int(cube_size)
        self.cube_size = S
        valid = lut[..., 0] >= 0
        self.valid = valid.astype(np.uint8)     # 1 inside the valid ring (a mask for OpenCV)
        ax = np.where(valid, texel(lut[..., 0], 6 * S), -8.0).astype(np.float32)
        ay = np.where(valid, texel(lut[..., 1], S), -8.0).astype(np.float32)
        # Fixed-point maps: the same bilinear weights at 1/32 texel, and a faster remap than float maps.
        self._atlas_maps = cv2.convertMaps(ax, ay, cv2.CV_16SC2)
        self._sky_u, self._sky_v = lut[..., 2].copy(), lut[..., 3].copy()
        self._sky = None

    def set_sky(self, sky_rgb):
        """The sky photograph, (h, w, 3) uint8 RGB equirectangular, row 0 the zenith (:func:`skies.load_sky`)."""
        sky = np.ascontiguousarray(np.asarray(sky_rgb, dtype=np.uint8)[..., ::-1])   # BGR, the output's order
        h, w = sky.shape[:2]
        self._sky = sky
        self._sky_x0 = texel(self._sky_u, w).astype(np.float32)
        # Clamped rows (OpenGL's CLAMP_TO_EDGE at the zenith and nadir), wrapped columns (REPEAT).
        self._sky_y = np.clip(texel(self._sky_v, h), 0.0, h - 1.0).astype(np.float32)

    def apply(self, atlas, sky_shift, tone, noise=None):
        """The camera image.

        Parameters
        ----------
        atlas : (S, 6 S, 4) uint8 RGBA
            The cube pass (row 0 = the texture's first row); alpha < 128 after interpolation shows the sky.
        sky_shift : float
            (chair yaw - sky yaw) / 2 pi: the sky turns against the chair (fraction of a turn).
        tone : Tone
            Gain and gamma as a table.
        noise : NoiseBank or None
            Sensor noise added after the tone (None: none).

        Returns
        -------
        (H, W, 3) uint8 BGR, black outside the valid ring.
        """
        cv2 = _cv2()
        S = self.cube_size
        if atlas.shape != (S, 6 * S, 4) or atlas.dtype != np.uint8:
            raise ValueError(f"LensPass: atlas must be ({S}, {6 * S}, 4) uint8, got {atlas.shape} {atlas.dtype}")
        if self._sky is None:
            raise ValueError("LensPass: set_sky first")
        g = cv2.remap(atlas, *self._atlas_maps, cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT)
        out = cv2.cvtColor(g, cv2.COLOR_RGBA2BGR)
        w = self._sky.shape[1]
        sx = self._sky_x0 - np.float32((sky_shift % 1.0) * w)
        sky = cv2.remap(self._sky, sx, self._sky_y, cv2.INTER_LINEAR, borderMode=cv2.BORDER_WRAP)
        undrawn = cv2.compare(cv2.extractChannel(g, 3), 128, cv2.CMP_LT)
        cv2.copyTo(sky, undrawn, out)
        out = cv2.LUT(out, tone.table)
        if noise is not None:
            out = cv2.add(out, noise.next(out.shape), dtype=cv2.CV_8U)
        return cv2.bitwise_and(out, out, mask=self.valid)


class Tone:
    """Gain and gamma as a 256-entry table: ``255 * clip(gain * v, 0, 1) ** gamma`` for v = i / 255, rounded."""

    def __init__(self, gain=1.0, gamma=1.0):
        v = np.arange(256, dtype=np.float64) / 255.0
        self.table = np.round(255.0 * np.clip(gain * v, 0.0, 1.0) ** gamma).astype(np.uint8)


class NoiseBank:
    """Gaussian sensor noise of ``sigma`` grey levels, rounded to integers, seeded.

    Drawing fresh normal deviates for every pixel of every frame costs more
    than the lens pass itself; instead the bank holds ``NOISE_FRAMES``
    frames' worth and each frame reads a contiguous run at a random offset
    (per pixel still independent N(0, sigma^2) values; a frame and the next
    share values only shifted by a random number of pixels).
    """

    def __init__(self, sigma, seed, pixels):
        if not (math.isfinite(sigma) and sigma > 0):
            raise ValueError(f"NoiseBank: sigma must be > 0, got {sigma!r}")
        self.pixels = int(pixels)
        self._rng = np.random.default_rng([int(seed), 104729])
        bank = self._rng.standard_normal(NOISE_FRAMES * self.pixels, dtype=np.float32) * np.float32(sigma)
        self._bank = np.clip(np.round(bank), -32768, 32767).astype(np.int16)

    def next(self, shape):
        """(shape) int16 noise for the next frame; ``shape`` holds at most ``pixels`` values."""
        n = int(np.prod(shape))
        if n > self.pixels:
            raise ValueError(f"NoiseBank: a frame of {n} values, the bank was made for {self.pixels}")
        start = int(self._rng.integers(0, len(self._bank) - n + 1))
        return self._bank[start:start + n].reshape(shape)


def faces_in_use(lut, cube_size, margin=2):
    """Per cube face, the atlas rectangle the lookup table samples, or None for a face it never samples.

    Returns a list of six ``(x, y, w, h)`` [px] boxes within each face's own S x S viewport (x, y from the
    face's lower-left corner, as OpenGL's scissor), ``margin`` texels wider on every side than the texels
    whose bilinear footprint the table touches, or None.  The cube pass may skip the rest: nothing of it
    reaches the image.
    """
    S = int(cube_size)
    lut = np.asarray(lut)
    valid = lut[..., 0] >= 0
    u = lut[..., 0][valid] * 6.0
    v = texel(lut[..., 1][valid], S)
    face = np.clip(np.floor(u).astype(np.int64), 0, 5)
    x = texel(u - face, S)
    boxes = []
    for f in range(6):
        sel = face == f
        if not sel.any():
            boxes.append(None)
            continue
        x0 = max(0, int(math.floor(x[sel].min())) - margin)
        x1 = min(S, int(math.floor(x[sel].max())) + 2 + margin)
        y0 = max(0, int(math.floor(v[sel].min())) - margin)
        y1 = min(S, int(math.floor(v[sel].max())) + 2 + margin)
        boxes.append((x0, y0, x1 - x0, y1 - y0))
    return boxes
