"""The Visual Compass Algorithm (dissertation sections 2.4, 4.2, 4.3).

Images are panoramas of shape (H, W): rows are elevations, columns azimuths,
and a column shift is a rotation about the vertical axis.  For a current view
``a`` and a snapshot ``b`` the rotational IDF curve is

    curve[delta] = idf(a, shift(b, delta)),  shift(b, delta)[:, j] = b[:, (j + delta) % W]

for every ``delta`` in ``0 .. W-1`` (eq. 2.4 - 2.6).  The VCA returns the best
shift (the first one on ties) and its IDF value; lower is more similar.

IDFs
----
``"ssd"`` mean squared difference (eq. 2.2), ``"sad"`` mean absolute
difference (eq. 2.3), both for uint8 or float32 images; ``"pld"`` the
percentage of unequal labels, 0 .. 100 (eq. 4.8), for uint8 or uint16 label
images (e.g. :func:`omnicam.lbp.lbp`).  Other integer dtypes are converted
when that is exact (to float32 for SSD and SAD, to uint8 / uint16 for PLD),
float64 to float32; bool, object, complex or out-of-range values raise
:class:`ValueError`.

Heading
-------
In the panorama, azimuth grows to the left (eq. 4.15: column ``W/2`` is
straight ahead, column ``W/2 - k`` is ``k`` pixels to the left).  The snapshot's
straight-ahead direction appears in the current view at azimuth
:func:`heading_from_shift` (shift, W) = 2 pi shift / W, wrapped to [-pi, pi):
radians, positive to the left (counter-clockwise seen from above, REP 103).
Turning the robot by that heading aligns it with the snapshot.

The heavy lifting is in C++ (``omnicam._native``): no shifted images are
made, each snapshot is reused for all W shifts while it is in cache, the
kernels use AVX2 / AVX-512BW when the CPU has them, and the GIL is released.
"""

import math

import numpy as np

from omnicam import _native

IDFS = ("ssd", "sad", "pld")

__all__ = ["IDFS", "compare", "rotational_idf", "rotational_idfs", "localize", "localize_matrix",
           "exact_reduction", "refine_shifts", "heading_from_shift", "shift_from_heading", "simd_levels", "simd_level",
           "set_simd_level"]


def _as_kernel_array(a, idf, what):
    """Return `a` as a C-contiguous uint8 / uint16 / float32 array for `idf`."""
    a = np.asarray(a)
    if a.dtype == np.bool_ or a.dtype.kind not in "uif":
        raise ValueError(f"{what}: dtype {a.dtype} is not an image dtype")
    if idf == "pld":
        if a.dtype.kind == "f":
            raise ValueError(f"{what}: 'pld' compares labels; got float dtype {a.dtype}, "
                             "give uint8 or uint16 label images")
        target = np.uint8 if a.dtype.itemsize == 1 else np.uint16
    elif a.dtype == np.uint8:
        target = np.uint8
    elif a.dtype.kind == "f" or a.dtype.kind in "iu":
        target = np.float32
    if a.dtype.kind == "f":
        if not np.all(np.isfinite(a)):
            raise ValueError(f"{what}: contains NaN or infinite values")
    elif a.dtype != target and a.size:
        # Integers must convert exactly: float32 holds integers up to 2^24.
        lo, hi = (-2 ** 24, 2 ** 24) if target is np.float32 else (np.iinfo(target).min, np.iinfo(target).max)
        if a.min() < lo or a.max() > hi:
            raise ValueError(f"{what}: values outside the exact {np.dtype(target).name} range [{lo}, {hi}]")
    return np.ascontiguousarray(a, dtype=target)


def _check_idf(idf):
    if idf not in IDFS:
        raise ValueError(f"unknown IDF {idf!r}; expected one of {', '.join(IDFS)}")


def _prepare(query, memory, idf):
    _check_idf(idf)
    q = np.asarray(query)
    m = np.asarray(memory)
    if q.ndim != 2:
        raise ValueError(f"query must be a 2-D (H, W) image, got shape {q.shape}")
    if m.ndim != 3:
        raise ValueError(f"memory must be an (N, H, W) array, got shape {m.shape}")
    if m.shape[0] == 0:
        raise ValueError("memory is empty (N = 0)")
    if q.shape[0] == 0 or q.shape[1] == 0:
        raise ValueError(f"query is empty (shape {q.shape})")
    if m.shape[1:] != q.shape:
        raise ValueError(f"memory images are {m.shape[1:]} but the query is {q.shape}")
    if q.dtype != m.dtype:
        raise ValueError(f"query dtype {q.dtype} differs from memory dtype {m.dtype}")
    return _as_kernel_array(q, idf, "query"), _as_kernel_array(m, idf, "memory")


def localize(query, memory, idf="sad", threads=1):
    """Align one current view with every snapshot of a memory (eq. 4.1, 4.4, 4.5).

    Parameters
    ----------
    query : (H, W) array
        Current view.
    memory : (N, H, W) array
        Snapshots, same shape and dtype as `query`.
    idf : {"ssd", "sad", "pld"}
    threads : int
        Worker threads over snapshots; 0 uses every core.

    Returns
    -------
    D : (N,) float64
        IDF value of the best alignment with each snapshot.
    S : (N,) int64
        Best shift with each snapshot, in ``0 .. W-1``.
    """
    q, m = _prepare(query, memory, idf)
    return _native.localize(q, m, idf, _threads(threads), False)


def _threads(threads):
    if isinstance(threads, bool) or not isinstance(threads, (int, np.integer)) or threads < 0:
        raise ValueError(f"threads must be an int >= 0, got {threads!r}")
    return int(threads)


def rotational_idfs(query, memory, idf="sad", threads=1):
    """The rotational IDF curve of `query` against every snapshot.

    Returns
    -------
    curves : (N, W) float64
        ``curves[i, delta] = idf(query, shift(memory[i], delta))``.
    """
    q, m = _prepare(query, memory, idf)
    return _native.localize(q, m, idf, _threads(threads), True)[2]


def rotational_idf(a, b, idf="sad"):
    """The whole rotational IDF curve of `a` against `b`.

    Returns
    -------
    curve : (W,) float64
        ``curve[delta] = idf(a, shift(b, delta))``.
    """
    return rotational_idfs(a, np.asarray(b)[None], idf)[0]


def compare(a, b, idf="sad"):
    """Best alignment of current view `a` with snapshot `b` (eq. 2.6 - 2.8).

    Parameters
    ----------
    a, b : (H, W) arrays of one dtype

    Returns
    -------
    shift : int
        Best shift in ``0 .. W-1`` (see :func:`heading_from_shift`).
    d : float
        IDF value at that shift.
    """
    D, S = localize(a, np.asarray(b)[None], idf)
    return int(S[0]), float(D[0])


def localize_matrix(memory, current, idf="sad", threads=1):
    """Every snapshot of `memory` against every view of `current` (5.4).

    Parameters
    ----------
    memory : (M, H, W) array
    current : (C, H, W) array

    Returns
    -------
    D : (M, C) float64
    S : (M, C) int64
        ``D[i, j], S[i, j]`` align current view j with snapshot i: the same
        numbers, bit for bit, as :func:`localize` of each view, found faster
        by :func:`exact_reduction` (checked and converted once).
    """
    _check_idf(idf)
    m, c = np.asarray(memory), np.asarray(current)
    if c.ndim != 3 or c.shape[0] == 0:
        raise ValueError(f"current must be a non-empty (C, H, W) array, got shape {c.shape}")
    if m.ndim != 3 or m.shape[0] == 0:
        raise ValueError(f"memory must be a non-empty (N, H, W) array, got shape {m.shape}")
    if m.shape[1:] != c.shape[1:]:
        raise ValueError(f"memory images are {m.shape[1:]} but the current views {c.shape[1:]}")
    if m.dtype != c.dtype:
        raise ValueError(f"current dtype {c.dtype} differs from memory dtype {m.dtype}")
    if 0 in m.shape[1:]:
        raise ValueError(f"images are empty (shape {m.shape[1:]})")
    m, c = _as_kernel_array(m, idf, "memory"), _as_kernel_array(c, idf, "current")
    m, c, pixels = exact_reduction(m, c, idf)
    threads = _threads(threads)
    D = np.empty((m.shape[0], c.shape[0]))
    S = np.empty(D.shape, dtype=np.int64)
    for j in range(c.shape[0]):
        D[:, j], S[:, j] = _native.localize(c[j], m, idf, threads, False, pixels=pixels)
    return D, S


def exact_reduction(memory, current, idf):
    """Smaller arrays that give the same D and S: ``(memory, current, pixels)``.

    * Rows holding one value in every image of both stacks add 0 at every
      shift (for SSD, SAD and PLD alike) and are left out; ``pixels`` (the
      full H * W) keeps the mean of the whole image.  Column histograms of
      labels (PCHL) are mostly such rows: labels that occur nowhere.
    * float32 images of whole numbers spanning at most 255 (PCHL's counts)
      become uint8 less their minimum, compared by the byte kernels (SAD
      and SSD see differences only): their sums are the same integers the
      float kernel adds up exactly in float64.  Spanning at most 32767
      (Sobel's derivatives for ksize 3 and 5), uint16 for SAD.
    * uint16 labels of at most 256 distinct values become uint8 (PLD
      compares labels for equality only, so any one-to-one relabelling
      gives the same counts): rotation-invariant LBP with 9 points
      labels 0 .. 511 but uses 60 of them.

    The inputs are kernel arrays of one dtype and shape (:func:`_as_kernel_array`).
    """
    h, w = memory.shape[1:]
    pixels = h * w
    lo = np.minimum(memory.min(axis=(0, 2)), current.min(axis=(0, 2)))
    hi = np.maximum(memory.max(axis=(0, 2)), current.max(axis=(0, 2)))
    keep = lo != hi
    if not keep.all():
        keep[np.argmax(keep) if keep.any() else 0] = True   # at least one row (all zeros add nothing)
        memory, current = np.ascontiguousarray(memory[:, keep]), np.ascontiguousarray(current[:, keep])
    lo, hi = lo[keep].min(), hi[keep].max()
    if memory.dtype == np.float32 and idf != "pld" and hi - lo <= (32767 if idf == "sad" else 255) and \
            all(np.array_equal(a, np.floor(a)) for a in (memory, current)):
        # SAD and SSD see differences only: the common offset lo changes nothing.
        dtype = np.uint8 if hi - lo <= 255 else np.uint16
        memory, current = ((a - lo).astype(dtype) for a in (memory, current))
    elif memory.dtype == np.uint16 and hi <= 255:
        memory, current = memory.astype(np.uint8), current.astype(np.uint8)
    elif memory.dtype == np.uint16:
        used = np.union1d(np.unique(memory), np.unique(current))
        if len(used) <= 256:
            memory, current = (np.searchsorted(used, a).astype(np.uint8) for a in (memory, current))
    return memory, current, pixels


def refine_shifts(curves):
    """Best shifts to a fraction of a column: a parabola through each curve's minimum.

    A whole-column heading is off by up to half a column (1.25 - 2.5 deg
    at 2.5 - 5 deg/px), and in closed loop that error steers the chair off
    the route steadily; the vertex of the parabola through the lowest point
    of the rotational IDF and its two (circular) neighbours removes most of
    it.

    Parameters
    ----------
    curves : (N, W) or (W,) array
        Rotational IDF curves (:func:`rotational_idfs`), W >= 3.

    Returns
    -------
    shifts : (N,) float64 (or float)
        In ``[-0.5, W - 0.5)``: the integer best shift (first on ties) plus an
        offset in [-0.5, 0.5]; 0 offset where the three points are not convex.
        :func:`heading_from_shift` takes it as it is.
    idfs : (N,) float64 (or float)
        The curve's minimum (not interpolated: it stays comparable with
        :func:`localize`'s).
    """
    c = np.asarray(curves, dtype=np.float64)
    one = c.ndim == 1
    c = np.atleast_2d(c)
    if c.ndim != 2 or c.shape[1] < 3:
        raise ValueError(f"curves must be (N, W) with W >= 3, got shape {np.shape(curves)}")
    w = c.shape[1]
    best = np.argmin(c, axis=1)
    rows = np.arange(len(c))
    lo, mid, hi = c[rows, (best - 1) % w], c[rows, best], c[rows, (best + 1) % w]
    curvature = lo - 2 * mid + hi
    with np.errstate(divide="ignore", invalid="ignore"):
        offset = np.where(curvature > 0, 0.5 * (lo - hi) / curvature, 0.0)
    shifts = best + np.clip(offset, -0.5, 0.5)
    if one:
        return float(shifts[0]), float(mid[0])
    return shifts, mid


def heading_from_shift(shift, width):
    """Heading in radians (positive = left / counter-clockwise) of a best shift.

    Parameters
    ----------
    shift : int or float, or array of them
        Best shift(s) from :func:`compare` / :func:`localize`, in ``0 .. width-1``,
        or sub-column ones from :func:`refine_shifts`.
    width : int
        Panorama width W.

    Returns
    -------
    float or ndarray
        ``2 pi shift / W`` wrapped to ``[-pi, pi)``: the azimuth at which the
        snapshot's straight-ahead direction appears in the current view.
    """
    if width <= 0:
        raise ValueError(f"width must be > 0, got {width}")
    h = 2 * np.pi * np.asarray(shift, dtype=np.float64) / width
    h = (h + np.pi) % (2 * np.pi) - np.pi
    return float(h) if np.ndim(h) == 0 else h


def shift_from_heading(heading, width):
    """Inverse of :func:`heading_from_shift`: the shift in ``0 .. width-1`` nearest a heading [rad]."""
    return int(round(heading * width / (2 * math.pi))) % width


def simd_levels():
    """Instruction-set paths this CPU can run (``"scalar"`` first, the best last)."""
    return list(_native.simd_levels())


def simd_level():
    """The instruction-set path in use."""
    return _native.simd_level()


def set_simd_level(level):
    """Use one path (``"scalar"``, ``"avx2"``, ``"avx512bw"``, ``"avx512"`` or ``"auto"``) for all kernels.

    ``avx512bw`` is AVX-512BW alone; ``avx512`` adds the bit-plane PLD
    kernel (VPOPCNTDQ, GFNI and VBMI).  :func:`simd_levels` lists what this
    CPU offers.

    The environment variable ``OMNICAM_SIMD`` sets the starting value.  All
    paths give identical results; this exists to test and measure that.
    """
    _native.set_simd_level(level)
