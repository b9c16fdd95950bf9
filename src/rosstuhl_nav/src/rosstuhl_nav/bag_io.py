"""Opening, repairing and reading bags with clear errors (dissertation 3.2.1).

A recorder that is killed leaves ``<name>.bag.active`` files without the
index rosbag writes on close; :func:`recover_active_bag` rebuilds it with
rosbag's own reindex API (what ``rosbag reindex`` does), keeping every
chunk that reached the disk.
"""
import os
import shutil
import struct

import rosbag

from . import storage as st
from .errors import NavError


class BagError(NavError):
    """A bag that cannot be read; ``str()`` names the file and the reason."""

    def __init__(self, path, reason):
        super().__init__(f"{path}: {reason}")
        self.path = path
        self.reason = reason


#: What rosbag and the struct/zlib/lz4 layers raise on broken files.
_READ_ERRORS = (rosbag.ROSBagException, rosbag.ROSBagFormatException, struct.error,
                ValueError, KeyError, IndexError, EOFError, OSError, RuntimeError)


def open_bag(path):
    """Open a finished bag for reading; raise :class:`BagError` if it is unreadable."""
    if os.path.exists(path) and not os.path.isfile(path):     # a FIFO would block the open, a device never end
        raise BagError(path, "not a regular file")
    try:
        return rosbag.Bag(path, "r")
    except rosbag.ROSBagUnindexedException:
        raise BagError(path, "unindexed (the writer did not close it): run the recorder's recovery "
                             "or `rosbag reindex`") from None
    except _READ_ERRORS as exc:
        raise BagError(path, f"unreadable ({type(exc).__name__}: {exc})") from None
    except Exception as exc:  # lz4/bz2 decompressors raise their own types
        raise BagError(path, f"unreadable ({type(exc).__name__}: {exc})") from None


def read_all(path, topics=None, raw=False):
    """All messages of a bag as a list of (topic, msg, t); raise :class:`BagError` on any damage.

    Reading everything before using any of it means a bag corrupt in its
    middle is rejected as a whole instead of being half used.
    """
    bag = open_bag(path)
    try:
        return list(bag.read_messages(topics=topics, raw=raw))
    except Exception as exc:
        raise BagError(path, f"corrupt data ({type(exc).__name__}: {exc})") from None
    finally:
        bag.close()


#: Room kept free beyond a bag's own size before it is repaired on a copy [bytes].
REPAIR_RESERVE = 1 << 20


def recover_active_bag(active_path):
    """Turn a ``.bag.active`` left by a killed writer into a readable ``.bag``.

    Returns the path of the recovered bag, or None when the file was empty
    (a session reserved but nothing written yet; it is removed).  Raises
    :class:`BagError` when reindexing fails.

    Where the file system has room for a copy, the copy is repaired and the
    ``.active`` file is left untouched on failure.  Where it has not (a disk
    that was full, a little space freed since), the file is repaired in
    place: reindexing only appends the index behind the data that reached the
    disk (and drops a chunk cut off in the middle), so it needs no more room
    than the index itself; a copy would fill the freed space and fail.
    """
    if not active_path.endswith(st.ACTIVE_SUFFIX):
        raise ValueError(f"{active_path} is not a {st.ACTIVE_SUFFIX} file")
    size = os.path.getsize(active_path)
    if size == 0:
        os.remove(active_path)
        return None
    final = active_path[: -len(st.ACTIVE_SUFFIX)] + st.BAG_SUFFIX
    in_place = shutil.disk_usage(os.path.dirname(active_path) or ".").free < size + REPAIR_RESERVE
    work = active_path if in_place else active_path[: -len(st.ACTIVE_SUFFIX)] + ".bag.repairing"
    try:
        if not in_place:
            shutil.copyfile(active_path, work)
        _reindex(work)
        open_bag(work).close()
    except Exception as exc:
        if not in_place and os.path.exists(work):
            os.remove(work)
        if isinstance(exc, BagError):
            raise
        raise BagError(active_path, f"reindex failed ({type(exc).__name__}: {exc})") from None
    os.replace(work, final)
    if not in_place:
        os.remove(active_path)
    return final


def _reindex(path):
    try:
        bag = rosbag.Bag(path, "r")  # closed properly after all (killed after close)
        bag.close()
    except rosbag.ROSBagUnindexedException:
        bag = rosbag.Bag(path, "a", allow_unindexed=True)
        try:
            for _ in bag.reindex():
                pass
        finally:
            bag.close()


def recover_storage(storage):
    """Recover every ``.bag.active`` in raw/ and places/.

    Returns
    -------
    recovered : list of str
        Paths of the bags made readable again.
    problems : list of str
        One line per file that could not be recovered (left in place).
    """
    recovered, problems = [], []
    for kind in (st.RAW, st.PLACES):
        folder = storage.folder(kind)
        if not os.path.isdir(folder):
            continue
        for name in sorted(os.listdir(folder)):
            if not name.endswith(st.ACTIVE_SUFFIX):
                continue
            try:
                path = recover_active_bag(os.path.join(folder, name))
            except BagError as exc:
                problems.append(str(exc))
            else:
                if path:
                    recovered.append(path)
    return recovered, problems
