"""Difference matrices computed elsewhere, read for ``omnicam evaluate report --distance-matrix D.npy ...``.

A difference matrix D holds one value per (memory snapshot, query) pair,
lower = more alike, laid out as the toolbox's own: shape (|M|, |C|), row i
the memory snapshot i, column j the query (current view) j.  A matrix with
one row per query, (|C|, |M|), is read with ``transpose=True``.  Files:

* ``.npy``: one 2-D array (``np.save``; no pickled objects);
* ``.npz``: the only array in it, else the one named ``D``;
* ``.csv`` / ``.txt``: one matrix row per line, numbers separated by
  commas or white space, ``#`` comments; no header.

Every matrix must be 2-D, at least 1 x 1, real numbers, all finite (a NaN
or inf is an error naming its row and column: r@p1 needs an order of all
values).  Several matrices (several configurations on one pair) must have
one shape.  :class:`MatrixResult` offers what the report reads from a
result file (:class:`omnicam.evaluation.results.Result`), so both give the
same tables and figures.
"""

import os
import re

import numpy as np

from omnicam.errors import UserError
from omnicam.evaluation.ground_truth_file import read_ground_truth

__all__ = ["load_matrix", "MatrixResult", "MATRIX_SUFFIXES", "DEFAULT_EPSILONS"]

MATRIX_SUFFIXES = (".npy", ".npz", ".csv", ".txt")
DEFAULT_EPSILONS = (0, 1, 2, 3, 4, 5)   # an experiment's default (omnicam.evaluation.experiment)
_UNSAFE = re.compile(r"[^A-Za-z0-9_.+@-]")


def _read_array(path):
    suffix = os.path.splitext(path)[1].lower()
    if suffix not in MATRIX_SUFFIXES:
        raise UserError(f"{path}: a difference matrix is {', '.join(MATRIX_SUFFIXES)}, not {suffix or 'no suffix'}")
    if not os.path.isfile(path):
        raise UserError(f"{path}: no such difference matrix file")
    try:
        if suffix == ".npy":
            return np.load(path, allow_pickle=False)
        if suffix == ".npz":
            with np.load(path, allow_pickle=False) as z:
                names = list(z.keys())
                if len(names) != 1 and "D" not in names:
                    raise UserError(f"{path}: holds {', '.join(names) or 'no arrays'}; expected one array or one "
                                    "named D")
                return z[names[0] if len(names) == 1 else "D"]
        with open(path) as f:
            first = next((ln for ln in f if ln.strip() and not ln.lstrip().startswith("#")), "")
        return np.loadtxt(path, delimiter="," if "," in first else None, ndmin=2, dtype=np.float64)
    except UserError:
        raise
    except (ValueError, OSError, EOFError, UnicodeDecodeError) as e:
        why = " ".join(str(e).split())
        raise UserError(f"{path}: not a readable {suffix[1:]} difference matrix ({why})") from None


def load_matrix(path, transpose=False):
    """(|M|, |C|) float64 difference matrix from `path` (module docstring), or UserError naming the file."""
    a = _read_array(path)
    if a.dtype.kind not in "iuf":
        raise UserError(f"{path}: holds {a.dtype} values; a difference matrix holds real numbers")
    if a.ndim != 2 or a.size == 0:
        raise UserError(f"{path}: shape {a.shape}; a difference matrix is 2-D with at least one row and column")
    a = np.asarray(a, dtype=np.float64)
    bad = ~np.isfinite(a)
    if bad.any():
        r, c = np.argwhere(bad)[0]
        raise UserError(f"{path}: {int(bad.sum())} value(s) not finite, the first at row {r}, column {c} "
                        f"({a[r, c]})")
    return np.ascontiguousarray(a.T) if transpose else a


def _name(path):
    stem = os.path.splitext(os.path.basename(path))[0]
    return _UNSAFE.sub("_", stem) or "D"


class MatrixResult:
    """One pair (a ground truth) and one configuration per difference matrix, as the report reads a result.

    Parameters
    ----------
    matrices : list of str
        Difference matrix files; each is a configuration named by its file name.
    ground_truth : str
        Ground truth file (:mod:`omnicam.evaluation.ground_truth_file`); the pair is named by it.
    transpose : bool
        The files hold (|C|, |M|) matrices (one row per query).
    epsilons : sequence of int >= 0
    tvcc_epsilon, tvcc_stages : int
        The simulated cascade (with two or more matrices).
    """

    def __init__(self, matrices, ground_truth, transpose=False, epsilons=DEFAULT_EPSILONS, tvcc_epsilon=0,
                 tvcc_stages=5):
        if not matrices:
            raise UserError("--distance-matrix: give at least one difference matrix")
        self._D = {}
        for path in matrices:
            name = _name(path)
            if name in self._D:
                raise UserError(f"{path}: a second matrix named {name!r}; give the files different names")
            D = load_matrix(path, transpose)
            first = next(iter(self._D.values()), D)
            if D.shape != first.shape:
                raise UserError(f"{path}: shape {D.shape}, but {matrices[0]} has {first.shape}")
            self._D[name] = D
        shape = first.shape
        self.pair = _name(ground_truth)
        self._g = read_ground_truth(ground_truth, shape[0], shape[1])
        self.path = ", ".join(os.path.abspath(p) for p in matrices)
        self.name = self.pair
        self.configurations = list(self._D)
        self.pairs = [self.pair]
        self.epsilons = [int(e) for e in epsilons]
        if not self.epsilons or any(e < 0 for e in self.epsilons):
            raise UserError(f"--epsilon: integers >= 0, got {list(epsilons)}")
        self.tvcc_epsilon = int(tvcc_epsilon)
        self.tvcc_stages = int(tvcc_stages)
        self.attrs = {}
        self._where = {"memory": f"rows of {os.path.basename(matrices[0])}",
                       "current": f"columns of {os.path.basename(matrices[0])}",
                       "ground_truth": os.path.abspath(ground_truth)}
        if transpose:
            self._where.update(memory=f"columns of {os.path.basename(matrices[0])} (transposed)",
                               current=f"rows of {os.path.basename(matrices[0])} (transposed)")
        self.description = (f"Difference matrices {self.path} (computed elsewhere; rows memory snapshots, "
                            f"columns queries{', transposed from the files' if transpose else ''}), ground "
                            f"truth {os.path.abspath(ground_truth)}")

    def close(self):
        pass

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def D(self, config, pair):
        return self._D[config]

    def g(self, pair):
        return self._g

    def idf(self, config):
        return "-"

    def cell_attrs(self, config, pair):
        return {}

    def pair_attrs(self, pair):
        return dict(self._where)
