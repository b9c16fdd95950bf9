"""Yaw <-> quaternion for a chair on the ground: the one conversion every package uses.

ROS poses carry orientations as unit quaternions (x, y, z, w); the chair
moves in the plane, so a yaw angle about +z (counter-clockwise seen from
above, 0 = along +x, radians) is all the stack reads or writes.  Pure
math on anything with ``x, y, z, w`` attributes (geometry_msgs/Quaternion,
a namedtuple): no ROS needed.
"""
import math


def yaw_from_quaternion(q):
    """The rotation about +z [rad, in [-pi, pi]] of quaternion ``q`` (its yaw in z-y-x Euler angles).

    A tilted quaternion gives the heading of its x axis projected onto the
    ground, as tf's ``euler_from_quaternion`` does.
    """
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def quaternion_from_yaw(yaw):
    """(x, y, z, w) of the rotation by ``yaw`` [rad] about +z (``w >= 0`` for yaw in [-pi, pi])."""
    return 0.0, 0.0, math.sin(0.5 * yaw), math.cos(0.5 * yaw)
