"""RosRemote: the Remote on the real nodes, through actionlib and rospy services.

Uses (docs/navigation.md, docs/base.md): the ``visual_navigation/follow_route``
action, the ``visual_navigation/{index,plan}`` and
``visual_navigation/recorder/{start,stop,mark_place}`` services,
``xeno/status``, ``/diagnostics`` (preflight_node's checks: a repeat is
refused while one fails, :mod:`rosstuhl_gui.preflight_gate`), ``odom`` (a cancel returns once the wheels stand), the
image aligner's latched layout ``visual_navigation/aligner/memory`` (the
loaded plan's places, for goals of other remotes too: nothing is planned
twice), and for the live picture ``sensors/omnicamera/image_raw``
+ ``omni_info`` and the matched snapshot's picture from the aligner's
``visual_navigation/aligner/picture`` (no bag is read here).  The caller
has called ``rospy.init_node``; every name is relative to its namespace.
"""
import math
import threading
import time

import actionlib
import rospy
from actionlib_msgs.msg import GoalStatus, GoalStatusArray
from diagnostic_msgs.msg import DiagnosticArray
from nav_msgs.msg import Odometry
from std_msgs.msg import String

from rosstuhl_base.msg import PanelEvent, XenoStatus
from rosstuhl_nav.msg import (FollowRouteAction, FollowRouteActionFeedback, FollowRouteActionGoal, FollowRouteGoal,
                              MemoryLayout)
from rosstuhl_nav.srv import AlignerPicture, Index, MarkPlace, Plan, StartRecording, StopRecording

from .preflight_gate import PREFIX, Preflight, preflight_from_statuses
from .remote import (ChairStatus, FollowResult, Leg, MemorySummary, Progress, Remote, RemoteError,
                     ResultBox, Views, itinerary_reached, plan_preview)

ACTION = "visual_navigation/follow_route"
INDEX = "visual_navigation/index"
PLAN = "visual_navigation/plan"
LAYOUT = "visual_navigation/aligner/memory"
PICTURE = "visual_navigation/aligner/picture"
RECORDER = "visual_navigation/recorder/"
STATUS = "xeno/status"
PANEL = "xeno/panel_events"
ODOM = "odom"
#: Wheel speeds below these count as standing still [m/s], [rad/s].
STANDSTILL = (0.01, 0.02)
IMAGE = "sensors/omnicamera/image_raw"
INFO = "sensors/omnicamera/omni_info"
#: preflight_node's report (rosstuhl_bringup, docs/bringup.md): absolute, as diagnostics are by convention
DIAGNOSTICS = "/diagnostics"
LOST = "visual_navigation/localizer/status"   # std_msgs/String, latched (docs/navigation.md, "When the chair is lost")


class RosRemote(Remote):
    """Remote over ROS.

    Parameters
    ----------
    timeout : float
        Default timeout of every call [s].
    live_views : bool
        Subscribe to the camera and ask the image aligner for the matched
        snapshot's picture for :meth:`views` (the GUI wants them; the CLI
        and the proxy do not).
    """

    def __init__(self, timeout=10.0, live_views=False):
        super().__init__(timeout)
        self._lock = threading.Lock()
        self._client = actionlib.SimpleActionClient(ACTION, FollowRouteAction)
        self._status = None
        self._status_time = None
        self._status_event = threading.Event()
        self._status_sub = rospy.Subscriber(STATUS, XenoStatus, self._on_status, queue_size=1)
        self._notices = []
        self._panel_sub = rospy.Subscriber(PANEL, PanelEvent, self._on_panel, queue_size=10)
        self._motion = None              # (monotonic time, |linear| [m/s], |angular| [rad/s]) of odom
        self._odom_sub = rospy.Subscriber(ODOM, Odometry, self._on_odom, queue_size=1)
        self._preflight = None           # (monotonic time heard, Preflight with age 0)
        self._diag_sub = rospy.Subscriber(DIAGNOSTICS, DiagnosticArray, self._on_diagnostics, queue_size=5)
        self._box = None
        self._progress = None
        self._preview = None
        self._views = _LiveViews() if live_views else None
        # Every goal on the server, ours or not (current_route): itineraries, feedback, status.
        self._goals = {}                 # goal id -> (itinerary, monotonic time heard)
        self._layout = (0.0, ())         # (monotonic time heard, places) of the aligner's last load
        self._feedback = None            # (goal id, FollowRouteFeedback)
        self._active = (None, 0.0)       # (goal id running on the server, monotonic time heard)
        self._watch_subs = [
            rospy.Subscriber(ACTION + "/goal", FollowRouteActionGoal, self._on_goal, queue_size=5),
            rospy.Subscriber(ACTION + "/feedback", FollowRouteActionFeedback, self._on_feedback, queue_size=5),
            rospy.Subscriber(ACTION + "/status", GoalStatusArray, self._on_goal_status, queue_size=5),
            rospy.Subscriber(LAYOUT, MemoryLayout, self._on_layout, queue_size=1),
            rospy.Subscriber(LOST, String, self._on_lost, queue_size=1)]
        self._lost = ""                  # the localizer's status line (latched)

    # --- plumbing ---------------------------------------------------------------
    def _service(self, name, srv, what, timeout):
        try:
            rospy.wait_for_service(name, self._timeout(timeout))
        except rospy.ROSException:
            raise RemoteError(what, f"service {rospy.resolve_name(name)} is not available "
                                    f"(is navigation.launch running?)") from None
        return rospy.ServiceProxy(name, srv)

    def _call(self, name, srv, what, timeout, *args):
        proxy = self._service(name, srv, what, timeout)
        try:
            return proxy(*args)
        except (rospy.ServiceException, rospy.ROSException) as exc:
            raise RemoteError(what, f"{rospy.resolve_name(name)} failed: {exc}") from None

    def _on_status(self, msg):
        with self._lock:
            self._status, self._status_time = msg, time.monotonic()
        self._status_event.set()

    def _on_diagnostics(self, msg):
        # Other nodes publish on /diagnostics too: only arrays that carry the preflight's statuses count.
        if not any(st.name.startswith(PREFIX) for st in msg.status):
            return
        report = preflight_from_statuses(
            (st.name, st.level, st.message, next((kv.value for kv in st.values if kv.key == "action"), ""))
            for st in msg.status)
        with self._lock:
            self._preflight = (time.monotonic(), report)

    def preflight(self):
        with self._lock:
            heard = self._preflight
        if heard is None:
            return None
        t, p = heard
        return Preflight(p.checks, p.safe, time.monotonic() - t)

    def _on_odom(self, msg):
        t = msg.twist.twist
        self._motion = (time.monotonic(), abs(t.linear.x), abs(t.angular.z))

    def _wait_standstill(self, timeout):
        """Until the odometry says the wheels stand; True then, False if they still turn after ``timeout``.

        Without odometry heard in the last second (no wheel odometry running) there is nothing to
        wait for: True at once.
        """
        deadline = time.monotonic() + timeout
        while True:
            m = self._motion
            now = time.monotonic()
            if m is None or now - m[0] > 1.0 or (m[1] < STANDSTILL[0] and m[2] < STANDSTILL[1]):
                return True
            if now > deadline:
                return False
            time.sleep(0.02)

    def _on_panel(self, msg):
        # The driver's panel (docs/base.md): a switch to user mode means the driver took over.
        if msg.input == PanelEvent.MODE:
            text = ("the driver took over: user mode" if msg.value == 0 else
                    "autonomous mode: the computer may drive")
            with self._lock:
                self._notices = (self._notices + [text])[-20:]

    def take_notices(self):
        with self._lock:
            out, self._notices = self._notices, []
        return out

    def _own_goal_id(self):
        gh = getattr(self._client, "gh", None)
        try:
            return gh.comm_state_machine.action_goal.goal_id.id
        except AttributeError:
            return None

    def _on_goal(self, msg):
        with self._lock:
            if len(self._goals) > 32:
                self._goals.clear()
            self._goals[msg.goal_id.id] = (tuple(msg.goal.itinerary), time.monotonic())

    def _on_layout(self, msg):
        """The aligner loaded a plan (or unloaded): its places, and the load the pictures must belong to."""
        with self._lock:
            self._layout = (time.monotonic(), tuple(msg.places) if msg.size else ())
        if self._views is not None:
            self._views.layout(msg.header.stamp)

    def _on_lost(self, msg):
        self._lost = str(msg.data)

    def _on_feedback(self, msg):
        with self._lock:
            self._feedback = (msg.status.goal_id.id, msg.feedback)
        if self._views is not None and msg.status.goal_id.id != self._own_goal_id():
            self._views.heading(int(msg.feedback.snapshot_index), float(msg.feedback.heading))

    def _on_goal_status(self, msg):
        running = [s.goal_id.id for s in msg.status_list if s.status in (GoalStatus.ACTIVE, GoalStatus.PREEMPTING)]
        with self._lock:
            self._active = (running[-1] if running else None, time.monotonic())

    def current_route(self):
        if self.is_following():
            with self._lock:
                return self._progress or Progress(self._preview.itinerary, (), -1, 0.0, 0.0)
        own = self._own_goal_id()          # ended (else is_following): its end is known, not a route
        with self._lock:
            gid, heard = self._active
            if gid is None or gid == own or time.monotonic() - heard > 2.0:
                return None
            itinerary, heard = self._goals.get(gid, ((), 0.0))
            loaded, places = self._layout
            if not places or loaded < heard:   # the aligner has not loaded this goal's plan yet
                places = itinerary
            fb = self._feedback[1] if self._feedback and self._feedback[0] == gid else None
        places = tuple(itinerary) or places   # the counter counts the itinerary's places only
        if fb is None:
            return Progress(places, (), -1, 0.0, 0.0)
        return Progress(places, tuple(itinerary_reached(fb.places_reached, places)), int(fb.snapshot_index),
                        float(fb.heading), float(fb.idf), self._lost)

    # --- memories and plans -------------------------------------------------
    def _index(self, rescan, timeout):
        return self._call(INDEX, Index, "list memories", timeout, bool(rescan))

    def memories(self, rescan=False, timeout=None):
        answer = self._index(rescan, timeout)
        return [MemorySummary(m.name, m.snapshot_count, tuple(m.places)) for m in answer.memories]

    def plan(self, itinerary, timeout=None):
        """The PlanPreview of the planner's answer; the legs' snapshot counts are the planner's (one call)."""
        itinerary = [str(p) for p in itinerary]
        answer = self._call(PLAN, Plan, "plan", timeout, itinerary)
        if not answer.success:
            raise RemoteError("plan", answer.message)
        legs = [Leg(answer.places[i], answer.places[i + 1], seg.memory, bool(seg.reverse), int(count))
                for i, (seg, count) in enumerate(zip(answer.segments, answer.snapshot_counts))]
        return plan_preview(itinerary, answer.places, legs)

    # --- following ------------------------------------------------------------
    def _start_follow(self, itinerary, on_progress=None, on_done=None, timeout=None):
        timeout = self._timeout(timeout)
        with self._lock:
            if self._box is not None and not self._box.done:
                raise RemoteError("follow", "a route is already being followed: cancel it first")
        if not self._client.wait_for_server(rospy.Duration(timeout)):
            raise RemoteError("follow", f"action server {rospy.resolve_name(ACTION)} is not available "
                                        "(is navigation.launch running?)")
        preview = self.plan(itinerary, timeout)
        box = ResultBox()
        places = tuple(itinerary)   # the counter counts the itinerary's places, not the plan's on the way

        def feedback(fb):
            p = Progress(places, tuple(itinerary_reached(fb.places_reached, places)), int(fb.snapshot_index),
                         float(fb.heading), float(fb.idf), self._lost)
            with self._lock:
                if self._box is box:
                    self._progress = p
            if self._views is not None:
                self._views.heading(p.snapshot_index, p.heading)
            if on_progress is not None:
                on_progress(p)

        def done(state, result):
            if result is None:
                r = FollowResult(False, f"goal ended without a result ({GoalStatus.to_string(state)})", ())
            else:
                r = FollowResult(bool(result.success) and state == GoalStatus.SUCCEEDED,
                                 result.reason or GoalStatus.to_string(state), tuple(result.places_reached))
            box.set(r)
            if on_done is not None:
                on_done(r)

        with self._lock:
            self._box, self._progress, self._preview = box, None, preview
        self._client.send_goal(FollowRouteGoal(itinerary=list(preview.itinerary)), done_cb=done,
                               feedback_cb=feedback)
        deadline = time.monotonic() + timeout
        while self._client.get_state() == GoalStatus.PENDING and not box.done:
            if time.monotonic() > deadline:
                self._client.cancel_goal()
                raise RemoteError("follow", "the server did not accept the goal within "
                                            f"{timeout:.1f} s")
            time.sleep(0.01)
        if box.done and self._client.get_state() == GoalStatus.REJECTED:
            raise RemoteError("follow", f"goal rejected: {box.result.reason or 'no reason given'}")
        return preview

    def cancel(self, timeout=None):
        timeout = self._timeout(timeout)
        with self._lock:
            box = self._box
        if box is not None and not box.done:
            start = time.monotonic()
            self._client.cancel_goal()
            result = box.wait(timeout)
            if result is None:
                raise RemoteError("cancel", f"the server did not end the goal within {timeout:.1f} s")
            # The server has published the stop; the chair needs a moment more to stand (what a caller
            # such as the CLI's Ctrl-C promises).
            if not self._wait_standstill(max(0.0, timeout - (time.monotonic() - start))):
                raise RemoteError("cancel", f"the goal ended, but odometry still shows the chair moving "
                                            f"{timeout:.1f} s after the cancel")
            return result
        # Not ours: cancel whatever the server runs (e.g. `remote cancel` from another shell).
        if not self._client.wait_for_server(rospy.Duration(timeout)):
            raise RemoteError("cancel", f"action server {rospy.resolve_name(ACTION)} is not available")
        self._client.cancel_all_goals()
        return None

    def is_following(self):
        with self._lock:
            return self._box is not None and not self._box.done

    def wait(self, timeout=None):
        with self._lock:
            box = self._box
        if box is None:
            return None
        return box.wait(self._timeout(timeout) if timeout is None else timeout)

    def progress(self):
        with self._lock:
            return self._progress

    def views(self):
        return self._views.get() if self._views is not None else Views()

    # --- teaching -------------------------------------------------------------
    def _start_recording(self, prefix, timeout):
        answer = self._call(RECORDER + "start", StartRecording, "start teaching", timeout, str(prefix or ""))
        if not answer.success:
            raise RemoteError("start teaching", answer.message)
        return answer.session

    def _mark_place(self, place, timeout):
        answer = self._call(RECORDER + "mark_place", MarkPlace, f"mark place {place!r}", timeout, place)
        if not answer.success:
            raise RemoteError(f"mark place {place!r}", answer.message)

    def _stop_recording(self, timeout):
        answer = self._call(RECORDER + "stop", StopRecording, "stop teaching", timeout)
        if not answer.success:
            raise RemoteError("stop teaching", answer.message)
        return answer.session, int(answer.snapshot_count)

    # --- the chair --------------------------------------------------------------
    def status(self, timeout=None):
        timeout = self._timeout(timeout)
        if not self._status_event.wait(timeout):
            raise RemoteError("status", f"no {rospy.resolve_name(STATUS)} within {timeout:.1f} s "
                                        "(is the xeno_interface running?)")
        with self._lock:
            m, t = self._status, self._status_time
        return ChairStatus(int(m.battery_percentage), int(m.gear), bool(m.autonomous_mode_enabled),
                           bool(m.can_connected), bool(m.stopped), time.monotonic() - t)

    def close(self):
        self._status_sub.unregister()
        self._panel_sub.unregister()
        self._odom_sub.unregister()
        self._diag_sub.unregister()
        for s in self._watch_subs:
            s.unregister()
        if self._views is not None:
            self._views.close()


class _LiveViews:
    """The camera's latest panorama and the matched snapshot's picture, for the GUI.

    The camera's panorama is made with omnicam's Unwrap on the OmniCameraInfo
    of the image when asked for (at the GUI's refresh rate), not per frame.
    The snapshot's picture comes from the image aligner, the one reader of
    the plan's snapshots (``visual_navigation/aligner/picture``): asked for
    in a thread of its own whenever the hypothesis moves to another
    snapshot, kept only while it belongs to the aligner's current load (the
    stamp of its last MemoryLayout).
    """

    def __init__(self):
        from omnicam.msg import OmniCameraInfo
        from sensor_msgs.msg import Image
        self._lock = threading.Lock()
        self._wake = threading.Condition(self._lock)
        self._image = self._info = None
        self._layout_stamp = None        # the aligner's current load (rospy.Time), None: none heard
        self._wanted = None              # (layout stamp, snapshot index) to show
        self._picture = None             # (layout stamp, index, panorama, reverse) fetched
        self._index, self._heading = -1, 0.0
        self._closed = False
        self._subs = [rospy.Subscriber(IMAGE, Image, self._on_image, queue_size=1, buff_size=2 ** 24),
                      rospy.Subscriber(INFO, OmniCameraInfo, self._on_info, queue_size=1)]
        self._fetcher = threading.Thread(target=self._fetch_loop, daemon=True)
        self._fetcher.start()

    def _on_image(self, msg):
        with self._lock:
            self._image = msg

    def _on_info(self, msg):
        with self._lock:
            self._info = msg

    def layout(self, stamp):
        """The aligner published a layout (a load or an unload) with header stamp ``stamp``."""
        with self._lock:
            self._layout_stamp = stamp
            self._picture = self._wanted = None
            self._index = -1

    def heading(self, index, heading):
        """The hypothesis: snapshot ``index`` of the loaded plan and the heading to it [rad]."""
        with self._lock:
            self._index, self._heading = index, heading
            if index >= 0 and self._layout_stamp is not None and self._wanted != (self._layout_stamp, index):
                self._wanted = (self._layout_stamp, index)
                self._wake.notify()

    def _fetch_loop(self):
        proxy = rospy.ServiceProxy(PICTURE, AlignerPicture)
        while True:
            with self._lock:
                while not self._closed and (self._wanted is None or self._picture is not None
                                            and self._picture[:2] == self._wanted):
                    self._wake.wait()
                if self._closed:
                    return
                stamp, index = self._wanted
            picture = _fetch_picture(proxy, index)
            with self._lock:
                if picture is None:
                    self._wanted = None          # asked again at the next change of snapshot
                elif picture[0] == stamp == self._layout_stamp:
                    self._picture = (stamp, index) + picture[1:]
                elif self._wanted == (stamp, index):
                    self._wanted = None          # the aligner has loaded another plan since

    def get(self):
        with self._lock:
            image, info, picture, index, heading = self._image, self._info, self._picture, self._index, self._heading
        current = snapshot = None
        if image is not None:
            from omnicam.image_msg import from_image_msg
            from rosstuhl_nav.aligner_pictures import picture as panorama_of
            try:   # made as the aligner makes the snapshot's picture beside it: the two views compare
                current = panorama_of(from_image_msg(image), info)
            except Exception as exc:   # a view we cannot unwrap must not take the GUI down
                rospy.logwarn_throttle(10, "cannot show the camera image: %s", exc)
        if picture is not None and index >= 0:
            snapshot, heading = facing_forward(picture[2], heading, picture[3])
        return Views(current, snapshot, heading)

    def close(self):
        with self._lock:
            self._closed = True
            self._wake.notify()
        for s in self._subs:
            s.unregister()


def _fetch_picture(proxy, index):
    """(layout stamp, panorama (h, w) uint8, reverse) of snapshot ``index`` from the aligner, None when it has none."""
    from omnicam.image_msg import from_image_msg
    try:
        proxy.wait_for_service(timeout=2.0)
        reply = proxy(index)
    except (rospy.ServiceException, rospy.ROSException) as exc:
        rospy.logwarn_throttle(10, "no snapshot picture from the image aligner: %s", exc)
        return None
    if not reply.success:
        rospy.logwarn_throttle(10, "no snapshot picture from the image aligner: %s", reply.message)
        return None
    try:
        return reply.layout_stamp, from_image_msg(reply.picture), bool(reply.reverse)
    except ValueError as exc:
        rospy.logwarn_throttle(10, "a bad snapshot picture from the image aligner: %s", exc)
        return None


def facing_forward(snapshot, heading, reverse):
    """A snapshot of a reversed segment as the chair sees the place driving it: (panorama, heading).

    Such a snapshot looks backwards: its panorama is rolled half a turn and
    pi is added to the heading (as the controller does), so the picture and
    the arrow show the direction the chair drives in.
    """
    import numpy as np
    if not reverse:
        return snapshot, heading
    a = np.asarray(snapshot)
    return np.roll(a, a.shape[1] // 2, axis=1), math.remainder(heading + math.pi, 2 * math.pi)
