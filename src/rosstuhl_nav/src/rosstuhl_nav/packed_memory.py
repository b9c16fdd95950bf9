"""Packed memories: a snapshots bag's preprocessed snapshots stored once, loaded in milliseconds.

A snapshots bag holds every snapshot as the camera gave it (a 640 x 640
image is 400 - 1200 kB); loading a plan from it decodes each one and runs
the navigation pipeline on it (unwrap, resize, LBP), a few milliseconds per
snapshot.  The image aligner instead keeps, beside each bag, what its load
makes of it::

    <root>/snapshots/<session>.<key>.pack

``key`` names what the file holds (:func:`pack_key`: the navigation
pipeline, the runtime cascade's deeper pipelines, the picture width and
:data:`PRODUCER_REVISION`), so each aligner configuration has its own
file and a changed one never reads another's.  The file holds, for every
snapshot of the bag in stamp order, its stamp, odometry pose and one
payload per layer (the navigation pipeline's output, each deeper stage's,
the picture), each encoded with :mod:`omnicam.packing` (LBP labels and
PCHL counts as bit planes of as many bits as their values need, the rest
as raw bytes) and restored bit for bit, so the loaded snapshots and every
IDF are the ones a load from the bag gives.

File format, version 1::

    ROSSTUHL-PACK\\n
    {JSON header}\\n            version, key, spec, count, record_bytes, layers (name, codec), bag (size, mtime_ns),
                              cameras (the distinct OmniCameraInfo fields), camera_of (each snapshot's; -1: none)
    count records of record_bytes each:
        stamp int64 [ns] | pose 7 x float64 (x y z [m], qx qy qz qw; NaN: no odometry)
        | the layers' payloads, in header order | CRC-32 of everything before it in the record
    (all little-endian)

A pack is *fresh* when its key and version are this code's and its
recorded bag size and modification time are the bag's now; anything else
(another version, a changed bag, a damaged header or record) is rebuilt
from the bag, which stays the memory's record: a pack is a derived file
that may be deleted at will.  :func:`read_pack` says what is wrong in one
line naming the file (and the snapshot, for a record whose checksum
fails).  No ROS.
"""
import copy
import hashlib
import json
import os
import tempfile
import zlib
from dataclasses import dataclass, field
from typing import List, Optional

import numpy as np

from omnicam.packing import Codec, CodecError, choose

from . import storage as st
from .camera_transfer import info_fields
from .errors import NavError
from .stamps import ns_to_time

MAGIC = b"ROSSTUHL-PACK\n"
VERSION = 1
SUFFIX = ".pack"
#: Part of every key: raise it when a pipeline element or the pictures change
#: what they make of an image, so that no pack of the old code is read.
PRODUCER_REVISION = 2     # 2: the snapshots' camera infos are packed too (knowledge transfer checks them)
MAX_HEADER_BYTES = 1 << 20
_POSE = 7


class PackError(NavError):
    """A pack that cannot be read or written; the message names the file (and the snapshot)."""


class StalePack(PackError):
    """A readable pack of another key, version or bag (rebuilt, not an error worth a warning)."""


@dataclass
class PackedMemory:
    """One memory's snapshots as its layers: ``layers[i]`` (N, ...) arrays, ``names[i]`` what each is."""
    stamps: np.ndarray                    # (N,) int64 ns
    poses: np.ndarray                     # (N, 7) float64, NaN rows: no odometry
    layers: List[np.ndarray] = field(default_factory=list)
    names: List[str] = field(default_factory=list)
    cameras: List[dict] = field(default_factory=list)   # the distinct OmniCameraInfo fields (no header)
    camera_of: Optional[np.ndarray] = None              # (N,) int: each snapshot's camera; -1 or None: none

    @property
    def size(self):
        return len(self.stamps)

    def records(self, memory):
        """The snapshots as :func:`rosstuhl_nav.image_aligner.read_snapshots` lists them, each image a reference.

        ``(stamp, (memory, k), info, pose)``: ``k`` indexes :meth:`snapshot`;
        ``info`` the snapshot's OmniCameraInfo (header stamp: the snapshot's) or None.
        """
        infos = [info_from_fields(c) for c in self.cameras]
        of = self.camera_of if self.camera_of is not None else np.full(self.size, -1)
        out = []
        for k, (s, p) in enumerate(zip(self.stamps, self.poses)):
            info = None
            if of[k] >= 0:
                info = copy.copy(infos[of[k]])
                info.header = copy.copy(info.header)
                info.header.stamp = ns_to_time(int(s))
            out.append((int(s), (memory, k), info, tuple(float(v) for v in p)))
        return out

    def snapshot(self, k):
        """Snapshot ``k``'s layers, in order."""
        return [layer[k] for layer in self.layers]


def info_from_fields(fields):
    from omnicam.msg import OmniCameraInfo
    return OmniCameraInfo(**fields)


def pack_key(spec):
    """The key of a pack holding ``spec`` (JSON-able: the layers' descriptions), 16 hex digits."""
    text = json.dumps({"revision": PRODUCER_REVISION, "spec": spec}, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def pack_path(storage, session, key):
    """``<root>/snapshots/<session>.<key>.pack``."""
    st.check_session_name(session)
    return os.path.join(storage.folder(st.SNAPSHOTS), f"{session}.{key}{SUFFIX}")


def bag_stamp(bag):
    """(size, mtime_ns) of the bag at path ``bag``: what a pack records of the bag it was made from."""
    info = os.stat(bag)
    return int(info.st_size), int(info.st_mtime_ns)


def _record_dtype(payload_bytes):
    return np.dtype([("stamp", "<i8"), ("pose", "<f8", (_POSE,)), ("payload", "u1", (payload_bytes,)),
                     ("crc", "<u4")])


def write_pack(path, memory, key, spec, bag):
    """Write ``memory`` (:class:`PackedMemory`) as the pack ``path`` of bag stamp ``bag`` (:func:`bag_stamp`).

    Written to a scratch file beside ``path`` and renamed: a reader sees the
    old pack or the new one whole.  Returns the bytes per record.  Raises
    PackError (a layer that cannot be encoded) or OSError.
    """
    n = memory.size
    codecs = []
    for name, layer in zip(memory.names, memory.layers):
        try:
            codecs.append(choose(layer))
        except CodecError as exc:
            raise PackError(f"{path}: layer {name}: {exc}") from None
    payload = sum(c.bytes_per_snapshot for c in codecs)
    rec = np.zeros(n, _record_dtype(payload))
    rec["stamp"], rec["pose"] = memory.stamps, memory.poses
    offset = 0
    for codec, layer in zip(codecs, memory.layers):
        rec["payload"][:, offset:offset + codec.bytes_per_snapshot] = codec.encode(layer)
        offset += codec.bytes_per_snapshot
    rows = rec.view(np.uint8).reshape(n, rec.dtype.itemsize)
    rec["crc"] = [zlib.crc32(row[:-4]) for row in rows]
    header = {"version": VERSION, "key": key, "spec": spec, "count": n, "record_bytes": rec.dtype.itemsize,
              "bag": {"size": bag[0], "mtime_ns": bag[1]}, "cameras": memory.cameras,
              "camera_of": [] if memory.camera_of is None else [int(c) for c in memory.camera_of],
              "layers": [{"name": name, "codec": c.to_dict()} for name, c in zip(memory.names, codecs)]}
    folder = os.path.dirname(path) or "."
    fd, scratch = tempfile.mkstemp(prefix=".pack-", dir=folder)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(MAGIC + json.dumps(header, sort_keys=True).encode() + b"\n")
            f.write(rec.tobytes())
        os.replace(scratch, path)
    except BaseException:
        if os.path.exists(scratch):
            os.remove(scratch)
        raise
    return rec.dtype.itemsize


def _header(path, data):
    """(header dict, offset of the first record) of a pack's bytes; PackError naming ``path``."""
    if not data.startswith(MAGIC):
        raise PackError(f"{path}: not a packed memory (no {MAGIC[:-1].decode()} line)")
    end = data.find(b"\n", len(MAGIC), len(MAGIC) + MAX_HEADER_BYTES)
    if end < 0:
        raise PackError(f"{path}: header line missing or over {MAX_HEADER_BYTES} bytes (truncated?)")
    try:
        header = json.loads(data[len(MAGIC):end].decode())
    except (UnicodeDecodeError, ValueError) as exc:
        raise PackError(f"{path}: header is not JSON ({exc})") from None
    if not isinstance(header, dict) or not isinstance(header.get("version"), int):
        raise PackError(f"{path}: header has no format version")
    return header, end + 1


def _codecs(path, header):
    """The layers' names and codecs of a version-1 header; PackError naming the field."""
    try:
        count, record, layers, bag = header["count"], header["record_bytes"], header["layers"], header["bag"]
        names = [str(layer["name"]) for layer in layers]
        codecs = [Codec.from_dict(layer["codec"]) for layer in layers]
        stamp = (int(bag["size"]), int(bag["mtime_ns"]))
    except (KeyError, TypeError, ValueError) as exc:   # CodecError is a ValueError
        raise PackError(f"{path}: bad header ({type(exc).__name__}: {exc})") from None
    if type(count) is not int or count < 0 or type(record) is not int:
        raise PackError(f"{path}: bad header (count {count!r}, record_bytes {record!r})")
    if record != _record_dtype(sum(c.bytes_per_snapshot for c in codecs)).itemsize:
        raise PackError(f"{path}: header's record_bytes {record} do not match its layers")
    return names, codecs, stamp


def read_pack(path, key, bag):
    """The :class:`PackedMemory` of the pack ``path``, checked against ``key`` and bag stamp ``bag``.

    Raises StalePack for a readable pack of another version, key or bag and
    PackError (one line naming the file, and the snapshot where a record's
    checksum fails) for a damaged one; OSError when it cannot be read.
    """
    import stat
    if not stat.S_ISREG(os.stat(path).st_mode):   # a FIFO would block the open, /dev/zero never end
        raise PackError(f"{path}: not a regular file")
    with open(path, "rb") as f:
        data = f.read(os.fstat(f.fileno()).st_size)
    header, offset = _header(path, data)
    if header["version"] != VERSION:
        raise StalePack(f"{path}: format version {header['version']}, this code reads {VERSION}")
    names, codecs, stamp = _codecs(path, header)
    if header.get("key") != key:
        raise StalePack(f"{path}: packed for key {header.get('key')!r}, not {key!r}")
    if stamp != tuple(bag):
        raise StalePack(f"{path}: made from another state of the bag (size, mtime {stamp}, now {tuple(bag)})")
    count, dtype = header["count"], _record_dtype(sum(c.bytes_per_snapshot for c in codecs))
    body = len(data) - offset
    if body != count * dtype.itemsize:
        raise PackError(f"{path}: {body} bytes of records, {count} snapshots of {dtype.itemsize} need "
                        f"{count * dtype.itemsize} (truncated or damaged)")
    rec = np.frombuffer(data, dtype, count, offset)
    rows = np.frombuffer(data, np.uint8, count * dtype.itemsize, offset).reshape(count, dtype.itemsize)
    for k, row in enumerate(rows):
        if zlib.crc32(row[:-4]) != int(rec["crc"][k]):
            raise PackError(f"{path}: snapshot {k} (stamp {int(rec['stamp'][k]) * 1e-9:.9f} s): checksum "
                            "mismatch, the record is damaged")
    layers, start = [], 0
    for codec in codecs:
        layers.append(codec.decode(rec["payload"][:, start:start + codec.bytes_per_snapshot]))
        start += codec.bytes_per_snapshot
    cameras, camera_of = _cameras(path, header, count)
    return PackedMemory(rec["stamp"].copy(), rec["pose"].copy(), layers, names, cameras, camera_of)


def _cameras(path, header, count):
    """(cameras, camera_of) of a header, checked; PackError naming the file."""
    cameras, of = header.get("cameras", []), header.get("camera_of", [])
    if not isinstance(cameras, list) or not all(isinstance(c, dict) for c in cameras) or \
            not isinstance(of, list) or len(of) not in (0, count) or \
            not all(type(c) is int and -1 <= c < len(cameras) for c in of):
        raise PackError(f"{path}: bad header (cameras {len(cameras) if isinstance(cameras, list) else cameras!r}, "
                        f"camera_of of {len(of) if isinstance(of, list) else of!r} for {count} snapshots)")
    try:
        for c in cameras:
            info_from_fields(c)
    except (TypeError, AttributeError) as exc:
        raise PackError(f"{path}: bad header (a camera: {exc})") from None
    return cameras, np.asarray(of, dtype=np.int64) if of else None


def build(snapshots, producers, check_cancelled=None):
    """The :class:`PackedMemory` of a bag's snapshots.

    Parameters
    ----------
    snapshots : list of (stamp ns, image msg, info msg or None, pose 7-tuple)
        :func:`rosstuhl_nav.image_aligner.read_snapshots` with ``odom_topic``.
    producers : list of (name, callable (image array, info msg) -> array)
        The layers: the navigation pipeline first.
    check_cancelled : callable () -> None, raising to give up; called before each snapshot.

    Raises PackError when a layer's snapshots differ in shape or dtype (no
    one array holds them: the load goes on from the bag).
    """
    from omnicam.image_msg import from_image_msg
    outputs = [[] for _ in producers]
    cameras, camera_of = {}, []
    for stamp, msg, info, _ in snapshots:
        if check_cancelled is not None:
            check_cancelled()
        if info is None:
            camera_of.append(-1)
        else:
            fields = info_fields(info)
            camera_of.append(cameras.setdefault(json.dumps(fields, sort_keys=True), len(cameras)))
        image = from_image_msg(msg)
        for out, (_, fn) in zip(outputs, producers):
            out.append(np.asarray(fn(image, info)))
    layers = []
    for (name, _), out in zip(producers, outputs):
        if out and any(o.shape != out[0].shape or o.dtype != out[0].dtype for o in out):
            raise PackError(f"layer {name}: snapshots of different sizes or types, not packed")
        layers.append(np.stack(out) if out else np.zeros((0, 1, 1), np.uint8))
    stamps = np.asarray([s[0] for s in snapshots], dtype=np.int64)
    poses = np.asarray([s[3] for s in snapshots], dtype=np.float64).reshape(-1, _POSE)
    return PackedMemory(stamps, poses, layers, [name for name, _ in producers],
                        [json.loads(c) for c in cameras], np.asarray(camera_of, dtype=np.int64))


class PackStore:
    """The packs of one aligner configuration in one storage root.

    Parameters
    ----------
    storage : rosstuhl_nav.storage.Storage
    spec : JSON-able description of the layers (:func:`pack_key`)
    producers : list of (name, callable (image, info) -> array), as for :func:`build`
    read_bag : callable (bag path) -> the snapshots list :func:`build` takes
    """

    def __init__(self, storage, spec, producers, read_bag):
        self.storage, self.spec, self.producers, self.read_bag = storage, spec, list(producers), read_bag
        self.key = pack_key(spec)

    def get(self, session, check_cancelled=None, notes=None):
        """The :class:`PackedMemory` of ``session``: its pack when fresh, else built from the bag and written.

        ``notes`` (a list) receives one line for a damaged pack or a pack
        that could not be written (the load goes on from what was built).
        Returns (memory, how: "read" or "built").  Raises PackError when the
        bag's snapshots cannot be packed; the bag reader's errors pass through.
        """
        bag = self.storage.bag_path(st.SNAPSHOTS, session)
        path = pack_path(self.storage, session, self.key)
        stamp = bag_stamp(bag)
        if os.path.exists(path):
            try:
                return read_pack(path, self.key, stamp), "read"
            except StalePack:
                pass
            except (PackError, OSError) as exc:
                if notes is not None:
                    notes.append(f"{exc}; rebuilding it from the bag")
        memory = build(self.read_bag(bag), self.producers, check_cancelled)
        if bag_stamp(bag) == stamp:   # not changed while it was read
            try:
                write_pack(path, memory, self.key, self.spec, stamp)
            except (PackError, OSError) as exc:
                if notes is not None:
                    notes.append(f"{path}: not written ({exc}); the next load reads the bag again")
        return memory, "built"
