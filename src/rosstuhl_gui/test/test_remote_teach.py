"""Teaching through the Remote ends by itself at the last chosen place (dissertation 3.2.2), on the fake Remote."""
import os
import sys

import pytest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from fake_remote import FakeRemote  # noqa: E402
from rosstuhl_gui.remote import RemoteError, TeachResult  # noqa: E402


def test_places_chosen_up_front_the_last_mark_stops_and_saves():
    r = FakeRemote()
    r.start_teach("yard", places=["gate", "shed", "pond"])
    assert r.teach_state().next_place == "gate" and not r.teach_state().next_is_last
    assert r.mark_place() is None and r.mark_place("shed") is None
    assert r.teach_state().next_is_last
    result = r.mark_place()
    assert result == TeachResult("yard_2026-12-16-06-00-00", 12, ("gate", "shed", "pond"))
    assert r.calls[-1] == "stop_teach" and r.recording is None and r.teach_state() is None
    assert r.memories_[-1].places == ("gate", "shed", "pond")


def test_places_chosen_as_the_chair_goes():
    r = FakeRemote()
    r.start_teach(places=["gate"])
    assert r.mark_place() is None                 # one place is where the route starts, not a route
    with pytest.raises(RemoteError, match="no place chosen to mark next"):
        r.mark_place()
    r.choose_places(["shed"])
    assert r.teach_state().chosen == ("gate", "shed") and r.teach_state().next_is_last
    r.choose_places(["shed", "pond"])             # more before the chair reaches shed
    assert r.mark_place() is None
    assert r.mark_place().places == ("gate", "shed", "pond")


def test_a_place_not_chosen_is_marked_before_the_next_chosen_one():
    r = FakeRemote()
    r.start_teach(places=["gate", "pond"])
    r.mark_place("gate")
    assert r.mark_place("bench") is None
    assert r.teach_state().chosen == ("gate", "bench", "pond")
    assert r.mark_place("pond").places == ("gate", "bench", "pond")


def test_without_chosen_places_it_runs_until_stop():
    r = FakeRemote()
    r.start_teach()
    assert r.mark_place("a") is None and r.mark_place("b") is None
    assert r.recording
    assert r.stop_teach().places == ("a", "b")


def test_teach_helper_ends_at_the_last_place_and_stops_once():
    r = FakeRemote()
    result = r.teach(["a", "b"])
    assert result.places == ("a", "b") and r.calls.count("stop_teach") == 1
    early = r.teach(["a", "b", "c"], at_place=lambda p: p != "c")
    assert early.places == ("a", "b") and r.calls.count("stop_teach") == 2


def test_bad_choices_are_refused():
    r = FakeRemote()
    with pytest.raises(RemoteError, match="not teaching"):
        r.choose_places(["a"])
    r.start_teach(places=["a"])
    with pytest.raises(RemoteError, match="empty place name"):
        r.choose_places(["b", "  "])
    r.fail[("mark", "a")] = "disk full"
    with pytest.raises(RemoteError):
        r.mark_place()
    assert r.teach_state().marked == ()           # a refused mark is not counted
