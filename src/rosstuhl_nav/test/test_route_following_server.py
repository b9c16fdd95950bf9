"""Route-following server core (one goal's state machine)."""
import math
import threading

import pytest

from rosstuhl_nav.route_following_server import (FollowRouteRunner, LoadAnswer, PlanAnswer, RouteFollowing,
                                                 ServiceUnavailable, WatchdogParams)


def started(itinerary=("A", "B", "C")):
    rf = RouteFollowing(itinerary)
    assert rf.on_plan(True, "", ["A", "X", "B", "C"]) is None
    assert rf.on_loaded(True, "", 42) is None
    return rf


def test_success_when_the_last_place_is_reached_with_feedback():
    rf = started()
    rf.on_hypothesis(3, 0.1, 5.0)
    assert rf.on_places_reached(42, ["A", "X"]) is None
    fb = rf.feedback()
    assert (fb.places_reached, fb.snapshot_index, fb.heading, fb.idf) == (["A", "X"], 3, 0.1, 5.0)
    out = rf.on_places_reached(42, ["A", "X", "B", "C"])
    assert out.success and out.reason == "reached C" and out.places_reached == ["A", "X", "B", "C"]


def test_places_of_an_earlier_load_are_ignored():
    rf = started()
    assert rf.on_places_reached(41, ["A", "X", "B", "C"]) is None
    assert rf.outcome() is None


def test_aborts():
    rf = RouteFollowing(["A", "Q"])
    out = rf.on_plan(False, "unknown place(s): 'Q'", [])
    assert not out.success and out.reason == "planner error: unknown place(s): 'Q'"
    rf = started()
    assert rf.on_status(True) is None
    assert rf.on_status(False).reason == "the chair left autonomous mode"
    rf = started()
    assert rf.on_failure("localization failure: x").reason == "localization failure: x"
    rf = started()
    rf.on_places_reached(42, ["A"])
    out = rf.on_cancel()
    assert (out.success, out.reason, out.places_reached) == (False, "cancelled", ["A"])
    assert rf.on_places_reached(42, ["A", "X", "B", "C"]) is None and rf.outcome().reason == "cancelled"


def test_autonomous_mode_check_can_be_disabled():
    rf = RouteFollowing(["A", "B"], require_autonomous=False)
    assert rf.on_status(False) is None


def test_places_heard_before_the_load_reply_count():
    rf = RouteFollowing(["A", "B"])
    rf.on_plan(True, "", ["A", "B"])
    assert rf.on_places_reached(7, ["A"]) is None          # the load's reply is still on its way
    assert rf.on_places_reached(6, ["A", "B"]) is None     # an older load's
    assert rf.on_loaded(True, "", 7) is None
    assert rf.reached == ["A"]
    assert rf.on_places_reached(7, ["A", "B"]).success


# -- the watchdog and the settled success ------------------------------------------------------------


def loaded(size=10, settle=3, **watchdog):
    rf = RouteFollowing(["A", "B"], watchdog=WatchdogParams(settle_count=settle, **watchdog))
    rf.on_plan(True, "", ["A", "B"])
    rf.on_loaded(True, "", 5, size=size, now=0.0)
    return rf


def test_success_waits_for_the_hypothesis_to_settle_on_the_last_snapshot():
    rf = loaded(size=10, settle=3)
    assert rf.on_hypothesis(9, 0.0, 1.0, now=1.0) is None
    assert rf.on_places_reached(5, ["A", "B"]) is None       # passed once: not yet
    assert rf.on_hypothesis(8, 0.0, 1.0, now=1.1) is None     # jumped back: count restarts
    assert rf.on_hypothesis(9, 0.0, 1.0, now=1.2) is None
    assert rf.on_hypothesis(9, 0.0, 1.0, now=1.3) is None
    out = rf.on_hypothesis(9, 0.0, 1.0, now=1.4)
    assert out.success and out.reason == "reached B"


@pytest.mark.parametrize("travel, hypotheses, settled", [
    # the last two snapshots 3 cm apart: alternating between them settles
    ([0.0, 0.5, 1.0, 1.5, 1.53], [4, 3, 4], True),
    ([0.0, 0.5, 1.0, 1.5, 1.53], [3, 3, 3], True),
    # 0.5 m before the last is not the end
    ([0.0, 0.5, 1.0, 1.5, 2.0], [4, 3, 4], False),
    # exactly settle_m before the last counts
    ([0.0, 0.5, 1.0, 1.85, 2.0], [3, 4, 3], True),
    # no layout, or one of another size: only the last snapshot counts
    ([], [4, 3, 4], False),
    ([0.0, 0.5, 1.0, 1.53], [4, 3, 4], False),
])
def test_snapshots_just_before_the_last_count_as_the_end(travel, hypotheses, settled):
    rf = loaded(size=5, settle=3)
    rf.on_layout(5, travel)
    rf.on_places_reached(5, ["A", "B"])
    for k, index in enumerate(hypotheses):
        out = rf.on_hypothesis(index, 0.0, 1.0, now=1.0 + 0.1 * k)
    assert (out is not None and out.success) == settled


def test_a_layout_heard_before_the_load_answer_is_kept_and_another_loads_is_ignored():
    rf = RouteFollowing(["A", "B"], watchdog=WatchdogParams(settle_count=2))
    rf.on_plan(True, "", ["A", "B"])
    rf.on_layout(5, [0.0, 1.0, 1.1])    # before the answer
    rf.on_layout(4, [0.0, 0.1, 0.2])    # an earlier load's
    rf.on_loaded(True, "", 5, size=3, now=0.0)
    assert rf.travel == [0.0, 1.0, 1.1]
    rf.on_layout(6, [0.0, 0.05, 0.1])   # not this goal's load
    assert rf.travel == [0.0, 1.0, 1.1]
    rf.on_places_reached(5, ["A", "B"])
    assert rf.on_hypothesis(1, 0.0, 1.0, now=1.0) is None
    assert rf.on_hypothesis(2, 0.0, 1.0, now=1.1).success


@pytest.mark.parametrize("events, expected", [
    # (time, index) hypotheses then a tick: no advance for 30 s ends the goal
    ([(10.0, 0), (20.0, 0)], None),
    ([(10.0, 0), (41.0, 0)], "no progress: at snapshot 0 of 10 for 31 s"),
    ([], "no progress: before the first snapshot for 31 s"),
])
def test_no_progress_ends_the_goal(events, expected):
    rf = loaded()
    for t, index in events:
        rf.on_hypothesis(index, 0.0, 1.0, now=t)
    last = events[-1][0] if events else 31.0
    out = rf.on_tick(last)
    assert (out.reason if out else None) == expected


def test_turning_on_the_spot_ends_the_goal_but_turning_while_driving_does_not():
    rf = loaded()
    rf.on_hypothesis(2, 0.0, 1.0, now=1.0)
    for k in range(80):                 # 2 full turns around a point: 8 deg per step
        rf.on_odometry(0.0, 0.0, math.radians(8 * k))
        if rf.on_tick(2.0):
            break
    assert rf.outcome() is not None and rf.outcome().reason.startswith("turning on the spot: 36")
    rf = loaded()
    rf.on_hypothesis(2, 0.0, 1.0, now=1.0)
    for k in range(80):                 # the same turning on a circle of 1 m radius
        a = math.radians(8 * k)
        rf.on_odometry(math.cos(a), math.sin(a), a + math.pi / 2)
        assert rf.on_tick(2.0) is None
    rf.on_hypothesis(3, 0.0, 1.0, now=3.0)   # progress resets both sums
    assert rf._turn == 0.0 and rf._travel == 0.0


def test_a_velocity_controller_fault_ends_the_goal_with_its_reason():
    rf = loaded()
    assert rf.on_drive_fault("ok") is None and rf.on_drive_fault("") is None and rf.outcome() is None
    out = rf.on_drive_fault("odometry disagrees with the command for 1.0 s: ...")
    assert not out.success and out.reason == ("the velocity controller stopped the chair: odometry disagrees "
                                              "with the command for 1.0 s: ...")
    rf.on_drive_fault("ok")
    assert rf.outcome() is out     # the first outcome stays


def test_bad_watchdog_parameters_are_refused():
    for bad in ({"no_progress_s": 0.0}, {"max_turn_in_place_deg": float("nan")}, {"settle_count": 0},
                {"settle_m": -0.1}, {"settle_m": float("inf")}):
        with pytest.raises(ValueError, match=next(iter(bad))):
            WatchdogParams(**bad).check()


# -- the runner with fake services -------------------------------------------------------------------
class FakeServices:
    """Planner and aligner that answer at once or when released; records every call."""

    def __init__(self, plan_ok=True, load_ok=True, load_gate=None, plan_error=None, load_error=None):
        self.calls = []
        self.plan_ok, self.load_ok = plan_ok, load_ok
        self.load_gate = load_gate
        self.plan_error, self.load_error = plan_error, load_error

    def plan(self, itinerary):
        self.calls.append(("plan", tuple(itinerary)))
        if self.plan_error:
            raise ServiceUnavailable(self.plan_error)
        return PlanAnswer(self.plan_ok, "" if self.plan_ok else "unknown place(s): 'Q'", ["seg"], list(itinerary),
                          ["dusk seg"], [0])

    def load(self, segments, places, experiences, experience_of):
        self.calls.append(("load", len(segments)))
        self.experiences = (list(experiences), list(experience_of))   # the plan's, passed on as they are
        if self.load_error:
            raise ServiceUnavailable(self.load_error)
        if self.load_gate is not None:
            self.load_gate.wait(5.0)
        return LoadAnswer(self.load_ok, "" if self.load_ok else "memory 'm' not found", 77, 4)

    def unload(self):
        self.calls.append(("unload",))


def make_runner(services, **kw):
    feedback = []
    runner = FollowRouteRunner(services.plan, services.load, services.unload, feedback.append,
                               clock=__import__("time").monotonic, sleep=__import__("time").sleep,
                               period=0.005, **kw)
    return runner, feedback


def run_in_thread(runner, itinerary, preempt=lambda: False):
    box = {}
    t = threading.Thread(target=lambda: box.setdefault("outcome", runner.execute(itinerary, preempt, lambda: False)))
    t.start()
    return t, box


def wait_until(cond, timeout=5.0):
    import time
    end = time.monotonic() + timeout
    while not cond() and time.monotonic() < end:
        time.sleep(0.002)
    return cond()


def test_runner_stops_while_loading_releases_while_following_and_stops_for_a_while_after():
    gate = threading.Event()
    services = FakeServices(load_gate=gate)
    runner, feedback = make_runner(services, stop_after_s=0.3)
    assert not runner.stop_requested()                       # idle: nothing to stop (teaching, teleop)
    t, box = run_in_thread(runner, ["A", "B"])
    assert wait_until(lambda: ("load", 1) in services.calls)
    assert runner.stop_requested()                           # the route is not ready yet
    gate.set()
    assert wait_until(lambda: not runner.stop_requested())   # loaded: released
    for i in range(4):
        runner.on_hypothesis(i, 0.0, 1.0)
    assert wait_until(lambda: feedback and feedback[-1].snapshot_index == 3)
    runner.on_places_reached(77, ["A", "B"])
    for _ in range(3):
        runner.on_hypothesis(3, 0.0, 1.0)
    t.join(5.0)
    assert box["outcome"].success and box["outcome"].reason == "reached B"
    assert runner.stop_requested()                           # ended: stop ...
    assert wait_until(lambda: not runner.stop_requested(), 2.0)   # ... for stop_after_s, then idle
    assert wait_until(lambda: services.calls[-1] == ("unload",))
    assert services.experiences == (["dusk seg"], [0])


@pytest.mark.parametrize("services, reason", [
    (FakeServices(plan_ok=False), "planner error: unknown place(s): 'Q'"),
    (FakeServices(plan_error="timed out"), "planner not available: timed out"),
    (FakeServices(load_ok=False), "image aligner could not load the plan: memory 'm' not found"),
    (FakeServices(load_error="timed out"), "image aligner not available: timed out"),
])
def test_runner_names_the_service_that_failed(services, reason):
    runner, _ = make_runner(services)
    out = runner.execute(["A", "B"], lambda: False, lambda: False)
    assert (out.success, out.reason) == (False, reason)
    assert runner.stop_requested()                           # just ended: stop


def test_cancel_during_a_load_unloads_at_once_and_after_the_late_load():
    gate = threading.Event()
    services = FakeServices(load_gate=gate)
    runner, _ = make_runner(services)
    cancel = threading.Event()
    t, box = run_in_thread(runner, ["A", "B"], preempt=cancel.is_set)
    assert wait_until(lambda: ("load", 1) in services.calls)
    cancel.set()
    t.join(2.0)
    assert box["outcome"].reason == "cancelled" and runner.stop_requested()
    assert wait_until(lambda: ("unload",) in services.calls)  # while the load still runs: aborts it
    gate.set()                                                # the load answers late, successfully
    assert wait_until(lambda: services.calls.count(("unload",)) == 2)
    runner.execute(["A", "B"], lambda: True, lambda: False)   # the next goal waits for that cleanup
