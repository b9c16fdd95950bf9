"""Visual memories as the evaluation reads them, their content digests and ground truth (5.1, 5.4).

A memory is a folder in the toolbox format of docs/navigation.md (images
sorted by name, optionally ``odometry.csv`` (file,stamp,x,y,...),
``gps.csv`` (file,stamp,latitude,longitude,...) and ``camera.yaml``).  A
recorder's snapshots bag is not read here (omnicam knows no bags): rosstuhl_nav
unpacks one into such a folder (``memory unpack BAG``, cached, or ``memory
export SESSION DIR``); a bag given here is a one-line error saying so.

Ground truth g (|C|,) maps each current view to its true best snapshot:

* ``{positions: odometry}`` / ``{positions: gps}``: the snapshot nearest in
  the plane (both memories' positions must be in one frame: the simulator's
  ground truth, GPS; wheel odometry of two sessions usually is not);
* ``{keys: [[c, m], ...]}``: key correspondences (current view c is
  snapshot m), the first and last current view included; the views between
  two keys are interpolated by travel distance (odometry.csv of both
  memories) or, without odometry, by index;
* ``{file: g.csv}``: one snapshot index per line (line k: current view k)
  or two columns ``query,memory`` (current view, snapshot), with or
  without a header: :mod:`omnicam.evaluation.ground_truth_file`;
* ``{same_index: true}``: view j is snapshot j (memories rendered at the
  same stations, e.g. beside each other).
"""

import csv
import hashlib
import math
import os

import numpy as np

from omnicam.errors import UserError
from omnicam.evaluation.ground_truth_file import read_ground_truth
from omnicam.image_files import read_image
from omnicam.memory_folder import snapshot_files

__all__ = ["Memory", "ground_truth", "GROUND_TRUTH_KINDS"]

GROUND_TRUTH_KINDS = ("positions", "keys", "file", "same_index")
_EARTH_RADIUS = 6371008.8


#: what a user who gave a snapshots bag is told to do first
UNPACK_HINT = "rosrun rosstuhl_nav memory unpack BAG (prints the folder)"


class Memory:
    """A memory folder: sorted image files, positions if known, calibration path if present.

    ``source`` and ``folder`` are the folder's absolute path.
    """

    def __init__(self, path):
        self.source = self.folder = os.path.abspath(path)
        if os.path.isfile(self.source):
            kind = "a snapshots bag" if self.source.endswith(".bag") else "a file"
            raise UserError(f"{self.source}: {kind}, not a memory folder; unpack a bag first: {UNPACK_HINT}")
        if not os.path.isdir(self.source):
            raise UserError(f"{self.source}: no such memory folder")
        self.files = snapshot_files(self.folder)
        self.names = [os.path.basename(f) for f in self.files]
        cam = os.path.join(self.folder, "camera.yaml")
        self.calibration = cam if os.path.isfile(cam) else None
        self._digest = None

    def __len__(self):
        return len(self.files)

    def side_file(self, name):
        """Where a file belonging to the memory goes by default: FOLDER/name."""
        return os.path.join(self.folder, name)

    def digest(self):
        """sha256 of every image's name and bytes and of the CSV / YAML side files."""
        if self._digest is None:
            h = hashlib.sha256()
            extras = [os.path.join(self.folder, n) for n in ("odometry.csv", "gps.csv", "camera.yaml")]
            for path in self.files + [p for p in extras if os.path.isfile(p)]:
                h.update(os.path.basename(path).encode() + b"\0")
                try:
                    with open(path, "rb") as f:
                        for block in iter(lambda: f.read(1 << 20), b""):
                            h.update(block)
                except OSError as e:
                    raise UserError(f"{path}: cannot read ({e.strerror})") from None
            self._digest = h.hexdigest()
        return self._digest

    def image(self, i):
        return read_image(self.files[i])

    def _table(self, name, columns):
        path = os.path.join(self.folder, name)
        if not os.path.isfile(path):
            raise UserError(f"{self.source}: no {name} (needed for this ground truth)")
        try:
            with open(path, newline="") as f:
                rows = list(csv.DictReader(f))
        except (OSError, UnicodeDecodeError, csv.Error) as e:
            raise UserError(f"{path}: not a readable CSV ({e})") from None
        by_file = {}
        for n, row in enumerate(rows, start=2):
            try:
                by_file[row["file"]] = [float(row[c]) for c in columns]
            except (KeyError, TypeError, ValueError):
                raise UserError(f"{path}: line {n}: needs numeric columns file,{','.join(columns)}") from None
        missing = [n for n in self.names if n not in by_file]
        if missing:
            raise UserError(f"{path}: no row for {len(missing)} snapshot(s), e.g. {missing[0]}")
        return np.array([by_file[n] for n in self.names])

    def positions(self, source="odometry"):
        """(N, 2) positions in metres: odometry x, y or GPS projected about the memory's first fix."""
        if source == "odometry":
            return self._table("odometry.csv", ("x", "y"))
        if source == "gps":
            ll = np.radians(self._table("gps.csv", ("latitude", "longitude")))
            return self._gps_metres(ll)
        raise UserError(f"ground truth positions: unknown source {source!r} (odometry or gps)")

    @staticmethod
    def _gps_metres(ll, origin=None):
        o = ll[0] if origin is None else origin
        return np.stack([(ll[:, 1] - o[1]) * math.cos(o[0]) * _EARTH_RADIUS, (ll[:, 0] - o[0]) * _EARTH_RADIUS], 1)

    def has_odometry(self):
        return os.path.isfile(os.path.join(self.folder, "odometry.csv"))

    def travel(self):
        """(N,) travel distance along the memory [m] from odometry (cumulative step lengths)."""
        p = self.positions("odometry")
        return np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(p, axis=0).T))])


def _gps_pair(memory, current):
    ll_m = np.radians(memory._table("gps.csv", ("latitude", "longitude")))
    ll_c = np.radians(current._table("gps.csv", ("latitude", "longitude")))
    return Memory._gps_metres(ll_m, ll_m[0]), Memory._gps_metres(ll_c, ll_m[0])


def ground_truth(spec, memory, current, base_dir=".", where="ground_truth"):
    """(|C|,) int64 ground truth for a pair from its YAML `spec` (see the module docstring)."""
    if not isinstance(spec, dict) or len(spec) != 1 or next(iter(spec)) not in GROUND_TRUTH_KINDS:
        raise UserError(f"{where}: expected one of {', '.join(GROUND_TRUTH_KINDS)} as the only key, got {spec!r}")
    kind, value = next(iter(spec.items()))
    nm, nc = len(memory), len(current)
    if kind == "same_index":
        if value is not True:
            raise UserError(f"{where}.same_index: must be true")
        if nm != nc:
            raise UserError(f"{where}.same_index: the memory has {nm} snapshots but the current views are {nc}")
        return np.arange(nc, dtype=np.int64)
    if kind == "positions":
        if value == "gps":
            pm, pc = _gps_pair(memory, current)
        else:
            pm, pc = memory.positions(value), current.positions(value)
        d2 = np.sum((pc[:, None, :] - pm[None, :, :]) ** 2, axis=2)
        return np.argmin(d2, axis=1).astype(np.int64)
    if kind == "file":
        path = value if os.path.isabs(str(value)) else os.path.join(base_dir, str(value))
        return read_ground_truth(path, nm, nc)
    # keys
    try:
        keys = sorted((int(c), int(m)) for c, m in value)
    except (TypeError, ValueError):
        raise UserError(f"{where}.keys: expected a list of [current, snapshot] index pairs") from None
    cs = [c for c, _ in keys]
    if not keys or cs[0] != 0 or cs[-1] != nc - 1 or len(set(cs)) != len(cs):
        raise UserError(f"{where}.keys: need one key per view, including the first (0) and last ({nc - 1}) view")
    if any(not 0 <= m < nm for _, m in keys):
        raise UserError(f"{where}.keys: snapshot indices must be in 0 .. {nm - 1}")
    if memory.has_odometry() and current.has_odometry():
        tm, tc = memory.travel(), current.travel()
    else:
        tm, tc = np.arange(nm, dtype=float), np.arange(nc, dtype=float)
    kc = np.array([tc[c] for c, _ in keys])
    km = np.array([tm[m] for _, m in keys])
    if np.any(np.diff(kc) <= 0):
        raise UserError(f"{where}.keys: the current views' travel distance does not increase between keys")
    target = np.interp(tc, kc, km)                        # travel along M of each current view
    g = np.abs(tm[None, :] - target[:, None]).argmin(axis=1)
    for c, m in keys:                                     # the keys themselves are exact
        g[c] = m
    return g.astype(np.int64)
