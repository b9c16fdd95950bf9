#!/usr/bin/env python3
"""rostest: rostest_closed_loop's tests on lockstep simulated time, and a clock paused mid-repeat.

The pause: while the chair follows the route, ``sim_chair/pause`` holds the
clock for ``~pause_s`` wall seconds.  No simulated time may pass, no node may
stop the chair (``global_stop`` stays false, ``xeno/status`` not stopped),
abort the goal or log a timeout (``/rosout``) in that time, and once the
clock goes on the repeat completes as the unpaused one did.

Throughout, every camera frame must be stamped on a frame time of the
camera's rate and none skipped: the lockstep renders the pose of each frame
time, not a later one (sim_camera once lost up to half of them to a
one-pose queue).
"""
import re
import threading
import time

import numpy as np
import rospy
import rostest
from actionlib_msgs.msg import GoalStatus
from rosgraph_msgs.msg import Log
from std_msgs.msg import Bool
from std_srvs.srv import SetBool

from omnicam.msg import OmniCameraInfo
from rosstuhl_base.msg import XenoStatus
from rostest_closed_loop import CI_TARGETS, ClosedLoopTest, alive
from rosstuhl_sim.lockstep import frame_index_at_or_after, is_frame_time
from rosstuhl_sim.route_geometry import Polyline
from rosstuhl_sim.sim_chair_client import repeat
from rosstuhl_sim.sim_report import Track, measure

# What a node says when its clock ran out on something (stop sources, commands, watchdogs, the localizer).
TIMED_OUT = re.compile(r"time[d ]?out|timeout|silent|stale|lapse|no .* for|too old|lost", re.IGNORECASE)


class Watch:
    """What the system says while the clock stands: stops, stopped status, log lines."""

    def __init__(self):
        self.lock = threading.Lock()
        self.stops, self.stopped, self.logs = [], [], []
        self.recording = False
        rospy.Subscriber("global_stop", Bool, lambda m: self.add(self.stops, m.data), queue_size=50)
        rospy.Subscriber("xeno/status", XenoStatus, lambda m: self.add(self.stopped, m.stopped), queue_size=50)
        rospy.Subscriber("/rosout_agg", Log, lambda m: self.add(self.logs, f"{m.name}: {m.msg}"), queue_size=200)

    def add(self, where, value):
        with self.lock:
            if self.recording:
                where.append(value)

    def record(self, on):
        with self.lock:
            self.recording = on
            if on:
                self.stops, self.stopped, self.logs = [], [], []


class FrameStamps:
    """Counts the camera's frames (their omni_info) stamped on a frame time of ``rate`` and off one."""

    def __init__(self, rate):
        self.rate, self.on_time, self.off_time, self.off = rate, 0, 0, []
        self.last, self.skipped = None, []    # the last frame time heard (index); frame times passed without a frame
        rospy.Subscriber("sensors/omnicamera/omni_info", OmniCameraInfo, self.on_info, queue_size=200)

    def on_info(self, msg):
        t = msg.header.stamp.to_nsec()
        if is_frame_time(t, self.rate):
            k = frame_index_at_or_after(t, self.rate)
            self.on_time += 1
            if self.last is not None and k > self.last + 1:
                self.skipped.append((t / 1e9, k - self.last - 1))
            self.last = k
        else:
            self.off_time += 1
            self.off.append((self.on_time, t / 1e9))


FRAMES = None


class ClosedLoopSimTimeTest(ClosedLoopTest):
    def test_0_the_clock_is_the_simulators(self):
        self.assertTrue(rospy.get_param("/use_sim_time"))
        t0, w0 = rospy.get_time(), time.monotonic()
        time.sleep(1.0)
        rospy.loginfo("closed loop sim time: %.2f simulated s in %.2f wall s", rospy.get_time() - t0,
                      time.monotonic() - w0)
        self.assertGreater(rospy.get_time(), t0)

    def test_2b_a_paused_clock_stops_nothing_and_the_repeat_completes(self):
        # Before test_3/test_4: test_4's stop/user_stop falls silent when it ends, which the stop
        # multiplexer takes as a stop for good (the safe side), so no repeat can follow it.
        watch, pause = Watch(), rospy.ServiceProxy("sim_chair/pause", SetBool)
        c, pause_s = self.chair, float(rospy.get_param("~pause_s", 6.0))
        result = {}

        def pause_when_driving():
            c.wait_for("the chair driving", lambda: c.truth is not None and c.truth[4] > 0.2, 120, alive)
            c.sleep(3.0)
            watch.record(True)
            pause(True)
            # After the call returned: the clock stands from here (it ran on while the call travelled, 0.06
            # simulated s once on a busy machine, and that is no failure of the pause).
            time.sleep(0.1)
            result["before"] = rospy.get_time()
            time.sleep(pause_s)      # wall seconds: the point of the test
            result["during"] = rospy.get_time() - result["before"]
            result["state"] = c.client.get_state()
            watch.record(False)
            result["watch"] = (list(watch.stops), list(watch.stopped), list(watch.logs))
            pause(False)

        thread = threading.Thread(target=pause_when_driving, daemon=True)
        thread.start()
        state, res, track, hyps, ended = repeat(c, self.scenario, self.teaching, self.progress, alive)
        thread.join(10)
        stops, stopped, logs = result["watch"]
        rospy.loginfo("closed loop sim time: paused %.0f wall s, %.3f simulated s passed; %d global_stop, "
                      "%d status, %d log lines", pause_s, result["during"], len(stops), len(stopped), len(logs))
        self.assertLess(result["during"], 0.05)
        self.assertEqual(result["state"], GoalStatus.ACTIVE)
        self.assertFalse(any(stops), stops)
        self.assertFalse(any(stopped), stopped)
        self.assertEqual([line for line in logs if TIMED_OUT.search(line)], [])
        self.assertEqual(state, GoalStatus.SUCCEEDED, res.reason if res else state)
        taught = Polyline(np.asarray(self.teaching.taught_xy))
        r = measure(taught, {k: tuple(v) for k, v in self.teaching.places_xy.items()}, Track.from_rows(track),
                    self.scenario.itinerary, res.success, res.reason, list(res.places_reached), end_time=ended,
                    targets=CI_TARGETS)
        rospy.loginfo("closed loop sim time, paused repeat: %s", r.summary())
        self.assertTrue(r.completed, r.summary())

    def test_9_every_frame_is_stamped_on_a_frame_time(self):
        rospy.loginfo("closed loop sim time: %d frames on frame times, %d off (after how many on, stamp): %s; "
                      "frame times skipped (stamp after, how many): %s", FRAMES.on_time, FRAMES.off_time,
                      FRAMES.off[:10], FRAMES.skipped[:10])
        self.assertGreater(FRAMES.on_time, 500)
        self.assertEqual(FRAMES.off_time, 0, FRAMES.off[:10])
        self.assertEqual(FRAMES.skipped, [])


if __name__ == "__main__":
    rospy.init_node("closed_loop_sim_time_test")
    FRAMES = FrameStamps(float(rospy.get_param("/sim_camera/rate", 8.0)))
    rostest.rosrun("rosstuhl_sim", "closed_loop_sim_time", ClosedLoopSimTimeTest)
