"""Local binary patterns on panoramas (Ojala et al. 2002; dissertation 4.3.1).

Sample ``p`` of ``P`` lies at ``(row - R sin(2 pi p / P), col + R cos(2 pi p / P))``,
bilinearly interpolated; bit ``p`` is set when that sample is >= the centre.
Columns wrap around (a panorama is circular in azimuth); rows beyond the top
or bottom repeat the edge row, so labels in the ``ceil(R)`` rows nearest
the top and bottom describe a neighbourhood folded onto the edge.

Kinds and their labels
----------------------
``default``  the pattern as a number, ``0 .. 2^P - 1`` (eq. 4.12)
``ri``       its smallest circular rotation (eq. 4.13)
``u2``       the pattern if uniform (at most 2 circular 0/1 transitions),
             ``2^P`` for every non-uniform one
``riu2``     the number of ones if uniform, ``P + 1`` otherwise

scikit-image's ``local_binary_pattern`` gives the same labels for
``default`` (= ``"default"``), ``ri`` (= ``"ror"``) and ``riu2``
(= ``"uniform"``) away from the border; ``u2`` is ``"nri_uniform"`` up to
renumbering (scikit-image numbers the uniform patterns 0 .. P(P-1)+1 and the
non-uniform ones P(P-1)+2).  The result is uint8 when every label fits in
it, else uint16.
"""

import numpy as np

from omnicam import _native
from omnicam.text_files import short

KINDS = ("default", "ri", "u2", "riu2")
SKIMAGE_METHOD = {"default": "default", "ri": "ror", "riu2": "uniform", "u2": "nri_uniform"}

__all__ = ["KINDS", "SKIMAGE_METHOD", "lbp", "label_table", "max_label", "check_params"]


def check_params(points, radius, kind, shape=None):
    """Raise ValueError (naming the parameter) unless the LBP parameters are valid.

    With `shape` (H, W) also check that the circle fits the image: the
    radius must be below H and below W / 2.
    """
    if kind not in KINDS:
        raise ValueError(f"type: unknown LBP kind {short(kind)}; expected one of {', '.join(KINDS)}")
    if isinstance(points, bool) or not isinstance(points, (int, np.integer)) or not 2 <= points <= 16:
        raise ValueError(f"points: must be an integer in [2, 16], got {points!r}")
    if kind == "u2" and points > 15:
        raise ValueError("points: u2 labels need points <= 15")
    if isinstance(radius, bool) or not isinstance(radius, (int, float, np.number)) or not np.isfinite(radius) \
            or radius <= 0:
        raise ValueError(f"radius: must be a finite number > 0, got {radius!r}")
    if shape is not None:
        h, w = shape
        if radius >= h or radius >= w / 2:
            raise ValueError(f"radius: {radius} is too large for a {w} x {h} image "
                             f"(must be below the height {h} and half the width {w / 2})")


def lbp(image, points, radius, kind="default"):
    """LBP labels of a grey panorama.

    Parameters
    ----------
    image : (H, W) array, any real dtype
    points : int
        P, the number of circle samples (2 .. 16).
    radius : float
        R, the circle radius in pixels.
    kind : {"default", "ri", "u2", "riu2"}

    Returns
    -------
    (H, W) uint8 or uint16 array of labels.
    """
    a = np.asarray(image)
    if a.ndim != 2:
        raise ValueError(f"image must be a 2-D (H, W) grey image, got shape {a.shape}")
    if a.dtype == np.bool_ or a.dtype.kind not in "uif":
        raise ValueError(f"image dtype {a.dtype} is not a grey image dtype")
    if a.size == 0:
        raise ValueError("image is empty")
    if a.dtype.kind == "f" and not np.all(np.isfinite(a)):
        raise ValueError("image contains NaN or infinite values")
    check_params(points, radius, kind, a.shape)
    return _native.lbp(np.ascontiguousarray(a, dtype=np.float64), int(points), float(radius), kind)


def label_table(points, kind):
    """(2^P,) array: the label of every raw P-bit pattern."""
    check_params(points, 1.0, kind)
    return np.asarray(_native.lbp_label_table(int(points), kind), dtype=np.int64)


def max_label(points, kind):
    """The largest label `kind` can give with `points` samples."""
    check_params(points, 1.0, kind)
    return int(_native.lbp_max_label(int(points), kind))
