"""Export / import between a snapshots bag and the toolbox's visual memory folder (5.4).

The folder (what ``omnicam localize --memory DIR`` and the offline
evaluations read)::

    DIR/000000.png ...   the snapshots in travel order (names sort in that order); import
                         also takes .jpg/.jpeg: the rule is omnicam.memory_folder's
    DIR/odometry.csv     file,stamp,x,y,z,qx,qy,qz,qw       one row per snapshot
    DIR/gps.csv          file,stamp,latitude,longitude,altitude   (only when the bag has NavSatFix)
    DIR/places.csv       file,stamp,place                   (only when places are known)
    DIR/camera.yaml      the OmniCameraInfo of the first snapshot, omnicam's YAML calibration format

Stamps are seconds with nine decimals (exact nanoseconds).  PNGs are
written losslessly in the image's own encoding (8-bit grey or BGR,
16-bit grey).
"""
import csv
import io
import math
import os


from . import bag_io, indexer
from . import storage as st
from .stamps import nearest_index, ns_to_time, stamp_ns
from .errors import NavError
from omnicam.image_msg import from_image_msg, to_image_msg
from omnicam.memory_folder import snapshot_names


ODOMETRY_COLUMNS = ("file", "stamp", "x", "y", "z", "qx", "qy", "qz", "qw")
GPS_COLUMNS = ("file", "stamp", "latitude", "longitude", "altitude")
PLACES_COLUMNS = ("file", "stamp", "place")
CAMERA_FILE = "camera.yaml"


class FolderError(NavError):
    """A folder that cannot be imported (or exported into); the message says what is wrong."""


def snapshot_name(index):
    """File name of the snapshot at position ``index`` in travel order."""
    return f"{index:06d}.png"


def check_empty(folder):
    """Create ``folder`` if needed; refuse one that already holds snapshots (never mix two memories)."""
    os.makedirs(folder, exist_ok=True)
    if snapshot_names(folder):
        raise FolderError(f"{folder} already holds PNG (or JPEG) snapshots: write into an empty folder")


def write_camera(folder, model):
    """camera.yaml: a camera model in omnicam's YAML calibration format."""
    import yaml
    with open(os.path.join(folder, CAMERA_FILE), "w") as f:
        yaml.safe_dump(model.to_dict(), f, sort_keys=True)


def format_stamp(ns):
    ns = int(ns)
    return f"{ns // 10**9}.{ns % 10**9:09d}"


def parse_stamp(text):
    text = text.strip()
    whole, _, frac = text.partition(".")
    if not whole.lstrip("-").isdigit() or (frac and not frac.isdigit()) or len(frac) > 9:
        raise ValueError(f"not a stamp in seconds: {text!r}")
    return int(whole) * 10**9 + int((frac or "0").ljust(9, "0"))


def export_memory(storage, session, folder):
    """Write snapshots/<session>.bag (and its places) as a visual memory folder.

    Returns the number of snapshots written.  Refuses a folder that already
    holds PNGs, so an export never mixes two memories.
    """
    import cv2
    path = storage.bag_path(st.SNAPSHOTS, session)
    if not os.path.exists(path):
        raise FolderError(f"no snapshots bag {path}")
    check_empty(folder)
    images, odoms, fixes, info = [], {}, {}, None
    for topic, msg, t in bag_io.read_all(path):
        stamp = stamp_ns(msg, t)
        if topic == st.IMAGE_TOPIC:
            images.append((stamp, msg))
        elif msg._type == "nav_msgs/Odometry":
            odoms[stamp] = msg
        elif msg._type == "sensor_msgs/NavSatFix":
            fixes[stamp] = msg
        elif msg._type == "omnicam/OmniCameraInfo" and info is None:
            info = msg
    images.sort(key=lambda p: p[0])
    names = []
    for k, (stamp, msg) in enumerate(images):
        name = snapshot_name(k)
        arr = from_image_msg(msg)
        if not cv2.imwrite(os.path.join(folder, name), arr):
            raise FolderError(f"could not write {name} ({msg.encoding}) into {folder}")
        names.append(name)
    stamps = [s for s, _ in images]

    def nearest(table, stamp):
        if not table:
            return None
        keys = sorted(table)
        return table[keys[nearest_index(keys, stamp)]]

    with open(os.path.join(folder, "odometry.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(ODOMETRY_COLUMNS)
        for name, stamp in zip(names, stamps):
            o = nearest(odoms, stamp)
            if o is None:
                continue
            p, q = o.pose.pose.position, o.pose.pose.orientation
            w.writerow([name, format_stamp(stamp), repr(p.x), repr(p.y), repr(p.z), repr(q.x), repr(q.y),
                        repr(q.z), repr(q.w)])
    if fixes:
        with open(os.path.join(folder, "gps.csv"), "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(GPS_COLUMNS)
            for name, stamp in zip(names, stamps):
                g = nearest(fixes, stamp)
                w.writerow([name, format_stamp(stamp), repr(g.latitude), repr(g.longitude), repr(g.altitude)])
    places_path = storage.bag_path(st.PLACES, session)
    if os.path.exists(places_path) and stamps:
        with open(os.path.join(folder, "places.csv"), "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(PLACES_COLUMNS)
            for place, t in indexer.read_places(places_path):
                w.writerow([names[nearest_index(stamps, t)], format_stamp(t), place])
    if info is not None:
        from omnicam import models
        write_camera(folder, models.from_msg(info))
    return len(names)


MAX_CSV_BYTES = 64 << 20      # a folder's CSV at most (10^5 snapshots take about 10 MB)


def _read_csv(path, columns, names=None):
    """The rows of ``path`` as dicts; FolderError naming the file for a FIFO, device, binary or huge file,
    a CSV syntax error (NUL bytes, a field over 128 KB), a header without ``columns`` or, given the
    folder's snapshot ``names``, a row for a file that is not one of them (a CSV of another folder)."""
    from omnicam.text_files import one_line, read_text, short
    text = read_text(path, MAX_CSV_BYTES, FolderError, "CSV file")
    if "\0" in text:          # Python's csv takes NUL bytes since 3.11; in a CSV they are damage
        raise FolderError(f"{path}: not a CSV file (NUL byte at character {text.index(chr(0))})")
    try:
        reader = csv.DictReader(io.StringIO(text, newline=""))
        rows = list(reader)
    except csv.Error as exc:
        raise FolderError(f"{path}: not a CSV file ({one_line(exc)})") from None
    if reader.fieldnames is not None and not set(columns) <= set(reader.fieldnames):
        raise FolderError(f"{path}: needs columns {', '.join(columns)}, has "
                          f"{one_line(', '.join(map(str, reader.fieldnames)))}")
    stranger = next((r["file"] for r in rows if names is not None and r["file"] not in names), None)
    if stranger is not None or any(r["file"] is None for r in rows):
        raise FolderError(f"{path}: {short(stranger)} is not a snapshot of the folder")
    return rows


def _number(path, row, key, default=None):
    """``row[key]`` as a finite float (``default`` when empty or absent); FolderError naming file, row and key."""
    from omnicam.text_files import short
    text = row.get(key)
    if default is not None and not text:
        return default
    try:
        value = float(text)
    except (TypeError, ValueError):
        value = math.nan
    if not math.isfinite(value):
        raise FolderError(f"{path}, {short(row.get('file'))}: {key}: must be a finite number, got {short(text)}")
    return value


def _read_snapshot(path):
    """The image at ``path`` (omnicam.image_files.read_image: a PNG or JPEG cut short is refused before
    OpenCV prints libpng's own line); FolderError naming the file."""
    from omnicam.errors import UserError
    from omnicam.image_files import read_image
    try:
        return read_image(path)
    except UserError as exc:
        raise FolderError(str(exc)) from None


def import_memory(folder, storage, session, period=1.0):
    """Write a visual memory folder as snapshots/<session>.bag (and places/ if places.csv exists).

    Snapshots without a stamp in odometry.csv get one ``period`` seconds
    apart.  Never overwrites an existing session.  Returns the snapshot count.
    """
    import rosbag
    from nav_msgs.msg import Odometry
    from sensor_msgs.msg import Image, NavSatFix
    from std_msgs.msg import String
    st.check_session_name(session)
    if not os.path.isdir(folder):
        raise FolderError(f"{folder} is not a folder")
    names = snapshot_names(folder)
    if not names:
        raise FolderError(f"{folder} holds no PNG (or JPEG) snapshots")
    storage.ensure()
    for kind in (st.SNAPSHOTS, st.PLACES):
        if os.path.exists(storage.bag_path(kind, session)):
            raise FolderError(f"session {session!r} already exists in {storage.folder(kind)}: pick another name")
    rows = {}
    odo_path = os.path.join(folder, "odometry.csv")
    if os.path.exists(odo_path):
        rows = {r["file"]: r for r in _read_csv(odo_path, ["file", "stamp", "x", "y"], set(names))}
    gps = {}
    gps_path = os.path.join(folder, "gps.csv")
    if os.path.exists(gps_path):     # (its rows once replaced odometry.csv's: a KeyError on 'x')
        gps = {r["file"]: r for r in _read_csv(gps_path, ["file", "latitude", "longitude", "altitude"], set(names))}
    info = None
    if os.path.exists(os.path.join(folder, "camera.yaml")):
        from omnicam import models
        try:
            info = models.load_calibration(os.path.join(folder, "camera.yaml")).to_msg()
        except ValueError as exc:
            raise FolderError(str(exc)) from None
    try:
        stamps = [parse_stamp(rows[n]["stamp"] or "") if n in rows else None for n in names]
    except ValueError as exc:
        from omnicam.text_files import one_line
        raise FolderError(f"{odo_path}: {one_line(exc)}") from None
    start = max([s for s in stamps if s is not None], default=0) + int(period * 1e9)
    for k, s in enumerate(stamps):
        if s is None:
            stamps[k] = start + k * int(period * 1e9)
    if any(b <= a for a, b in zip(stamps, stamps[1:])):
        raise FolderError(f"{odo_path}: stamps must increase in file-name order")
    target = storage.bag_path(st.SNAPSHOTS, session)
    try:
        with rosbag.Bag(target + ".active", "w") as bag:
            for name, stamp in zip(names, stamps):
                arr = _read_snapshot(os.path.join(folder, name))
                t = ns_to_time(stamp)
                img = to_image_msg(arr, msg_class=Image)
                img.header.stamp = t
                bag.write(st.IMAGE_TOPIC, img, t)
                if info is not None:
                    info.header.stamp = t
                    bag.write(st.INFO_TOPIC, info, t)
                if name in rows:
                    r = rows[name]
                    o = Odometry()
                    o.header.stamp = t
                    o.header.frame_id = "odom"
                    p, q = o.pose.pose.position, o.pose.pose.orientation
                    p.x, p.y = _number(odo_path, r, "x"), _number(odo_path, r, "y")
                    p.z = _number(odo_path, r, "z", 0.0)
                    q.x, q.y, q.z = (_number(odo_path, r, k, 0.0) for k in ("qx", "qy", "qz"))
                    q.w = _number(odo_path, r, "qw", 1.0)
                    bag.write(st.ODOM_TOPIC, o, t)
                if name in gps:
                    g = gps[name]
                    fix = [_number(gps_path, g, k) for k in ("latitude", "longitude", "altitude")]
                    bag.write("gps/fix", NavSatFix(header=img.header, latitude=fix[0], longitude=fix[1],
                                                   altitude=fix[2]), t)
        places_csv = os.path.join(folder, "places.csv")
        if os.path.exists(places_csv):
            by_name = dict(zip(names, stamps))
            marks = []
            for r in _read_csv(places_csv, ["file", "place"], set(names)):
                if not r["place"]:
                    raise FolderError(f"{places_csv}: {r['file']}: no place name")
                try:
                    marks.append((r["place"], parse_stamp(r["stamp"]) if r.get("stamp") else by_name[r["file"]]))
                except ValueError as exc:
                    from omnicam.text_files import one_line
                    raise FolderError(f"{places_csv}: {one_line(exc)}") from None
            with rosbag.Bag(storage.bag_path(st.PLACES, session), "w") as bag:
                for place, stamp in sorted(marks, key=lambda m: m[1]):
                    bag.write(st.PLACE_TOPIC, String(data=place), ns_to_time(stamp))
    except BaseException:
        # Nothing half-written stays behind under the session's name.
        for leftover in (target + ".active", storage.bag_path(st.PLACES, session)):
            if os.path.exists(leftover):
                os.remove(leftover)
        raise
    os.replace(target + ".active", target)
    return len(names)
