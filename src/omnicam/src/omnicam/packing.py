"""Snapshots stored in as few bits as their values need, restored bit for bit.

A stack of preprocessed snapshots, (N, H, W), is encoded per snapshot into
a fixed number of bytes and decoded back to the very same array (same
dtype, same bits), so every IDF of a decoded snapshot is the IDF of the
original, bit for bit.

Encodings (:class:`Codec`)
--------------------------
``"planes"``  whole numbers ``0 .. 2^b - 1`` (LBP labels as uint8 / uint16,
              PCHL's float32 counts) as ``b`` bit planes: plane ``p`` holds
              bit ``p`` of every pixel, pixel ``k`` (row-major) at byte
              ``k // 8``, bit ``k % 8`` (least significant first); the planes
              follow one another, each ``ceil(H W / 8)`` bytes.  ``b`` is the
              bit length of the stack's largest value (at least 1): LBP with
              P = 7 (labels 0 .. 127) takes 7 bits a pixel, uniform rotation-
              invariant LBP with P = 8 (10 labels) 4, a PCHL count of at most
              126 7 bits of its float32's 32.  These are the planes the
              bit-plane PLD compares (two labels differ iff a plane differs).
``"table"``   the same planes holding each pixel's index into a table of the
              values that occur (sorted, at most 2^16), where that takes
              fewer planes: u2 LBP with P = 8 labels 0 .. 256 but uses 59 of
              them, 6 planes instead of 9.  (PLD compares labels for
              equality only, and the table restores the values themselves.)
``"raw"``     the array's own bytes (grey levels, float features, anything
              whose planes would not be smaller).

:func:`choose` picks the encoding of a stack; :meth:`Codec.encode` and
:meth:`Codec.decode` work on whole stacks at once (NumPy, no Python loop
over snapshots).  A codec is described by a plain dict
(:meth:`Codec.to_dict`, :meth:`Codec.from_dict`), which is what a file
stores beside the payloads.
"""
from dataclasses import dataclass
from typing import Tuple

import numpy as np

from omnicam.errors import OmnicamError

__all__ = ["Codec", "CodecError", "choose", "ENCODINGS", "DTYPES"]

ENCODINGS = ("planes", "table", "raw")
#: dtypes a codec restores (the outputs of omnicam's pipelines)
DTYPES = ("uint8", "uint16", "int16", "int32", "float32", "float64")
MAX_PLANES = 16


class CodecError(OmnicamError, ValueError):
    """A codec description or payload that does not fit (the message says what)."""


@dataclass(frozen=True)
class Codec:
    """How one snapshot of shape ``shape`` and dtype ``dtype`` is stored: ``bytes_per_snapshot`` bytes."""
    encoding: str
    dtype: str
    shape: Tuple[int, int]
    bits: int = 0            # planes ("planes", "table"); 0 for "raw"
    table: Tuple[int, ...] = ()   # "table": the values, sorted; pixel value = table[index in the planes]

    def __post_init__(self):
        if self.encoding not in ENCODINGS:
            raise CodecError(f"unknown encoding {self.encoding!r} (known: {', '.join(ENCODINGS)})")
        if self.dtype not in DTYPES:
            raise CodecError(f"unsupported dtype {self.dtype!r} (known: {', '.join(DTYPES)})")
        if len(self.shape) != 2 or not all(isinstance(s, int) and 0 < s <= 1 << 16 for s in self.shape):
            raise CodecError(f"shape must be two sizes in 1 .. 65536, got {self.shape!r}")
        if self.encoding != "raw" and not 1 <= self.bits <= MAX_PLANES:
            raise CodecError(f"{self.encoding}: bits must be in 1 .. {MAX_PLANES}, got {self.bits!r}")
        if self.encoding == "raw" and self.bits != 0:
            raise CodecError(f"raw: bits must be 0, got {self.bits!r}")
        if self.encoding == "table":
            t = self.table
            if not 1 <= len(t) <= 2 ** self.bits or any(type(v) is not int or not 0 <= v < 2 ** MAX_PLANES for v in t) \
                    or any(b <= a for a, b in zip(t, t[1:])):
                raise CodecError(f"table: must be 1 .. {2 ** self.bits} increasing whole numbers below "
                                 f"{2 ** MAX_PLANES}, got {len(t)} values")
        elif self.table:
            raise CodecError(f"{self.encoding}: takes no table")

    @property
    def pixels(self):
        return self.shape[0] * self.shape[1]

    @property
    def plane_bytes(self):
        return (self.pixels + 7) // 8

    @property
    def bytes_per_snapshot(self):
        """Stored bytes of one snapshot."""
        if self.encoding == "raw":
            return self.pixels * np.dtype(self.dtype).itemsize
        return self.bits * self.plane_bytes

    @property
    def array_bytes(self):
        """Bytes of one decoded snapshot (what the pipeline made)."""
        return self.pixels * np.dtype(self.dtype).itemsize

    def to_dict(self):
        d = {"encoding": self.encoding, "dtype": self.dtype, "shape": list(self.shape), "bits": self.bits}
        if self.encoding == "table":
            d["table"] = list(self.table)
        return d

    @classmethod
    def from_dict(cls, d):
        """The codec of :meth:`to_dict`'s dict; CodecError for anything else."""
        keys = {"encoding", "dtype", "shape", "bits"}
        if not isinstance(d, dict) or set(d) - {"table"} != keys:
            raise CodecError(f"a codec is a mapping of encoding, dtype, shape, bits (and table), got {str(d)[:200]}")
        table = d.get("table", [])
        if not isinstance(table, list):
            raise CodecError("table must be a list of whole numbers")
        shape = d["shape"]
        if not isinstance(shape, list) or len(shape) != 2 or any(type(s) is not int for s in shape):
            raise CodecError(f"shape must be two integers, got {shape!r}")
        if type(d["bits"]) is not int or not isinstance(d["encoding"], str) or not isinstance(d["dtype"], str):
            raise CodecError(f"bad codec fields: {d!r}")
        return cls(d["encoding"], d["dtype"], tuple(shape), d["bits"], tuple(table))

    def encode(self, stack):
        """(N, bytes_per_snapshot) uint8 of an (N, H, W) stack of this codec's dtype and shape.

        Raises CodecError when the stack does not fit (another shape or
        dtype, or a value the planes cannot hold exactly).
        """
        a = np.asarray(stack)
        if a.ndim != 3 or a.shape[1:] != self.shape or a.dtype != np.dtype(self.dtype):
            raise CodecError(f"expected an (N, {self.shape[0]}, {self.shape[1]}) {self.dtype} stack, "
                             f"got {a.shape} {a.dtype}")
        n = a.shape[0]
        if self.encoding == "raw":
            return np.ascontiguousarray(a).view(np.uint8).reshape(n, self.bytes_per_snapshot)
        values = a.reshape(n, self.pixels)
        if self.encoding == "table":
            table = np.asarray(self.table, dtype=np.float64)
            values = np.searchsorted(table, values.astype(np.float64))
            if not _whole(a, MAX_PLANES) or np.any(table[np.minimum(values, len(table) - 1)] != a.reshape(n, -1)):
                raise CodecError("values that are not in the table")
        elif not _whole(a, self.bits):
            raise CodecError(f"values outside the whole numbers 0 .. {2 ** self.bits - 1} of {self.bits} planes")
        values = values.astype(np.uint32)
        out = np.empty((n, self.bits, self.plane_bytes), np.uint8)
        for p in range(self.bits):
            out[:, p] = np.packbits(((values >> p) & 1).astype(np.uint8), axis=1, bitorder="little")
        return out.reshape(n, self.bytes_per_snapshot)

    def decode(self, payload):
        """The (N, H, W) stack of an (N, bytes_per_snapshot) uint8 payload: the encoded stack, bit for bit."""
        p = np.asarray(payload)
        if p.ndim != 2 or p.shape[1] != self.bytes_per_snapshot or p.dtype != np.uint8:
            raise CodecError(f"expected (N, {self.bytes_per_snapshot}) uint8 payloads, got {p.shape} {p.dtype}")
        n = p.shape[0]
        if self.encoding == "raw":
            return np.ascontiguousarray(p).view(np.dtype(self.dtype)).reshape((n,) + self.shape).copy()
        planes = p.reshape(n, self.bits, self.plane_bytes)
        values = np.zeros((n, self.pixels), np.uint16 if self.bits > 8 else np.uint8)
        for b in range(self.bits):
            bit = np.unpackbits(planes[:, b], axis=1, count=self.pixels, bitorder="little")
            values |= bit.astype(values.dtype) << b
        if self.encoding == "table":
            if values.size and int(values.max()) >= len(self.table):
                raise CodecError(f"a table index {int(values.max())} beyond the table's {len(self.table)} values")
            values = np.asarray(self.table, dtype=np.uint16)[values]
        return values.astype(np.dtype(self.dtype)).reshape((n,) + self.shape)


def _whole(a, bits):
    """True when every value of `a` is a whole number in 0 .. 2^bits - 1 that its dtype gives back exactly.

    Floats must also not be -0.0 (it would come back as +0.0: equal, but
    not the same bits).
    """
    if a.size == 0:
        return True
    if a.dtype.kind == "f":
        if not np.all(np.isfinite(a)) or np.any(np.signbit(a)) or not np.array_equal(a, np.floor(a)):
            return False
    elif a.dtype.kind not in "ui":
        return False
    return bool(a.min() >= 0 and a.max() < 2 ** bits)


def choose(stack):
    """The smallest :class:`Codec` that restores the (N, H, W) ``stack`` bit for bit.

    Bit planes where the values are whole numbers ``0 .. 2^16 - 1`` and the
    planes take fewer bytes than the array (of table indexes where that
    takes fewer planes than the values); the raw bytes otherwise.
    """
    a = np.asarray(stack)
    if a.ndim != 3 or 0 in a.shape:
        raise CodecError(f"expected a non-empty (N, H, W) stack, got shape {a.shape}")
    if a.dtype.name not in DTYPES:
        raise CodecError(f"unsupported dtype {a.dtype} (known: {', '.join(DTYPES)})")
    shape = (int(a.shape[1]), int(a.shape[2]))
    raw = Codec("raw", a.dtype.name, shape)
    if not _whole(a, MAX_PLANES):
        return raw
    bits = max(1, int(a.max()).bit_length())
    planes = Codec("planes", a.dtype.name, shape, bits)
    # The values that occur: a histogram, linear in the pixels (np.unique sorts them all).
    used = np.flatnonzero(np.bincount((a if a.dtype.kind == "u" else a.astype(np.int64)).ravel(),
                                      minlength=1 << bits))
    table_bits = max(1, int(len(used) - 1).bit_length())
    if table_bits < bits:
        planes = Codec("table", a.dtype.name, shape, table_bits, tuple(int(v) for v in used))
    return planes if planes.bytes_per_snapshot < raw.bytes_per_snapshot else raw
