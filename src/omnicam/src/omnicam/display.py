"""Turning pipeline outputs into viewable mono8 images (pipeline_node)."""

import numpy as np

__all__ = ["to_display"]


def to_display(image, max_label=None):
    """(H, W) uint8 for a viewer: labels spread over 0..255, floats min-max scaled.

    Parameters
    ----------
    image : (H, W) array
    max_label : int, optional
        For label images: the largest possible label.
    """
    a = np.asarray(image)
    if a.ndim == 3:
        return np.ascontiguousarray(a.astype(np.uint8))
    if max_label:
        return (a.astype(np.float64) * (255.0 / max_label)).round().astype(np.uint8)
    if a.dtype == np.uint8:
        return a
    lo, hi = float(np.min(a)), float(np.max(a))
    if hi <= lo:
        return np.zeros(a.shape, np.uint8)
    return ((a - lo) * (255.0 / (hi - lo))).round().astype(np.uint8)
