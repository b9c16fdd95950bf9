#!/usr/bin/env python3
"""rostest of the stop paths and the sim's CAN end under abuse (docs/base.md, Safety behaviour).

Two trials of every stop path (the full table: ``rosrun rosstuhl_sim safety_table``), each
to standstill within 0.5 s by the ground truth; 10^5 random bytes on the encoder line while
driving at 0.3 m/s change the odometry by < 2 % and < 0.05 rad against the same drive
without them, and at standstill by < 0.05 m and rad; the true speed stays within 0.02 m/s
of the limits, also with cmd_vel above them; a stranger's well-formed
joystick frames do not move the chair; a flood on the sim's port does not stop its loop.
"""
import socket
import time
import unittest
from urllib.parse import urlsplit

import rospy
import rostest
import xenocan
from std_msgs.msg import String

from rosstuhl_base.msg import SerialStats
from rosstuhl_sim.msg import SimStats
from rosstuhl_sim.safety_trials import TARGET_S, Trials, noise_row, standstill_times, table
from rosstuhl_base.topic_probe import Latest


class SafetyTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.trials = Trials()
        cls.sim_stats = Latest("sim_chair/stats", SimStats)
        cls.odom_stats = Latest("wheel_odometry/stats", SerialStats)
        cls.vc_status = Latest("velocity_controller/status", String)

    @classmethod
    def tearDownClass(cls):
        cls.trials.close()

    def test_1_encoder_noise_and_the_speed_limit(self):
        # Issue 21.4: the same drive without and with 10^5 noise bytes (0.3 m/s, 0.1 rad/s), the
        # noise at standstill, and the true speed from rest with cmd_vel above the 0.5 m/s limit.
        trials = self.trials
        clean = trials.odometry_under_noise(0)
        noisy = trials.odometry_under_noise(100_000)
        still = trials.odometry_under_noise(100_000, linear=0.0)
        peak = trials.speed_limit_peak()
        runs = (("driving, no noise", clean), ("driving, 10^5 noise bytes", noisy),
                ("standstill, 10^5 noise bytes", still))
        rows = [noise_row(what, r) for what, r in runs]
        rospy.loginfo("safety: encoder noise\n" + "\n".join(rows)
                      + f"\nspeed limit: true peak {peak[0]:.3f} m/s, {peak[1]:.3f} rad/s"
                      + f"\nodometry {self.odom_stats.msg}; velocity_controller: {self.vc_status.msg}")
        self.sim_stats.wait(lambda m: m.encoder_noise_bytes >= 200_000, 3.0, "noise sent")
        self.assertEqual(self.odom_stats.msg.format, "framed")
        self.assertGreater(self.odom_stats.msg.garbage_bytes, 150_000)   # most of it read and dropped
        self.assertLess(still["odom_distance"], 0.05)
        self.assertLess(abs(still["odom_turn"]), 0.05)
        # The sim's slip and per-wheel radius error make odometry differ from the ground truth by
        # themselves; what the noise adds is the difference to the clean drive.
        ratio = [r["odom_distance"] / r["truth_distance"] for r in (clean, noisy)]
        self.assertLess(abs(ratio[1] - ratio[0]), 0.02, (clean, noisy))
        heading = [r["odom_turn"] - r["truth_turn"] for r in (clean, noisy)]
        self.assertLess(abs(heading[1] - heading[0]), 0.05, (clean, noisy))
        for linear, angular in (clean["peak"], noisy["peak"], peak):
            self.assertLessEqual(linear, 0.52)
            self.assertLessEqual(angular, 0.52)

    def test_2_stop_paths(self):
        results = self.trials.run(2, log=rospy.loginfo)
        rospy.loginfo("safety:\n" + table(results))
        for path, trials in results.items():
            self.assertLessEqual(max(standstill_times(trials)), TARGET_S, f"{path}: {trials}")

    def test_3_a_stranger_cannot_drive_the_sim(self):
        trials = self.trials
        with trials.driver.lock:
            trials.driver.linear = 0.0
        trials.wait(trials.truth.halted, 3.0, "standing")
        before = self.sim_stats.msg.frames_rejected
        port = urlsplit(rospy.get_param("sim_chair/can_url_bound")).port
        profile = xenocan.Profile.load(xenocan.default_profile_path())
        forward = xenocan.Codec(profile).joystick(profile.joystick_active_id, 0, 45).to_wire()
        trials.truth.reset_peak()
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
            for _ in range(100):           # 2 s of a 50 Hz joystick at 45 % forward
                sock.sendto(forward, ("127.0.0.1", port))
                time.sleep(0.02)
        self.assertEqual(trials.truth.peak, (0.0, 0.0))
        self.sim_stats.wait(lambda m: m.frames_rejected >= before + 100, 3.0, "stranger's frames rejected")

    def test_4_a_flood_does_not_starve_the_sim(self):
        trials = self.trials
        port = urlsplit(rospy.get_param("sim_chair/can_url_bound")).port
        seen = trials.truth.count
        sent, end = 0, time.monotonic() + 3.0
        connected = True
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
            datagram = bytes(16)
            while time.monotonic() < end and sent < 400_000:
                for _ in range(200):
                    sock.sendto(datagram, ("127.0.0.1", port))
                sent += 200
                connected = connected and trials.status.can_connected
        truth_rate = (trials.truth.count - seen) / 3.0
        rospy.loginfo(f"safety: flood of {sent} datagrams in 3 s: ground truth at {truth_rate:.0f} Hz, "
                      f"sim stats {self.sim_stats.msg}")
        self.assertGreater(truth_rate, 10.0)   # 50 Hz unflooded; 0 before the bound (it never left receive())
        self.assertTrue(connected, "can_connected went false during the flood")


if __name__ == "__main__":
    rospy.init_node("safety_test")
    rostest.rosrun("rosstuhl_sim", "safety", SafetyTest)
