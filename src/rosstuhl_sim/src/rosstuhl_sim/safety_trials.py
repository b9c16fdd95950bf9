"""Stop-path trials on the simulated chair: event -> standstill, read from ``sim/ground_truth``.

Not a node core: a measuring tool (rospy) shared by ``test/safety.test`` and
``scripts/safety_table`` (which prints the safety table of docs/base.md).
It expects ``sim.launch`` running with ``velocity_controller:=false
xeno_interface:=false``: it starts both nodes itself, so that it can kill
them with SIGKILL and start them again.

Each trial drives at 0.5 m/s (a 20 Hz ``cmd_vel`` and ``stop/user_stop``
false from a thread), waits for steady speed, makes its stop event at a
recorded time and measures the time until the ground truth reports
standstill (both velocities exactly zero: the sim's wheels stopped), and
until it first reports braking (the speed below the cruise by more than the
sim's speed noise): the software's share and the physics' share of the stop.
"""
import collections
import math
import os
import signal
import statistics
import subprocess
import threading
import time

import rospy
from geometry_msgs.msg import Twist
from nav_msgs.msg import Odometry
from sensor_msgs.msg import Joy
from std_msgs.msg import Bool, String, UInt32
from std_srvs.srv import Trigger

from rosstuhl_base.msg import XenoStatus
from rosstuhl_gui.remote import FollowResult, Leg, plan_preview
from rosstuhl_gui.udp_client import UdpClient
from rosstuhl_gui.udp_proxy import ProxyCore, ProxyParams
from rosstuhl_gui.udp_server import UdpServer, open_socket

TARGET_S = 0.5          # CI bound (safety.test): every stop path to standstill within this
# [s] the earliest a path can make the chair brake after its event: its timeout, less one 50 Hz frame
# where the timeout runs from the last frame before the event.  A trial whose chair began braking
# sooner was stopped by something else (one of the trials' own publishers late on a loaded machine).
EARLIEST_BRAKING_S = {"source_silent": 0.15, "cmd_vel_silent": 0.15, "hold_to_run_lapsed": 0.15,
                      "velocity_controller_killed": 0.08, "xeno_interface_killed": 0.08, "can_link_lost": 0.08}
TABLE_TARGET_S = 0.25   # issue 21.5's target, printed in the table (see docs/base.md for what bounds it)
BRAKING_DROP = 0.03     # [m/s] below the cruise speed: braking (the sim's speed noise is 1 %, 0.005 m/s)
CRUISE_FRACTION = 0.9   # of the 0.5 m/s cruise: a trial whose event finds the chair slower is made again


def start_node(*args):
    """A node as a child process of its own group, so it can be killed hard."""
    return subprocess.Popen(["rosrun", "rosstuhl_base", *args], stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)


def kill(proc):
    if proc is not None and proc.poll() is None:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()


class Truth:
    """The latest ground truth, and when the chair was last seen moving / standing."""

    def __init__(self):
        self.msg = None
        self.count = 0
        self.lock = threading.Lock()
        self.peak = (0.0, 0.0)   # max |linear|, |angular| since reset_peak()
        self.history = collections.deque(maxlen=400)   # (arrival [s, monotonic], linear [m/s]), 8 s at 50 Hz
        rospy.Subscriber("sim/ground_truth", Odometry, self.on_msg, queue_size=10)

    def on_msg(self, msg):
        t = msg.twist.twist
        with self.lock:
            self.msg = msg
            self.count += 1
            self.arrival = time.monotonic()
            self.history.append((self.arrival, t.linear.x))
            self.peak = (max(self.peak[0], abs(t.linear.x)), max(self.peak[1], abs(t.angular.z)))

    def reset_peak(self):
        with self.lock:
            self.peak = (0.0, 0.0)

    def speed(self):
        return 0.0 if self.msg is None else self.msg.twist.twist.linear.x

    def halted(self):
        t = self.msg.twist.twist
        return t.linear.x == 0.0 and t.angular.z == 0.0

    def speed_before(self, t0):
        """Median linear speed [m/s] of the last 10 messages before ``t0`` (0 if none)."""
        with self.lock:
            before = [v for t, v in self.history if t <= t0][-10:]
        return statistics.median(before) if before else 0.0

    def braking_began(self, t0):
        """[s, monotonic] of the first message after ``t0`` more than BRAKING_DROP below the speed before it."""
        with self.lock:
            history = list(self.history)
        before = [v for t, v in history if t <= t0][-10:]
        if not before:
            return None
        cruise = statistics.median(before)
        return next((t for t, v in history if t > t0 and v < cruise - BRAKING_DROP), None)


class Track:
    """Path length [m] and heading change [rad] of an Odometry topic since :meth:`reset`."""

    def __init__(self, topic):
        self.lock = threading.Lock()
        self.last = None
        self.reset()
        rospy.Subscriber(topic, Odometry, self.on_msg, queue_size=50)

    def on_msg(self, msg):
        p, q = msg.pose.pose.position, msg.pose.pose.orientation
        pose = (p.x, p.y, 2.0 * math.atan2(q.z, q.w))
        with self.lock:
            if self.last is not None:
                self.distance += math.hypot(pose[0] - self.last[0], pose[1] - self.last[1])
                turn = pose[2] - self.last[2]
                self.turn += math.atan2(math.sin(turn), math.cos(turn))
            self.last = pose

    def reset(self):
        with self.lock:
            self.distance = self.turn = 0.0

    def read(self):
        with self.lock:
            return self.distance, self.turn


class Driver(threading.Thread):
    """Publishes ``cmd_vel`` and every stop source it was given, at ``rate`` Hz, until told otherwise."""

    def __init__(self, rate=20.0):
        super().__init__(daemon=True)
        self.rate = rate
        self.cmd = rospy.Publisher("cmd_vel", Twist, queue_size=1)
        self.linear, self.angular = 0.0, 0.0
        self.command_on = True
        self.sources = {}    # name -> [publisher, value, publishing]
        self.lock = threading.Lock()
        self.last_cmd = None
        self.last_sent = {}        # source -> [s, monotonic] just after its last message was published
        self.add_source("user_stop", False)
        self.start()

    def add_source(self, name, value, publishing=True):
        with self.lock:
            if name not in self.sources:
                self.sources[name] = [rospy.Publisher(f"stop/{name}", Bool, queue_size=1), value, publishing]
            self.sources[name][1:] = [value, publishing]

    def publish_source_now(self, name):
        pub, value, _ = self.sources[name]
        pub.publish(Bool(value))

    def run(self):
        while not rospy.is_shutdown():
            with self.lock:
                if self.command_on:
                    twist = Twist()
                    twist.linear.x, twist.angular.z = self.linear, self.angular
                    self.cmd.publish(twist)
                    self.last_cmd = time.monotonic()
                for name, (pub, value, publishing) in self.sources.items():
                    if publishing:
                        pub.publish(Bool(value))
                        self.last_sent[name] = time.monotonic()
            time.sleep(1.0 / self.rate)


class HeldRoute:
    """What the UDP proxy's Remote needs for a hold-to-run follow, and no more: the route is a token
    (the trials drive the chair by ``cmd_vel``); the stop under test is the proxy's ``stop/udp_proxy``."""

    def __init__(self):
        self.following, self.on_done = False, None

    def start_follow(self, itinerary, on_done=None):
        self.following, self.on_done = True, on_done
        legs = [Leg(a, b, "trial", False, 2) for a, b in zip(itinerary, itinerary[1:])]
        return plan_preview(itinerary, itinerary, legs)

    def is_following(self):
        return self.following

    def cancel(self):
        if self.following:
            self.following = False
            self.on_done(FollowResult(False, "cancelled", ()))

    def progress(self):
        return None


class RemoteHold:
    """The udp_proxy's core behind its real socket server, a real UdpClient, and a thread doing what
    udp_proxy_node's loop does (tick at ``~rate`` or just after a lapse, publish ``stop/udp_proxy``,
    cancel a lapsed follow), with the default ProxyParams."""

    def __init__(self):
        key = os.urandom(32)
        self.params = ProxyParams()
        self.core = ProxyCore(HeldRoute(), key, self.params)
        sock = open_socket("127.0.0.1", 0)
        self.server = UdpServer(sock, self.core, log=lambda text: rospy.logwarn("safety trials: " + text)).start()
        self.client = UdpClient(sock.getsockname(), key, timeout=0.5)
        self.pub = rospy.Publisher("stop/udp_proxy", Bool, queue_size=1)
        self.done = threading.Event()
        self.early_lapses = 0       # lapses while the client was still sending (see lapse())
        threading.Thread(target=self.node_loop, daemon=True).start()

    def node_loop(self):
        next_tick = time.monotonic()
        while not self.done.is_set() and not rospy.is_shutdown():
            now = time.monotonic()
            stopping, cancel = self.core.tick(now)
            if cancel:
                self.core.remote.cancel()
            self.pub.publish(Bool(stopping))
            if now >= next_tick:
                next_tick = max(next_tick + 1.0 / self.params.rate, now)
            time.sleep(max(0.0, self.core.next_wake(next_tick) - time.monotonic()))

    def lapse(self, keepalives=10, period=0.05, tries=5):
        """Follow with hold-to-run, keep it alive, fall silent; [s, monotonic] just before the last keep-alive.

        A keep-alive late on a loaded machine lets the hold lapse while the client still sends (a stop
        on the safe side, counted in ``early_lapses``); that try is released and made again.
        """
        for _ in range(tries):
            self.client.call("follow", itinerary=["a", "b"], hold_to_run=True)
            for _ in range(keepalives):
                last = time.monotonic()
                self.client.call("keepalive")
                time.sleep(period)
            if not self.core.stopping:
                return last
            self.early_lapses += 1
            self.release()
        raise AssertionError(f"hold-to-run lapsed during its keep-alives in {tries} tries")

    def release(self, timeout=5.0):
        """Wait until the proxy's stop ended (``stop_hold`` after the cancel)."""
        end = time.monotonic() + timeout
        while self.core.stopping and time.monotonic() < end:
            time.sleep(0.05)

    def close(self):
        self.done.set()
        self.client.close()
        self.server.close()


class Trials:
    """The stop paths of docs/base.md's safety table, each one a method returning seconds."""

    def __init__(self):
        self.truth = Truth()
        self.status = None
        rospy.Subscriber("xeno/status", XenoStatus, self.on_status, queue_size=1)
        self.joy_count = 0       # xeno/joy messages: the velocity controller is up
        rospy.Subscriber("xeno/joy", Joy, self.on_joy, queue_size=1)
        self.driver = Driver()
        self.noise_pub = rospy.Publisher("sim/encoder_noise", UInt32, queue_size=1)
        self.odom_track, self.truth_track = Track("odom"), Track("sim/ground_truth")
        self.controller = self.interface = None
        self.new_sources = 0
        self.last_braking = None    # seconds from the last trial's event to its first braking (None: not seen)
        self.last_cruise = 0.0      # [m/s] the speed just before the last trial's event
        self.not_cruising = 0       # trials made again: a stop began before the path could act (void_trial)
        self.link_pub = rospy.Publisher("sim/can_link", Bool, queue_size=1, latch=True)
        self.controller_status = "ok"    # velocity_controller/status (latched): "ok" or its fault
        self.faults_acknowledged = 0     # controller faults cleared by a zero command in cruise()
        self.global_stop = None
        rospy.Subscriber("velocity_controller/status", String, self.on_controller_status, queue_size=1)
        rospy.Subscriber("global_stop", Bool, self.on_global_stop, queue_size=1)
        self.remote_hold = RemoteHold()
        self.start_interface()
        self.start_controller()

    def on_status(self, msg):
        self.status = msg

    def on_joy(self, _msg):
        self.joy_count += 1

    def on_controller_status(self, msg):
        self.controller_status = msg.data

    def on_global_stop(self, msg):
        self.global_stop = msg.data

    def state(self):
        """The chain's state in one line (for a trial that cannot get the chair going)."""
        s = self.status
        chair = "no xeno/status" if s is None else (
            f"xeno/status: CAN {'up' if s.can_connected else 'down'}, "
            f"{'autonomous' if s.autonomous_mode_enabled else 'user mode'}, "
            f"{'stopped' if s.stopped else 'not stopped'}, gear {s.gear}")
        return (f"true speed {self.truth.speed():.2f} m/s, global_stop {self.global_stop}, {chair}, "
                f"velocity_controller: {self.controller_status}")

    def wait(self, predicate, timeout, what):
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if predicate():
                return
            time.sleep(0.01)
        raise AssertionError(f"{what}: not within {timeout} s ({self.state()})")

    def start_controller(self):
        kill(self.controller)
        self.joy_count = 0
        self.controller = start_node("velocity_controller_node")
        # Starting it takes seconds on a loaded machine; the trials time the stop, not the start.
        self.wait(lambda: self.joy_count >= 3, 30.0, "velocity_controller publishing xeno/joy")

    def start_interface(self):
        kill(self.interface)
        self.interface = start_node("xeno_interface_node", "_transport_param:=sim_chair/peer_url")
        self.ensure_autonomous()

    def ensure_autonomous(self):
        """Wait for CAN up; press the horn if the chair is in user mode; wait for autonomous in gear 2."""
        self.wait(lambda: self.status is not None and self.status.can_connected, 20.0, "CAN up")
        if not self.status.autonomous_mode_enabled:
            rospy.wait_for_service("sim_chair/press_horn", 10.0)
            rospy.ServiceProxy("sim_chair/press_horn", Trigger)()
        self.wait(lambda: self.status.autonomous_mode_enabled and self.status.gear == 2, 5.0,
                  "autonomous in gear 2")

    def close(self):
        kill(self.controller)
        kill(self.interface)
        self.remote_hold.close()

    def cruise(self, linear=0.5, timeout=20.0):
        """Release every stop, drive at ``linear`` until the ground truth is steady near it.

        A velocity-controller fault (odometry disagreeing with the reference for over 1 s: the chair
        held still by a stop the controller's status gate had not yet heard of, on a loaded machine)
        holds the chair until the command is zero: acknowledged here as a user would, by a zero
        command for 0.2 s, and counted in ``faults_acknowledged``.
        """
        d = self.driver
        with d.lock:
            d.command_on = True
            d.linear, d.angular = linear, 0.0
            for name, entry in d.sources.items():
                entry[1:] = [False, True]
        end = time.monotonic() + timeout
        while self.truth.speed() <= 0.9 * linear:
            if time.monotonic() > end:
                raise AssertionError(f"cruising at {linear} m/s: not within {timeout} s ({self.state()})")
            if self.controller_status != "ok":
                self.faults_acknowledged += 1
                with d.lock:
                    d.linear = 0.0
                self.wait(lambda: self.controller_status == "ok", 5.0, "the fault cleared by a zero command")
                with d.lock:
                    d.linear = linear
            time.sleep(0.01)
        time.sleep(0.3)

    def until_halted(self, t0, limit=3.0):
        """Seconds from ``t0`` to standstill; keeps when braking began for run() (before a restart
        of a killed node outlasts the ground truth's history)."""
        self.wait(lambda: self.truth.msg is not None and self.truth.halted(), limit, "standstill")
        took = time.monotonic() - t0
        began = self.truth.braking_began(t0)
        self.last_braking = None if began is None else began - t0
        self.last_cruise = self.truth.speed_before(t0)
        return took

    # --- the stop paths ------------------------------------------------------------------
    def known_source_true(self):
        """``stop/user_stop`` (subscribed from the start) says true."""
        self.cruise()
        with self.driver.lock:
            self.driver.sources["user_stop"][1] = True
            t0 = time.monotonic()
            self.driver.publish_source_now("user_stop")
        return self.until_halted(t0)

    def new_source_true(self):
        """A ``stop/<name>`` never seen before appears and says true (at 10 Hz, as a node would)."""
        self.cruise()
        self.new_sources += 1
        name = f"trial_{os.getpid()}_{self.new_sources}"
        pub = rospy.Publisher(f"stop/{name}", Bool, queue_size=1)
        done = threading.Event()

        def speak():                       # 10 Hz from its first message, until the chair stands
            while not done.is_set():
                pub.publish(Bool(True))
                done.wait(0.1)
        t0 = time.monotonic()
        threading.Thread(target=speak, daemon=True).start()
        try:
            took = self.until_halted(t0)
        finally:
            done.set()
        # It stays a live source from now on (silence would be a stop), released.
        with self.driver.lock:
            self.driver.sources[name] = [pub, False, True]
        return took

    def source_silent(self):
        """A live source (``stop/user_stop``) falls silent: no news is a stop."""
        self.cruise()
        with self.driver.lock:
            self.driver.sources["user_stop"][2] = False
            t0 = self.driver.last_sent["user_stop"]     # its last message: the silence began there
        return self.until_halted(t0)

    def cmd_vel_silent(self):
        """The ``cmd_vel`` publisher falls silent (its node hangs or dies)."""
        self.cruise()
        with self.driver.lock:
            self.driver.command_on = False
            t0 = self.driver.last_cmd
        return self.until_halted(t0)

    def velocity_controller_killed(self):
        """SIGKILL of velocity_controller: xeno_interface's command timeout."""
        self.cruise()
        t0 = time.monotonic()
        kill(self.controller)
        took = self.until_halted(t0)
        self.start_controller()
        return took

    def xeno_interface_killed(self):
        """SIGKILL of xeno_interface: the chair's power module hears no joystick frames."""
        self.cruise()
        t0 = time.monotonic()
        kill(self.interface)
        took = self.until_halted(t0)
        self.status = None
        self.start_interface()
        return took

    def can_link_lost(self):
        """The CAN link is cut (`sim/can_link` false: a pulled cable): the power module hears no joystick frames."""
        self.cruise()
        t0 = time.monotonic()
        self.link_pub.publish(Bool(False))
        took = self.until_halted(t0)
        time.sleep(0.2)
        self.link_pub.publish(Bool(True))
        self.ensure_autonomous()
        return took

    def hold_to_run_lapsed(self):
        """The UDP remote's hold-to-run client falls silent (time from its last keep-alive)."""
        self.cruise()
        t0 = self.remote_hold.lapse()
        took = self.until_halted(t0)
        self.remote_hold.release()
        return took

    PATHS = ("known_source_true", "new_source_true", "source_silent", "cmd_vel_silent",
             "velocity_controller_killed", "xeno_interface_killed", "can_link_lost", "hold_to_run_lapsed")

    def run(self, trials, paths=PATHS, log=print):
        """{path: [(seconds to standstill, seconds to the first braking or None) per trial]}, in ``paths``' order.

        ``log`` sees each figure as it comes.  The new-source trials run last: each leaves one more live
        source that the trials' driver thread must keep publishing, and on a loaded machine every one of
        them is one more chance of a stop by silence in the trials that follow.
        """
        results = {path: [] for path in paths}
        for path in sorted(paths, key=lambda p: p == "new_source_true"):
            while len(results[path]) < trials:
                took = getattr(self, path)()
                void = self.void_trial(path)
                if void:
                    # A stop before this path's event could act (a publisher late on the loaded machine):
                    # not this path's figure.  Counted, made again.
                    self.not_cruising += 1
                    log(f"{path}: {void}: trial made again")
                    if self.not_cruising > 10 * trials:
                        raise AssertionError(f"{path}: the chair kept stopping before the event")
                    continue
                braking = self.last_braking
                results[path].append((took, braking))
                log(f"{path} trial {len(results[path])}: {took:.3f} s (braking after "
                    + ("?" if braking is None else f"{braking:.3f} s") + ")")
        return results

    def void_trial(self, path):
        """Why the last trial of ``path`` measured something else ('' if it did not)."""
        if self.last_cruise < CRUISE_FRACTION * 0.5:
            return f"not cruising at the event ({self.last_cruise:.2f} m/s)"
        earliest = EARLIEST_BRAKING_S.get(path, 0.0)
        if self.last_braking is not None and self.last_braking < earliest:
            return f"braking {self.last_braking:.3f} s after the event, before this path can act ({earliest} s)"
        return ""

    # --- issue 21.4: odometry under encoder noise, and the speed limit ---------------------
    def odometry_under_noise(self, count=100_000, linear=0.3, angular=0.1, seconds=10.0):
        """Drive at (``linear``, ``angular``) for ``seconds`` with ``count`` noise bytes injected at the start.

        The sim sends them at 256 behind each 20 ms frame: 10^5 take 7.8 s.
        ``count`` 0 is the same drive without noise (the sim's own slip and
        radius error make odometry and ground truth differ anyway).  Returns
        a dict: odometry's and the ground truth's path length [m] and heading
        change [rad], the true peak (linear, angular) and the seconds driven.
        ``linear`` 0 measures at standstill.
        """
        d = self.driver
        if linear > 0.0:
            self.cruise(linear)
        else:
            with d.lock:
                d.linear = d.angular = 0.0
            self.wait(self.truth.halted, 5.0, "standing")
        with d.lock:
            d.angular = angular if linear > 0.0 else 0.0
        time.sleep(0.5 if linear > 0.0 else 0.1)
        self.odom_track.reset()
        self.truth_track.reset()
        self.truth.reset_peak()
        if count:
            self.noise_pub.publish(UInt32(count))
        time.sleep(seconds)
        (odom_d, odom_t), (truth_d, truth_t) = self.odom_track.read(), self.truth_track.read()
        with d.lock:
            d.angular = 0.0
        return dict(odom_distance=odom_d, truth_distance=truth_d, odom_turn=odom_t, truth_turn=truth_t,
                    peak=self.truth.peak, seconds=seconds)

    def speed_limit_peak(self, command=0.8, seconds=6.0, angular=0.3):
        """True peak (linear, angular) from rest while ``cmd_vel`` asks for ``command`` m/s (limit 0.5).

        The first half straight, the second half with ``angular`` rad/s.
        """
        d = self.driver
        with d.lock:
            d.linear = d.angular = 0.0
        self.wait(self.truth.halted, 5.0, "standing")
        self.truth.reset_peak()
        with d.lock:
            d.linear = command
        time.sleep(seconds / 2)
        with d.lock:
            d.angular = angular
        time.sleep(seconds / 2)
        with d.lock:
            d.linear = d.angular = 0.0
        return self.truth.peak


def noise_row(what, r):
    """One markdown row of :meth:`Trials.odometry_under_noise`'s result."""
    ratio = r["odom_distance"] / r["truth_distance"] - 1.0 if r["truth_distance"] > 0.05 else 0.0
    return (f"| {what} | {r['seconds']:.1f} | {r['truth_distance']:.3f} | {r['odom_distance']:.3f} "
            f"| {100 * ratio:+.1f} % | {r['truth_turn']:.3f} | {r['odom_turn']:.3f} | {r['peak'][0]:.3f} |")


def standstill_times(trials):
    """The seconds to standstill of :meth:`Trials.run`'s (standstill, braking began) pairs."""
    return [took for took, _ in trials]


def table(results, target=TABLE_TARGET_S):
    """The markdown rows of the safety table.

    Per path: trials, min / median / max seconds from the event to standstill, the max seconds
    to the first braking (the software's share; the rest is the sim's braking), the target and
    whether the max meets it.
    """
    doc = {path: " ".join(getattr(Trials, path).__doc__.split()).replace("``", "`") for path in results}
    rows = ["| stop path | trials | min [s] | median [s] | max [s] | braking began, max [s] | target | met |",
            "|---|---|---|---|---|---|---|---|"]
    for path, trials in results.items():
        times = standstill_times(trials)
        began = [b for _, b in trials if b is not None]
        began_text = f"{max(began):.3f}" if len(began) == len(trials) else (
            f"{max(began):.3f} ({len(trials) - len(began)} not seen)" if began else "not seen")
        ok = "yes" if max(times) <= target else "**no**"
        rows.append(f"| {doc[path]} | {len(times)} | {min(times):.3f} | {statistics.median(times):.3f} "
                    f"| {max(times):.3f} | {began_text} | <= {target} s | {ok} |")
    return "\n".join(rows)
