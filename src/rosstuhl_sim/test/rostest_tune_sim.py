#!/usr/bin/env python3
"""rostest: ``rosrun rosstuhl_base tune`` on the simulated chair with changed dynamics (tune_sim.test).

The chair of tune_sim.test has weaker, slower, lopsided motors (motor gain 0.6, a 0.4 s motor
time constant the default chair does not have, the left wheel 10 % stronger than the right).
The tune runs as a user runs it, a process of its own driving through cmd_vel, velocity_controller,
xeno_interface and stop_multiplexer, with this test's stop button (stop/user_stop at 50 Hz) the
one stop source:

1. without a live stop source it refuses, and nothing moves;
2. it drives its plan with the shipped gains and again with the tuned ones, in one run; judged
   here from sim/ground_truth (not the tune's own odometry), every step misses a target with the
   shipped gains and meets all with the tuned ones (rise <= 1 s, overshoot <= 10 %, steady-state
   error <= 0.03 m/s or 0.05 rad/s); the gains are in the profile copy, which rosstuhl_bringup's
   validation accepts, and in the running controller;
3. the stop button pressed during a step stops the chair within the safety table's 0.5 s
   (ground truth) and ends the tune at once (status 4); released, the chair stays still.
"""
import os
import shutil
import subprocess
import threading
import time
import unittest

import rospkg
import rospy
import rostest
from dynamic_reconfigure.client import Client
from geometry_msgs.msg import Twist
from nav_msgs.msg import Odometry
from std_msgs.msg import Bool, String

from rosstuhl_base.msg import XenoStatus
from rosstuhl_base.topic_probe import Latest
from rosstuhl_base.tune import GAIN_NAMES, TuneParams, step_metrics
from rosstuhl_bringup.profile import load_profile
from rosstuhl_sim.safety_trials import TARGET_S

PARAMS = TuneParams()
SCRATCH = os.environ.get("ROSSTUHL_TEST_SCRATCH", "/tmp")


class Record:
    """(arrival time, linear, angular) of a Twist or Odometry topic."""

    def __init__(self, topic, kind):
        self.rows, self.lock = [], threading.Lock()
        rospy.Subscriber(topic, kind, self.on_msg, queue_size=100)

    def on_msg(self, msg):
        twist = msg.twist.twist if hasattr(msg, "twist") else msg
        with self.lock:
            self.rows.append((time.monotonic(), twist.linear.x, twist.angular.z))

    def between(self, start, end):
        with self.lock:
            return [r for r in self.rows if start <= r[0] <= end]


class StopButton(threading.Thread):
    """stop/user_stop at 50 Hz while ``publishing``: ``pressed`` True is the button down."""

    def __init__(self):
        super().__init__(daemon=True)
        self.pub = rospy.Publisher("stop/user_stop", Bool, queue_size=1)
        self.pressed, self.publishing = False, False

    def run(self):
        while not rospy.is_shutdown():
            if self.publishing:
                try:
                    self.pub.publish(Bool(self.pressed))
                except rospy.ROSException:   # shutting down
                    return
            time.sleep(0.02)


def steps_of(commands):
    """[(onset time, axis, level)] of the held steps in ``commands`` (rows of :class:`Record`)."""
    steps, run = [], None
    for t, linear, angular in commands + [(None, 0.0, 0.0)]:
        key = ("linear", linear) if linear else ("angular", angular) if angular else None
        if run is not None and key != run[1]:
            if run[2] - run[0] >= PARAMS.hold - 0.2:
                steps.append((run[0], *run[1]))
            run = None
        if key is not None and run is None:
            run = [t, key, t]
        elif run is not None:
            run[2] = t
    return steps


def judge(truth, commands):
    """[(axis, level, StepMetrics)] of every step in ``commands``, from the ground truth."""
    out = []
    for onset, axis, level in steps_of(commands):
        rows = truth.between(onset, onset + PARAMS.hold)
        values = [r[1] if axis == "linear" else r[2] for r in rows]
        out.append((axis, level, step_metrics([r[0] - onset for r in rows], values, level, PARAMS.hold,
                                              PARAMS.ss_window)))
    return out


# A loaded CI machine delays topics: the tune's watch allows 1 s of silence here (0.5 s by default).
TUNE = ["rosrun", "rosstuhl_base", "tune", "stale_s:=1.0"]


def run_tune(*args, timeout=200.0):
    proc = subprocess.run(TUNE + list(args), capture_output=True, text=True, timeout=timeout)
    rospy.loginfo(f"tune {' '.join(args)}: status {proc.returncode}\n{proc.stdout}\n{proc.stderr}")
    return proc


class TuneSimTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.truth = Record("sim/ground_truth", Odometry)
        cls.commands = Record("cmd_vel", Twist)
        cls.phases = []
        rospy.Subscriber("tune/phase", String, lambda m: cls.phases.append((time.monotonic(), m.data)))
        cls.button = StopButton()
        cls.button.start()
        Latest("xeno/status", XenoStatus).wait(lambda m: m.autonomous_mode_enabled and not m.stopped, 60.0,
                                               "the sim chair autonomous")
        Latest("global_stop", Bool).wait(lambda m: True, 30.0, "stop_multiplexer")

    def phase_time(self, prefix, after=0.0):
        """When the last phase starting with ``prefix`` came (after ``after``)."""
        return [t for t, text in self.phases if text.startswith(prefix) and t >= after][-1]

    def test_1_no_live_stop_source_no_tune(self):
        start = time.monotonic()
        proc = run_tune(timeout=60.0)
        self.assertEqual(proc.returncode, 3, proc.stderr)
        self.assertIn("tune refused: no live stop source", proc.stderr)
        self.assertEqual([r for r in self.commands.between(start, time.monotonic()) if r[1:] != (0.0, 0.0)], [])

    def test_2_tuned_gains_meet_the_targets_the_shipped_ones_miss(self):
        self.button.pressed, self.button.publishing = False, True
        profile = os.path.join(SCRATCH, "tune_sim_profile.yaml")
        shipped_profile = os.path.join(rospkg.RosPack().get_path("rosstuhl_bringup"), "config/profiles/sim.yaml")
        shutil.copy(shipped_profile, profile)
        start = time.monotonic()
        proc = run_tune(f"profile:={profile}")
        self.assertEqual(proc.returncode, 0, proc.stderr)
        # The shipped gains' pass ends where the first tuned pass begins; the verdict is the last tuned pass's
        # (a pass the machine spoilt is driven once more, the tune's retries).
        first_tuned = [t for t, text in self.phases if text.startswith("tune: pass 2") and t >= start][0]
        second = self.phase_time("tune: pass 2", start)
        shipped = judge(self.truth, self.commands.between(start, first_tuned))
        tuned = judge(self.truth, self.commands.between(second, time.monotonic()))
        rows = [f"{axis} {level:+.1f}: shipped {a} | tuned {b}" for (axis, level, a), (_, _, b) in zip(shipped, tuned)]
        rospy.loginfo("tune_sim: ground truth\n" + "\n".join(rows))
        self.assertEqual([(a, lv) for a, lv, _ in shipped], [("linear", 0.2), ("linear", 0.4), ("angular", 0.3),
                                                             ("angular", -0.3)])
        self.assertEqual([(a, lv) for a, lv, _ in tuned], [(a, lv) for a, lv, _ in shipped])
        for (axis, level, before), (_, _, after) in zip(shipped, tuned):
            self.assertFalse(before.meets(PARAMS.targets, axis), f"shipped gains on {axis} {level}: {before}")
            self.assertTrue(after.meets(PARAMS.targets, axis), f"tuned gains on {axis} {level}: {after}")
        checked = load_profile(profile, rospkg.RosPack().get_path)
        running = Client("velocity_controller", timeout=10.0).get_configuration(timeout=10.0)
        for name in GAIN_NAMES:
            self.assertAlmostEqual(getattr(checked.base, name), running[name], places=3, msg=name)
        self.assertNotAlmostEqual(checked.base.ff_linear, 0.9, places=2)
        self.assertEqual(open(profile + ".bak").read(), open(shipped_profile).read())

    def test_3_the_stop_button_aborts_the_tune(self):
        self.button.pressed, self.button.publishing = False, True
        start = time.monotonic()
        proc = subprocess.Popen(TUNE + ["write:=false"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        try:
            deadline = time.monotonic() + 60.0
            while not any(t >= start and text.startswith("tune: pass 1") for t, text in self.phases):
                self.assertLess(time.monotonic(), deadline, "the tune did not start")
                time.sleep(0.05)
            while not (self.truth.rows and self.truth.rows[-1][1] > 0.15):
                self.assertLess(time.monotonic(), deadline, "the tune did not drive")
                time.sleep(0.01)
            pressed = time.monotonic()
            self.button.pressed = True
            _, err = proc.communicate(timeout=10.0)
            exited = time.monotonic()
        finally:
            if proc.poll() is None:
                proc.kill()
        rospy.loginfo(f"tune_sim: stop button -> tune exit {exited - pressed:.3f} s: {err.strip()}")
        self.assertEqual(proc.returncode, 4, err)
        time.sleep(max(0.0, pressed + 2.0 - time.monotonic()))
        halted = next((t for t, lin, ang in self.truth.between(pressed, time.monotonic())
                       if lin == 0.0 and ang == 0.0), None)
        self.assertIsNotNone(halted, "no standstill within 2 s of the stop button")
        rospy.loginfo(f"tune_sim: stop button -> standstill {halted - pressed:.3f} s (ground truth)")
        # global_stop/sources (who) may come a moment after global_stop itself: then "a stop source".
        self.assertRegex(err, r"tune aborted: global stop \((user_stop|a stop source)\)")
        self.assertLessEqual(halted - pressed, TARGET_S)
        self.assertLess(exited - pressed, 3.0)   # the process, rospy's shutdown included
        self.button.pressed = False
        time.sleep(3.0)                    # released (and the multiplexer's 1 s hold over): nothing resumes
        moving = [r for r in self.truth.between(halted, time.monotonic()) if r[1:] != (0.0, 0.0)]
        self.assertEqual(moving, [])
        self.assertEqual([r for r in self.commands.between(pressed + 0.1, time.monotonic()) if r[1:] != (0.0, 0.0)],
                         [])


if __name__ == "__main__":
    rospy.init_node("tune_sim_test")
    rostest.rosrun("rosstuhl_sim", "tune_sim", TuneSimTest)
