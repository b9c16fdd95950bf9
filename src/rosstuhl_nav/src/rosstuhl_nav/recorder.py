"""Demonstration recording core (dissertation 3.2.1, 3.2.2), ROS-free apart from rosbag.

A session writes ``raw/<s>.bag.active`` and ``places/<s>.bag.active``,
flushing both at least every ``flush_period`` seconds and after every
place mark, so that a killed recorder loses at most that much data: the
next :meth:`Recorder.recover` (run by :meth:`Recorder.start` too) reindexes
the leftovers and builds their snapshots bags.

A full disk does not wedge it: a failed write is counted (``write_errors``,
the first reason in ``write_error``; the node logs it throttled) and the
session goes on; :meth:`Recorder.stop` always ends the session, and when
the bags cannot be closed cleanly they stay ``.active`` (what reached the
disk, reindexed by the next :meth:`recover`) and the session is reported
incomplete; :meth:`Recorder.start` refuses to begin below
``min_free_bytes`` of free space (:meth:`free_bytes`).
"""
import math
import os
import shutil
import threading
from dataclasses import dataclass, field

import rosbag
from std_msgs.msg import String

from . import bag_io, indexer, memory_tau
from . import spatial_filter
from . import storage as st
from .errors import NavError


# [topic, type] pairs: a list, because the parameter server would split a
# mapping's keys that contain slashes into nested namespaces.
DEFAULT_TOPICS = (
    ("sensors/omnicamera/image_raw", "sensor_msgs/Image"),
    ("sensors/omnicamera/omni_info", "omnicam/OmniCameraInfo"),
    ("odom", "nav_msgs/Odometry"),
    ("xeno/status", "rosstuhl_base/XenoStatus"),
    ("gps/fix", "sensor_msgs/NavSatFix"),
    ("imu/data", "sensor_msgs/Imu"),
    ("xeno/panel_events", "rosstuhl_base/PanelEvent"),   # the driver's inputs while teaching
)


@dataclass(frozen=True)
class RecorderNodeParams:
    """The recorder node's parameters: ``~<field>``, section ``recorder`` of config/navigation.yaml."""
    storage_root: str = ""           # "": the default root (storage.default_root)
    snapshot_distance: float = 0.5   # [m] between kept snapshots
    snapshot_turn_deg: float = 15.0  # [deg] also a snapshot after this much turning; inf: by distance only
    flush_period: float = 1.0        # [s] most data a kill can lose
    min_free_mb: float = 500.0       # [MiB] start refuses with less free space
    calibrate_tau: bool = True       # after stop: the new memory's own tau
    tau_margin: float = memory_tau.MARGIN
    topics: list = field(default_factory=lambda: [list(t) for t in DEFAULT_TOPICS])   # [[topic, type], ...]

    def check(self):
        for name in ("snapshot_distance", "snapshot_turn_deg", "flush_period", "tau_margin"):
            if not getattr(self, name) > 0:
                raise ValueError(f"~{name} must be > 0, got {getattr(self, name)}")
        for name in ("snapshot_distance", "flush_period", "min_free_mb", "tau_margin"):
            if not getattr(self, name) < math.inf:
                raise ValueError(f"~{name} must be finite, got {getattr(self, name)}")
        if not self.min_free_mb >= 0:
            raise ValueError(f"~min_free_mb must be >= 0, got {self.min_free_mb}")
        return self

    def recorder(self, storage):
        """The :class:`Recorder` of these parameters on ``storage``."""
        return Recorder(storage, distance=self.snapshot_distance, turn=math.radians(self.snapshot_turn_deg),
                        flush_period=self.flush_period, min_free_bytes=int(self.min_free_mb * 2 ** 20))


class RecorderError(NavError):
    """A request the recorder cannot honour (already recording, not recording, ...)."""


class IncompleteSession(RecorderError):
    """The session ended, but not all of it reached the disk (``session`` names it)."""

    def __init__(self, message, session):
        super().__init__(message)
        self.session = session


class Recorder:
    """Writes one session at a time into a :class:`~rosstuhl_nav.storage.Storage`.

    Parameters
    ----------
    storage : Storage
    distance : float
        Snapshot spacing of the spatial filter [m].
    turn : float
        Also a snapshot after this much turning [rad] (``inf``: by distance only).
    flush_period : float
        Longest time between two flushes of the open bags [s].
    clock : callable () -> float
        Seconds, monotonic; injected for tests.
    """

    def __init__(self, storage, distance=0.5, flush_period=1.0, clock=None, turn=math.inf,
                 min_free_bytes=500 * 2 ** 20):
        import time
        self.storage = storage.ensure()
        self.distance = float(distance)
        if self.distance <= 0:
            raise ValueError(f"snapshot distance must be > 0 m, got {distance}")
        self.turn = float(turn)
        if not self.turn > 0:
            raise ValueError(f"snapshot turn must be > 0 rad (inf: off), got {turn}")
        self.flush_period = float(flush_period)
        self._clock = clock or time.monotonic
        self._lock = threading.Lock()
        self.session = None
        self._raw = self._places = None
        self._last_flush = 0.0
        self.places_marked = []
        self.min_free_bytes = int(min_free_bytes)
        self.write_errors = 0          # failed writes in this session
        self.write_error = ""          # the first one's reason

    @property
    def recording(self):
        return self.session is not None

    def recover(self):
        """Repair what a killed recorder left; build missing snapshots bags.

        Returns (recovered paths, problem lines); nothing is deleted that holds data.
        """
        recovered, problems = bag_io.recover_storage(self.storage)
        snap_dir = self.storage.folder(st.SNAPSHOTS)
        for name in os.listdir(snap_dir):
            if name.endswith(st.ACTIVE_SUFFIX):  # a filter run that was killed: redo it
                os.remove(os.path.join(snap_dir, name))
        have = set(self.storage.sessions(st.SNAPSHOTS))
        for session in self.storage.sessions(st.RAW):
            if session in have:
                continue
            try:
                spatial_filter.filter_bag(self.storage.bag_path(st.RAW, session),
                                          self.storage.bag_path(st.SNAPSHOTS, session), self.distance,
                                          turn=self.turn, marks=self._marks(session, problems))
            except bag_io.BagError as exc:
                problems.append(str(exc))
            except OSError as exc:   # no room for the snapshots bag: the raw bag is kept, built at a later start
                problems.append(f"{self.storage.bag_path(st.SNAPSHOTS, session)}: not built ({exc.strerror}); "
                                f"{self.free_bytes() / 2 ** 20:.1f} MiB free")
        return recovered, problems

    def free_bytes(self):
        """Free space [bytes] on the storage's file system (for an unprivileged user)."""
        return shutil.disk_usage(self.storage.root).free

    def start(self, prefix=None):
        """Open a new session; returns its name."""
        with self._lock:
            if self.recording:
                raise RecorderError(f"already recording session {self.session}")
            if prefix:
                st.check_session_name(prefix)
        free = self.free_bytes()
        if free < self.min_free_bytes:
            raise RecorderError(f"only {free / 2 ** 20:.0f} MiB free in {self.storage.root}, "
                                f"{self.min_free_bytes / 2 ** 20:.0f} MiB needed to start recording")
        self.recover()
        with self._lock:
            session = self.storage.new_session(prefix or None)
            self._raw = rosbag.Bag(self.storage.bag_path(st.RAW, session, active=True), "w")
            self._places = rosbag.Bag(self.storage.bag_path(st.PLACES, session, active=True), "w")
            self.session = session
            self.places_marked = []
            self.write_errors, self.write_error = 0, ""
            self._last_flush = self._clock()
            return session

    def record(self, topic, msg, t):
        """Store one message (``t`` a genpy/rospy Time); ignored while not recording.

        Returns False when not recording or when the write failed (counted in
        ``write_errors``; e.g. the disk is full): the session goes on.
        """
        with self._lock:
            if not self.recording:
                return False
            try:
                self._raw.write(topic, msg, t)
                if self._clock() - self._last_flush >= self.flush_period:
                    self._flush()
            except OSError as exc:
                self._write_failed(exc)
                return False
            return True

    def _write_failed(self, exc):
        self.write_errors += 1
        if not self.write_error:
            self.write_error = (f"cannot write session {self.session}: "
                                f"{os.strerror(exc.errno) if exc.errno else exc}")

    def mark_place(self, place, t):
        """Store that the chair is at ``place`` at time ``t``."""
        place = (place or "").strip()
        if not place:
            raise RecorderError("empty place name")
        with self._lock:
            if not self.recording:
                raise RecorderError("not recording: start a session first")
            try:
                self._places.write(st.PLACE_TOPIC, String(data=place), t)
                self._flush()
            except OSError as exc:
                self._write_failed(exc)
                raise RecorderError(f"place {place!r} not stored: {self.write_error}") from None
            self.places_marked.append(place)

    def _flush(self):
        for bag in (self._raw, self._places):
            bag.flush()
            # Bag.flush() closes the chunk but leaves its index records in
            # Python's file buffer; without them the reindexer drops the
            # last chunk, so push them to the OS too.
            bag._file.flush()
        self._last_flush = self._clock()

    def stop(self):
        """Close the session and filter it; returns (session, snapshot count).

        The session always ends.  If a bag cannot be closed (the disk is
        full) or writes failed, both bags stay ``.active`` with what reached
        the disk and :class:`IncompleteSession` is raised after the session
        has ended: the next :meth:`recover` (at the next start) reindexes them.
        """
        with self._lock:
            if not self.recording:
                raise RecorderError("not recording")
            session = self.session
            failures = []
            for bag in (self._raw, self._places):
                try:
                    bag.close()
                except OSError as exc:
                    failures.append(os.strerror(exc.errno) if exc.errno else str(exc))
                    try:
                        bag._file.close()   # give the descriptor back; the data stays
                    except OSError:
                        pass
            if self.write_errors:
                failures.append(f"{self.write_errors} writes failed ({self.write_error})")
            self._raw = self._places = None
            self.session = None
            if failures:
                raise IncompleteSession(f"session {session} is incomplete: {'; '.join(failures)}; "
                                        f"what reached the disk stays in raw/{session}.bag.active "
                                        f"until the next start recovers it", session)
            for kind in (st.RAW, st.PLACES):
                os.replace(self.storage.bag_path(kind, session, active=True),
                           self.storage.bag_path(kind, session))
        problems = []
        count = spatial_filter.filter_bag(self.storage.bag_path(st.RAW, session),
                                          self.storage.bag_path(st.SNAPSHOTS, session), self.distance,
                                          turn=self.turn, marks=self._marks(session, problems))
        return session, count

    def _marks(self, session, problems):
        """When each place of a session was marked [ns] (none where its places bag is missing or broken:
        the snapshots are then chosen by travel and turning alone, and ``problems`` says why)."""
        path = self.storage.bag_path(st.PLACES, session)
        if not os.path.exists(path):
            return []
        try:
            return [t for _, t in indexer.read_places(path)]
        except bag_io.BagError as exc:
            problems.append(f"{exc}: snapshots of {session} chosen without its place marks")
            return []


# -- the node's logic: topics, services, status --------------------------------------------------------
def parse_topics(entries, message_class):
    """The ``~topics`` parameter: a list of [topic, type] pairs -> ([(topic, class)], problem lines).

    ``message_class(type name)`` gives the message class or None
    (``roslib.message.get_message_class``).  A malformed entry or an
    unknown type is left out with a line that names it; the rest is recorded.
    """
    pairs, problems = [], []
    for entry in entries:
        if not (isinstance(entry, (list, tuple)) and len(entry) == 2 and all(isinstance(e, str) for e in entry)):
            problems.append(f"~topics entry {entry!r} is not a [topic, type] pair: ignored")
            continue
        topic, type_name = entry
        cls = message_class(type_name)
        if cls is None:
            problems.append(f"unknown message type {type_name} for topic {topic}: not recorded")
            continue
        pairs.append((topic, cls))
    return pairs, problems


# Message types whose subscription costs a share of a core for nothing while no session runs (rospy
# deserialises every frame): subscribed only while recording.
HEAVY_TYPES = ("sensor_msgs/Image", "sensor_msgs/CompressedImage")


class TopicSwitch:
    """Which recorded topics are subscribed: light ones always, heavy ones (images) only while recording.

    An idle recorder that kept its image subscription cost 4.6 % of a core
    during a repeat (docs/performance.md, "Closed-loop latency").

    Parameters
    ----------
    topics : [(topic, message class)] as :func:`parse_topics` returns them
    subscribe : callable (topic, message class, connect) -> handle with ``unregister()`` (a rospy.Subscriber
        in the node); ``connect`` is True for the heavy topics, subscribed as a session starts: the node
        then waits briefly for a publisher's connection
    heavy : message type names subscribed only while recording
    """

    def __init__(self, topics, subscribe, heavy=HEAVY_TYPES):
        self._subscribe = subscribe
        self.heavy = [(t, c) for t, c in topics if getattr(c, "_type", "") in heavy]
        self._always = [subscribe(t, c, False) for t, c in topics if (t, c) not in self.heavy]
        self._while_recording = []

    def update(self, recording):
        """Subscribe the heavy topics when ``recording`` turns true, drop them when it turns false."""
        if recording and not self._while_recording:
            self._while_recording = [self._subscribe(t, c, True) for t, c in self.heavy]
        elif not recording:
            self.drop(self._while_recording)

    def subscribed(self):
        """The number of live subscriptions (light + heavy)."""
        return len(self._always) + len(self._while_recording)

    def close(self):
        self.drop(self._while_recording)
        self.drop(self._always)

    @staticmethod
    def drop(handles):
        while handles:
            handles.pop().unregister()


def status_msg(recorder, session, stamp):
    """rosstuhl_nav/RecorderStatus of ``recorder`` now (``session``: the one to report when not recording)."""
    from rosstuhl_nav.msg import RecorderStatus
    try:
        free = recorder.free_bytes()
    except OSError:
        free = 0
    msg = RecorderStatus(recording=recorder.recording, session=recorder.session or session, free_bytes=free,
                         min_free_bytes=recorder.min_free_bytes, write_errors=recorder.write_errors,
                         error=recorder.write_error)
    msg.header.stamp = stamp
    return msg


class RecorderRunner:
    """The recorder node without ROS: one call per recorded message, the three services, the status.

    Parameters
    ----------
    recorder : Recorder
    clock : callable () -> genpy.Time, the stamp of records, marks and the status (ROS time in the node)
    publish_status : callable (RecorderStatus) -> None
        Called after every start and stop and by :meth:`publish_status` (once a second in the node).
    log : callable (level, text) -> None
        level "info", "warn", "error", or "write_error" (per message while a disk is full: the node
        throttles it).
    after_stop : callable (session) -> str, optional
        Run after a session stopped complete (the node: calibrate its tau, memory_tau.py); what it
        returns is the StopRecording message.
    switch : TopicSwitch, optional
        Told whether a session runs after every start and stop, so images are
        subscribed only while recording (subscribed before the session begins,
        so its first frames are not lost to the connection set-up).
    """

    def __init__(self, recorder, clock, publish_status, log=lambda level, text: None, after_stop=None,
                 switch=None):
        self.recorder, self.clock, self._publish, self.log = recorder, clock, publish_status, log
        self.after_stop = after_stop
        self.switch = switch
        self.last_session = ""

    def recover(self):
        """Recover what a recorder that did not stop left behind (before recording anything)."""
        recovered, problems = self.recorder.recover()
        for path in recovered:
            self.log("warn", f"recovered {path} (left by a recorder that did not stop)")
        for line in problems:
            self.log("error", line)

    def record(self, topic, msg):
        r = self.recorder
        if not r.record(topic, msg, self.clock()) and r.write_errors:
            self.log("write_error", f"{r.write_error} ({r.write_errors} writes failed so far)")

    def publish_status(self):
        self._publish(status_msg(self.recorder, self.last_session, self.clock()))

    def start(self, prefix):
        """StartRecording: (success, message, session)."""
        self._switch(True)
        try:
            session = self.recorder.start(prefix or None)
        except (RecorderError, ValueError, OSError) as exc:
            self._switch(self.recorder.recording)   # refused: idle again, unless already recording
            return False, str(exc), ""
        self.log("info", f"recording session {session}")
        self.last_session = session
        self.publish_status()
        return True, "", session

    def stop(self):
        """StopRecording: (success, message, session, snapshots)."""
        try:
            session, count = self._stop()
        except IncompleteSession as exc:   # ended, but not all of it reached the disk
            self.log("error", str(exc))
            self.publish_status()
            return False, str(exc), exc.session, 0
        except Exception as exc:  # a filter error must not kill the node: the raw bag is safe
            self.publish_status()
            return False, f"{type(exc).__name__}: {exc}", "", 0
        self.publish_status()
        self.log("info", f"session {session} stopped, {count} snapshots")
        return True, self.after_stop(session) if self.after_stop else "", session, count

    def _stop(self):
        try:
            return self.recorder.stop()
        finally:
            self._switch(self.recorder.recording)

    def _switch(self, recording):
        if self.switch is not None:
            self.switch.update(recording)

    def mark(self, place):
        """MarkPlace: (success, message)."""
        try:
            self.recorder.mark_place(place, self.clock())
        except (RecorderError, OSError) as exc:
            return False, str(exc)
        return True, ""
