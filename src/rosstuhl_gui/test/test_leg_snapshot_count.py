"""Plan previews count a leg's snapshots from the nearest place stamps (ties to the earlier)."""
from rosstuhl_gui.remote import leg_snapshot_count


def test_leg_snapshot_count():
    index = ([10.0, 20.0, 30.0], [0, 8, 19])           # place stamps [s], their snapshot indexes
    assert leg_snapshot_count(index, 10.0, 30.0) == 20
    assert leg_snapshot_count(index, 30.2, 19.9) == 12  # reversed leg: 19 - 8 + 1
    assert leg_snapshot_count(index, 15.0, 25.0) == 9   # both ties go to the earlier place: 0 .. 8
    assert leg_snapshot_count(([], []), 1.0, 2.0) == 0
