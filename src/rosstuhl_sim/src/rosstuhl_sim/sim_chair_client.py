"""Driving the simulated chair from a client: the demo's and the closed-loop tests' side of ROS.

:class:`SimChairClient` subscribes what a client needs of a running ``sim_demo.launch``
(ground truth, XenoStatus, camera images, hypotheses) and offers the
calls (``cmd_vel``, ``sim/set_pose``, ``sim/appearance``, recorder
services, the FollowRoute action).  :func:`teach` drives a scenario's
route with the scripted demonstrator while the recorder records;
:func:`repeat` puts the chair down beside the first place and follows the
itinerary.  Both record the ground truth they drove.  Their times are the
client's :meth:`SimChairClient.clock`: ROS time under ``/use_sim_time``
(the lockstep mode), else the monotonic clock.  This is a rospy
client library (it needs a running master), used by ``nodes/sim_demo``
and ``test/rostest_closed_loop.py``; the logic without ROS is in
:mod:`rosstuhl_sim.demonstrator`, :mod:`rosstuhl_sim.sim_demo` and
:mod:`rosstuhl_sim.sim_report`.
"""
import math
import os
import threading
import time

import numpy as np
from rosstuhl_base import proc_stat
from rosstuhl_base.node_clock import node_clock, uses_sim_time
from rosstuhl_base.quaternion import yaw_from_quaternion

from .leg_tracking import LegTracker, itinerary_legs, network_places
from .route_geometry import Polyline
from .sim_demo import Teaching, event_line, repeat_line, teach_line
from .errors import SimError


class SystemDown(SimError):
    """The launched system did not come up or died; the message says what is missing."""


def master_is_child(uri, parent_pid):
    """Whether the ROS master at ``uri`` is a child process of ``parent_pid`` (the demo's roslaunch).

    A free port can be taken between choosing it and roslaunch's bind (suites run demos side by side), and
    any node's XML-RPC server answers the master's online check: the master's parent says whose it is.
    False when nothing answers, the answer is not a pid, or the process is gone.
    """
    import xmlrpc.client

    import rosgraph
    try:
        return proc_stat.parent_pid(int(rosgraph.Master("/sim_demo", master_uri=uri).getPid())) == int(parent_pid)
    except (OSError, ValueError, xmlrpc.client.Error, rosgraph.MasterException):
        return False


class SimChairClient:
    """The running system as the demo sees it: ground truth, commands, recorder, action client."""

    def __init__(self):
        import actionlib
        import rospy
        from geometry_msgs.msg import Pose2D, Twist
        from nav_msgs.msg import Odometry
        from rosstuhl_base.msg import XenoStatus
        from std_msgs.msg import String

        from omnicam.msg import OmniCameraInfo
        from rosstuhl_nav.msg import FollowRouteAction, Hypothesis, MemoryLayout
        self.rospy, self.Twist, self.Pose2D = rospy, Twist, Pose2D
        self.clock = node_clock(rospy.get_param, rospy.get_time)
        self.sim_time = uses_sim_time(rospy.get_param)
        self.lock = threading.Lock()
        self.truth = None          # (t, x, y, yaw, v): arrival time [s, self.clock], pose, linear speed
        self.angular = 0.0         # [rad/s] of the newest ground truth
        self.status = None
        self.images = 0            # camera frames seen (their omni_info)
        self.track = None          # list of truth rows while recording one
        self.hypotheses = None     # list of (t, index, heading, idf, reverse, experience) while recording them
        self.hypothesis = None
        self.layout = None         # the newest MemoryLayout with a plan loaded (kept after the unload)
        self.info = None           # the camera's newest OmniCameraInfo
        self.cmd = rospy.Publisher("cmd_vel", Twist, queue_size=1)
        self.set_pose_pub = rospy.Publisher("sim/set_pose", Pose2D, queue_size=1, latch=True)
        self.appearance_pub = rospy.Publisher("sim/appearance", String, queue_size=1, latch=True)
        self.calibration_pub = rospy.Publisher("sim/camera_calibration", String, queue_size=1, latch=True)
        # A queue deep enough for every frame: this count is the demo's frames-per-second line.
        rospy.Subscriber("sensors/omnicamera/omni_info", OmniCameraInfo, self.on_info, queue_size=100)
        rospy.Subscriber("sim/ground_truth", Odometry, self.on_truth, queue_size=10)
        rospy.Subscriber("xeno/status", XenoStatus, self.on_status, queue_size=1)
        rospy.Subscriber("visual_navigation/localizer/hypothesis", Hypothesis, self.on_hypothesis, queue_size=10)
        rospy.Subscriber("visual_navigation/aligner/memory", MemoryLayout, self.on_layout, queue_size=1)
        self.client = actionlib.SimpleActionClient("visual_navigation/follow_route", FollowRouteAction)

    def on_truth(self, msg):
        p, tw = msg.pose.pose, msg.twist.twist
        row = (self.clock(), p.position.x, p.position.y, yaw_from_quaternion(p.orientation), tw.linear.x)
        with self.lock:
            self.truth = row
            self.angular = tw.angular.z
            if self.track is not None:
                self.track.append(row)

    def on_status(self, msg):
        self.status = msg

    def on_info(self, msg):
        # The camera publishes one info with each image: counting these counts the frames without
        # taking (and deserializing) 1.2 MB images that nothing here looks at.
        self.info = msg
        self.images += 1

    def on_layout(self, msg):
        if msg.size:
            self.layout = msg

    def plan_teachings(self):
        """The :class:`rosstuhl_sim.sim_demo.PlanTeachings` of the last plan loaded (empty before a load)."""
        from .sim_demo import PlanTeachings
        m = self.layout
        if m is None:
            return PlanTeachings()
        return PlanTeachings(list(m.segment_starts), [s.memory for s in m.segments], list(m.segment_taus),
                             [e.memory for e in m.experiences], list(m.experience_taus))

    def on_hypothesis(self, msg):
        row = (self.clock(), msg.index, msg.heading, msg.idf, float(msg.reverse), msg.experience)
        with self.lock:
            self.hypothesis = row
            if self.hypotheses is not None:
                self.hypotheses.append(row)

    def sleep(self, seconds):
        """Sleep ``seconds`` on :attr:`clock`; under sim time at most max(5 s, 10 x seconds) of wall time,
        so a clock that stopped for good (a dead simulator) cannot hang the caller, whose loop checks it."""
        if not self.sim_time:
            time.sleep(seconds)
            return
        end, wall_end = self.clock() + seconds, time.monotonic() + max(5.0, 10.0 * seconds)
        while self.clock() < end and time.monotonic() < wall_end and not self.rospy.is_shutdown():
            time.sleep(0.002)

    def wait_for(self, what, cond, timeout, alive):
        # Wall time on purpose: a give-up bound for a system that may not be running (nor its clock) at all.
        end = time.monotonic() + timeout
        while not cond():
            if not alive():
                raise SystemDown(f"the system stopped while waiting for {what}")
            if time.monotonic() > end:
                raise SystemDown(f"gave up after {timeout:.0f} s waiting for {what}")
            time.sleep(0.05)

    def wait_autonomous(self, timeout, alive, retry_s=5.0):
        """:meth:`wait_for` autonomous mode on XenoStatus, pressing the horn again as a rider would.

        sim_chair presses the horn once at start (``autonomous_at_start``); a press is a toggle, and a
        xeno interface whose clock jumps at the start can take it for two or declare the bus lost (2 of
        about 45 suite starts came up in user mode, docs/simulation.md).  So while the status says user
        mode ``retry_s`` wall seconds after the last press, the horn is pressed again.
        """
        from std_srvs.srv import Trigger
        press = self.rospy.ServiceProxy("sim_chair/press_horn", Trigger)
        last_press = [time.monotonic()]

        def autonomous():
            if self.status is None:
                return False
            if self.status.autonomous_mode_enabled:
                return True
            if time.monotonic() - last_press[0] > retry_s:
                try:
                    press()
                except (self.rospy.ServiceException, self.rospy.ROSException):
                    pass    # sim_chair not up yet: the next turn tries again
                last_press[0] = time.monotonic()
            return False
        self.wait_for("autonomous mode on xeno/status", autonomous, timeout, alive)

    def drive(self, linear, angular):
        t = self.Twist()
        t.linear.x, t.angular.z = linear, angular
        self.cmd.publish(t)

    def put_down(self, x, y, yaw):
        self.set_pose_pub.publish(self.Pose2D(x, y, yaw))

    def switch_camera(self, path, alive):
        """The simulated camera renders through calibration ``path`` from now on (another camera on the chair);
        returns once its camera info says so."""
        from omnicam.models import load_calibration
        want = load_calibration(path).to_msg()
        fields = ("model", "version", "width", "height", "orientation")

        def switched():
            info = self.info
            return info is not None and all(getattr(info, k) == getattr(want, k) for k in fields)
        self.calibration_pub.publish(path)
        self.wait_for(f"the camera of {os.path.basename(path)}", switched, 20, alive)

    def standstill(self):
        """The newest ground truth says the chair does not move."""
        return self.truth is not None and abs(self.truth[4]) < 1e-3 and abs(self.angular) < 1e-3

    def service(self, name, srv_type):
        self.rospy.wait_for_service(name, timeout=30)
        return self.rospy.ServiceProxy(name, srv_type)


def teach(chair, scenario, progress, alive, key="", route=None, name=None):
    """Drive the route with the scripted driver while the recorder records; returns the Teaching (``key``
    identifies what it depends on, see :meth:`Scenario.teach_key`).  ``route`` (a Polyline) and ``name``
    (the session's prefix): one of a network's further routes instead of the scenario's own."""
    from rosstuhl_sim.demonstrator import Demonstrator, DemonstratorParams
    from rosstuhl_nav.srv import MarkPlace, StartRecording, StopRecording
    route = scenario.route if route is None else route
    start = chair.service("visual_navigation/recorder/start", StartRecording)
    mark = chair.service("visual_navigation/recorder/mark_place", MarkPlace)
    stop = chair.service("visual_navigation/recorder/stop", StopRecording)
    x0, y0, yaw0 = route.at(0.0)
    chair.put_down(x0, y0, yaw0)
    chair.wait_for("the chair at the route's start",
                   lambda: chair.truth and math.hypot(chair.truth[1] - x0, chair.truth[2] - y0) < 0.05, 10, alive)
    chair.sleep(1.0)   # a few camera frames of the start before recording
    answer = start(name or scenario.name)
    if not answer.success:
        raise SystemDown(f"the recorder refused to start: {answer.message}")
    with chair.lock:
        chair.track = []
    t0 = chair.clock()
    driver = Demonstrator(route, DemonstratorParams(speed=scenario.teach_speed, lookahead=scenario.teach_lookahead))
    places = list(route.places)
    marked, places_xy = [], {}

    def mark_now(name):
        reply = mark(name)
        if not reply.success:
            raise SystemDown(f"the recorder refused place {name!r}: {reply.message}")
        marked.append(name)
        places_xy[name] = [chair.truth[1], chair.truth[2]]

    deadline = t0 + 3.0 * route.length / scenario.teach_speed + 60.0
    while not driver.done:
        if not alive():
            raise SystemDown("the system stopped while teaching")
        if chair.clock() > deadline:
            raise SystemDown(f"the scripted driver did not finish the route in {deadline - t0:.0f} s")
        _, x, y, yaw, _ = chair.truth
        linear, angular = driver.command(x, y, yaw)
        chair.drive(linear, angular)
        while len(marked) < len(places) - 1 and driver.progress >= places[len(marked)][1]:
            mark_now(places[len(marked)][0])
        progress(chair.clock(), teach_line("teach", driver.progress, route.length, marked))
        chair.sleep(0.05)
    for _ in range(5):
        chair.drive(0.0, 0.0)
        chair.sleep(0.05)
    chair.wait_for("the chair to stop", lambda: abs(chair.truth[4]) < 0.01, 10, alive)
    while len(marked) < len(places):
        mark_now(places[len(marked)][0])
    chair.sleep(0.5)
    reply = stop()
    if not reply.success:
        raise SystemDown(f"the recorder could not stop: {reply.message}")
    with chair.lock:
        taught, chair.track = [[r[1], r[2]] for r in chair.track], None
    teaching = Teaching(key, reply.session, reply.snapshot_count, taught, places_xy,
                        chair.clock() - t0, time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()))
    progress(chair.clock(), teach_line("teach", route.length, route.length, marked, reply.snapshot_count) +
             f", session {reply.session}", force=True)
    return teaching


def repeat(chair, scenario, teaching, progress, alive):
    """Put the chair down beside the start and follow the itinerary.

    The console shows the places reached, missed and turned round at as they happen, judged on the ground
    truth leg by leg (:class:`rosstuhl_sim.leg_tracking.LegTracker`, the one the report uses).

    Returns (goal state, FollowRoute result or None, ground-truth rows, hypothesis rows, end time
    [s, monotonic, when the goal left the active states]).
    """
    import yaml
    from actionlib_msgs.msg import GoalStatus
    from std_msgs.msg import String

    from rosstuhl_nav.msg import FollowRouteGoal
    others = teaching.others()
    tracker = LegTracker(itinerary_legs(Polyline(np.asarray(teaching.taught_xy)), teaching.places_xy,
                                        scenario.steps(), others), network_places(teaching.places_xy, others))
    chair.appearance_pub.publish(String(yaml.safe_dump(scenario.appearance, default_flow_style=True)))
    if scenario.repeat_calibration:   # another camera than the teaching's (knowledge transfer, 4.5.2)
        chair.switch_camera(scenario.repeat_calibration, alive)
        progress(chair.clock(), f"[repeat] camera now {os.path.basename(scenario.repeat_calibration)}", force=True)
    x, y, yaw = scenario.start_pose()
    chair.put_down(x, y, yaw)
    chair.wait_for("the chair at the repeat's start",
                   lambda: chair.truth and math.hypot(chair.truth[1] - x, chair.truth[2] - y) < 0.05, 10, alive)
    chair.sleep(1.5)   # views of the new pose and lighting reach the aligner
    if not chair.client.wait_for_server(chair.rospy.Duration(30)):
        raise SystemDown("no FollowRoute action server (visual_navigation/follow_route)")
    with chair.lock:
        chair.track, chair.hypotheses = [], []
    t0 = chair.clock()
    chair.client.send_goal(FollowRouteGoal(itinerary=list(scenario.itinerary)))
    active = (GoalStatus.PENDING, GoalStatus.ACTIVE, GoalStatus.PREEMPTING)
    cancelled, travelled = False, 0.0
    while chair.client.get_state() in active:
        if not alive():
            raise SystemDown("the system stopped during the repeat")
        now = chair.clock()
        if now - t0 > scenario.timeout and not cancelled:
            progress(now, f"[repeat] no result after {scenario.timeout:.0f} s: cancelling the goal", force=True)
            chair.client.cancel_goal()
            cancelled = True
        travelled = _follow(chair, tracker, progress, now, t0, travelled)
        chair.sleep(0.05)
    ended = chair.clock()
    chair.client.wait_for_result(chair.rospy.Duration(5.0))   # the status can arrive before the result
    chair.sleep(0.5)   # the chair's standstill after the end belongs to the record
    with chair.lock:
        track, hyps = chair.track, chair.hypotheses
        chair.track = chair.hypotheses = None
    events = [e for row in track[len(tracker.t):] for e in tracker.add(row[0], row[1], row[2])]
    for event in events + tracker.close():
        progress(ended, event_line(event, len(tracker.itinerary), t0), force=True)
    return chair.client.get_state(), chair.client.get_result(), track, hyps, ended


def _follow(chair, tracker, progress, now, t0, travelled):
    """Feed the ground truth since the last call to ``tracker``; print its events and the progress line.
    Returns the distance driven [m] (``travelled`` so far plus the new rows')."""
    with chair.lock:
        rows = chair.track[len(tracker.t):]
        hyp = chair.hypothesis
    for row in rows:
        if tracker.xy:
            travelled += math.hypot(row[1] - tracker.xy[-1][0], row[2] - tracker.xy[-1][1])
        for event in tracker.add(row[0], row[1], row[2]):
            progress(now, event_line(event, len(tracker.itinerary), t0), force=True)
    if not tracker.t:
        return travelled
    index, heading, idf, reverse = (hyp[1], hyp[2], hyp[3], hyp[4]) if hyp else (-1, 0.0, float("nan"), 0.0)
    progress(now, repeat_line(now - t0, travelled, tracker.reached(), tracker.itinerary, index, idf, heading,
                              tracker.lateral[-1], reverse=bool(reverse)))
    return travelled
