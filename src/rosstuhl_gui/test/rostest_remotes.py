#!/usr/bin/env python3
"""rostest: the command-line remote and the UDP proxy teach and repeat a route on the real nodes.

recorder, indexer, planner, image_aligner, localizer, controller,
route_following_server, stop_multiplexer and gui.launch's udp_proxy and
route_views run for real; this node plays the camera (rosstuhl_nav's
synthetic world), odometry and the chair's XenoStatus.  Outcomes are read
from the system (recorder's bags through the indexer, the action's states,
global_stop, the proxy's counters), not from the remote under test.
"""
import math
import os
import shutil
import signal
import subprocess
import sys
import threading
import time
import unittest

import rospkg
import rospy
import rostest
from actionlib_msgs.msg import GoalStatusArray
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Path
from rosstuhl_base import proc_stat
from rosstuhl_base.msg import XenoStatus
from std_msgs.msg import Bool, String

sys.path.insert(0, os.path.join(rospkg.RosPack().get_path("rosstuhl_nav"), "test"))
from replay_world import CORNERS, SEED, Camera, repeat_poses  # noqa: E402

from rosstuhl_gui.msg import ProxyStats  # noqa: E402
from rosstuhl_gui.ros_remote import RosRemote  # noqa: E402
from rosstuhl_gui.udp_client import UdpClient, UdpRemote  # noqa: E402
from rosstuhl_gui.udp_protocol import MAX_DATAGRAM, load_key, encode  # noqa: E402
from rosstuhl_nav import synthetic  # noqa: E402
from rosstuhl_nav.srv import Index  # noqa: E402


class RemotesTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.root = rospy.get_param("~storage_root")
        for kind in ("raw", "snapshots", "places"):      # a rerun by hand starts empty too
            folder = os.path.join(cls.root, kind)
            for name in os.listdir(folder) if os.path.isdir(folder) else []:
                os.remove(os.path.join(folder, name))
        taught = synthetic.route(CORNERS, step=0.25)
        cls.taught = taught
        cls.world = synthetic.World(SEED, avoid=synthetic.route(CORNERS, step=0.1)[:, :2])
        cls.cam = Camera()
        cls.cam.odom = _InFrame(cls.cam.odom, "odom", "base_link")     # rviz wants the odometry's frames
        cls.lock = threading.Lock()
        cls.global_stop, cls.sources, cls.stats, cls.paths = [], [], None, []
        cls.seen_goals, cls.active = set(), False
        rospy.Subscriber("global_stop", Bool, cls.on_global_stop)
        rospy.Subscriber("global_stop/sources", String, lambda m: cls.sources.append((rospy.get_time(), m.data)))
        rospy.Subscriber("udp_proxy/stats", ProxyStats, cls.on_stats)
        rospy.Subscriber("visual_navigation/route_views/planned_path", Path, lambda m: cls.paths.append(m))
        cls.matches, cls.driven = [], []
        rospy.Subscriber("visual_navigation/route_views/matched_snapshot", PoseStamped, cls.matches.append)
        rospy.Subscriber("visual_navigation/route_views/driven_path", Path, cls.driven.append)
        rospy.Subscriber("visual_navigation/follow_route/status", GoalStatusArray, cls.on_goal_status)
        cls.status = rospy.Publisher("xeno/status", XenoStatus, queue_size=1)
        cls.running = True
        threading.Thread(target=cls.chair, daemon=True).start()
        cls.cam.wait_for_subscribers()
        rospy.wait_for_service("visual_navigation/recorder/start", 30)
        deadline = time.monotonic() + 30
        while not rospy.has_param("udp_proxy/bound_port"):
            assert time.monotonic() < deadline, "the udp proxy did not start"
            rospy.sleep(0.1)
        cls.address = ("127.0.0.1", rospy.get_param("udp_proxy/bound_port"))
        ros_home = os.environ.get("ROS_HOME") or os.path.expanduser("~/.ros")
        cls.key = load_key(os.path.join(ros_home, "rosstuhl", "udp_proxy.key"))

    @classmethod
    def chair(cls):
        rate = rospy.Rate(10)
        while cls.running and not rospy.is_shutdown():
            cls.status.publish(XenoStatus(autonomous_mode_enabled=True, can_connected=True, gear=2,
                                          battery_percentage=80))
            rate.sleep()

    @classmethod
    def on_global_stop(cls, msg):
        with cls.lock:
            cls.global_stop.append((rospy.get_time(), msg.data))

    @classmethod
    def on_stats(cls, msg):
        cls.stats = msg

    @classmethod
    def on_goal_status(cls, msg):
        cls.seen_goals.update(s.goal_id.id for s in msg.status_list)
        cls.active = any(s.status == s.ACTIVE for s in msg.status_list)

    def remote(self, *args):
        # Its own process group: a Ctrl-C reaches rosrun and the remote together, as in a terminal.
        return subprocess.Popen(["rosrun", "rosstuhl_gui", "remote"] + list(args), stdin=subprocess.PIPE,
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)

    def drive(self, poses, until, rate_hz=8.0, settle=4.0):
        rate = rospy.Rate(rate_hz)
        k, deadline = 0, None
        while not until():
            self.cam.publish(self.world, poses[min(k, len(poses) - 1)])
            k += 1
            if k >= len(poses):
                deadline = deadline or time.monotonic() + settle
                if time.monotonic() > deadline:
                    break
            rate.sleep()
        return until()

    def wait_active(self, proc, timeout=30.0):
        """Until the remote's goal runs (a remote process needs a few seconds to start)."""
        deadline = time.monotonic() + timeout
        while not self.active:
            self.assertIsNone(proc.poll(), "the remote ended before its goal became active")
            self.assertLess(time.monotonic(), deadline, "the remote's goal never became active")
            self.cam.publish(self.world, repeat_poses()[0])
            rospy.sleep(0.1)

    def wait_recording(self, proc, timeout=30.0):
        """Until the recorder has a session open (its raw bag is .active)."""
        raw = os.path.join(self.root, "raw")
        deadline = time.monotonic() + timeout
        while not (os.path.isdir(raw) and any(f.endswith(".active") for f in os.listdir(raw))):
            self.assertIsNone(proc.poll(), "the remote ended before a session started")
            self.assertLess(time.monotonic(), deadline, "no session started")
            rospy.sleep(0.05)

    def test_1_cli_teaches_the_route(self):
        proc = self.remote("teach", "--prefix", "taught", "--places", "A", "B", "C")
        self.wait_recording(proc)
        places = {0: "A", 20: "B", len(self.taught) - 1: "C"}
        rate = rospy.Rate(8)
        for k, pose in enumerate(self.taught):
            self.cam.publish(self.world, pose)
            if k in places:
                rospy.sleep(0.1)
                proc.stdin.write("\n")
                proc.stdin.flush()
            rate.sleep()
        out, err = proc.communicate(timeout=60)
        self.assertEqual(proc.returncode, 0, err)
        self.assertIn("places A B C", out)
        index = rospy.ServiceProxy("visual_navigation/index", Index)(True)
        memories = {m.name: m for m in index.memories}
        self.assertEqual(len(memories), 1, index)
        memory = next(iter(memories.values()))
        self.assertTrue(memory.name.startswith("taught_"))
        self.assertEqual(list(memory.places), ["A", "B", "C"])
        self.assertGreaterEqual(memory.snapshot_count, 15)
        self.assertIn(f"{memory.snapshot_count} snapshots", out)

    def test_2_cli_plans_and_follows(self):
        out = subprocess.run(["rosrun", "rosstuhl_gui", "remote", "plan", "C", "A"], capture_output=True,
                             text=True, timeout=60)
        self.assertEqual(out.returncode, 0, out.stderr)
        self.assertIn("(reversed)", out.stdout)
        bad = subprocess.run(["rosrun", "rosstuhl_gui", "remote", "plan", "A", "Atlantis"], capture_output=True,
                             text=True, timeout=60)
        self.assertEqual(bad.returncode, 1)
        self.assertEqual(len(bad.stderr.strip().splitlines()), 1, bad.stderr)
        self.assertIn("unknown place(s): 'Atlantis'", bad.stderr)
        proc = self.remote("follow", "A", "B", "C")
        self.wait_active(proc)
        self.assertTrue(self.drive(repeat_poses(), lambda: proc.poll() is not None), "follow did not end")
        out, err = proc.communicate(timeout=10)
        self.assertEqual(proc.returncode, 0, out + err)
        self.assertIn("done: reached C", out)
        self.assertIn("reached A", out)
        # route_views published the plan's path: one pose per snapshot, in the odometry frame.
        self.assertTrue(self.paths, "no planned path")
        self.assertEqual(self.paths[-1].header.frame_id, "odom")
        self.assertGreaterEqual(len(self.paths[-1].poses), 15)
        xs = [p.pose.position.x for p in self.paths[-1].poses]
        self.assertAlmostEqual(xs[0], 0.0, delta=0.6)
        self.assertAlmostEqual(max(xs), CORNERS[-1][0], delta=0.5)

    def test_3_ctrl_c_cancels_and_returns_after_the_stop(self):
        proc = self.remote("follow", "A", "C")
        poses = repeat_poses()
        self.wait_active(proc)
        self.drive(poses[:8], lambda: False, settle=0)
        t0 = rospy.get_time()
        os.killpg(proc.pid, signal.SIGINT)
        self.drive(poses[12:], lambda: proc.poll() is not None, settle=5)
        out, err = proc.communicate(timeout=10)
        self.assertEqual(proc.returncode, 1, out + err)
        self.assertIn("stopped: cancelled", out)
        with self.lock:
            self.assertTrue(any(t >= t0 and data for t, data in self.global_stop), "no global stop")

    def test_4_udp_remote_follows_with_hold_to_run(self):
        remote = UdpRemote(UdpClient(self.address, self.key), hold_to_run=True)
        try:
            status = remote.status()
            self.assertTrue(status.autonomous and status.can_connected)
            self.assertEqual(status.battery_percentage, 80)
            self.assertEqual(remote.places(), ["A", "B", "C"])
            watcher = RosRemote()            # another remote sees the route (what the GUI shows)
            remote.start_follow(["A", "B", "C"])
            seen = []
            self.assertTrue(self.drive(repeat_poses(), lambda: seen.append(watcher.current_route()) or
                                       not remote.is_following()))
            result = remote.wait(1)
            self.assertTrue(result.success, result)
            self.assertEqual(result.reason, "reached C")
            routes = [r for r in seen if r is not None]
            self.assertTrue(routes, "the watching RosRemote never saw the route")
            self.assertEqual(routes[-1].places, ("A", "B", "C"))
            self.assertEqual(routes[-1].places_reached[:2], ("A", "B"))
            deadline = time.monotonic() + 3
            while watcher.current_route() is not None and time.monotonic() < deadline:
                rospy.sleep(0.1)
            self.assertIsNone(watcher.current_route())
            # The driver's panel: a switch to user mode is a notice (the GUI shows it).
            from rosstuhl_base.msg import PanelEvent
            panel = rospy.Publisher("xeno/panel_events", PanelEvent, queue_size=1)
            deadline = time.monotonic() + 5
            while panel.get_num_connections() == 0 and time.monotonic() < deadline:
                rospy.sleep(0.05)
            # A first message on a fresh connection can be lost: say it again until it is heard.
            notices = []
            deadline = time.monotonic() + 5
            while not notices and time.monotonic() < deadline:
                panel.publish(PanelEvent(input=PanelEvent.MODE, name="mode", value=0))
                rospy.sleep(0.2)
                notices = watcher.take_notices()
            self.assertTrue(notices, "no notice of the driver taking over")
            self.assertEqual(set(notices), {"the driver took over: user mode"})
            watcher.close()
        finally:
            remote.close()

    def test_5_silent_hold_to_run_client_stops_the_chair(self):
        client = UdpClient(self.address, self.key)
        try:
            client.call("follow", itinerary=["A", "C"], hold_to_run=True)
            poses = repeat_poses()
            with client.hold():                        # keep-alives every 0.05 s, as UdpRemote polls
                self.drive(poses[:6], lambda: False, settle=0)
            t0 = client.last_sent                      # the client's last keep-alive
            stopped = lambda: any(t >= t0 and "udp_proxy" in s for t, s in self.sources)  # noqa: E731
            self.drive(poses[6:], stopped, settle=3)
            self.assertTrue(stopped(), f"stop/udp_proxy never stopped the chair: {self.sources[-3:]}")
            t_stop = next(t for t, s in self.sources if t >= t0 and "udp_proxy" in s)
            timeout = rospy.get_param("udp_proxy/keepalive_timeout")
            rospy.loginfo("hold-to-run: last keep-alive -> global_stop names udp_proxy after %.3f s "
                          "(keepalive_timeout %.2f s)", t_stop - t0, timeout)
            # The stop path from global_stop to standstill takes 0.22-0.25 s (docs/base.md): 0.5 s in all
            # leaves the proxy and the multiplexer 0.25 s; generous here for the shared machine.
            self.assertLess(t_stop - t0, timeout + 0.3)
            deadline = time.monotonic() + 5
            while client.call("progress")["following"] and time.monotonic() < deadline:
                rospy.sleep(0.1)
            progress = client.call("progress")
            self.assertEqual(progress["result"]["reason"], "cancelled")
            deadline = time.monotonic() + 3
            while self.stats.keepalive_stops < 1 and time.monotonic() < deadline:
                rospy.sleep(0.1)         # the counters come at 1 Hz
            self.assertGreaterEqual(self.stats.keepalive_stops, 1)
        finally:
            client.close()

    def test_7_gui_repeats_the_route(self):
        """The Kivy GUI (its own process, under Xvfb) on RosRemote teaches P -> Q, then repeats A -> C."""
        if shutil.which("xvfb-run") is None:
            self.skipTest("xvfb-run is not installed")
        import json
        import tempfile
        out = os.path.join(os.environ.get("ROSSTUHL_TEST_SCRATCH", tempfile.gettempdir()), "gui_ros")
        shutil.rmtree(out, ignore_errors=True)
        home = tempfile.mkdtemp(prefix="kivy_")
        env = dict(os.environ, KIVY_HOME=home, KIVY_NO_ARGS="1", KIVY_NO_CONSOLELOG="1")
        driver = os.path.join(os.path.dirname(os.path.abspath(__file__)), "gui_driver.py")
        proc = subprocess.Popen(["xvfb-run", "-a", "-s", "-screen 0 1280x800x24", sys.executable, driver, out,
                                 "--ros"], env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        # Teach: the GUI marks P, drives 2.5 s, marks Q and finishes, while the camera runs along the route.
        self.wait_recording(proc, timeout=60)
        self.drive(self.taught, lambda: False, settle=0)
        self.wait_active(proc, timeout=60)
        self.drive(repeat_poses(), lambda: proc.poll() is not None, settle=10)
        log = proc.communicate(timeout=30)[0]
        with open(os.path.join(out, "result.json")) as f:
            result = json.load(f)
        self.assertEqual(result["failure"], [], log[-3000:])
        checks = result["checks"]
        self.assertTrue(checks["teach_done"].startswith("taught "), checks["teach_done"])
        memories = rospy.ServiceProxy("visual_navigation/index", Index)(False).memories
        taught = [m for m in memories if list(m.places) == ["P", "Q"]]
        self.assertEqual(len(taught), 1, memories)
        self.assertIn(f"{taught[0].snapshot_count} snapshots", checks["teach_done"])
        self.assertGreaterEqual(taught[0].snapshot_count, 3)
        self.assertEqual(checks["places"], ["A", "B", "C", "P", "Q"])
        self.assertEqual(checks["end"], ["repeat", "arrived: reached C"], log[-3000:])

    def test_8_udp_remote_teaches(self):
        remote = UdpRemote(UdpClient(self.address, self.key))
        try:
            session = remote.start_teach("phone")
            self.assertTrue(session.startswith("phone_"))
            rate = rospy.Rate(8)
            for k, pose in enumerate(self.taught[:16]):
                self.cam.publish(self.world, pose)
                if k in (0, 15):
                    rospy.sleep(0.1)
                    remote.mark_place("D" if k == 0 else "E")
                rate.sleep()
            result = remote.stop_teach()
        finally:
            remote.close()
        self.assertEqual((result.session, result.places), (session, ("D", "E")))
        memory = {m.name: m for m in rospy.ServiceProxy("visual_navigation/index", Index)(True).memories}[session]
        self.assertEqual((list(memory.places), memory.snapshot_count), (["D", "E"], result.snapshot_count))
        self.assertGreaterEqual(result.snapshot_count, 5)

    def test_9_route_views_in_rviz(self):
        """route_views on a real follow (matched snapshot near the camera's pose); rviz renders it once."""
        if shutil.which("Xvfb") is None or shutil.which("rviz") is None:
            self.skipTest("Xvfb or rviz is not installed")
        import numpy as np
        from PIL import ImageGrab
        import rosgraph
        out = os.path.join(os.environ.get("ROSSTUHL_TEST_SCRATCH", "/tmp"), "gui")
        os.makedirs(out, exist_ok=True)
        display = ":%d" % (200 + os.getpid() % 500)
        xvfb = subprocess.Popen(["Xvfb", display, "-screen", "0", "1200x760x24", "-nolisten", "tcp"],
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        config = os.path.join(rospkg.RosPack().get_path("rosstuhl_gui"), "config", "rosstuhl.rviz")
        rviz = subprocess.Popen(["rosrun", "rviz", "rviz", "-d", config, "__name:=rviz_test"],
                                env=dict(os.environ, DISPLAY=display), stdout=subprocess.DEVNULL,
                                stderr=subprocess.DEVNULL)
        client = UdpClient(self.address, self.key)
        try:
            master = rosgraph.Master("/remotes_test")
            deadline = time.monotonic() + 30
            while "/rviz_test" not in [n for _, nodes in master.getSystemState()[0] for n in nodes]:
                self.assertIsNone(rviz.poll(), "rviz exited")
                self.assertLess(time.monotonic(), deadline, "rviz did not come up")
                rospy.sleep(0.2)
            rospy.sleep(2.0)                       # its displays subscribe
            self.paths.clear()
            client.call("follow", itinerary=["A", "C"])
            poses = repeat_poses()
            rate = rospy.Rate(8)
            green, image, k = 0, None, 0
            for k, pose in enumerate(poses):
                self.cam.publish(self.world, pose)
                if k >= 12 and green <= 200:
                    image = ImageGrab.grab(xdisplay=display)
                    a = np.asarray(image.convert("RGB")).astype(int)
                    green = int(np.sum((a[..., 1] > 180) & (a[..., 0] < 100) & (a[..., 2] < 100)))
                    if green > 200:
                        matched, here = self.matches[-1], pose
                rate.sleep()
            self.drive(poses[-1:], lambda: not client.call("progress")["following"], settle=8)
            self.assertIsNone(rviz.poll(), "rviz exited")
            image.save(os.path.join(out, "route_views.png"))
            self.assertGreater(green, 200, "rviz did not draw the planned route")
            self.assertEqual(client.call("progress")["result"]["reason"], "reached C")
            # The matched snapshot (from the real localizer) lies on the route, near the camera.
            self.assertLess(math.hypot(matched.pose.position.x - here[0], matched.pose.position.y - here[1]), 1.0)
            self.assertGreaterEqual(len(self.driven[-1].poses), 20)
            self.assertEqual(self.driven[-1].header.frame_id, "odom")
        finally:
            client.close()
            rviz.terminate()
            try:
                rviz.wait(10)
            except subprocess.TimeoutExpired:
                rviz.kill()
            xvfb.terminate()
            xvfb.wait(10)

    def test_6_hostile_loop_through_the_real_node(self):
        import random
        import socket
        rng = random.Random(3)
        deadline = time.monotonic() + 5
        while (self.stats is None or self.stats.stopping) and time.monotonic() < deadline:
            rospy.sleep(0.1)      # the hold-to-run stop of test 5 is released
        client = UdpClient(self.address, self.key)
        valid = []
        for _ in range(20):
            client._seq += 1
            valid.append(encode(self.key, {"v": 1, "sid": client.sid, "seq": client._seq, "ts": time.time(),
                                           "cmd": "status", "args": {}}))
        rospy.sleep(1.1)
        before = self.stats
        cpu_before = proxy_cpu_s()
        goals_before = set(self.seen_goals)
        sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        good = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)    # the originals come from another source
        wrong = b"w" * 32
        n = 10_000
        t0 = time.monotonic()
        for i in range(n):
            kind = i % 6
            if kind == 0:
                d = rng.randbytes(rng.randint(0, 300))
            elif kind == 1:
                d = valid[i % 20][:-5]                                   # truncated JSON, MAC no longer fits
            elif kind == 2:
                d = encode(wrong, {"v": 1, "sid": "x", "seq": i, "ts": time.time(), "cmd": "follow",
                                   "args": {"itinerary": ["A", "C"]}})
            elif kind == 3:
                d = encode(self.key, {"v": 1, "sid": f"s{i}", "seq": 1, "ts": time.time() - 2.5,
                                      "cmd": "follow", "args": {"itinerary": ["A", "C"]}})   # stale
            elif kind == 4:
                d = valid[i % 20] if i > 40 else rng.randbytes(10)       # replays after their first delivery
            else:
                d = rng.randbytes(MAX_DATAGRAM + 100)
            if i == 40:
                for v in valid:                                          # the originals, once
                    good.sendto(v, self.address)
            sock.sendto(d, self.address)
            if i % 25 == 24:
                time.sleep(0.003)     # bounded rate (< 8k/s), so the socket's buffer does not overflow
        sent = time.monotonic() - t0
        deadline = time.monotonic() + 20
        while time.monotonic() < deadline:
            s = self.stats
            if s.received - before.received >= n + 20:
                break
            rospy.sleep(0.2)
        s = self.stats
        cpu = proxy_cpu_s() - cpu_before
        dropped = sum(getattr(s, k) - getattr(before, k) for k in
                      ("oversized", "malformed", "unauthenticated", "stale", "replayed"))
        throttled = s.throttled - before.throttled
        rospy.loginfo("hostile loop: %d datagrams sent in %.2f s; udp_proxy CPU %.0f us per datagram "
                      "(including its 50 Hz stop loop); %d throttled by source, %d checked and dropped, "
                      "accepted %d", n, sent, 1e6 * cpu / n, throttled, dropped, s.accepted - before.accepted)
        self.assertEqual(s.received - before.received, n + 20)
        self.assertEqual(s.accepted - before.accepted, 20)
        self.assertEqual(dropped + throttled, n)
        self.assertGreater(dropped, 50)          # the source's burst and rate reached the checks
        rospy.sleep(0.5)
        self.assertEqual(self.seen_goals, goals_before, "a hostile datagram started a goal")
        self.assertTrue(client.call("status")["can_connected"])     # still answers
        client.close()
        sock.close()
        good.close()


class _InFrame:
    """A publisher of nav_msgs/Odometry that fills in frame ids left empty."""

    def __init__(self, publisher, frame, child):
        self.publisher, self.frame, self.child = publisher, frame, child

    def publish(self, msg):
        msg.header.frame_id = msg.header.frame_id or self.frame
        msg.child_frame_id = msg.child_frame_id or self.child
        self.publisher.publish(msg)

    def get_num_connections(self):
        return self.publisher.get_num_connections()


def proxy_cpu_s():
    """CPU seconds (user + system) the udp_proxy process has used."""
    import rosgraph
    import xmlrpc.client
    uri = rosgraph.Master("/remotes_test").lookupNode("/udp_proxy")
    pid = xmlrpc.client.ServerProxy(uri).getPid("/remotes_test")[2]
    return proc_stat.cpu_seconds(pid)


if __name__ == "__main__":
    rospy.init_node("remotes_test")
    try:
        rostest.rosrun("rosstuhl_gui", "remotes", RemotesTest)
    finally:
        RemotesTest.running = False
