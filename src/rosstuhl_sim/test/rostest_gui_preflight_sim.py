#!/usr/bin/env python3
"""rostest: on chair.launch chair:=sim the GUI's Remote refuses a repeat while a preflight check fails.

gui_preflight_sim.test brings the stack up with its preflight_node.  Through
rosstuhl_gui.ros_remote.RosRemote (what the GUI, the CLI and the UDP proxy
hold) the test teaches a two-place route with the chair standing (the
teach ends by itself at the last chosen place), waits until the preflight
on /diagnostics has no failing check, then renames the GPS + IMU pty's link
away: preflight reports ``gps: LINK missing`` and ``start_follow`` must
raise naming the check, with no goal sent.  With the link back and the
preflight clear again the same repeat is accepted, then cancelled.
"""
import os
import time
import unittest

import rospy
import rostest

from rosstuhl_gui.remote import RemoteError
from rosstuhl_gui.ros_remote import RosRemote

UP_S = 100.0         # the whole stack up from a cold start on a busy machine
REPORT_S = 30.0      # preflight_node reports every 4 s; a busy machine may take a few


def until(what, condition, limit, remote=None):
    """``condition()`` once true; else an AssertionError naming ``what`` and the preflight last heard."""
    deadline = time.monotonic() + limit
    while time.monotonic() < deadline and not rospy.is_shutdown():
        value = condition()
        if value:
            return value
        time.sleep(0.5)
    last = remote.preflight() if remote is not None else None
    heard = "no preflight heard" if last is None else "; ".join(c.text() for c in last.checks if c.level != "ok")
    raise AssertionError(f"{what}: not within {limit:.0f} s (last preflight: {heard or 'all ok'})")


class GuiPreflightSimTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.remote = RosRemote(timeout=30.0)
        cls.link = rospy.get_param("~gps_imu_link")
        t0 = time.monotonic()
        until("the chair's status", lambda: cls.remote.status(timeout=5.0).can_connected, UP_S)
        cls.first = until("a preflight with no failing check",
                          lambda: (lambda p: p if p is not None and not p.failing else None)(cls.remote.preflight()),
                          max(10.0, UP_S - (time.monotonic() - t0)), cls.remote)
        rospy.loginfo("gui_preflight_sim: up after %.1f s: %s", time.monotonic() - t0, cls.first.summary())

    @classmethod
    def tearDownClass(cls):
        if os.path.lexists(cls.link + ".away"):
            os.rename(cls.link + ".away", cls.link)
        cls.remote.close()

    def test_1_teaching_ends_by_itself_at_the_last_chosen_place(self):
        r = self.remote
        session = r.start_teach("gate", places=["gp_start", "gp_end"])
        self.assertIsNone(r.mark_place())                 # gp_start
        self.assertTrue(r.teach_state().next_is_last)
        time.sleep(2.0)
        result = r.mark_place()                            # gp_end: the session stops and is filtered
        self.assertIsNotNone(result)
        self.assertEqual((result.session, result.places), (session, ("gp_start", "gp_end")))
        self.assertGreaterEqual(result.snapshot_count, 2)
        self.assertIsNone(r.teach_state())
        until("the indexer lists the route", lambda: "gp_end" in r.places(rescan=True), 30.0)

    def test_2_a_failing_check_refuses_the_repeat(self):
        os.rename(self.link, self.link + ".away")
        try:
            failing = until("preflight: gps fails", lambda: (lambda p: p is not None and any(
                c.name == "gps" for c in p.failing))(self.remote.preflight()), REPORT_S, self.remote)
            self.assertTrue(failing)
            with self.assertRaises(RemoteError) as raised:
                self.remote.start_follow(["gp_start", "gp_end"])
            text = str(raised.exception)
            self.assertTrue(text.startswith(f"follow: repeat refused: preflight check gps fails: gps: {self.link} "
                                            "missing -> check the GPS + IMU board's cable"), text)
            self.assertFalse(self.remote.is_following())
            self.assertIsNone(self.remote.wait(0.0))       # no goal was ever sent by this Remote
        finally:
            os.rename(self.link + ".away", self.link)

    def test_3_the_repeat_is_allowed_when_the_preflight_is_ok_again(self):
        until("preflight clear again", lambda: (lambda p: p is not None and not p.failing)(self.remote.preflight()),
              REPORT_S, self.remote)
        self.assertTrue(self.remote.repeat_gate().allowed)
        preview = self.remote.start_follow(["gp_start", "gp_end"])
        self.assertEqual(preview.places, ("gp_start", "gp_end"))
        self.remote.cancel()
        self.assertIsNotNone(self.remote.wait(10.0))


if __name__ == "__main__":
    rospy.init_node("gui_preflight_sim_test")
    rostest.rosrun("rosstuhl_sim", "gui_preflight_sim", GuiPreflightSimTest)
