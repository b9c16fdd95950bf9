"""The visual memory storage: ``raw/``, ``snapshots/`` and ``places/`` (dissertation 3.2.1).

One demonstration session is one bag name present in each of the three
folders::

    <root>/raw/<session>.bag         every recorded sensor topic, full rate
    <root>/snapshots/<session>.bag   the raw bag spatially filtered (one image per 0.5 m)
    <root>/places/<session>.bag      std_msgs/String place names, at the time the chair was there

A bag that is still being written carries the suffix ``.bag.active`` (as
``rosbag record`` does); a crashed recorder leaves it behind and
:func:`rosstuhl_nav.bag_io.recover_active_bag` turns it into a
readable ``.bag``.
"""
import datetime
import os
import re

RAW = "raw"
SNAPSHOTS = "snapshots"
PLACES = "places"
FOLDERS = (RAW, SNAPSHOTS, PLACES)

BAG_SUFFIX = ".bag"
ACTIVE_SUFFIX = ".bag.active"

#: Topic names inside the bags (relative names as recorded, no leading slash).
IMAGE_TOPIC = "sensors/omnicamera/image_raw"
INFO_TOPIC = "sensors/omnicamera/omni_info"
ODOM_TOPIC = "odom"
PLACE_TOPIC = "place"

_NAME_RE = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")


def default_root():
    """``$ROS_HOME/rosstuhl`` (``~/.ros/rosstuhl`` when ROS_HOME is unset)."""
    ros_home = os.environ.get("ROS_HOME") or os.path.join(os.path.expanduser("~"), ".ros")
    return os.path.join(ros_home, "rosstuhl")


def check_session_name(name):
    """Raise ValueError unless ``name`` is usable as a bag name (no path tricks)."""
    if not isinstance(name, str) or not _NAME_RE.match(name) or name.endswith(".bag"):
        raise ValueError(f"invalid session name {name!r}: use letters, digits, '_', '-', '.'")
    return name


class Storage:
    """Paths of one storage root; creates the three folders on demand.

    Parameters
    ----------
    root : str
        The storage root (a ROS param of the nodes, default :func:`default_root`).
    """

    def __init__(self, root=None):
        self.root = os.path.abspath(os.path.expanduser(root or default_root()))

    def ensure(self):
        for folder in FOLDERS:
            os.makedirs(os.path.join(self.root, folder), exist_ok=True)
        return self

    def folder(self, kind):
        if kind not in FOLDERS:
            raise ValueError(f"unknown storage folder {kind!r}; one of {FOLDERS}")
        return os.path.join(self.root, kind)

    def bag_path(self, kind, session, active=False):
        check_session_name(session)
        return os.path.join(self.folder(kind), session + (ACTIVE_SUFFIX if active else BAG_SUFFIX))

    def sessions(self, kind=SNAPSHOTS):
        """Sorted names of the finished bags in one folder."""
        folder = self.folder(kind)
        if not os.path.isdir(folder):
            return []
        return sorted(f[: -len(BAG_SUFFIX)] for f in os.listdir(folder)
                      if f.endswith(BAG_SUFFIX) and not f.startswith("."))

    def _taken(self, session):
        """Whether any file of any folder already uses this session name."""
        for kind in FOLDERS:
            folder = self.folder(kind)
            if not os.path.isdir(folder):
                continue
            for f in os.listdir(folder):
                if f == session + BAG_SUFFIX or f.startswith(session + BAG_SUFFIX + "."):
                    return True
        return False

    def new_session(self, prefix=None, now=None):
        """Reserve a session name that no earlier session uses.

        The name is ``<prefix>_<UTC time>`` (or just the time), with ``_2``,
        ``_3``... appended when taken, so a restart in the same second
        never overwrites an earlier session.  The reservation is an empty
        ``raw/<name>.bag.active`` created with O_EXCL.
        """
        self.ensure()
        now = now or datetime.datetime.now(datetime.timezone.utc)
        base = now.strftime("%Y-%m-%d-%H-%M-%S")
        if prefix:
            base = check_session_name(prefix) + "_" + base
        for n in range(1, 10000):
            name = base if n == 1 else f"{base}_{n}"
            if self._taken(name):
                continue
            try:
                fd = os.open(self.bag_path(RAW, name, active=True), os.O_CREAT | os.O_EXCL | os.O_WRONLY)
            except FileExistsError:
                continue
            os.close(fd)
            return name
        raise RuntimeError(f"no free session name for {base!r} in {self.root}")
