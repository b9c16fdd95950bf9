"""Depth images of rendered views: the 5.5.1 correction of small sky blobs, and the nearest obstacle of a view.

A depth image here is what :meth:`rosstuhl_sim.sim_render.OmniRenderer.render_depth`
returns and ``sim_memory offsets --depth`` stores beside each snapshot
(format: :mod:`omnicam.memory_folder`): float32 (H, W) metric distance [m]
from the camera centre along each pixel's ray, ``inf`` where the sky shows,
NaN outside the valid ring.

Dissertation 5.5.1: depth images rendered from tree crowns hold small
blobs "at infinity" (sky seen through gaps between leaves).  They were
corrected by (1) a mask of the pixels at infinity, (2) that mask opened
with a 3 x 3 structuring element, which removes the small blobs, (3) the
difference of the two masks: the pixels of the small blobs, (4) each of
those pixels given the median of the valid (finite) depths around it.
:func:`fill_sky_blobs` does that; "around it" is not specified there, here
it is the smallest square window (5 x 5, then 9 x 9, ... up to
``max_window``) that holds a finite depth.
"""

import numpy as np

__all__ = ["fill_sky_blobs", "nearest_obstacle"]


def fill_sky_blobs(depth, max_window=33):
    """The 5.5.1 correction: small blobs at infinity replaced by the median of the finite depths around them.

    Parameters
    ----------
    depth : (H, W) float array [m], ``inf`` = sky, NaN = no data (outside the ring; never changed, never used)
    max_window : int
        Largest odd side of the window searched for finite depths [px]; a
        blob pixel without any in it stays ``inf``.

    Returns
    -------
    filled : (H, W) float32 copy of ``depth``
    blob : (H, W) bool, the pixels of the small blobs (the "mask difference")
    """
    import cv2
    depth = np.asarray(depth, dtype=np.float32)
    if depth.ndim != 2:
        raise ValueError(f"fill_sky_blobs: depth must be (H, W), got shape {depth.shape}")
    if not (isinstance(max_window, int) and max_window >= 3 and max_window % 2 == 1):
        raise ValueError(f"fill_sky_blobs: max_window must be an odd int >= 3, got {max_window!r}")
    mask = np.isposinf(depth).astype(np.uint8)
    opened = cv2.morphologyEx(mask, cv2.MORPH_OPEN, np.ones((3, 3), np.uint8), borderType=cv2.BORDER_REPLICATE)
    blob = (mask == 1) & (opened == 0)
    filled = depth.copy()
    halves = list(range(2, max_window // 2, 2)) + [max_window // 2]
    for r, c in zip(*np.nonzero(blob)):
        for half in halves:
            win = depth[max(r - half, 0):r + half + 1, max(c - half, 0):c + half + 1]
            valid = win[np.isfinite(win)]
            if valid.size:
                filled[r, c] = np.median(valid)
                break
    return filled, blob


def nearest_obstacle(depth, obstacle):
    """Distance [m] of the nearest object a view sees: the smallest depth of its pixels that see an object.

    ``obstacle`` (H, W) bool marks the pixels whose surface is an object (the
    renderer's third output), so the ground and the paved paths, which every
    downward ray meets within a few metres, do not count; only pixels inside
    the camera's field of view (finite depth) do.  ``inf`` when no object is seen.
    """
    depth = np.asarray(depth)
    obstacle = np.asarray(obstacle, dtype=bool)
    if depth.shape != obstacle.shape or depth.ndim != 2:
        raise ValueError(f"nearest_obstacle: depth {depth.shape} and obstacle {obstacle.shape} must be one (H, W)")
    seen = depth[obstacle & np.isfinite(depth)]
    return float(seen.min()) if seen.size else float("inf")
