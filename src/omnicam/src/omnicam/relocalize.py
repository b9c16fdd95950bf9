"""Relocalization at scale: the global step (dissertation 4.1, 4.2) against many snapshots, coarse to fine.

Brute force aligns a view with every snapshot at every shift (``vca.localize``,
about 4-5 us per 144 x 36 snapshot on 2 threads: 0.5 s at 100 000).  Here a
rotation-invariant descriptor per snapshot picks ``k`` candidates with one
matrix-vector product, and the exact VCA on those ``k`` chooses the answer, so
the answer is always a true VCA minimum over the candidates and equals the
brute-force one whenever that snapshot is among them.

Descriptors
-----------
A panorama (H, W) (rows elevations, columns azimuths) is cut into ``bands``
horizontal bands of about H / bands rows.

* ``"fourier"`` (for the SAD and SSD on grey levels): per row the magnitudes
  of the first ``harmonics`` coefficients of its discrete Fourier transform
  along the azimuth, ``|F_r[j]| / W`` for j = 0 .. harmonics - 1 [grey
  levels], summed over the rows of a band and divided by sqrt(rows in the
  band).  A column shift multiplies F_r[j] by a unit phase, so the magnitude
  does not change: a turned view has the same descriptor.  By Parseval,
  ``| |A| - |B| | <= |A - B e^(i phi)|`` and Cauchy-Schwarz over a band's
  rows, ``|desc(a) - desc(b)|**2 <= H * SSD(a, shift(b, d))`` for every
  shift d (SSD the mean squared difference of eq. 2.2): snapshots far in
  descriptor space are far for the VCA at every turn.
* ``"histogram"`` (for the PLD on labels): per band the histogram of
  ``label % bins`` as fractions of the band's pixels.  Turning keeps the
  histogram; half the L1 distance of two band histograms is a lower bound of
  the fraction of unequal labels in that band at every shift.  The index
  searches with the squared L2 distance of these vectors.

Shapes: descriptors (N, D) float32 with D = bands * harmonics (fourier) or
bands * bins (histogram).
"""
import dataclasses

import numpy as np

from omnicam import vca

__all__ = ["IndexParams", "GlobalIndex", "Relocalization", "descriptors"]


@dataclasses.dataclass(frozen=True)
class IndexParams:
    """How the coarse index describes a panorama."""

    bands: int = 9        # horizontal bands (clipped to the image height)
    harmonics: int = 16   # Fourier coefficients per row kept, DC included ("fourier")
    bins: int = 16        # label histogram bins per band ("histogram"; labels taken modulo bins)
    k: int = 256          # candidates handed to the exact VCA

    def check(self):
        for name in ("bands", "harmonics", "bins", "k"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1:
                raise ValueError(f"IndexParams.{name}: must be an int >= 1, got {v!r}")
        return self


@dataclasses.dataclass(frozen=True)
class Relocalization:
    """One global localization: the best snapshot among the candidates.

    index : int      the snapshot (row of the memory)
    shift : int      its best VCA shift, 0 .. W-1 (``vca.heading_from_shift``)
    idf : float      its IDF value
    candidates : (k,) int64  the snapshots the exact VCA was run on, ascending
    """

    index: int
    shift: int
    idf: float
    candidates: np.ndarray


def _kind(idf):
    return "histogram" if idf == "pld" else "fourier"


def _bands(h, bands):
    """Row ranges [(r0, r1), ...] of min(bands, h) bands covering 0 .. h."""
    edges = np.linspace(0, h, min(bands, h) + 1).round().astype(int)
    return list(zip(edges[:-1], edges[1:]))


def descriptors(images, idf="sad", params=IndexParams()):
    """Rotation-invariant descriptors (N, D) float32 of images (N, H, W) (see the module doc).

    Raises ValueError for anything but a non-empty (N, H, W) stack of image dtype.
    """
    params.check()
    m = np.asarray(images)
    if m.ndim != 3 or 0 in m.shape:
        raise ValueError(f"images must be a non-empty (N, H, W) array, got shape {m.shape}")
    if m.dtype == np.bool_ or m.dtype.kind not in "uif":
        raise ValueError(f"images: dtype {m.dtype} is not an image dtype")
    n, h, w = m.shape
    parts = []
    if _kind(idf) == "fourier":
        keep = min(params.harmonics, w // 2 + 1)
        for r0, r1 in _bands(h, params.bands):
            mag = np.abs(np.fft.rfft(m[:, r0:r1].astype(np.float32), axis=2)[..., :keep]) / w
            parts.append(mag.sum(axis=1) / np.sqrt(r1 - r0))
    else:
        if m.dtype.kind == "f":
            raise ValueError(f"idf 'pld' compares labels; got float dtype {m.dtype}")
        bins = params.bins
        for r0, r1 in _bands(h, params.bands):
            lab = (m[:, r0:r1].reshape(n, -1).astype(np.int64) % bins) + bins * np.arange(n)[:, None]
            parts.append(np.bincount(lab.ravel(), minlength=n * bins).reshape(n, bins) / ((r1 - r0) * w))
    return np.ascontiguousarray(np.concatenate(parts, axis=1), dtype=np.float32)


class GlobalIndex:
    """Coarse-to-fine global localization against a fixed memory.

    Build once per memory (:meth:`build`); :meth:`query` is the global step.
    The index keeps a reference to the memory (no copy) and its descriptors
    (N x D float32, e.g. 144 floats = 576 bytes per snapshot at the defaults).
    """

    def __init__(self, memory, desc, idf, params):
        self.memory, self.desc, self.idf, self.params = memory, desc, idf, params
        self._sq = np.einsum("ij,ij->i", desc, desc)

    @classmethod
    def build(cls, memory, idf="sad", params=IndexParams()):
        """Index the snapshots ``memory`` (N, H, W) for the IDF ``idf`` (one of ``vca.IDFS``)."""
        if idf not in vca.IDFS:
            raise ValueError(f"unknown IDF {idf!r}; expected one of {', '.join(vca.IDFS)}")
        memory = np.asarray(memory)
        return cls(memory, descriptors(memory, idf, params), idf, params)

    def __len__(self):
        return self.memory.shape[0]

    def candidates(self, view, k=None):
        """The ``k`` snapshots (default ``params.k``) nearest to ``view`` (H, W) in descriptor space, ascending."""
        k = self.params.k if k is None else int(k)
        if k < 1:
            raise ValueError(f"k must be >= 1, got {k}")
        view = np.asarray(view)
        if view.shape != self.memory.shape[1:]:
            raise ValueError(f"view is {view.shape}, the memory's snapshots {self.memory.shape[1:]}")
        q = descriptors(view[None], self.idf, self.params)[0]
        d2 = self._sq - 2.0 * (self.desc @ q)   # + |q|^2, the same for all: not needed to rank
        if k >= len(d2):
            return np.arange(len(d2), dtype=np.int64)
        return np.sort(np.argpartition(d2, k - 1)[:k]).astype(np.int64)

    def query(self, view, k=None, threads=0):
        """The global step: the exact VCA (``vca.localize``) on the ``k`` candidates; a :class:`Relocalization`.

        Ties go to the lowest snapshot index, as with ``np.argmin`` over brute force.
        """
        cand = self.candidates(view, k)
        D, S = vca.localize(view, self.memory[cand], self.idf, threads=threads)
        best = int(np.argmin(D))
        return Relocalization(index=int(cand[best]), shift=int(S[best]), idf=float(D[best]), candidates=cand)
