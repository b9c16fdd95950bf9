#!/usr/bin/env python3
"""rostest: the GUI, the command-line remote and the UDP remote each teach and repeat on the simulated chair.

sim_demo.launch runs for real (simulated chair on UDP CAN, base system,
navigation, the GL-rendered camera) with gui.launch's UDP proxy.  The
scenario (rosstuhl_sim/config/scenarios/remotes.yaml) has three pieces of
about 4 m, one per remote, each with its own three places.

Teaching: this node is the driver only: the scripted pure-pursuit
demonstrator (:mod:`rosstuhl_sim.demonstrator`) drives the chair on
``cmd_vel`` from place to place and stops there; the remote under test
starts the session, marks each place when told the chair is there (the
CLI's ``teach --places`` prompt, the GUI's "Reached <place>" button in its
own Xvfb process, the UDP client's teach_mark) and stops it.  Repeating:
the chair is put down 0.2 m beside the remote's first place, yawed 5 deg,
and the remote follows its places (CLI ``follow``, GUI START, UDP follow).

Every outcome is read from ``sim/ground_truth`` (where the chair really
ended, how far it strayed from the path it really drove while taught, its
speed after a Ctrl-C) or from the storage on disk (snapshot count, places),
never from the node under test; what the remotes say is only compared with
that.
"""
import json
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
import unittest

import numpy as np
import rospkg
import rospy
import rostest

from file_opens import FileOpens
from rosstuhl_gui.udp_client import UdpClient, UdpRemote
from rosstuhl_gui.udp_protocol import load_key
from rosstuhl_nav import storage as st
from rosstuhl_sim.demonstrator import Demonstrator, DemonstratorParams
from rosstuhl_nav.indexer import read_places, read_snapshot_stamps
from rosstuhl_sim.route_geometry import Polyline
from rosstuhl_sim.sim_chair_client import SimChairClient
from rosstuhl_sim.sim_report import Track, measure
from rosstuhl_sim.sim_scenario import load_scenario

# The GUI test driver is rosstuhl_gui's (its own tests run it too).
GUI_DRIVER = os.path.join(rospkg.RosPack().get_path("rosstuhl_gui"), "test", "gui_driver.py")
REMOTES = ("cli", "gui", "udp")
# Ground-truth bounds of a repeat (a 4 m piece from 0.2 m beside its start, yawed 5 deg).
# Chair at rest -> the true position of the remote's last place.  The demo's target is 0.5 m
# (docs/performance.md), but on these 4 m pieces the localizer sometimes jumps from the third-last to
# the last snapshot when the chair is at the second-last, and the route ends there, one snapshot
# spacing (0.4-0.5 m) early: measured 0.01-0.62 m (docs/gui.md).  0.8 m still tells the remote's own
# last place from any other (2 m apart).
FINAL_DISTANCE_M = 0.8
CROSS_TRACK_MAX_M = 0.5         # to the path truly driven while taught
CROSS_TRACK_MEAN_M = 0.25
CANCEL_STANDSTILL_S = 1.0       # Ctrl-C of `follow` in the remote's shell -> ground-truth speed 0


def alive():
    return not rospy.is_shutdown()


class Lines:
    """A subprocess's stdout, line by line on a thread, searchable while it runs."""

    def __init__(self, proc):
        self.proc, self.lines, self._cond = proc, [], threading.Condition()
        self.eof = False
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self):
        for line in self.proc.stdout:
            with self._cond:
                self.lines.append(line.rstrip("\n"))
                self._cond.notify_all()
        with self._cond:
            self.eof = True
            self._cond.notify_all()

    def text(self):
        with self._cond:
            return "\n".join(self.lines)

    def wait_for(self, pattern, timeout, start=0):
        """The first line from ``start`` on matching ``pattern`` (regex), and its index; AssertionError on
        timeout or when the process ended without it."""
        rx = re.compile(pattern)
        deadline = time.monotonic() + timeout
        with self._cond:
            while True:
                for i in range(start, len(self.lines)):
                    if rx.search(self.lines[i]):
                        return self.lines[i], i
                left = deadline - time.monotonic()
                if left <= 0 or self.eof:
                    break
                self._cond.wait(min(left, 0.5))
        raise AssertionError(f"no line matching {pattern!r} within {timeout:.0f} s; output:\n" +
                             "\n".join(self.lines[-30:]))


class Gui:
    """The Kivy GUI in its own process under Xvfb (gui_driver.py --serve), on commands."""

    def __init__(self, out_dir):
        shutil.rmtree(out_dir, ignore_errors=True)
        home = tempfile.mkdtemp(prefix="kivy_")
        env = dict(os.environ, KIVY_HOME=home, KIVY_NO_ARGS="1", KIVY_NO_CONSOLELOG="1")
        self.proc = subprocess.Popen(["xvfb-run", "-a", "-s", "-screen 0 1280x800x24", sys.executable,
                                      GUI_DRIVER, out_dir, "--serve"],
                                     env=env, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                     stderr=subprocess.STDOUT, text=True, start_new_session=True)
        self.lines = Lines(self.proc)
        self.seen = 0

    def send(self, op, timeout=60.0, **args):
        """Send one command; its reply (a dict)."""
        self.proc.stdin.write(json.dumps({"op": op, **args}) + "\n")
        self.proc.stdin.flush()
        line, i = self.lines.wait_for(r"^GUI> ", timeout, start=self.seen)
        self.seen = i + 1
        reply = json.loads(line[len("GUI> "):])
        if not reply["ok"]:
            raise AssertionError(f"GUI {op}: {reply['error']}")
        return reply

    def close(self):
        if self.proc.poll() is None:
            try:
                self.proc.stdin.write(json.dumps({"op": "quit"}) + "\n")
                self.proc.stdin.close()
                self.proc.wait(20)
            except (OSError, subprocess.TimeoutExpired):
                os.killpg(self.proc.pid, signal.SIGKILL)
                self.proc.wait(10)


def piece(route, s0, s1, step=0.05):
    """The route between arc lengths s0 and s1 [m] as a Polyline of its own."""
    s = np.append(np.arange(s0, s1, step), s1)
    return Polyline(np.asarray([route.at(v)[:2] for v in s]))


class SimRemotesTest(unittest.TestCase):
    taught = {}          # remote -> dict(places, places_xy, path, reported snapshots, session)
    times = {}

    @classmethod
    def setUpClass(cls):
        t0 = time.monotonic()
        cls.scenario = load_scenario(rospy.get_param("~scenario"))
        cls.root = rospy.get_param("~storage_root")
        for kind in st.FOLDERS:                      # a rerun by hand starts empty too
            folder = os.path.join(cls.root, kind)
            for name in os.listdir(folder) if os.path.isdir(folder) else []:
                os.remove(os.path.join(folder, name))
        route = cls.scenario.route
        cls.places = {r: [n for n, _ in route.places if n.startswith(r)] for r in REMOTES}
        # The GUI starts (Xvfb, Kivy, rospy) while the system comes up and the CLI teaches.
        cls.gui = None
        if shutil.which("xvfb-run") is not None:
            cls.gui = Gui(os.path.join(os.environ.get("ROSSTUHL_TEST_SCRATCH", tempfile.gettempdir()), "gui_sim"))
        cls.chair = c = SimChairClient()
        c.wait_for("ground truth", lambda: c.truth is not None, 60, alive)
        c.wait_autonomous(60, alive)
        c.wait_for("camera images", lambda: c.images > 3, 60, alive)
        c.wait_for("the recorder", lambda: _has_service("visual_navigation/recorder/start"), 60, alive)
        c.wait_for("the udp proxy", lambda: rospy.has_param("udp_proxy/bound_port"), 60, alive)
        cls.address = ("127.0.0.1", rospy.get_param("udp_proxy/bound_port"))
        ros_home = os.environ.get("ROS_HOME") or os.path.expanduser("~/.ros")
        cls.key = load_key(os.path.join(ros_home, "rosstuhl", "udp_proxy.key"))
        x, y, yaw = route.at(0.0)
        c.put_down(x, y, yaw)
        c.wait_for("the chair at the start", lambda: math.hypot(c.truth[1] - x, c.truth[2] - y) < 0.05, 10, alive)
        cls.times["system up"] = time.monotonic() - t0

    @classmethod
    def tearDownClass(cls):
        if cls.gui is not None:
            cls.gui.close()
        shell = getattr(cls, "shell", None)
        if shell is not None and shell[0].poll() is None:
            os.killpg(shell[0].pid, signal.SIGKILL)
        rospy.loginfo("sim_remotes: phase times [s]: %s", {k: round(v, 1) for k, v in cls.times.items()})

    # --- the driver and the ground truth -------------------------------------------------
    def drive_to(self, place, on_the_way=()):
        """Drive with the scripted demonstrator from where the chair stands to ``place``; stop there.

        ``on_the_way``: (arc length [m], fn) pairs; each fn() is called once when the driver passes it.
        """
        c, route = self.chair, self.scenario.route
        s0 = route.project(c.truth[1], c.truth[2])[0]
        s1 = route.place(place)
        if s1 - s0 < 0.15:
            return                                   # there already (the end of the previous piece)
        driver = Demonstrator(piece(route, s0, s1),
                              DemonstratorParams(speed=self.scenario.teach_speed,
                                                 lookahead=self.scenario.teach_lookahead))
        pending = sorted(on_the_way, key=lambda e: e[0])
        deadline = time.monotonic() + 3.0 * (s1 - s0) / self.scenario.teach_speed + 30.0
        while not driver.done:
            self.assertTrue(alive())
            self.assertLess(time.monotonic(), deadline, f"the scripted driver did not reach {place}")
            _, x, y, yaw, _ = c.truth
            c.drive(*driver.command(x, y, yaw))
            while pending and s0 + driver.progress >= pending[0][0]:
                pending.pop(0)[1]()
            time.sleep(0.05)
        self.stop_driving()

    def stop_driving(self):
        c = self.chair
        for _ in range(5):
            c.drive(0.0, 0.0)
            time.sleep(0.05)
        c.wait_for("the chair to stop", lambda: abs(c.truth[4]) < 0.01, 10, alive)

    def record(self, on):
        """Start (True) or end (False) recording ground truth and the localizer's hypotheses; returns
        (truth rows, hypothesis rows) on end."""
        c = self.chair
        with c.lock:
            rows, hyps = c.track, c.hypotheses
            c.track, c.hypotheses = ([], []) if on else (None, None)
        return rows, hyps

    def put_down_beside(self, place):
        """The chair 0.2 m left of ``place``, yawed 5 deg (the scenario's repeat start), standing."""
        c, sc = self.chair, self.scenario
        x, y, yaw = sc.route.at(sc.route.place(place))
        left = yaw + math.pi / 2
        x, y = x + sc.start_offset * math.cos(left), y + sc.start_offset * math.sin(left)
        c.put_down(x, y, yaw + math.radians(sc.start_yaw_deg))
        c.wait_for(f"the chair beside {place}", lambda: math.hypot(c.truth[1] - x, c.truth[2] - y) < 0.05, 10,
                   alive)
        n = c.images
        c.wait_for("fresh camera views", lambda: c.images >= n + 4, 20, alive)   # views of the new pose

    def teach_with(self, remote, start, mark, stop):
        """Drive the remote's places with the scripted driver; ``mark(place)`` returns once the remote has
        marked it.  The chair stands at the first and last place when they are marked (their true
        positions are exact); the middle ones are marked on the move, as a rider would."""
        t0 = time.monotonic()
        places = self.places[remote]
        route = self.scenario.route
        self.drive_to(places[0])
        start()
        self.record(True)
        places_xy, threads, errors = {}, [], []

        def mark_here(place):
            mark(place)
            places_xy[place] = (self.chair.truth[1], self.chair.truth[2])

        def mark_on_the_move(place):
            def run():
                try:
                    mark_here(place)
                except BaseException as exc:         # re-raised below, on the test's thread
                    errors.append(exc)
            threads.append(threading.Thread(target=run, daemon=True))
            threads[-1].start()

        try:
            mark_here(places[0])
            self.drive_to(places[-1], [(route.place(p), lambda p=p: mark_on_the_move(p)) for p in places[1:-1]])
            for t in threads:                        # marks in order: the last waits for the middle ones
                t.join(60)
            if errors:
                raise errors[0]
            self.assertEqual(list(places_xy), places[:-1], "a mark on the way did not return")
            mark_here(places[-1])
            result = stop()
        finally:
            rows, _ = self.record(False)
            self.stop_driving()
            _end_session()            # a failed remote leaves no session open for the next one
        self.taught[remote] = dict(places=places, places_xy=places_xy, path=Polyline(np.asarray(rows)[:, 1:3]),
                                   **result)
        self.times[f"{remote} teach"] = time.monotonic() - t0
        self.check_memory_on_disk(remote)

    def check_memory_on_disk(self, remote):
        t = self.taught[remote]
        storage = st.Storage(self.root)
        snapshots = read_snapshot_stamps(storage.bag_path(st.SNAPSHOTS, t["session"]))
        self.assertEqual(t["snapshots"], len(snapshots),
                         f"{remote}: the remote reported {t['snapshots']} snapshots, the memory holds "
                         f"{len(snapshots)}")
        self.assertGreaterEqual(len(snapshots), 8)       # 4 m at one snapshot per 0.5 m
        names = [p for p, _ in read_places(storage.bag_path(st.PLACES, t["session"]))]
        self.assertEqual(names, t["places"])
        rospy.loginfo("sim_remotes: %s taught %s: %d snapshots (reported and on disk), places at %s (ground truth)",
                      remote, t["session"], len(snapshots),
                      ", ".join(f"{p} ({x:.2f}, {y:.2f})" for p, (x, y) in t["places_xy"].items()))

    def repeat_with(self, remote, follow):
        """Put the chair down beside the remote's first place; ``follow(itinerary)`` returns
        (success, reason, places reached) once the remote says the route has ended; checked on ground truth."""
        self.assertTrue(remote in self.taught, f"{remote} did not teach")
        t = self.taught[remote]
        itinerary = [t["places"][0], t["places"][-1]]
        t0 = time.monotonic()
        self.put_down_beside(itinerary[0])
        self.record(True)
        success, reason, reached = follow(itinerary)      # reached: None where the remote shows no list
        ended = time.monotonic()
        self.chair.wait_for("a standstill after the route", self.chair.standstill, 10, alive)
        rows, hyps = self.record(False)
        track = Track.from_rows(rows)
        r = measure(t["path"], t["places_xy"], track, t["places"], success, reason,
                    t["places"] if reached is None else reached)
        # The localizer's last hypotheses with where the chair truly was: why a repeat ended where it did.
        ends = [(h[1], float(np.interp(h[0], track.t, track.x)), float(np.interp(h[0], track.t, track.y)))
                for h in hyps[-6:]]
        rospy.loginfo("sim_remotes: %s repeat, last hypotheses (snapshot, true x, true y): %s", remote,
                      ", ".join(f"({i}, {x:.2f}, {y:.2f})" for i, x, y in ends))
        self.times[f"{remote} repeat"] = time.monotonic() - t0
        rospy.loginfo("sim_remotes: %s repeat %s: %s", remote, " -> ".join(itinerary), r.summary())
        self.assertTrue(success, f"{remote}: {reason}")
        self.assertEqual(reason, f"reached {t['places'][-1]}")
        if reached is not None:
            self.assertEqual(list(reached), t["places"], r.summary())
        self.assertLess(r.final_distance_m, FINAL_DISTANCE_M, r.summary())
        self.assertLess(r.cross_track_max_m, CROSS_TRACK_MAX_M, r.summary())
        self.assertLess(r.cross_track_mean_m, CROSS_TRACK_MEAN_M, r.summary())
        self.assertGreater(r.distance_m, 3.0, r.summary())
        self.assertLess(ended - t0, 90.0)
        return r

    # --- the remotes --------------------------------------------------------------------
    def cli(self, *args):
        proc = subprocess.Popen(["rosrun", "rosstuhl_gui", "remote"] + list(args), stdin=subprocess.PIPE,
                                stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                                start_new_session=True)    # its own group: a Ctrl-C reaches rosrun and python
        return proc, Lines(proc)

    def test_1_cli_teaches(self):
        proc, out = self.cli("teach", "--prefix", "cli", "--places", *self.places["cli"])
        marks = [0]

        def start():
            out.wait_for(r"recording session cli_", 30)

        def mark(place):
            # The CLI waits in its prompt for this place (the prompt has no newline: it shares the line
            # of the confirmation that follows the Enter).
            proc.stdin.write("\n")
            proc.stdin.flush()
            marks[0] += 1
            out.wait_for(rf"drive to '{place}', then press Enter.*marked {place} \({marks[0]}/3\)$", 30)

        def stop():
            line, _ = out.wait_for(r"session \S+: \d+ snapshots, places", 90)
            self.assertEqual(proc.wait(30), 0, out.text())
            session, count, places = re.search(r"session (\S+): (\d+) snapshots, places (.*)$", line).groups()
            self.assertEqual(places.split(), self.places["cli"])
            return dict(session=session, snapshots=int(count))

        try:
            self.teach_with("cli", start, mark, stop)
        finally:
            if proc.poll() is None:
                os.killpg(proc.pid, signal.SIGKILL)

    def test_2_gui_teaches(self):
        if self.gui is None:
            self.skipTest("xvfb-run is not installed")
        gui = self.gui

        def start():
            ready = gui.send("ready")
            self.assertEqual(ready["can"], "CAN ok", ready)
            reply = gui.send("teach", places=self.places["gui"])
            self.assertTrue(reply["recording"], reply)
            self.assertEqual(reply["places"], self.places["gui"])

        def mark(place):
            reply = gui.send("reach")
            last = place == self.places["gui"][-1]
            self.assertEqual(reply["pressed"], f"Reached {place}" + ("\n(last: ends teaching)" if last else ""),
                             reply)                                            # the button walks the list
            if last:                                                           # and the last one ends it
                self.assertFalse(reply["recording"], reply)
                self.assertTrue(reply["message"].startswith("taught "), reply)
            else:
                self.assertEqual(reply["message"], f"marked {place}", reply)

        def stop():
            reply = gui.send("finish", timeout=120)
            m = re.match(r"taught (\S+): (\d+) snapshots, places (.*)$", reply["message"])
            self.assertIsNotNone(m, reply)
            self.assertEqual(m.group(3).split(), self.places["gui"])
            return dict(session=m.group(1), snapshots=int(m.group(2)))

        self.teach_with("gui", start, mark, stop)

    def test_3_udp_teaches(self):
        remote = UdpRemote(UdpClient(self.address, self.key))
        session = []
        try:
            def start():
                session.append(remote.start_teach("udp"))

            def stop():
                result = remote.stop_teach()
                self.assertEqual((result.session, list(result.places)), (session[0], self.places["udp"]))
                return dict(session=result.session, snapshots=result.snapshot_count)

            self.teach_with("udp", start, remote.mark_place, stop)
        finally:
            remote.close()

    def cli_shell(self):
        """One `remote shell` for the CLI's repeat and its Ctrl-C (a process start costs seconds under load)."""
        if getattr(type(self), "shell", None) is None or type(self).shell[0].poll() is not None:
            type(self).shell = self.cli("shell")
        return type(self).shell

    def shell_command(self, line):
        """Type a command into the shell; the index of the first output line that may answer it."""
        proc, out = self.cli_shell()
        with out._cond:
            first = len(out.lines)
        proc.stdin.write(line + "\n")
        proc.stdin.flush()
        return first

    def test_4_cli_repeats(self):
        def follow(itinerary):
            _, out = self.cli_shell()
            first = self.shell_command("follow " + " ".join(itinerary))
            _, i = out.wait_for(r"(?:^|> )(done|failed|stopped): ", 90, start=first)
            text = "\n".join(out.lines[first:i + 1])
            m = re.search(r"(?:^|> )(done|failed): (.*)$", text, re.M)
            self.assertIsNotNone(m, text)
            # Its progress lines name the places as they are reached (the last may come with the result only).
            lines = re.findall(r"(?:^|> )reached (.*) \(\d+/\d+\)$", text, re.M)
            reached = [p for line in lines for p in line.split(", ")]
            self.assertEqual(reached, itinerary[:len(reached)], text)   # the itinerary's places only (19.3)
            self.assertGreaterEqual(len(reached), 2, text)
            return m.group(1) == "done", m.group(2), None

        self.repeat_with("cli", follow)

    def test_5_gui_repeats(self):
        if self.gui is None:
            self.skipTest("xvfb-run is not installed")
        gui = self.gui

        def follow(itinerary):
            opens = FileOpens(st.Storage(self.root).folder(st.SNAPSHOTS))   # from before the plan on
            try:
                return watched(itinerary, opens)
            finally:
                opens.close()

        def watched(itinerary, opens):
            reply = gui.send("repeat", places=itinerary)
            self.assertEqual(reply["screen"], "following", reply)
            # The plan shown before START: the two legs through gui2 and the snapshots from gui1's to gui3's
            # (as the index places them: the snapshot nearest in time to each mark).
            self.assertTrue(reply["plan"].startswith("2 leg(s)"), reply)
            memory = _memory(self.taught["gui"]["session"])
            span = memory.place_indexes[-1] - memory.place_indexes[0] + 1
            rospy.loginfo("sim_remotes: gui plan %r; the index puts gui1-gui3 at snapshots %s of %d", reply["plan"],
                          list(memory.place_indexes), memory.snapshot_count)
            self.assertIn(f"{span} snapshots", reply["plan"])
            end = gui.send("await_end", limit=80, timeout=100)
            bag = os.path.basename(st.Storage(self.root).bag_path(st.SNAPSHOTS, self.taught["gui"]["session"]))
            # The aligner reads the memory's pack (rosstuhl_nav.packed_memory, written by the tau calibration
            # after the teach) where one is up to date, else the bag: either counts as the load's one read.
            session = self.taught["gui"]["session"]
            read = sum(n for name, n in opens.take().items()
                       if name == bag or (name.startswith(session + ".") and name.endswith(".pack")))
            m = re.match(r"(arrived|route ended): (.*)$", end["message"])
            self.assertIsNotNone(m, end)
            # One owner of the loaded plan: the image aligner reads the goal's snapshots once (its load), and
            # the GUI's live picture of the matched snapshot comes from it, not from a second read of the bag.
            rospy.loginfo("sim_remotes: gui repeat: the snapshots bag or its pack was opened %d time(s); a matched "
                          "snapshot was shown in %d of %d picture polls", read, end["pictured"], end["polls"])
            self.assertEqual(read, 1, "opens of the goal's snapshots bag or pack during the GUI's repeat")
            self.assertGreater(end["pictured"], end["polls"] // 2, end)
            return m.group(1) == "arrived", m.group(2), None

        self.repeat_with("gui", follow)

    def test_6_udp_repeats(self):
        remote = UdpRemote(UdpClient(self.address, self.key), hold_to_run=True)
        try:
            def follow(itinerary):
                preview = remote.start_follow(itinerary)
                self.assertEqual(list(preview.places), self.places["udp"])
                result = remote.wait(90)
                self.assertIsNotNone(result, "no result within 90 s")
                return result.success, result.reason, list(result.places_reached)

            self.repeat_with("udp", follow)
        finally:
            remote.close()

    def test_7_ctrl_c_in_the_cli_stops_the_chair(self):
        self.assertTrue("cli" in self.taught, "cli did not teach")
        c = self.chair
        places = self.taught["cli"]["places"]
        t_start = time.monotonic()
        self.put_down_beside(places[0])
        proc, out = self.cli_shell()
        try:
            first = self.shell_command(f"follow {places[0]} {places[-1]}")
            c.wait_for("the chair driving (ground truth >= 0.2 m/s)", lambda: c.truth[4] >= 0.2, 60, alive)
            t0 = time.monotonic()
            os.killpg(proc.pid, signal.SIGINT)       # Ctrl-C in the terminal: the shell's process group
            t_still = t_back = None              # [s] after the Ctrl-C: ground-truth standstill, the CLI's answer
            while (t_still is None or t_back is None) and time.monotonic() - t0 < 30:
                if t_still is None and c.standstill():
                    t_still = c.truth[0] - t0
                if t_back is None and any("stopped: " in line for line in out.lines[first:]):
                    t_back = time.monotonic() - t0
                time.sleep(0.02)
            self.assertIsNotNone(t_still, "the chair did not stop within 30 s of the Ctrl-C")
            self.assertIsNotNone(t_back, "the CLI did not answer the Ctrl-C within 30 s")
            self.shell_command("quit")
            code = proc.wait(30)
        finally:
            if proc.poll() is None:
                os.killpg(proc.pid, signal.SIGKILL)
        self.times["ctrl-c"] = time.monotonic() - t_start
        rospy.loginfo("sim_remotes: Ctrl-C of follow in the remote's shell -> ground-truth standstill after "
                      "%.2f s, the CLI said 'stopped' after %.2f s", t_still, t_back)
        text = "\n".join(out.lines[first:])
        self.assertIn("stopped: cancelled", text)
        self.assertEqual(code, 0, text)                    # the shell went on after the Ctrl-C, then quit
        self.assertLess(t_still, CANCEL_STANDSTILL_S)
        self.assertLessEqual(t_still, t_back + 0.05, "the CLI answered before the chair had stopped")
        self.assertTrue(c.standstill(), "the chair moves again after the cancel")


def _end_session():
    """Stop a recording session that is still open (nothing to do after a remote's own stop)."""
    from rosstuhl_nav.srv import StopRecording
    try:
        rospy.ServiceProxy("visual_navigation/recorder/stop", StopRecording)()
    except rospy.ServiceException:
        pass


def _memory(session):
    """The indexer's entry of one memory."""
    from rosstuhl_nav.srv import Index
    memories = {m.name: m for m in rospy.ServiceProxy("visual_navigation/index", Index)(True).memories}
    return memories[session]


def _has_service(name):
    try:
        rospy.wait_for_service(name, 0.5)
        return True
    except rospy.ROSException:
        return False


if __name__ == "__main__":
    rospy.init_node("sim_remotes_test")
    rostest.rosrun("rosstuhl_sim", "sim_remotes", SimRemotesTest)
