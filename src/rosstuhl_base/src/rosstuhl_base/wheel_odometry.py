"""wheel_odometry core: a TickOdometry's state as nav_msgs/Odometry and the odom -> base_link tf.

The node (``nodes/wheel_odometry_node``) reads packets (encoder_packets),
integrates them (diff_drive.TickOdometry) and publishes what these
functions build; nothing here reads a clock or does I/O (``stamp`` and
``now`` are passed in).
"""
from .quaternion import quaternion_from_yaw


def diagonal_covariance(diagonal):
    """A row-major 6x6 covariance (36 floats) with ``diagonal`` (6 floats) on its diagonal."""
    if len(diagonal) != 6:
        raise ValueError(f"a covariance diagonal has 6 values, got {len(diagonal)}")
    return [float(diagonal[i // 7]) if i % 7 == 0 else 0.0 for i in range(36)]


def odometry_msg(odometry, stamp, now, frame_id="odom", child_frame_id="base_link", pose_covariance=None,
                 twist_covariance=None):
    """nav_msgs/Odometry of ``odometry`` (a diff_drive.TickOdometry).

    Parameters
    ----------
    stamp : the header stamp (rospy/genpy Time)
    now : float, the monotonic seconds ``odometry.update`` was given (for the velocity)
    pose_covariance, twist_covariance : 36 floats each (:func:`diagonal_covariance`), or None: zeros
    """
    from nav_msgs.msg import Odometry
    msg = Odometry()
    msg.header.stamp, msg.header.frame_id, msg.child_frame_id = stamp, frame_id, child_frame_id
    msg.pose.pose.position.x, msg.pose.pose.position.y = odometry.x, odometry.y
    q = msg.pose.pose.orientation
    q.x, q.y, q.z, q.w = quaternion_from_yaw(odometry.theta)
    msg.twist.twist.linear.x, msg.twist.twist.angular.z = odometry.velocity(now)
    if pose_covariance is not None:
        msg.pose.covariance = list(pose_covariance)
    if twist_covariance is not None:
        msg.twist.covariance = list(twist_covariance)
    return msg


def transform_msg(odom):
    """The odom -> base_link geometry_msgs/TransformStamped of an :func:`odometry_msg`."""
    from geometry_msgs.msg import TransformStamped
    t = TransformStamped()
    t.header = odom.header
    t.child_frame_id = odom.child_frame_id
    t.transform.translation.x, t.transform.translation.y = odom.pose.pose.position.x, odom.pose.pose.position.y
    t.transform.rotation = odom.pose.pose.orientation
    return t
