"""Lockstep simulation time without ROS or a clock of its own (docs/simulation.md, "Simulation time").

In lockstep mode the simulated chair owns the clock (``/clock``, every node
on ``/use_sim_time``): :class:`Lockstep` steps simulated time by a fixed
``step`` and stops on the camera's frame times.  Each frame time ``T`` is
due at ``T + answer_latency``: there the clock holds

* until the camera has published the frame stamped ``T`` (once a camera
  has been heard at all), at most ``frame_timeout`` wall seconds;
* then, while answers are expected (a memory is loaded), until the
  navigation chain's answer stamped ``T`` (the localizer's hypothesis)
  came, at most ``answer_timeout`` wall seconds;

and it also holds while paused (:meth:`pause`: a test or a user holding
the world still) and while it would run faster than ``rate_cap``
simulated seconds per wall second (0: no cap).  With ``answer_latency``
one frame period the simulation steps on, the camera renders frame ``T +
period`` and the aligner works on frame ``T`` at the same time (a
pipeline of three); with 0 each frame is rendered and answered before
time moves on.

So simulated time goes as fast as rendering and the nodes answer, and a
loaded machine gives the same run, only slower.  The bounded waits are the
only thing here about the wall: a camera or a chain that died must not
stop the simulation for good (each give-up is counted).

:class:`FrameClock` is the camera's side: which ground-truth stamps are
frame times.  Simulated time is integer nanoseconds (frame times ``round(k
* 1e9 / rate)`` are exact on both sides); wall times are seconds of one
monotonic clock passed in.
"""
import collections
import math
from dataclasses import dataclass

from .errors import SimError

NS = 10**9


class LockstepError(SimError, ValueError):
    """A bad lockstep setting; the message names it."""


def frame_time_ns(k, rate):
    """The k-th frame time [ns] of a camera at ``rate`` fps that started at simulated time 0."""
    return int(round(k * NS / rate))


def frame_index_at_or_after(t_ns, rate):
    """The smallest k with frame_time_ns(k, rate) >= t_ns."""
    k = max(0, int(math.floor(t_ns * rate / NS)))
    while frame_time_ns(k, rate) < t_ns:
        k += 1
    while k > 0 and frame_time_ns(k - 1, rate) >= t_ns:
        k -= 1
    return k


def is_frame_time(t_ns, rate):
    """Whether ``t_ns`` [ns] is exactly one of the frame times of a camera at ``rate`` fps."""
    return frame_time_ns(frame_index_at_or_after(t_ns, rate), rate) == t_ns


@dataclass(frozen=True)
class LockstepParams:
    step: float = 0.02              # [s simulated] kinematics and /clock step (the joystick's rhythm)
    frame_rate: float = 8.0         # [frames / s simulated] the camera's rate
    answer_latency: float = 0.125   # [s simulated] the chain's answer to frame T is awaited at T + this
    frame_timeout: float = 5.0      # [s wall] longest hold for one camera frame
    answer_timeout: float = 2.0     # [s wall] longest hold for one answer
    rate_cap: float = 0.0           # [simulated s / wall s] 0: as fast as it goes

    def check(self, source="lockstep"):
        for name in ("step", "frame_rate", "frame_timeout", "answer_timeout"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not (math.isfinite(value)
                                                                                      and value > 0):
                raise LockstepError(f"{source}: {name} must be a number > 0, got {value!r}")
        for name in ("answer_latency", "rate_cap"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not (math.isfinite(value)
                                                                                      and value >= 0):
                raise LockstepError(f"{source}: {name} must be a number >= 0, got {value!r}")
        if self.step > 1.0 / self.frame_rate:
            raise LockstepError(f"{source}: step {self.step} s is longer than a frame (1 / {self.frame_rate} s)")
        return self


@dataclass
class LockstepStats:
    steps: int = 0
    frames_missed: int = 0      # frame holds given up after frame_timeout
    frames_skipped: int = 0     # frame times passed with no frame stamped on them (a later frame came)
    frames_off_time: int = 0    # frames whose stamp is no frame time (the camera rendered another pose)
    answers_missed: int = 0     # answer holds given up after answer_timeout
    held_camera_s: float = 0.0  # [s wall] spent waiting for frames
    held_answer_s: float = 0.0  # [s wall] spent waiting for answers
    held_rate_s: float = 0.0    # [s wall] spent under the rate cap
    held_paused_s: float = 0.0  # [s wall] spent paused


class Lockstep:
    """The simulated clock: :meth:`hold` says whether it must stay, :meth:`advance` moves it on.

    The caller loops: ``reason = hold(wall)``; if None, ``t = advance(wall)``,
    publish ``t`` on /clock and step the simulation to it (on a frame time,
    :attr:`frame_due`, publishing the pose the camera renders); else wait a
    little (handling the bus) and ask again.  :meth:`on_frame` and
    :meth:`on_answer` take the stamps [ns] of published frames and answers.
    """

    frame_due = False   # the last advance landed on a frame time

    def __init__(self, params: LockstepParams, start_ns=0):
        self.params = params.check()
        self.step_ns = int(round(params.step * NS))
        self.latency_ns = int(round(params.answer_latency * NS))
        self.now_ns = int(start_ns)
        # The clock starts at start_ns; the first frame time is the first one after it.
        self.next_frame = frame_index_at_or_after(self.now_ns + 1, params.frame_rate)
        self.pending = collections.deque()  # frame times [ns] reached whose frame and answer are awaited
        self.last_frame_ns = self.last_answer_ns = -1
        self._heard = set()                 # frame times [ns] the camera published a frame stamped on
        self.camera_seen = False
        self.expect_answers = False
        self.paused = False
        self.stats = LockstepStats()
        self._hold_since = None             # [s wall] when the current hold began
        self._hold_reason = None
        self._last_wall = None
        self._start = None                  # (wall s, sim ns) of the first advance: the rate cap's origin

    @property
    def now(self):
        """Simulated time [s]."""
        return self.now_ns / NS

    # --- what the simulation hears --------------------------------------------------------
    def on_frame(self, stamp_ns):
        """The camera published the frame stamped ``stamp_ns`` (and so passed every earlier frame time)."""
        self.camera_seen = True
        stamp_ns = int(stamp_ns)
        self.last_frame_ns = max(self.last_frame_ns, stamp_ns)
        # A later frame passes the hold too (a camera that skipped must not stop the clock), but it is
        # counted: a frame time rendered from another pose breaks the lockstep's promise of exact frames.
        if is_frame_time(stamp_ns, self.params.frame_rate):
            self._heard.add(stamp_ns)
        else:
            self.stats.frames_off_time += 1

    def on_answer(self, stamp_ns):
        """The chain answered the frame stamped ``stamp_ns`` (and so every earlier one)."""
        self.last_answer_ns = max(self.last_answer_ns, int(stamp_ns))

    def set_expect_answers(self, expect):
        """Answers are expected (a memory is loaded) or not (then none is awaited)."""
        self.expect_answers = bool(expect)

    def pause(self, paused):
        self.paused = bool(paused)

    # --- the clock ------------------------------------------------------------------------
    def _due_reason(self):
        """What the oldest due frame time still waits for ("camera", "answer"), or None; drops done ones."""
        while self.pending and self.now_ns >= self.pending[0] + self.latency_ns:
            t = self.pending[0]
            if self.camera_seen and self.last_frame_ns < t:
                return "camera"
            if self.expect_answers and self.last_answer_ns < t:
                return "answer"
            self._drop_pending()
        return None

    def _drop_pending(self, missed=False):
        t = self.pending.popleft()
        if self.camera_seen and not missed and t not in self._heard:
            self.stats.frames_skipped += 1
        self._heard = {s for s in self._heard if s > t}

    def _reason(self, wall):
        if self.paused:
            return "paused"
        reason = self._due_reason()
        if reason is not None:
            return reason
        if self.params.rate_cap > 0 and self._start is not None:
            wall0, sim0 = self._start
            if (self._next_ns() - sim0) / NS > self.params.rate_cap * (wall - wall0):
                return "rate"
        return None

    def hold(self, wall):
        """Why the clock must stay at :attr:`now_ns` at wall time ``wall`` [s], or None to advance."""
        self._account(wall)
        reason = self._reason(wall)
        if reason != self._hold_reason:
            self._hold_reason, self._hold_since = reason, wall
        timeout = {"camera": self.params.frame_timeout, "answer": self.params.answer_timeout}.get(reason)
        if timeout is not None and wall - self._hold_since >= timeout:
            if reason == "camera":
                self.stats.frames_missed += 1
            else:
                self.stats.answers_missed += 1
            self._drop_pending(missed=reason == "camera")
            self._hold_reason = None
            return self.hold(wall)
        return reason

    def _account(self, wall):
        if self._last_wall is not None and self._hold_reason is not None:
            field = {"camera": "held_camera_s", "answer": "held_answer_s", "rate": "held_rate_s",
                     "paused": "held_paused_s"}[self._hold_reason]
            setattr(self.stats, field, getattr(self.stats, field) + max(0.0, wall - self._last_wall))
        self._last_wall = wall

    def _next_ns(self):
        nxt = min(self.now_ns + self.step_ns, frame_time_ns(self.next_frame, self.params.frame_rate))
        if self.pending and self.pending[0] + self.latency_ns > self.now_ns:
            nxt = min(nxt, self.pending[0] + self.latency_ns)
        return nxt

    def advance(self, wall):
        """Step simulated time to the next step, frame time or due point; returns it [ns].

        Call only when :meth:`hold` said None.
        """
        if self._start is None:
            self._start = (wall, self.now_ns)
        self.now_ns = self._next_ns()
        self.stats.steps += 1
        self._hold_reason = None
        self.frame_due = self.now_ns == frame_time_ns(self.next_frame, self.params.frame_rate)
        if self.frame_due:
            self.next_frame += 1
            self.pending.append(self.now_ns)   # the truth at this stamp is published after this call
        return self.now_ns

    def factor(self, wall):
        """Simulated seconds per wall second since the first advance (None before)."""
        if self._start is None or wall <= self._start[0]:
            return None
        return (self.now_ns - self._start[1]) / NS / (wall - self._start[0])


class FrameClock:
    """The camera's side: which ground-truth stamps [ns] are frames to render."""

    def __init__(self, rate):
        if isinstance(rate, bool) or not isinstance(rate, (int, float)) or not (math.isfinite(rate) and rate > 0):
            raise LockstepError(f"sim_camera: rate must be > 0 frames/s, got {rate!r}")
        self.rate = float(rate)
        self.next_frame = None

    def due(self, stamp_ns):
        """Whether the pose stamped ``stamp_ns`` is a frame (the first at or after the next frame time)."""
        if self.next_frame is None:   # the first pose heard: the first frame is the first frame time from it
            self.next_frame = frame_index_at_or_after(int(stamp_ns), self.rate)
        if stamp_ns < frame_time_ns(self.next_frame, self.rate):
            return False
        # A skipped frame time (the chair gave up waiting) is not caught up: the next one is after this stamp.
        self.next_frame = frame_index_at_or_after(int(stamp_ns) + 1, self.rate)
        return True


class LiveInput:
    """A periodic input the clock waits for, such as the velocity controller's 50 Hz joystick command.

    The camera and the localizer are awaited at frame times; a command
    published on a node's own timer is not, and on a loaded machine the
    clock ran on while that node was starved: the xeno interface's command
    went older than its 0.1 s timeout, the chair braked and the velocity
    controller's disagreement stop held it (a lost-suite run, 2026-12-24).
    Once heard, :meth:`holds` keeps the clock at ``now_ns`` until a message
    stamped at least ``now_ns - lag_ns`` came, for at most ``wait_s`` wall
    seconds; after ``dead_after`` such give-ups in a row the input counts as
    gone (a node killed in a stop trial) and is not waited for until it is
    heard again.  Never heard: never waited for.
    """

    def __init__(self, lag_ns, wait_s=0.5, dead_after=3):
        if not (lag_ns >= 0 and wait_s > 0 and dead_after >= 1):
            raise LockstepError(f"live input: lag {lag_ns!r} ns, wait {wait_s!r} s, dead after {dead_after!r}")
        self.lag_ns, self.wait_s, self.dead_after = int(lag_ns), float(wait_s), int(dead_after)
        self.last_ns = None          # newest stamp heard [ns]
        self.gave_up = 0             # give-ups in a row
        self.missed = 0              # give-ups in all
        self._since = None           # (now_ns, wall) of the current hold

    def heard(self, stamp_ns):
        stamp_ns = int(stamp_ns)
        self.last_ns = stamp_ns if self.last_ns is None else max(self.last_ns, stamp_ns)
        if self._since is None or stamp_ns >= self._since[0] - self.lag_ns:
            self.gave_up = 0

    def holds(self, now_ns, wall):
        """Whether the clock must stay at ``now_ns`` [ns] at wall time ``wall`` [s]."""
        if self.last_ns is None or self.last_ns >= now_ns - self.lag_ns or self.gave_up >= self.dead_after:
            self._since = None
            return False
        if self._since is None or self._since[0] != now_ns:
            self._since = (now_ns, wall)
        if wall - self._since[1] < self.wait_s:
            return True
        self.gave_up += 1
        self.missed += 1
        self._since = None
        return False
