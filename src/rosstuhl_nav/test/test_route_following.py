"""Route-following server core (one goal's state machine)."""
from rosstuhl_nav.route_following import RouteFollowing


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
