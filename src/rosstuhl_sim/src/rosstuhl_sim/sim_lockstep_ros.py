"""sim_chair's lockstep mode on ROS: the :class:`rosstuhl_sim.lockstep.Lockstep` clock with its topics.

sim_chair_node builds one when ``~lockstep`` is set: it publishes ``/clock``,
hears the camera's frames (``sensors/omnicamera/omni_info``, small, sent
after each image), the chain's answers (``~answer_topic``: any message
type with a Header first, only its stamp is read) and whether a memory is
loaded (``visual_navigation/aligner/memory``), and offers ``~pause``.
"""
import struct
import threading
import time
import warnings

import rospy
from rosgraph_msgs.msg import Clock
from std_srvs.srv import SetBool, SetBoolResponse

from omnicam.msg import OmniCameraInfo
from rosstuhl_nav.msg import MemoryLayout
from rosstuhl_sim.lockstep import NS, Lockstep, LockstepParams

# The clock starts at 1 s: ROS time 0 means "no clock yet" to every rospy node.
START_NS = NS
# [s wall] longest wait for the xeno interface's answer to one joystick frame.  It answers in about a
# millisecond; 0.05 s was too short on a loaded machine (load 6 on 2 cores): simulated time ran on
# without the chain's commands, the power module braked and the velocity controller's disagreement
# stop held the chair (families suite, 2026-12-24).
CAN_ANSWER_WAIT = 0.5
# After this many unanswered frames in a row the interface counts as gone (killed in a stop trial, or
# not started): no wait until it answers again, so a dead link does not slow the simulation 25-fold.
CAN_DEAD_AFTER = 3


def header_stamp_ns(buff):
    """The stamp [ns] of a serialized message that begins with a std_msgs/Header (seq, secs, nsecs)."""
    _seq, secs, nsecs = struct.unpack_from("<III", buff)
    return secs * NS + nsecs


def lockstep_params():
    camera = rospy.get_param("~camera", "sim_camera")
    return LockstepParams(step=float(rospy.get_param("~lockstep_step", 0.02)),
                          frame_rate=float(rospy.get_param(f"{camera}/rate", 8.0)),
                          answer_latency=float(rospy.get_param("~answer_latency", 0.125)),
                          frame_timeout=float(rospy.get_param("~frame_timeout", 5.0)),
                          answer_timeout=float(rospy.get_param("~answer_timeout", 2.0)),
                          rate_cap=float(rospy.get_param("~rate_cap", 0.0))).check("sim_chair")


class LockstepClockNode:
    """The simulated clock of sim_chair with its subscriptions; :meth:`spin` runs the simulation on it."""

    def __init__(self):
        self.lock = Lockstep(lockstep_params(), start_ns=START_NS)
        self.mutex = threading.Lock()       # the callbacks' threads and the loop share the clock
        # Published without a queue: the loop writes each /clock to every node's socket itself.  With a
        # queue, rospy wakes one writer thread per subscriber (every node) for each step, and publishing
        # took 4.3 ms of the loop's wall time per 0.02 s step on 2 cores (1.6 ms without; docs/performance.md).
        # A /clock message is 12 bytes: a subscriber that stopped reading fills its socket buffer only
        # after thousands of steps.
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", SyntaxWarning)   # rospy's nudge towards queue_size
            self.clock_pub = rospy.Publisher("/clock", Clock, queue_size=None)
        rospy.Subscriber("sensors/omnicamera/omni_info", OmniCameraInfo, self.locked(
            lambda m: self.lock.on_frame(m.header.stamp.to_nsec())), queue_size=10)
        rospy.Subscriber(rospy.get_param("~answer_topic", "visual_navigation/localizer/hypothesis"), rospy.AnyMsg,
                         self.locked(lambda m: self.lock.on_answer(header_stamp_ns(m._buff))), queue_size=10)
        rospy.Subscriber("visual_navigation/aligner/memory", MemoryLayout, self.locked(
            lambda m: self.lock.set_expect_answers(m.size > 0)), queue_size=1)
        rospy.Service("~pause", SetBool, self.on_pause)
        self.next_log_ns = START_NS
        self.loop_s = [0.0, 0.0, 0.0]   # [s wall] publishing /clock, stepping, awaiting the CAN answers
        self.can_missed = 0             # joystick frames the interface did not answer within CAN_ANSWER_WAIT
        self.can_unanswered = 0         # ... in a row (CAN_DEAD_AFTER: no more waiting)
        p = self.lock.params
        rospy.loginfo(f"sim_chair: lockstep simulated time, step {p.step} s, frames at {p.frame_rate:g} fps, "
                      f"answers awaited at frame + {p.answer_latency} s, rate cap {p.rate_cap or 'none'}")

    def locked(self, fn):
        def call(msg):
            with self.mutex:
                fn(msg)
        return call

    def on_pause(self, req):
        with self.mutex:
            self.lock.pause(req.data)
        rospy.loginfo(f"sim_chair: clock {'paused' if req.data else 'resumed'} at {self.lock.now:.3f} s")
        return SetBoolResponse(success=True, message="paused" if req.data else "running")

    def now(self):
        """Simulated time [s]."""
        return self.lock.now

    def stamp(self):
        return rospy.Time(self.lock.now_ns // NS, self.lock.now_ns % NS)

    def spin(self, sim, step):
        """Until shutdown: hold or advance the clock, publish it, ``step(now, frame_due)`` the simulation.

        Wall time here is the lockstep's own (bounded waits, the rate cap): how long to wait, never what
        time it is in the simulation.
        """
        while not rospy.is_shutdown():
            with self.mutex:
                reason = self.lock.hold(time.monotonic())
                if reason is None:
                    self.lock.advance(time.monotonic())
                frame_due = self.lock.frame_due
            if reason is not None:
                sim.receive(0.002)          # the bus is heard while the clock stands
                continue
            t0 = time.monotonic()
            self.clock_pub.publish(Clock(clock=self.stamp()))
            t1 = time.monotonic()
            sent, obeyed = sim.joystick_frames_sent, sim.counters.frames_obeyed
            step(self.now(), frame_due)
            t2 = time.monotonic()
            self.await_can(sim, sent, obeyed)
            self.loop_s[0] += t1 - t0
            self.loop_s[1] += t2 - t1
            self.loop_s[2] += time.monotonic() - t2
            self.log_stats()

    def await_can(self, sim, sent, obeyed):
        """The xeno interface answers each redirected joystick frame with one 0x081: wait for it (bounded)."""
        redirected = sim.joystick_id != sim.profile.joystick_active_id
        if not (redirected and sim.joystick_frames_sent > sent):
            sim.receive(0.0)
            return
        wait = CAN_ANSWER_WAIT if self.can_unanswered < CAN_DEAD_AFTER else 0.0
        end = time.monotonic() + wait
        sim.receive(0.0)
        while sim.counters.frames_obeyed == obeyed and time.monotonic() < end and not rospy.is_shutdown():
            sim.receive(0.002)
        if sim.counters.frames_obeyed != obeyed:
            self.can_unanswered = 0
        else:
            self.can_unanswered += 1
            self.can_missed += wait > 0

    def log_stats(self):
        """One line every 60 simulated seconds: the factor so far and where the wall time went."""
        if self.lock.now_ns < self.next_log_ns:
            return
        self.next_log_ns = self.lock.now_ns + 60 * NS
        factor, s = self.lock.factor(time.monotonic()), self.lock.stats
        rospy.loginfo(f"sim_chair: lockstep at {self.lock.now:.1f} s, {factor or 0:.2f}x real time; held for "
                      f"frames {s.held_camera_s:.1f} s, answers {s.held_answer_s:.1f} s, rate cap "
                      f"{s.held_rate_s:.1f} s, paused {s.held_paused_s:.1f} s wall; missed {s.frames_missed} "
                      f"frames, {s.answers_missed} answers; {s.frames_skipped} frame times skipped, "
                      f"{s.frames_off_time} frames off time, {self.can_missed} CAN answers; "
                      f"publishing /clock {self.loop_s[0]:.1f} s, "
                      f"stepping {self.loop_s[1]:.1f} s, awaiting CAN answers {self.loop_s[2]:.1f} s")
