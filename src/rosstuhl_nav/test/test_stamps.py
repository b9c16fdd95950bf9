"""Stamps: ns <-> genpy.Time, a message's stamp, and the one "nearest stamp, ties to the earlier" rule."""
import numpy as np
import pytest
import rosbag

from rosstuhl_nav.stamps import nearest_index, nearest_indexes, ns_to_time, raw_stamp_ns, stamp_ns


def test_nearest_index():
    stamps = [10, 20, 30]
    assert [nearest_index(stamps, t) for t in (0, 14, 15, 16, 29, 99)] == [0, 0, 0, 1, 2, 2]


@pytest.mark.parametrize("stamps, targets, expected", [
    ([10, 20, 30], [0, 10, 14, 15, 16, 25, 30, 99], [0, 0, 0, 0, 1, 1, 2, 2]),   # 15, 25: ties to the earlier
    ([5], [-1, 5, 9], [0, 0, 0]),
    ([10, 10, 20], [10, 15, 21], [0, 1, 2]),                                     # equal stamps
    ([0.5, 1.5], [1.0, 1.2], [0, 1]),                                           # any unit (seconds here)
])
def test_nearest_indexes_is_the_scalar_rule_for_every_target(stamps, targets, expected):
    assert nearest_indexes(stamps, targets).tolist() == expected
    assert [nearest_index(stamps, t) for t in targets] == expected


def test_nearest_of_big_integer_stamps_is_exact():
    # ns since 1970 need all 64 bits: a float rounding would pick the later one of a tie.
    base = 1_700_000_000 * 10**9
    stamps = np.array([base, base + 2], dtype=np.int64)
    assert nearest_index(stamps, base + 1) == 0 and nearest_index(stamps, base + 2) == 1


def test_nearest_of_no_stamps_is_refused():
    with pytest.raises(ValueError, match="no stamps"):
        nearest_indexes([], [1])


def test_ns_to_time_round_trips():
    for ns in (0, 1, 10**9 - 1, 10**9, 1_700_000_000 * 10**9 + 123_456_789):
        t = ns_to_time(ns)
        assert t.to_nsec() == ns and 0 <= t.nsecs < 10**9


def test_raw_stamps_match_deserialized_ones(tmp_path):
    from nav_msgs.msg import Odometry
    from std_msgs.msg import String
    path = str(tmp_path / "b.bag")
    odom = Odometry()
    odom.header.stamp = ns_to_time(5 * 10**9 + 7)
    with rosbag.Bag(path, "w") as bag:
        bag.write("odom", odom, ns_to_time(9 * 10**9))
        bag.write("s", String(data="x"), ns_to_time(3 * 10**9))
        bag.write("odom", Odometry(), ns_to_time(4 * 10**9))      # zero stamp: bag time
    with rosbag.Bag(path) as bag:
        raw = [raw_stamp_ns(m, t) for _, m, t in bag.read_messages(raw=True)]
        full = [stamp_ns(m, t) for _, m, t in bag.read_messages()]
    assert raw == full == [3 * 10**9, 4 * 10**9, 5 * 10**9 + 7]
