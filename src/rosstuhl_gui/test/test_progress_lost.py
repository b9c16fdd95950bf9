"""The localizer's status line in the GUI's progress (Progress.lost, over ROS and the UDP proxy)."""
import pytest

from rosstuhl_gui.remote import Progress
from rosstuhl_gui.udp_client import _progress


@pytest.mark.parametrize("lost, shown", [
    ("", ""), ("localized", ""),
    ("localized, slowing: best IDF above tau", "localized, slowing: best IDF above tau"),
    ("lost: stopped (no snapshot stands out: contrast 0.99 > 0.98, 0.7 s)",
     "lost: stopped (no snapshot stands out: contrast 0.99 > 0.98, 0.7 s)"),
])
def test_the_following_screen_shows_the_status_only_while_the_localizer_doubts(lost, shown):
    assert Progress(("A", "B"), ("A",), 3, 0.1, 5.0, lost).lost_line == shown


def test_the_udp_proxys_progress_carries_the_status_and_an_older_proxy_none():
    d = {"places": ["A", "B"], "places_reached": [], "snapshot_index": 2, "heading": 0.0, "idf": 1.0}
    assert _progress(d).lost == ""
    assert _progress({**d, "lost": "lost: slowing (x, 0.2 s)"}).lost_line == "lost: slowing (x, 0.2 s)"
