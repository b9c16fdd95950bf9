"""Spatial filter raw -> snapshots: one image per ``distance`` metres of odometry travel (3.2.1).

Beyond the dissertation, an image is also kept after every ``turn``
radians of turning (odometry yaw, 15 deg by default): at 0.5 m spacing a
tight quarter turn holds only two or three snapshots, too few for the
localizer to follow the chair round it.  And the last image is kept (if
the chair moved at least ``distance / 5`` after the last kept one): a
demonstration ends where the driver stopped and marked the last place,
and a memory that ended up to 0.5 m earlier would end every repeat short
of that place.
"""
import math
import os

import numpy as np
import rosbag

from . import bag_io
from . import storage as st
from .stamps import nearest_indexes, ns_to_time, raw_stamp_ns
from rosstuhl_base.quaternion import yaw_from_quaternion


def travelled(odometry):
    """Cumulative path length along odometry positions.

    Parameters
    ----------
    odometry : (M, 2) array of x, y [m]

    Returns
    -------
    (M,) array [m], starting at 0.
    """
    odometry = np.asarray(odometry, dtype=float).reshape(-1, 2)
    if len(odometry) == 0:
        return np.zeros(0)
    steps = np.hypot(*np.diff(odometry, axis=0).T)
    return np.concatenate([[0.0], np.cumsum(steps)])


def turned(odom_yaw):
    """Cumulative absolute turning along odometry headings.

    Parameters
    ----------
    odom_yaw : (M,) array [rad] (any wrapping)

    Returns
    -------
    (M,) array [rad], starting at 0, non-decreasing.
    """
    yaw = np.asarray(odom_yaw, dtype=float).reshape(-1)
    if len(yaw) == 0:
        return np.zeros(0)
    steps = np.abs(np.angle(np.exp(1j * np.diff(yaw))))
    return np.concatenate([[0.0], np.cumsum(steps)])


def select_snapshots(odom_stamps, odom_xy, image_stamps, distance=0.5, odom_yaw=None, turn=math.inf):
    """Indexes of the images to keep: the first, then each one ``distance`` past the last kept
    or ``turn`` radians of turning after it, and the last one if it is ``distance / 5`` past.

    Parameters
    ----------
    odom_stamps : (M,) int array, nanoseconds, increasing
    odom_xy : (M, 2) array of positions [m]
    image_stamps : (K,) int array, nanoseconds, increasing
    distance : float
        Travel between snapshots [m], > 0.
    odom_yaw : (M,) array [rad] or None
        Odometry headings; needed only for ``turn``.
    turn : float
        Turning between snapshots [rad], > 0; ``inf`` keeps by travel only.

    Returns
    -------
    (L,) int array of indexes into ``image_stamps``; empty when there are no
    images or no odometry (no travel can be measured).
    """
    if not distance > 0:
        raise ValueError(f"snapshot distance must be > 0 m, got {distance}")
    if not turn > 0:
        raise ValueError(f"snapshot turn must be > 0 rad (inf: off), got {turn}")
    image_stamps = np.asarray(image_stamps, dtype=np.int64)
    odom_stamps = np.asarray(odom_stamps, dtype=np.int64)
    if len(image_stamps) == 0 or len(odom_stamps) == 0:
        return np.zeros(0, dtype=int)
    path = travelled(odom_xy)
    # np.interp clamps outside the odometry's time span: no travel there.
    at_image = np.interp(image_stamps.astype(float), odom_stamps.astype(float), path)
    if odom_yaw is not None and math.isfinite(turn):
        turn_at = np.interp(image_stamps.astype(float), odom_stamps.astype(float), turned(odom_yaw))
    else:
        turn_at = np.zeros(len(at_image))
    kept = [0]
    for k in range(1, len(at_image)):
        # A tiny tolerance so that exactly 0.5 m steps are not lost to rounding.
        if (at_image[k] - at_image[kept[-1]] >= distance - 1e-9
                or turn_at[k] - turn_at[kept[-1]] >= turn - 1e-9):
            kept.append(k)
    last = len(at_image) - 1
    if kept[-1] != last and at_image[last] - at_image[kept[-1]] >= distance / 5:
        kept.append(last)   # where the demonstration ended
    return np.asarray(kept, dtype=int)


def filter_bag(raw_path, snapshots_path, distance=0.5, image_topic=st.IMAGE_TOPIC,
               odom_topic=st.ODOM_TOPIC, turn=math.inf):
    """Write the snapshots bag of a raw bag.

    Keeps the images chosen by :func:`select_snapshots` (``distance`` [m],
    ``turn`` [rad]) and, for every
    other topic, the one message nearest in time to each kept image (its
    OmniCameraInfo, which has the same stamp, odometry, GPS, ...).  Messages
    are copied serialized (raw), at the image's stamp as bag time.  The bag
    is written as ``.active`` and renamed when complete, so a crash never
    leaves a half snapshots bag under the final name.

    Returns
    -------
    int : the number of snapshots written.
    """
    stamps = {}
    odom_xy, odom_yaw = [], []
    bag = bag_io.open_bag(raw_path)
    try:
        for topic, raw, t in bag.read_messages(raw=True):
            stamps.setdefault(topic, []).append(raw_stamp_ns(raw, t))
            if topic == odom_topic:   # the only messages that need deserializing
                msg = raw[4]()
                msg.deserialize(raw[1])
                p = msg.pose.pose.position
                odom_xy.append((p.x, p.y))
                odom_yaw.append(yaw_from_quaternion(msg.pose.pose.orientation))
    except Exception as exc:
        raise bag_io.BagError(raw_path, f"corrupt data ({type(exc).__name__}: {exc})") from None
    finally:
        bag.close()
    images = np.asarray(stamps.get(image_topic, []), dtype=np.int64)
    odom = np.asarray(stamps.get(odom_topic, []), dtype=np.int64)
    # Bags are in receive order; stamps may be slightly out of order.
    order = {topic: np.argsort(np.asarray(s, dtype=np.int64), kind="stable") for topic, s in stamps.items()}
    if odom_topic in order:
        odom_sorted, xy_sorted = odom[order[odom_topic]], np.asarray(odom_xy)[order[odom_topic]]
        yaw_sorted = np.asarray(odom_yaw)[order[odom_topic]]
    else:
        odom_sorted, xy_sorted, yaw_sorted = odom, np.zeros((0, 2)), np.zeros(0)
    image_order = order.get(image_topic, np.zeros(0, dtype=int))
    chosen_sorted = select_snapshots(odom_sorted, xy_sorted, images[image_order], distance, yaw_sorted, turn)
    keep = {}  # topic -> {position in bag order: output stamp}
    targets = images[image_order][chosen_sorted] if len(images) else np.zeros(0, dtype=np.int64)
    keep[image_topic] = {int(image_order[i]): int(images[image_order[i]]) for i in chosen_sorted}
    for topic, s in stamps.items():
        if topic == image_topic or len(targets) == 0:
            continue
        s_sorted = np.asarray(s, dtype=np.int64)[order[topic]]
        picks = nearest_indexes(s_sorted, targets)
        keep[topic] = {int(order[topic][p]): int(tgt) for p, tgt in zip(picks, targets)}
    active = snapshots_path + ".active" if snapshots_path.endswith(st.BAG_SUFFIX) else snapshots_path + ".part"
    counters = {}
    with rosbag.Bag(active, "w") as out, bag_io.open_bag(raw_path) as bag:
        for topic, raw_msg, t in bag.read_messages(raw=True):
            n = counters.get(topic, 0)
            counters[topic] = n + 1
            wanted = keep.get(topic, {})
            if n in wanted:
                out.write(topic, raw_msg, ns_to_time(wanted[n]), raw=True)
    os.replace(active, snapshots_path)
    return len(keep[image_topic])
