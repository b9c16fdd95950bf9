"""Image aligner core: synthetic visual memory and windowed VCA (dissertation 3.2.3).

:func:`load_synthetic_memory` concatenates the snapshots of a plan's
segments (reversed segments in reverse order) and preprocesses every
snapshot once; :class:`ImageAligner` then aligns each current view with
the snapshots inside its window using :func:`omnicam.vca.localize`.

:class:`ImageAlignerRunner` is the ``image_aligner`` node without ROS: the
load/unload and window services, the camera infos by stamp
(:class:`InfoCache`) and one result per view, with its publishers and
clock passed in; ``nodes/image_aligner_node`` only builds it.
"""
import os
import threading
from dataclasses import dataclass, field
from typing import List

import numpy as np

from . import bag_io
from . import storage as st
from .stamps import nearest_index, ns_to_time, stamp_ns
from .localizer import LocalizerParams
from .errors import NavError
from .packed_memory import PackError, PackStore
from .camera_transfer import CameraDiffers, TransferError, TransferSources, camera_view, transfer_note
from .preprocessing import make_preprocessor
from .experiences import Comparison, Experience, best_experience, experience_mapping
from omnicam.image_msg import from_image_msg


@dataclass
class SyntheticMemory:
    images: np.ndarray            # (N, H, W) preprocessed snapshots
    stamps: np.ndarray            # (N,) int64 ns, capture time of each snapshot
    reverse: np.ndarray           # (N,) bool, snapshot of a reversed segment
    segment_starts: List[int] = field(default_factory=list)
    places: List[str] = field(default_factory=list)
    place_indexes: List[int] = field(default_factory=list)
    poses: np.ndarray = None      # (N, 7) odometry x y z [m], qx qy qz qw of each snapshot (NaN rows: unknown)
    memories: List[str] = field(default_factory=list)   # (N,) the memory each snapshot comes from

    @property
    def size(self):
        return len(self.stamps)

    def travel(self):
        """(N,) [m] odometry distance along the memory, in travel order, to each snapshot.

        ``travel()[0] == 0``; each step is the straight-line distance between
        consecutive snapshots' odometry positions.  Where the memory changes
        (a junction between two demonstrations) the step is 0: their odometry
        frames are unrelated and the junction is one place.  Empty when any
        snapshot's position is unknown (a bag without odometry).
        """
        xy = None if self.poses is None else self.poses[:, :2]
        if xy is None or len(xy) != self.size or not np.isfinite(xy).all():
            return np.zeros(0)
        if self.size == 0:
            return np.zeros(0)
        steps = np.hypot(*np.diff(xy, axis=0).T)
        if len(self.memories) == self.size:
            names = np.asarray(self.memories, dtype=object)
            steps[names[1:] != names[:-1]] = 0.0
        return np.concatenate([[0.0], np.cumsum(steps)])


# Bounds of one load (docs/navigation.md, image_aligner): a plan beyond them is refused
# before any snapshot is preprocessed.  The number of snapshots has no fixed bound
# (MAX_SNAPSHOTS 0): a plan is refused when its memory would not fit (plan_bytes).
MAX_SEGMENTS = 1000
MAX_SNAPSHOTS = 0
MAX_CAMERAS = 4          # reads of one load: the configured pipeline, then one more per other camera met
STAMP_TOLERANCE_NS = 10 * 10 ** 9   # a segment's range may reach this far past its snapshots
# Bytes per snapshot besides its preprocessed image: the SyntheticMemory's stamp, reverse
# flag, pose and memory name (8 + 1 + 56 + 8), and what one view against the whole memory
# allocates per snapshot besides a float64 rotational IDF curve of W values: the result
# arrays and the AlignerResult message's Python lists (measured ~350).
SNAPSHOT_OVERHEAD_BYTES = 73 + 400


def plan_bytes(count, image, extra=0):
    """[bytes] RAM a loaded memory of ``count`` snapshots like ``image`` (one preprocessed (H, W) snapshot) takes.

    The stack of preprocessed snapshots, their metadata, what a global
    view allocates per snapshot (:data:`SNAPSHOT_OVERHEAD_BYTES`, the W-value
    float64 IDF curve) and ``extra`` bytes per snapshot made beside it in the
    same pass (a runtime cascade's deeper stages, the pictures).
    """
    image = np.asarray(image)
    width = image.shape[-1] if image.ndim else 1
    return int(count) * (int(image.nbytes) + 8 * width + SNAPSHOT_OVERHEAD_BYTES + int(extra))


def available_memory():
    """[bytes] RAM the system can give without swapping (MemAvailable of /proc/meminfo), None where unknown."""
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    return None


def _mb(n):
    return f"{n / 1e6:.1f} MB"


class PlanLoadError(NavError):
    """A plan that cannot be loaded (missing or broken bag, no snapshots in a segment)."""


class LoadAborted(PlanLoadError):
    """The load was given up because ``cancelled()`` said so (the message says by what)."""


class LoadGate:
    """Which load is current: a newer load or an unload makes the one in flight give up.

    ``token = gate.begin()`` at the start of a load, ``gate.cancelled(token)``
    as the load's ``cancelled`` callable, ``gate.abort("aborted by unload")``
    from another thread; ``gate.current(token)`` before installing a result.
    """

    def __init__(self):
        self._lock = threading.Lock()
        self._generation = 0
        self._reason = ""

    def begin(self):
        with self._lock:
            self._generation += 1
            self._reason = "aborted by a newer load"
            return self._generation

    def abort(self, reason):
        with self._lock:
            self._generation += 1
            self._reason = reason

    def current(self, token):
        with self._lock:
            return token == self._generation

    def cancelled(self, token):
        """A ``cancelled`` callable for :func:`load_synthetic_memory`."""
        def check():
            with self._lock:
                return None if token == self._generation else self._reason
        return check


def read_snapshots(path, image_topic=st.IMAGE_TOPIC, info_topic=st.INFO_TOPIC, odom_topic=None):
    """Images of a snapshots bag with their OmniCameraInfo, in stamp order.

    Returns
    -------
    list of (stamp ns, image msg, info msg or None), or with ``odom_topic``
    given, of (stamp ns, image msg, info msg or None, pose (x, y, z [m],
    qx, qy, qz, qw) of the odometry message nearest in stamp (ties to the
    earlier), all NaN when the bag holds no odometry)
    """
    images, infos, odometry = [], {}, []
    topics = [image_topic, info_topic] + ([odom_topic] if odom_topic else [])
    for topic, msg, t in bag_io.read_all(path, topics=topics):
        stamp = stamp_ns(msg, t)
        if topic == image_topic:
            images.append((stamp, msg))
        elif topic == info_topic:
            infos[stamp] = msg
        else:
            p, q = msg.pose.pose.position, msg.pose.pose.orientation
            odometry.append((stamp, p.x, p.y, p.z, q.x, q.y, q.z, q.w))
    images.sort(key=lambda p: p[0])
    fallback = next(iter(infos.values()), None)
    if not odom_topic:
        return [(s, img, infos.get(s, fallback)) for s, img in images]
    odometry.sort(key=lambda r: r[0])
    odom_stamps = [r[0] for r in odometry]
    out = []
    for s, img in images:
        pose = odometry[nearest_index(odom_stamps, s)][1:] if odometry else (float("nan"),) * 7
        out.append((s, img, infos.get(s, fallback), pose))
    return out


def load_synthetic_memory(storage, segments, places, preprocess, cancelled=None,
                          max_segments=MAX_SEGMENTS, max_snapshots=MAX_SNAPSHOTS, available=available_memory,
                          extra_bytes=None, reader=None, decode=from_image_msg):
    """Build the synthetic visual memory of a plan.

    Parameters
    ----------
    storage : Storage
    segments : list of objects with ``memory``, ``start``, ``end`` (ns) and ``reverse``
    places : list of str, ``len(segments) + 1`` names (may be empty)
    preprocess : callable (image (H0, W0[, 3]) array, info msg) -> (H, W) array
        The representation pipeline; run once per snapshot here.

    cancelled : callable () -> str or None
        Asked between segments and between snapshots; a non-empty answer
        aborts the load with :class:`LoadAborted` carrying that answer.
    max_segments, max_snapshots : int
        A plan with more is refused (:class:`PlanLoadError`); ``max_snapshots``
        0 (the default): no limit on the number.
    available : callable () -> int bytes or None
        RAM the load may take (:func:`available_memory`; None: unknown, not
        checked).  After the first snapshot is preprocessed, a plan whose
        :func:`plan_bytes` exceed it is refused (:class:`PlanLoadError`
        naming the snapshot count and the bytes) before the others are.
    extra_bytes : callable () -> int or None
        Asked after the first snapshot: bytes per snapshot that ``preprocess``
        keeps beside its output (a cascade's stages, pictures), counted in
        that check.
    reader : callable (memory name, bag path) -> list, or None
        Where a memory's snapshots come from: the list :func:`read_snapshots`
        gives with ``odom_topic`` (None: that, from the bag); each entry's
        image is passed through ``decode`` and then ``preprocess``.  A packed
        memory (:mod:`rosstuhl_nav.packed_memory`) lists references to its
        stored snapshots instead.
    decode : callable (the entry's image) -> what ``preprocess`` takes
        (:func:`omnicam.image_msg.from_image_msg` for image messages).

    Where two consecutive segments share their junction snapshot (same
    memory, same stamp) it is kept once.  A segment whose time range lies
    more than ``STAMP_TOLERANCE_NS`` outside all of its memory's snapshots
    is refused.
    """
    def check_cancelled():
        why = cancelled() if cancelled is not None else None
        if why:
            raise LoadAborted(why)

    if places and len(places) != len(segments) + 1:
        raise PlanLoadError(f"{len(places)} places for {len(segments)} segments: expected {len(segments) + 1}")
    if len(segments) > max_segments:
        raise PlanLoadError(f"{len(segments)} segments: more than the limit of {max_segments}")
    cache = {}
    chosen = []          # (memory, stamp, image msg, info msg, reverse, odometry pose)
    starts, ends = [], []
    for number, seg in enumerate(segments):
        check_cancelled()
        if seg.memory not in cache:
            cache[seg.memory] = _memory_snapshots(storage, seg.memory, reader)
        snaps = cache[seg.memory]
        stamps = [s[0] for s in snaps]
        if seg.end < stamps[0] - STAMP_TOLERANCE_NS or seg.start > stamps[-1] + STAMP_TOLERANCE_NS:
            raise PlanLoadError(f"segment {number} ({seg.memory!r}): time range {seg.start * 1e-9:.3f} .. "
                                f"{seg.end * 1e-9:.3f} s lies outside its snapshots "
                                f"({stamps[0] * 1e-9:.3f} .. {stamps[-1] * 1e-9:.3f} s)")
        a, b = nearest_index(stamps, seg.start), nearest_index(stamps, seg.end)
        part = [(seg.memory, s, img, info, bool(seg.reverse), pose) for s, img, info, pose in snaps[a:b + 1]]
        if seg.reverse:
            part.reverse()
        if chosen and part and chosen[-1][:2] == part[0][:2]:
            part = part[1:]
        starts.append(len(chosen))
        chosen.extend(part)
        ends.append(len(chosen) - 1)
        if max_snapshots and len(chosen) > max_snapshots:
            raise PlanLoadError(f"the plan holds more than {max_snapshots} snapshots (the limit): "
                                f"{len(chosen)} after {number + 1} of {len(segments)} segments")
    if segments and not chosen:
        raise PlanLoadError("the plan's segments hold no snapshots")
    cache = snaps = part = None   # the unchosen messages go now, each chosen one once it is preprocessed
    msgs = [[c[2], c[3]] for c in chosen]
    chosen = [(c[0], c[1], c[4], c[5]) for c in chosen]   # (memory, stamp, reverse, pose)
    stack = None
    for k, msg in enumerate(msgs):
        check_cancelled()
        image = np.asarray(preprocess(decode(msg[0]), msg[1]))
        msgs[k] = None
        if stack is None:
            stack = _allocate(len(chosen), image, available, extra_bytes() if extra_bytes is not None else 0)
        elif image.shape != stack.shape[1:] or image.dtype != stack.dtype:
            raise PlanLoadError("the pipeline made snapshots of different sizes or types: "
                                f"{stack.shape[1:]} {stack.dtype} and {image.shape} {image.dtype}")
        stack[k] = image
    if stack is None:
        stack = np.zeros((0, 1, 1), np.uint8)
    place_indexes = ([0] + ends) if places else []
    memory = SyntheticMemory(stack, np.asarray([c[1] for c in chosen], dtype=np.int64),
                             np.asarray([c[2] for c in chosen], dtype=bool), starts, list(places), place_indexes,
                             np.asarray([c[3] for c in chosen], dtype=float).reshape(-1, 7), [c[0] for c in chosen])
    return memory


def _memory_snapshots(storage, memory, reader=None):
    """The snapshots list of one memory (``reader``'s, else :func:`read_snapshots` of its bag); PlanLoadError
    for a missing or broken bag or one without snapshots."""
    path = storage.bag_path(st.SNAPSHOTS, memory)
    if not os.path.exists(path):
        raise PlanLoadError(f"memory {memory!r} not found in {storage.folder(st.SNAPSHOTS)}")
    try:
        snaps = reader(memory, path) if reader is not None else read_snapshots(path, odom_topic=st.ODOM_TOPIC)
    except bag_io.BagError as exc:
        raise PlanLoadError(f"cannot load memory {memory!r}: {exc}") from None
    if not snaps:
        raise PlanLoadError(f"memory {memory!r} has no snapshots")
    return snaps


def _allocate(count, image, available, extra=0):
    """The (count, H, W) stack for snapshots like ``image``, or PlanLoadError when the plan would not fit in RAM."""
    need = plan_bytes(count, image, extra)
    free = available() if available is not None else None
    if free is not None and need > free:
        beside = f", {extra} beside it (cascade stages, pictures)" if extra else ""
        raise PlanLoadError(f"the plan's {count} snapshots need {_mb(need)} of memory ({count} x "
                            f"{need // count} bytes: {image.shape} {image.dtype} preprocessed, its IDF curve "
                            f"and metadata{beside}) but only {_mb(free)} are available")
    try:
        return np.empty((count,) + image.shape, image.dtype)
    except MemoryError:
        raise PlanLoadError(f"the plan's {count} snapshots need {_mb(need)} of memory: allocating "
                            f"{_mb(count * image.nbytes)} for them failed") from None


@dataclass(frozen=True)
class ImageAlignerNodeParams:
    """The image_aligner node's parameters: ``~<field>``, section ``image_aligner`` of config/navigation.yaml."""
    storage_root: str = ""               # "": the default root (storage.default_root)
    idf: str = ""                        # "": visual_navigation/idf (the pipeline file's), else sad
    threads: int = 0                     # VCA threads; 0: all cores
    half_window: int = LocalizerParams.half_window   # after a load the window is [0, 2 h + 1)
    subcolumn: bool = True               # headings to a fraction of a column
    off_route: bool = True               # off-route direction Tx per window snapshot (Algorithm 1)
    off_route_half_width_deg: float = 45.0
    max_snapshots: int = MAX_SNAPSHOTS   # > 0: a plan holding more is refused; 0: RAM decides
    cascade_file: str = ""               # a runtime cascade (TVCC) of `omnicam evaluate cascade`; "": one stage
    picture_width: int = 360             # [px] each snapshot's picture for the front ends; 0: no pictures
    global_index_above: int = 20000      # larger memories: whole-memory views coarse to fine; 0: never
    global_candidates: int = 256         # snapshots the exact VCA sees in such a view
    packed: bool = True                  # loads read snapshots/<session>.<key>.pack (made on the first load)
    knowledge_transfer: bool = True      # another camera's snapshots: compared over what both see (4.5.2)

    def check(self):
        if self.threads < 0:
            raise ValueError(f"~threads must be >= 0 (0: all cores), got {self.threads}")
        if self.half_window < 0:
            raise ValueError(f"~half_window must be >= 0, got {self.half_window}")
        if not 0 < self.off_route_half_width_deg <= 180:
            raise ValueError(f"~off_route_half_width_deg must be in (0, 180], got {self.off_route_half_width_deg}")
        if self.max_snapshots < 0:
            raise ValueError(f"~max_snapshots must be >= 0 (0: no limit, RAM decides), got {self.max_snapshots}")
        if self.global_index_above < 0 or self.global_candidates < 1:
            raise ValueError(f"~global_index_above must be >= 0 and ~global_candidates >= 1, got "
                             f"{self.global_index_above} and {self.global_candidates}")
        if not 0 <= self.picture_width <= 4096:
            raise ValueError(f"~picture_width must be in 0..4096 px (0: no pictures), got {self.picture_width}")
        return self


class ImageAligner:
    """Windowed VCA of current views against a loaded synthetic memory.

    Parameters
    ----------
    preprocess : callable (image array, info msg) -> (H, W) array
    idf : str
        One of omnicam.vca.IDFS.
    threads : int
        Threads for the VCA (0 = all cores).
    default_half_window : int
        After a load the window is [0, 2 * default_half_window + 1).
    subcolumn : bool
        Headings to a fraction of a column (:func:`omnicam.vca.refine_shifts`);
        False gives the dissertation's whole-column headings.
    off_route : bool
        Also the off-route direction Tx to each window snapshot
        (:func:`omnicam.off_route.off_route_directions`, the whole window at
        once: a few microseconds per snapshot at 144 x 36).
    off_route_half_width_deg : float
        Half width of its front and back sub-images.  45 deg, not the offline
        default of 90: the closed-loop figures of docs/performance.md were
        measured with 45.
    global_index_above : int
        A memory of more snapshots gets a :class:`omnicam.relocalize.GlobalIndex`
        at load; a view against the whole memory (the localizer's global search
        while lost) is then compared only with the index's ``global_candidates``
        snapshots (rotation-invariant descriptors), the exact VCA on those.
        0: never (brute force over the whole memory).
    """

    def __init__(self, preprocess, idf="sad", threads=1, default_half_window=5, subcolumn=True, off_route=True,
                 off_route_half_width_deg=45.0, global_index_above=0, global_candidates=256):
        from omnicam import off_route as off_route_module, vca
        if idf not in vca.IDFS:
            raise ValueError(f"unknown IDF {idf!r}; one of {', '.join(vca.IDFS)}")
        self._vca, self._off_route = vca, off_route_module
        self.preprocess = preprocess
        self.idf = idf
        self.threads = int(threads)
        self.default_half_window = int(default_half_window)
        self.subcolumn = bool(subcolumn)
        self.off_route = bool(off_route)
        self.off_route_half_width_deg = float(off_route_half_width_deg)
        self.global_index_above, self.global_candidates = int(global_index_above), int(global_candidates)
        self.global_index = None
        self.memory = None
        self.experiences = []     # rosstuhl_nav.experiences.Experience list: other teachings of the segments
        self.window = (0, 0)

    def load(self, memory, experiences=()):
        """Load ``memory`` (SyntheticMemory) and its segments' other ``experiences`` (Experience list)."""
        from omnicam.relocalize import GlobalIndex, IndexParams
        self.memory = memory
        self.experiences = list(experiences)
        self.global_index = None
        if 0 < self.global_index_above < memory.size:
            self.global_index = GlobalIndex.build(memory.images, self.idf, IndexParams(k=self.global_candidates))
        self.window = (0, min(memory.size, 2 * self.default_half_window + 1))
        return self.window

    def unload(self):
        self.memory = None
        self.experiences = []
        self.global_index = None
        self.window = (0, 0)

    def set_window(self, start, end):
        """Set [start, end) clamped to the memory; end <= start or -1 means to the end."""
        size = self.memory.size if self.memory is not None else 0
        start = min(max(int(start), 0), size)
        end = size if (end < 0 or end <= start) else min(int(end), size)
        self.window = (start, end)
        return self.window

    def align(self, image, info):
        """VCA of one current view against the window, in the plan's memory and each experience.

        Returns
        -------
        indexes : (K,) int, headings : (K,) float [rad, + = left], idfs : (K,) float,
        stamps : (K,) int ns, reverse : (K,) bool, offsets : (K,) float (Tx, > 0 = right
        of the route; empty when ``off_route`` is off), experiences : (K,) int (which
        experience each entry's numbers come from: 0 the plan's own memory, k the k-th
        of :attr:`experiences`; :func:`rosstuhl_nav.experiences.best_experience`) -- or
        None when nothing is loaded.  A global view through the index compares the
        plan's own memory only.
        """
        if self.memory is None or self.memory.size == 0:
            return None
        start, end = self.window
        if end <= start:
            return None
        query = np.asarray(self.preprocess(image, info))
        indexed = self.global_index is not None and (start, end) == (0, self.memory.size)
        if indexed:
            idx = self.global_index.candidates(query)   # the global view, coarse to fine
            snapshots = self.memory.images[idx]
        else:
            idx = np.arange(start, end)
            snapshots = self.memory.images[start:end]
        headings, idfs, offsets = self._compare(query, snapshots)
        numbers = np.zeros(len(idx), dtype=np.int64)
        if self.experiences and not indexed:
            idfs, headings, offsets, numbers = best_experience(idfs, headings, offsets,
                                                               self._experience_comparisons(query, idx))
        return (idx, headings, idfs, self.memory.stamps[idx], self.memory.reverse[idx], offsets, numbers)

    def _compare(self, query, snapshots):
        """(headings [rad], IDFs, off-route Tx or empty) of the preprocessed ``query`` against (K, H, W) snapshots."""
        if self.subcolumn:
            curves = self._vca.rotational_idfs(query, snapshots, idf=self.idf, threads=self.threads)
            S, D = self._vca.refine_shifts(curves)
        else:
            D, S = self._vca.localize(query, snapshots, idf=self.idf, threads=self.threads)
        width = query.shape[1]
        headings = np.asarray(self._vca.heading_from_shift(np.asarray(S), width), dtype=float)
        offsets = np.zeros(0)
        if self.off_route:
            whole = np.rint(np.asarray(S)).astype(np.int64) % width
            offsets = self._off_route.off_route_directions(query, snapshots, whole, idf=self.idf,
                                                           half_width_deg=self.off_route_half_width_deg,
                                                           threads=self.threads).tx
        return headings, np.asarray(D, dtype=float), np.asarray(offsets, dtype=float)

    def _experience_comparisons(self, query, idx):
        """The view against each experience's snapshots at the window's plan snapshots ``idx`` it covers."""
        out = []
        for e in self.experiences:
            entries = np.flatnonzero(e.covers(idx))
            if not len(entries):
                continue
            headings, idfs, offsets = self._compare(query, e.memory.images[e.snapshots_of(idx[entries])])
            out.append(Comparison(e.number, e.name, entries, idfs, headings, offsets))
        return out


# -- the node's logic: services, camera info cache, one alignment per view ---------------------------
def release_memory():
    """Give an unloaded memory back to the system now: collect, then trim glibc's heap."""
    import ctypes
    import gc
    gc.collect()
    try:
        ctypes.CDLL("libc.so.6").malloc_trim(0)
    except (OSError, AttributeError):   # not glibc: the allocator keeps what it keeps
        pass


@dataclass
class MemoryRange:
    """What a load takes of one memory: snapshots ``start`` .. ``end`` (ns), ``reverse`` = travelled backwards."""
    memory: str
    start: int
    end: int
    reverse: bool


def ranges_from_msgs(segments):
    """rosstuhl_nav/MemorySegment messages (LoadMemory request) -> :class:`MemoryRange` list."""
    return [MemoryRange(s.memory, s.start.to_nsec(), s.end.to_nsec(), bool(s.reverse)) for s in segments]


def experience_pairs(experience_of, ranges):
    """LoadMemory's ``experience_of`` and experiences (:class:`MemoryRange`) -> (segment, range) pairs.

    Raises PlanLoadError when the two differ in length.
    """
    if len(experience_of) != len(ranges):
        raise PlanLoadError(f"{len(ranges)} experiences but {len(experience_of)} experience_of indexes: "
                            "need one each")
    return [(int(i), r) for i, r in zip(experience_of, ranges)]


@dataclass
class AlignerLayout:
    """The loaded synthetic memory as the localizer needs it (MemoryLayout; size 0: nothing loaded)."""
    stamp: object = None                 # the load's stamp (the runner's clock), None: none yet
    size: int = 0
    places: List[str] = field(default_factory=list)
    place_indexes: List[int] = field(default_factory=list)
    segment_starts: List[int] = field(default_factory=list)
    segment_reverse: List[bool] = field(default_factory=list)
    travel: List[float] = field(default_factory=list)   # [m] along the memory to each snapshot (empty: unknown)
    ranges: List[MemoryRange] = field(default_factory=list)   # the plan's segments as loaded
    segment_taus: List[float] = field(default_factory=list)   # each segment's memory's own tau (inf: none)
    # (size, 7) odometry x y z qx qy qz qw of each snapshot (NaN rows: unknown), or None; an array, so not compared
    poses: object = field(default=None, compare=False)
    experiences: List[MemoryRange] = field(default_factory=list)   # other experiences loaded (number k at k - 1)
    experience_segments: List[int] = field(default_factory=list)   # the plan's segment of each
    experience_taus: List[float] = field(default_factory=list)     # each one's memory's own tau (inf: none)


@dataclass
class LoadReply:
    """The LoadMemory answer."""
    success: bool
    message: str
    size: int
    place_indexes: List[int]
    stamp: object


def layout_msg(layout):
    """:class:`AlignerLayout` -> rosstuhl_nav/MemoryLayout (a None stamp stays zero)."""
    from rosstuhl_nav.msg import MemoryLayout, MemorySegment
    msg = MemoryLayout(size=layout.size, places=list(layout.places), place_indexes=list(layout.place_indexes),
                       segment_starts=list(layout.segment_starts), segment_reverse=list(layout.segment_reverse),
                       travel=list(layout.travel), segments=[MemorySegment(r.memory, ns_to_time(r.start),
                                                                           ns_to_time(r.end), r.reverse)
                                                             for r in layout.ranges],
                       segment_taus=[float(t) for t in layout.segment_taus],
                       experiences=[MemorySegment(r.memory, ns_to_time(r.start), ns_to_time(r.end), r.reverse)
                                    for r in layout.experiences],
                       experience_segments=[int(i) for i in layout.experience_segments],
                       experience_taus=[float(t) for t in layout.experience_taus])
    if layout.poses is not None:
        from geometry_msgs.msg import Point, Pose, Quaternion
        msg.poses = [Pose(Point(*row[:3]), Quaternion(*row[3:])) for row in np.asarray(layout.poses, dtype=float)]
    if layout.stamp is not None:
        msg.header.stamp = layout.stamp
    return msg


def result_msg(header, out, stages=()):
    """The tuple of :meth:`ImageAligner.align` (and a cascade's stage results) -> rosstuhl_nav/AlignerResult."""
    from rosstuhl_nav.msg import AlignerResult
    from .aligner_cascade import stage_fields
    idx, headings, idfs, stamps, reverse, offsets, experiences = out
    names, taus, stage_idfs, stage_headings = stage_fields(stages)
    return AlignerResult(header=header, headings=headings.tolist(), idfs=idfs.tolist(),
                         stamps=[ns_to_time(s) for s in stamps], indexes=idx.tolist(),
                         reverse=reverse.tolist(), offsets=offsets.tolist(), stage_names=names, stage_taus=taus,
                         stage_idfs=stage_idfs, stage_headings=stage_headings,
                         experiences=np.asarray(experiences, dtype=np.int64).tolist())


class InfoCache:
    """The latest OmniCameraInfo messages by stamp (they share the images' stamps).

    :meth:`get` answers the info of an image's stamp, else the newest one
    heard, else None; at most ``size`` are kept (the oldest heard goes first).
    """

    def __init__(self, size=50):
        self.size = int(size)
        self._lock = threading.Lock()
        self._infos = {}   # stamp ns -> info, in the order heard

    def put(self, stamp, info):
        with self._lock:
            self._infos[stamp] = info
            while len(self._infos) > self.size:
                self._infos.pop(next(iter(self._infos)))

    def get(self, stamp):
        with self._lock:
            infos = self._infos
            return infos.get(stamp) or (infos[next(reversed(infos))] if infos else None)


def aligner_pack_store(storage, pipeline, preprocess, cascade=None, pictures=None):
    """The :class:`rosstuhl_nav.packed_memory.PackStore` of an aligner configuration.

    Its layers: the navigation pipeline (``pipeline``, the list that
    ``preprocess`` runs), each deeper stage of ``cascade``
    (:class:`rosstuhl_nav.aligner_cascade.AlignerCascade` or None), the
    pictures of ``pictures`` (:class:`rosstuhl_nav.aligner_pictures.SnapshotPictures`
    or None); the key names all of them, so ``memory pack`` makes the pack
    that the node configured alike reads.
    """
    producers, spec = [("navigation", preprocess)], [{"navigation": pipeline}]
    if cascade is not None:
        for stage, prep in zip(cascade.deeper, cascade.preprocessors):
            producers.append((f"stage {stage['name']}", prep))
            spec.append({"stage": stage["pipeline"]})
    if pictures is not None:
        producers.append(("picture", pictures.make))
        spec.append({"picture_width": pictures.width})
    return PackStore(storage, spec, producers, lambda path: read_snapshots(path, odom_topic=st.ODOM_TOPIC))


class ImageAlignerRunner:
    """The image_aligner node without ROS: load/unload and window services, camera infos, views.

    Parameters
    ----------
    core : ImageAligner
    storage : rosstuhl_nav.storage.Storage
    preprocess : callable, the pipeline (as for :func:`load_synthetic_memory`)
    publish_result : callable (header, tuple of :meth:`ImageAligner.align`) -> None
    publish_layout : callable (AlignerLayout) -> None
    clock : callable () -> stamp
        The stamp of a load (ROS time in the node); passed through, never compared.
    available : callable () -> bytes or None
        RAM a load may take (:func:`available_memory`).
    log : callable (level, text) -> None, level "info", "notice" or "warn"
        "notice": a warning said once per load; "warn" lines come per view
        (the node throttles them).
    max_snapshots : int
        0: no limit on the number (RAM decides, ``available``).
    release : callable () -> None
        Called after an unload (:func:`release_memory`).
    cascade : rosstuhl_nav.aligner_cascade.AlignerCascade or None
        A runtime cascade: its deeper stages' snapshots are made in the same
        pass over the bags, and each view is compared in them too
        (``publish_result`` then gets the stage results as a third argument).
    pictures : rosstuhl_nav.aligner_pictures.SnapshotPictures or None
        Made in the same pass: each snapshot as a picture for the front ends
        (:meth:`picture`); None: no pictures.
    memory_taus : callable (list of memory names) -> (taus, notes) or None
        Each memory's own tau (:func:`rosstuhl_nav.memory_tau.memory_taus`
        with this storage, pipeline and IDF), put in the layout per segment;
        the notes are logged.  None: the layout carries no taus.
    pack_pipeline : list or None
        The definition of ``preprocess`` (the navigation pipeline's list):
        loads then read each memory's pack (:mod:`rosstuhl_nav.packed_memory`:
        the preprocessed snapshots, the deeper stages' and the pictures, bit
        for bit what the bag gives), making it from the bag on the first
        load.  None: every load reads the bags.
    pipeline : list or None
        The definition of ``preprocess`` where packs are off (default: ``pack_pipeline``).
    knowledge_transfer : bool
        Snapshots of another camera than the live one (its newest
        OmniCameraInfo at the load) are compared over the elevations both
        see (:mod:`rosstuhl_nav.camera_transfer`, 4.5.2); needs the pipeline's
        definition.  False: every load uses the pipeline as it is.

    Each service call may come in its own thread: an unload (or a newer
    load) arriving while a load is in progress makes that load give up at
    its next snapshot (:class:`LoadGate`).  Call :meth:`start` once before
    anything else: it publishes the empty layout.
    """

    def __init__(self, core, storage, preprocess, publish_result, publish_layout, clock,
                 log=lambda level, text: None, max_snapshots=MAX_SNAPSHOTS, release=release_memory, info_cache=50,
                 available=available_memory, cascade=None, pictures=None, memory_taus=None, pack_pipeline=None,
                 pipeline=None, knowledge_transfer=False):
        self.core, self.storage, self.preprocess, self.cascade = core, storage, preprocess, cascade
        self.pictures, self.memory_taus = pictures, memory_taus
        self.packs = None if pack_pipeline is None else aligner_pack_store(storage, pack_pipeline, preprocess,
                                                                           cascade, pictures)
        self.publish_result, self.publish_layout = publish_result, publish_layout
        self.clock, self.log, self.release = clock, log, release
        self.max_snapshots, self.available = max_snapshots, available
        self.lock = threading.Lock()    # the core: one alignment or load install at a time
        self.gate = LoadGate()
        self.infos = InfoCache(info_cache)
        spec = pack_pipeline if pipeline is None else pipeline
        self.sources = TransferSources(
            spec, preprocess, self.packs, make_preprocessor,
            None if pack_pipeline is None else lambda s, prep: aligner_pack_store(storage, s, prep, cascade, pictures),
            enabled=knowledge_transfer and spec is not None)
        self.load_cameras = None   # the cameras the loaded plan's pipeline was made for (None: unchecked)

    def start(self):
        self.publish_layout(AlignerLayout())

    def load(self, ranges, places, experiences=()):
        """LoadMemory: ``ranges`` (:class:`MemoryRange`), ``places``; empty ranges unload. Returns LoadReply.

        ``experiences``: (segment index, :class:`MemoryRange`) of other teachings of the
        segments (the planner's); each is loaded beside the plan (:meth:`_load_experiences`).
        """
        stamp = self.clock()
        if not ranges:
            self.gate.abort("aborted by unload")
            with self.lock:
                self.core.unload()
                self.core.preprocess, self.load_cameras = self.preprocess, None
                if self.cascade is not None:
                    self.cascade.unload()
                if self.pictures is not None:
                    self.pictures.unload(stamp)
            self.release()
            self.publish_layout(AlignerLayout(stamp))
            return LoadReply(True, "unloaded", 0, [], stamp)
        token = self.gate.begin()
        try:
            memory, deeper, pictures, how, loaded, src = self._read_all(ranges, list(places), experiences, token)
        except LoadAborted as exc:
            self.log("info", f"load {exc}")
            return LoadReply(False, str(exc), 0, [], stamp)
        except PlanLoadError as exc:
            return LoadReply(False, str(exc), 0, [], stamp)
        except TransferError as exc:
            return LoadReply(False, f"knowledge transfer: {exc}", 0, [], stamp)
        except Exception as exc:  # a pipeline failing on a snapshot: say so, keep running
            return LoadReply(False, f"preprocessing the snapshots failed: {type(exc).__name__}: {exc}", 0, [], stamp)
        with self.lock:
            if not self.gate.current(token):   # an unload came between the last snapshot and here
                return LoadReply(False, self.gate.cancelled(token)() or "aborted", 0, [], stamp)
            if self.cascade is not None:
                try:
                    self.cascade.install(deeper, memory.size)
                except NavError as exc:
                    return LoadReply(False, f"runtime cascade: {exc}", 0, [], stamp)
            self.core.load(memory, [e for e, _ in loaded])
            self.core.preprocess, self.load_cameras = src.preprocess, src.cameras
            if self.pictures is not None:
                self.pictures.install(pictures, memory.reverse, stamp)
        self.publish_layout(AlignerLayout(stamp, memory.size, memory.places, memory.place_indexes,
                                          memory.segment_starts, [bool(r.reverse) for r in ranges],
                                          list(memory.travel()), list(ranges), self._segment_taus(ranges),
                                          memory.poses, [r for _, r in loaded], [e.segment for e, _ in loaded],
                                          self._segment_taus([r for _, r in loaded]) if loaded else []))
        also = f" and {len(loaded)} other experiences of them" if loaded else ""
        self.log("info", f"loaded {memory.size} snapshots from {len(ranges)} segments{also}{how}")
        if src.common is not None:
            self.log("info", transfer_note(src))
        return LoadReply(True, "", memory.size, memory.place_indexes, stamp)

    def _read_all(self, ranges, places, experiences, token):
        """(memory, deeper, pictures, how, experiences loaded, source) of one load, and the source it used.

        Read with the configured pipeline first; where a snapshot turns out
        to be of another camera than the live one (knowledge transfer on),
        read again with the pipeline equalized for every camera met so far
        (:class:`rosstuhl_nav.camera_transfer.TransferSources`).
        """
        src = self.sources.first(self.infos.get(None))
        for _ in range(MAX_CAMERAS):
            try:
                memory, deeper, pictures, how = self._read_plan(ranges, places, token, src)
                return memory, deeper, pictures, how, self._load_experiences(memory, ranges, experiences, token,
                                                                             src), src
            except CameraDiffers as exc:
                src = self.sources.for_cameras(exc.cameras)
        raise PlanLoadError(f"the plan's snapshots come from more than {MAX_CAMERAS - 1} cameras")

    def _read_plan(self, ranges, places, token, src):
        """(memory, the deeper stages' snapshots, the pictures, how) of one load: from packs where on, else the bags.

        ``src``: the :class:`rosstuhl_nav.camera_transfer.LoadSource` (pipeline, packs) to read with.
        A plan whose snapshots cannot be packed (a layer of snapshots of
        different sizes) is read from the bags, with a notice.
        """
        if src.packs is not None:
            notes = []
            try:
                return self._read_packed(ranges, places, token, notes, src)
            except PackError as exc:
                notes.append(f"{exc}; loading from the bags")
            finally:
                for line in notes:
                    self.log("notice", line)
        return self._read_bags(ranges, places, token, src) + ("",)

    def _read_bags(self, ranges, places, token, src):
        """(memory, deeper, pictures) of a load from the bags."""
        # One pass over the bags: every deeper cascade stage and the pictures see each snapshot as it is decoded.
        preprocess, deeper, pictures = src.checked(src.preprocess), None, None
        if self.cascade is not None:
            preprocess, deeper = self.cascade.collecting(preprocess)
        if self.pictures is not None:
            preprocess, pictures = self.pictures.collecting(preprocess)

        def beside():   # bytes per snapshot kept besides stage 0's, from the first snapshot's
            return sum(int(out[0].nbytes) for out in (deeper or []) + [pictures or []] if out)
        memory = load_synthetic_memory(self.storage, ranges, places, preprocess, cancelled=self.gate.cancelled(token),
                                       max_snapshots=self.max_snapshots, available=self.available,
                                       extra_bytes=beside)
        return memory, deeper, pictures

    def _read_packed(self, ranges, places, token, notes, src, beside=True):
        """(memory, deeper, pictures, how) of a load from the memories' packs (each made from its bag if need be).

        ``beside`` False: the plain pipeline's layer only (an experience's load; deeper and pictures None).
        """
        packs, collected, counts = {}, [], {"read": 0, "built": 0}
        cancelled = self.gate.cancelled(token)

        def check():
            why = cancelled()
            if why:
                raise LoadAborted(why)

        def reader(name, path):
            packs[name], how = src.packs.get(name, check, notes)
            counts[how] += 1
            return packs[name].records(name)

        def from_pack(ref, info):
            src.check(info)
            layers = packs[ref[0]].snapshot(ref[1])
            if beside:
                collected.append([np.array(a) for a in layers[1:]])   # copies: the memory's layers go after the load
            return layers[0]
        memory = load_synthetic_memory(self.storage, ranges, places, from_pack, cancelled=cancelled,
                                       max_snapshots=self.max_snapshots, available=self.available,
                                       extra_bytes=lambda: sum(int(a.nbytes) for a in collected[0]) if collected else 0,
                                       reader=reader, decode=lambda ref: ref)
        how = f" ({counts['read']} memories read from packs, {counts['built']} packed now)"
        if not beside:
            return memory, None, None, how
        stages = len(self.cascade.deeper) if self.cascade is not None else 0
        deeper = [[c[i] for c in collected] for i in range(stages)] if self.cascade is not None else None
        pictures = [c[stages] for c in collected] if self.pictures is not None else None
        return memory, deeper, pictures, how

    def _load_experiences(self, memory, ranges, experiences, token, src):
        """(Experience, MemoryRange) of each experience that loads, numbered from 1 in the request's order.

        Each is one segment of its own memory, preprocessed by the plain pipeline
        (a runtime cascade's deeper stages and the pictures are the plan's only).
        One that is travelled the other way round from its segment, or whose bag
        is missing or broken, is left out with a notice: the plan's own memory
        still drives.  An unload or newer load aborts (LoadAborted); a segment
        index outside the plan is a PlanLoadError.
        """
        out, travel = [], memory.travel()
        for k, (segment, rng) in enumerate(experiences):
            if not 0 <= int(segment) < len(ranges):
                raise PlanLoadError(f"experience {k + 1} ({rng.memory!r}) of segment {segment}: "
                                    f"the plan has {len(ranges)} segments")
            if bool(rng.reverse) != bool(ranges[segment].reverse):
                self.log("notice", f"experience {rng.memory!r} of segment {segment} left out: travelled the "
                                   "other way round from the segment (its views face the other way)")
                continue
            try:
                own = self._read_experience(rng, token, src)
            except LoadAborted:
                raise
            except PlanLoadError as exc:
                self.log("notice", f"experience {rng.memory!r} of segment {segment} left out: {exc}")
                continue
            lo, hi, mapping = experience_mapping(travel, memory.segment_starts, memory.size, int(segment),
                                                 own.travel(), own.size)
            out.append((Experience(len(out) + 1, rng.memory, int(segment), own, lo, hi, mapping), rng))
        return out

    def _read_experience(self, rng, token, src):
        """One experience's segment as a memory of its own: from its memory's pack where packs are on
        (the plain pipeline's layer, bit for bit the bag's), else, or where it cannot be packed, from the bag."""
        if src.packs is not None:
            notes = []
            try:
                return self._read_packed([rng], [], token, notes, src, beside=False)[0]
            except PackError as exc:
                notes.append(f"{exc}; loading experience {rng.memory!r} from its bag")
            finally:
                for line in notes:
                    self.log("notice", line)
        return load_synthetic_memory(self.storage, [rng], [], src.checked(src.preprocess),
                                     cancelled=self.gate.cancelled(token),
                                     max_snapshots=self.max_snapshots, available=self.available)

    def _segment_taus(self, ranges):
        """Each range's memory's own tau (empty without ``memory_taus``); says which tau or why none."""
        if self.memory_taus is None:
            return []
        taus, notes = self.memory_taus([r.memory for r in ranges])
        for line in notes:
            self.log("info" if " from " in line else "notice", f"tau of memory {line}")
        return [float(t) for t in taus]

    def picture(self, index):
        """AlignerPicture: (success, message, layout stamp, reverse, (h, w) uint8 picture or None)."""
        if self.pictures is None:
            return False, "pictures are off (~pictures false)", None, False, None
        try:
            image, reverse, stamp = self.pictures.get(int(index))
        except IndexError as exc:
            return False, str(exc), self.pictures.stamp, False, None
        return True, "", stamp, reverse, image

    def window(self, start, end):
        """AlignerWindow: (success, message, start, end) of the window set."""
        with self.lock:
            if self.core.memory is None:
                return False, "no memory loaded", 0, 0
            start, end = self.core.set_window(start, end)
        return True, "", start, end

    def on_info(self, stamp, info):
        """An OmniCameraInfo heard with header stamp ``stamp`` [ns]."""
        self.infos.put(stamp, info)

    def on_image(self, msg):
        """A sensor_msgs/Image: align it (with the camera info of its stamp) and publish the result."""
        info = self.infos.get(msg.header.stamp.to_nsec())
        cameras = self.load_cameras
        if cameras is not None and info is not None and camera_view(info) not in cameras:
            self.log("warn", f"the camera ({camera_view(info)}) is not the one the plan was loaded for: "
                             "start the goal again to load it for this camera")
        try:
            image = from_image_msg(msg)
        except ValueError as exc:
            self.log("warn", f"dropped an image: {exc}")
            return
        with self.lock:
            try:
                out = self.core.align(image, info)
                stages = self.cascade.compare(image, info, out[0]) if out is not None and self.cascade else None
            except Exception as exc:
                self.log("warn", f"alignment failed: {type(exc).__name__}: {exc}")
                return
        if out is not None:
            if stages is None:
                self.publish_result(msg.header, out)
            else:
                self.publish_result(msg.header, out, stages)
