"""Yaw <-> quaternion: the one conversion (rosstuhl_base.quaternion) against known rotations."""
import math
from collections import namedtuple

import pytest

from rosstuhl_base.quaternion import quaternion_from_yaw, yaw_from_quaternion

Q = namedtuple("Q", "x y z w")


@pytest.mark.parametrize("yaw, q", [
    (0.0, (0, 0, 0, 1)),
    (math.pi / 2, (0, 0, math.sqrt(0.5), math.sqrt(0.5))),        # +90 deg: counter-clockwise (left)
    (-math.pi / 2, (0, 0, -math.sqrt(0.5), math.sqrt(0.5))),
    (math.pi, (0, 0, 1, 0)),
])
def test_known_rotations(yaw, q):
    assert quaternion_from_yaw(yaw) == pytest.approx(q)
    assert yaw_from_quaternion(Q(*q)) == pytest.approx(yaw)


def test_round_trip_wraps_into_minus_pi_pi():
    for k in range(-20, 21):
        yaw = 0.4 * k
        back = yaw_from_quaternion(Q(*quaternion_from_yaw(yaw)))
        assert -math.pi <= back <= math.pi
        assert math.remainder(back - yaw, 2 * math.pi) == pytest.approx(0.0, abs=1e-12)


def test_a_negated_quaternion_is_the_same_yaw_and_geometry_msgs_work():
    from geometry_msgs.msg import Quaternion
    x, y, z, w = quaternion_from_yaw(1.0)
    assert yaw_from_quaternion(Quaternion(-x, -y, -z, -w)) == pytest.approx(1.0)
    assert yaw_from_quaternion(Quaternion(x, y, z, w)) == pytest.approx(1.0)


def test_a_tilted_pose_gives_the_heading_of_its_x_axis_on_the_ground():
    # 30 deg yaw, then 20 deg pitch about the new y axis: x still points along 30 deg seen from above.
    cy, sy = math.cos(math.radians(15)), math.sin(math.radians(15))
    cp, sp = math.cos(math.radians(10)), math.sin(math.radians(10))
    q = Q(-sy * sp, cy * sp, sy * cp, cy * cp)
    assert yaw_from_quaternion(q) == pytest.approx(math.radians(30))
