"""Stamps: integer nanoseconds, a message's stamp, and the nearest stamp.

The cores keep times as integer nanoseconds (exact, ROS-free); these are
the conversions to and from what rosbag and rospy hand over, and the one
"nearest stamp" rule every lookup uses.
"""
import struct

import genpy
import numpy as np


def ns_to_time(ns):
    """Nanoseconds -> genpy.Time (what rosbag and rospy take)."""
    ns = int(ns)
    return genpy.Time(ns // 10**9, ns % 10**9)


def stamp_ns(msg, t):
    """Header stamp of a message in nanoseconds, or the bag time ``t`` if it has none (or zero)."""
    header = getattr(msg, "header", None)
    if header is not None and (header.stamp.secs or header.stamp.nsecs):
        return header.stamp.to_nsec()
    return t.to_nsec()


def raw_stamp_ns(raw, t):
    """:func:`stamp_ns` of a message read with ``raw=True``, without deserializing it.

    A std_msgs/Header is serialized first (uint32 seq, uint32 secs, uint32
    nsecs), so the stamp of a 1 MB image costs 8 bytes of parsing.
    """
    _, data, _, _, pytype = raw
    if getattr(pytype, "_has_header", False) and len(data) >= 12:
        secs, nsecs = struct.unpack_from("<II", data, 4)
        if secs or nsecs:
            return secs * 10**9 + nsecs
    return t.to_nsec()


def nearest_indexes(stamps, targets):
    """For each target the index of the nearest stamp, ties to the earlier one.

    Parameters
    ----------
    stamps : (N,) sorted array, N >= 1 (ns, or any unit: integers stay exact)
    targets : (K,) array, the same unit

    Returns
    -------
    (K,) int array of indexes into ``stamps``; a target before the first
    (after the last) stamp gets 0 (N - 1).
    """
    stamps = np.asarray(stamps)
    targets = np.asarray(targets)
    if len(stamps) == 0:
        raise ValueError("no stamps to pick the nearest from")
    i = np.searchsorted(stamps, targets)
    right = np.minimum(i, len(stamps) - 1)
    left = np.maximum(i - 1, 0)
    pick_left = (i >= 1) & ((i >= len(stamps)) | (targets - stamps[left] <= stamps[right] - targets))
    return np.where(pick_left, left, right).astype(int)


def nearest_index(stamps, t):
    """:func:`nearest_indexes` of one target ``t``: an int."""
    return int(nearest_indexes(stamps, [t])[0])
