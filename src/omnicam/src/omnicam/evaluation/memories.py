"""Visual memories as the evaluation reads them, their content digests and ground truth (5.1, 5.4).

A memory is a folder in the toolbox format of docs/navigation.md (images
sorted by name, optionally ``odometry.csv`` (file,stamp,x,y,...),
``gps.csv`` (file,stamp,latitude,longitude,...) and ``camera.yaml``) or a
recorder's snapshots bag (``<root>/snapshots/<session>.bag``).  A bag is
unpacked once, by rosstuhl_nav's own ``memory export`` code, into a cache
folder keyed by the bag's path, size and modification time
(``$OMNICAM_CACHE``, else ``$XDG_CACHE_HOME/omnicam`` or
``~/.cache/omnicam``, sub-folder ``bag-memories/``), so the evaluation
reads exactly what ``memory export`` would write (places too, when the bag
sits in a storage root beside its places bag); results name the bag, and
the digest is that of the unpacked content (a bag and its export digest
alike).

Ground truth g (|C|,) maps each current view to its true best snapshot:

* ``{positions: odometry}`` / ``{positions: gps}``: the snapshot nearest in
  the plane (both memories' positions must be in one frame: the simulator's
  ground truth, GPS; wheel odometry of two sessions usually is not);
* ``{keys: [[c, m], ...]}``: key correspondences (current view c is
  snapshot m), the first and last current view included; the views between
  two keys are interpolated by travel distance (odometry.csv of both
  memories) or, without odometry, by index;
* ``{file: g.csv}``: one snapshot index per current view, one per line
  (a header line ``g`` is allowed);
* ``{same_index: true}``: view j is snapshot j (memories rendered at the
  same stations, e.g. beside each other).
"""

import csv
import hashlib
import math
import os
import shutil
import tempfile

import numpy as np

from omnicam.cli import UserError, memory_files, read_image

__all__ = ["Memory", "ground_truth", "GROUND_TRUTH_KINDS"]

GROUND_TRUTH_KINDS = ("positions", "keys", "file", "same_index")
_EARTH_RADIUS = 6371008.8


def cache_root():
    """Where snapshots bags are unpacked (see the module docstring)."""
    base = os.environ.get("OMNICAM_CACHE") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache"), "omnicam")
    return os.path.join(base, "bag-memories")


def _bag_storage(path, scratch):
    """(storage, session) through which rosstuhl_nav's export reads the bag at `path`."""
    from rosstuhl_nav import storage as st
    folder, name = os.path.split(path)
    session = name[: -len(st.BAG_SUFFIX)] if name.endswith(st.BAG_SUFFIX) else ""
    try:
        if os.path.basename(folder) == st.SNAPSHOTS and session:
            st.check_session_name(session)
            return st.Storage(os.path.dirname(folder)), session   # places/<session>.bag comes along
    except ValueError:
        pass
    root = os.path.join(scratch, "storage")
    os.makedirs(os.path.join(root, st.SNAPSHOTS))
    os.symlink(path, os.path.join(root, st.SNAPSHOTS, "memory" + st.BAG_SUFFIX))
    return st.Storage(root), "memory"


def unpack_bag(path):
    """The cache folder holding the snapshots bag `path` as a memory folder (unpacked on first use).

    Raises UserError naming the bag when it is unreadable, corrupt or holds no images.
    """
    try:
        from rosstuhl_nav import bag_io, visual_memory_folder as vmf
    except ImportError as e:
        raise UserError(f"{path}: reading a snapshots bag needs rosstuhl_nav and rosbag "
                        f"(source scripts/env.sh): {e}") from None
    info = os.stat(path)
    key = hashlib.sha256(f"{os.path.realpath(path)}\0{info.st_size}\0{info.st_mtime_ns}".encode()).hexdigest()[:24]
    final = os.path.join(cache_root(), key)
    if os.path.isdir(final):
        return final
    try:
        os.makedirs(cache_root(), exist_ok=True)
        scratch = tempfile.mkdtemp(prefix="unpack-", dir=cache_root())
    except OSError as e:
        raise UserError(f"{cache_root()}: cannot unpack {path} there ({e.strerror}); set OMNICAM_CACHE") from None
    try:
        storage, session = _bag_storage(path, scratch)
        out = os.path.join(scratch, "memory")
        try:
            count = vmf.export_memory(storage, session, out)
        except bag_io.BagError as e:
            raise UserError(f"{path}: not a readable snapshots bag ({e.reason})") from None
        except vmf.FolderError as e:
            raise UserError(f"{path}: {e}") from None
        except Exception as e:   # e.g. an image message of an unknown encoding
            raise UserError(f"{path}: cannot read the snapshots ({type(e).__name__}: {e})") from None
        if count == 0:
            raise UserError(f"{path}: no images on topic sensors/omnicamera/image_raw (not a snapshots bag?)")
        try:
            os.replace(out, final)
        except OSError:
            if not os.path.isdir(final):   # else another process unpacked it first
                raise
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    return final


class Memory:
    """A memory folder or snapshots bag: sorted image files, positions if known, calibration path if present.

    ``source`` is the path given (folder or bag, absolute); ``folder`` the
    folder the images are read from (the cache folder for a bag); ``bag``
    is the bag's path or None.
    """

    def __init__(self, path):
        self.source = os.path.abspath(path)
        if os.path.isfile(self.source):
            self.bag = self.source
            self.folder = unpack_bag(self.source)
        elif os.path.isdir(self.source):
            self.bag = None
            self.folder = self.source
        else:
            raise UserError(f"{self.source}: no such memory folder or snapshots bag")
        self.files = memory_files(self.folder)
        self.names = [os.path.basename(f) for f in self.files]
        cam = os.path.join(self.folder, "camera.yaml")
        self.calibration = cam if os.path.isfile(cam) else None
        self._digest = None

    def __len__(self):
        return len(self.files)

    def side_file(self, name):
        """Where a file belonging to the memory goes: FOLDER/name, or <bag without .bag>.name beside a bag."""
        if self.bag is None:
            return os.path.join(self.folder, name)
        stem = self.bag[:-4] if self.bag.endswith(".bag") else self.bag
        return f"{stem}.{name}"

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
        try:
            with open(path) as f:
                lines = [ln.strip() for ln in f if ln.strip()]
        except (OSError, UnicodeDecodeError) as e:
            raise UserError(f"{path}: cannot read the ground truth ({e})") from None
        if lines and lines[0] == "g":
            lines = lines[1:]
        try:
            g = np.array([int(v) for v in lines], dtype=np.int64)
        except ValueError:
            raise UserError(f"{path}: the ground truth must be one integer per line") from None
        if g.shape != (nc,):
            raise UserError(f"{path}: {g.size} entries for {nc} current views")
        if g.size and (g.min() < 0 or g.max() >= nm):
            raise UserError(f"{path}: snapshot indices must be in 0 .. {nm - 1}")
        return g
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
