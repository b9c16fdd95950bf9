"""wheel_odometry core: a TickOdometry's state as nav_msgs/Odometry and the odom -> base_link tf.

The node (``nodes/wheel_odometry_node``) reads packets (encoder_packets),
integrates them (diff_drive.TickOdometry) and publishes what these
functions build; nothing here reads a clock or does I/O (``stamp`` and
``now`` are passed in).
"""
import math
from dataclasses import dataclass, field
from typing import List

from .node_params import ParamError, check_range, check_text, short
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


@dataclass(frozen=True)
class WheelOdometryNodeParams:
    """The wheel_odometry node's parameters (``~<field>``; docs/base.md, wheel_odometry)."""
    port: str = "/dev/ttyUSB0"           # serial port or pyserial URL of the encoder microcontroller
    baud: int = 115200
    reconnect_s: float = 1.0             # [s] between tries to reopen a missing or failed port
    wheel_radius: float = 0.175          # [m]
    wheel_separation: float = 0.564      # [m]
    ticks_per_revolution: int = 496
    velocity_window: float = 0.2         # [s] the velocity is the travel over this window
    packet_period: float = 0.02          # [s] the firmware's frame period
    max_wheel_speed: float = 2.78        # [m/s] frames with more ticks than this speed are refused
    max_rate_factor: float = 1.5         # frames faster than this x the firmware's rate are refused
    rate_burst_s: float = 10.0           # [s] of frames that may come at once (a stalled reader's backlog)
    accept_legacy: bool = True           # the old unchecked packets before the first frame
    stale_s: float = 2.0                 # [s] a gap this long restarts the sequence check
    frame_id: str = "odom"
    child_frame_id: str = "base_link"
    publish_tf: bool = True
    pose_covariance_diagonal: List[float] = field(default_factory=lambda: [0.001, 0.001, 1e6, 1e6, 1e6, 0.03])
    twist_covariance_diagonal: List[float] = field(default_factory=lambda: [0.002, 0.001, 1e6, 1e6, 1e6, 0.01])

    def check(self):
        """Raise ParamError (one line naming the parameter) on a bad value; returns self."""
        for name in ("port", "frame_id", "child_frame_id"):
            check_text(name, getattr(self, name))
        check_range("baud", self.baud, 50, 4_000_000)
        check_range("reconnect_s", self.reconnect_s, 0.01, 3600.0, unit="s")
        for name in ("wheel_radius", "wheel_separation"):
            check_range(name, getattr(self, name), 0.01, 10.0, unit="m")
        check_range("ticks_per_revolution", self.ticks_per_revolution, 1, 1_000_000)
        check_range("velocity_window", self.velocity_window, 0.0, 10.0, low_open=True, unit="s")
        check_range("packet_period", self.packet_period, 0.001, 1.0, unit="s")
        check_range("max_wheel_speed", self.max_wheel_speed, 0.0, 20.0, low_open=True, unit="m/s")
        check_range("max_rate_factor", self.max_rate_factor, 1.0, 100.0)
        check_range("rate_burst_s", self.rate_burst_s, 0.0, 3600.0, low_open=True, unit="s")
        check_range("stale_s", self.stale_s, 0.0, 3600.0, low_open=True, unit="s")
        for name in ("pose_covariance_diagonal", "twist_covariance_diagonal"):
            _check_diagonal(name, getattr(self, name))
        return self


def _check_diagonal(name, values):
    if len(values) != 6 or not all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
                                   and v >= 0 for v in values):
        raise ParamError(f"~{name} must be 6 finite numbers >= 0, got {short(values)}")
