"""A Remote held in memory, for the unit tests of the CLI, the UDP proxy and the GUI.

It records every call in ``calls``; a started route advances one snapshot
per :meth:`step` (or by itself every ``auto_step`` seconds) and reaches a
place every ``per_place`` steps.  ``fail`` maps an operation name
("plan", "follow", "status", ...) to a reason that makes it raise.
"""
import threading
import time

import numpy as np

from rosstuhl_gui.remote import (ChairStatus, FollowResult, Leg, MemorySummary, Progress, Remote, RemoteError,
                                 ResultBox, Views, itinerary_reached, plan_preview)


class FakeRemote(Remote):
    def __init__(self, memories=None, auto_step=None, per_place=3, timeout=1.0):
        super().__init__(timeout)
        self.memories_ = memories if memories is not None else [MemorySummary("garden", 21, ("door", "bench", "pond"))]
        self.calls = []
        self.fail = {}
        self.per_place = per_place
        self.auto_step = auto_step
        self.lock = threading.Lock()
        self.box = None
        self.progress_ = None
        self.recording = None
        self.snapshots_per_mark = 4
        self.chair = ChairStatus(87, 2, True, True, False, 0.1)
        self._thread = None
        self.foreign = None           # a Progress: a route another remote started
        self.notices = []
        self.preflight_ = None        # a Preflight report, None: no preflight running

    def _check(self, op):
        self.calls.append(op)
        if op in self.fail:
            raise RemoteError(op, self.fail[op])

    def memories(self, rescan=False, timeout=None):
        self._check("memories")
        return list(self.memories_)

    def plan(self, itinerary, timeout=None):
        self._check("plan")
        known = {p for m in self.memories_ for p in m.places}
        unknown = [p for p in itinerary if p not in known]
        if len(itinerary) < 2:
            raise RemoteError("plan", "an itinerary needs at least two places")
        if unknown:
            raise RemoteError("plan", f"unknown place(s): {', '.join(map(repr, unknown))}")
        order = list(self.memories_[0].places)
        legs = [Leg(a, b, self.memories_[0].name, order.index(b) < order.index(a), 7)
                for a, b in zip(itinerary, itinerary[1:])]
        return plan_preview(itinerary, itinerary, legs)

    def _start_follow(self, itinerary, on_progress=None, on_done=None, timeout=None):
        self.calls.append(("follow", tuple(itinerary)))
        if "follow" in self.fail:
            raise RemoteError("follow", self.fail["follow"])
        with self.lock:
            if self.box is not None and not self.box.done:
                raise RemoteError("follow", "a route is already being followed: cancel it first")
        preview = self.plan(itinerary)
        with self.lock:
            self.box = ResultBox()
            self.preview, self.index = preview, -1
            self.on_progress, self.on_done = on_progress, on_done
            self.progress_ = None
        if self.auto_step:
            self._thread = threading.Thread(target=self._auto, args=(self.box,), daemon=True)
            self._thread.start()
        return preview

    def _auto(self, box):
        while not box.done:
            time.sleep(self.auto_step)
            self.step()

    def step(self):
        """One snapshot further along the route (ends it with success after the last place)."""
        with self.lock:
            if self.box is None or self.box.done:
                return
            self.index += 1
            passed = self.preview.places[:min(len(self.preview.places), 1 + self.index // self.per_place)]
            # as the real remote: the itinerary's places only, not those the plan passes on the way
            itinerary = self.preview.itinerary
            p = Progress(itinerary, tuple(itinerary_reached(passed, itinerary)), self.index,
                         0.1 * ((-1) ** self.index), 3.5)
            self.progress_ = p
            done = len(passed) == len(self.preview.places)
        if self.on_progress:
            self.on_progress(p)
        if done:   # the server's result lists every place passed
            self._end(FollowResult(True, f"reached {self.preview.places[-1]}", tuple(passed)))

    def _end(self, result):
        with self.lock:
            box, cb = self.box, self.on_done
        box.set(result)
        if cb:
            cb(result)

    def abort(self, reason):
        reached = self.progress_.places_reached if self.progress_ else ()
        self._end(FollowResult(False, reason, tuple(reached)))

    def preflight(self):
        return self.preflight_

    def take_notices(self):
        out, self.notices = self.notices, []
        return out

    def current_route(self):
        return self.foreign if self.foreign is not None else super().current_route()

    def cancel(self, timeout=None):
        self.calls.append("cancel")
        if self.foreign is not None and not self.is_following():
            self.foreign = None       # cancels any goal on the server
            return None
        with self.lock:
            box = self.box
        if box is None or box.done:
            return None
        reached = self.progress_.places_reached if self.progress_ else ()
        self._end(FollowResult(False, "cancelled", tuple(reached)))
        return box.result

    def is_following(self):
        with self.lock:
            return self.box is not None and not self.box.done

    def wait(self, timeout=None):
        with self.lock:
            box = self.box
        return None if box is None else box.wait(timeout if timeout is not None else self.timeout)

    def progress(self):
        with self.lock:
            return self.progress_

    def views(self):
        y, x = np.mgrid[0:40, 0:160]
        cur = ((x * 3 + y * 2) % 256).astype(np.uint8)
        return Views(cur, np.roll(cur, 7, axis=1), self.progress_.heading if self.progress_ else 0.0)

    def _start_recording(self, prefix, timeout):
        self._check("start_teach")
        if self.recording:
            raise RemoteError("start teaching", "already recording")
        self.recording = f"{prefix or 'session'}_2026-12-16-06-00-00"
        self.marks = []
        return self.recording

    def _mark_place(self, place, timeout):
        self._check(("mark", place))
        if not self.recording:
            raise RemoteError(f"mark place {place!r}", "not recording")
        self.marks.append(place)

    def _stop_recording(self, timeout):
        self._check("stop_teach")
        if not self.recording:
            raise RemoteError("stop teaching", "not recording")
        name, self.recording = self.recording, None
        self.memories_.append(MemorySummary(name, self.snapshots_per_mark * len(self.marks), tuple(self.marks)))
        return name, self.snapshots_per_mark * len(self.marks)

    def status(self, timeout=None):
        self._check("status")
        return self.chair
