"""Who opens a file: Linux inotify IN_OPEN events on one folder, counted per file name.

The launch-level proof that a goal's snapshots bag is read once, by the
image aligner alone: every process on the machine that opens it counts.
The kernel merges an event into an identical one still unread, so a thread
reads the events as they come, and closes are watched too (an open, a
close, an open are never identical neighbours).  No ROS, Linux only
(ctypes on libc's inotify_init1 / inotify_add_watch).
"""
import ctypes
import os
import select
import struct
import threading

IN_OPEN = 0x00000020
IN_CLOSE = 0x00000008 | 0x00000010     # IN_CLOSE_WRITE | IN_CLOSE_NOWRITE
_EVENT = struct.Struct("iIII")          # wd, mask, cookie, len; then len bytes of NUL-padded name


class FileOpens:
    """Counts the opens of each file in ``folder`` from now on (:meth:`take`); :meth:`close` when done."""

    def __init__(self, folder):
        libc = ctypes.CDLL(None, use_errno=True)
        self._fd = libc.inotify_init1(os.O_NONBLOCK | os.O_CLOEXEC)
        if self._fd < 0:
            raise OSError(ctypes.get_errno(), "inotify_init1")
        if libc.inotify_add_watch(self._fd, os.fsencode(folder), IN_OPEN | IN_CLOSE) < 0:
            err = ctypes.get_errno()
            os.close(self._fd)
            raise OSError(err, f"inotify_add_watch {folder}")
        self._lock = threading.Lock()
        self._counts = {}
        self._stop = False
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self):
        while not self._stop:
            if select.select([self._fd], [], [], 0.1)[0]:
                self._drain()

    def _drain(self):
        while True:
            try:
                data = os.read(self._fd, 1 << 16)
            except (BlockingIOError, OSError):
                return
            pos = 0
            while pos + _EVENT.size <= len(data):
                _, mask, _, size = _EVENT.unpack_from(data, pos)
                name = data[pos + _EVENT.size:pos + _EVENT.size + size].rstrip(b"\0").decode(errors="replace")
                pos += _EVENT.size + size
                if mask & IN_OPEN and name:
                    with self._lock:
                        self._counts[name] = self._counts.get(name, 0) + 1

    def take(self, settle=0.3):
        """The opens counted so far by file name (after ``settle`` s for events in flight)."""
        threading.Event().wait(settle)
        with self._lock:
            return dict(self._counts)

    def close(self):
        self._stop = True
        self._thread.join(2.0)
        os.close(self._fd)
