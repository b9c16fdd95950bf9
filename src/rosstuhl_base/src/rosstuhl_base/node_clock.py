"""The clock a node keeps its timeouts, rates and watchdogs on (docs/simulation.md, "Simulation time").

Under ``/use_sim_time`` (the simulator's lockstep mode) that is ROS time,
which follows the simulator's ``/clock``: a paused clock times nothing out
and a fast one makes every timeout come sooner in wall time.  Otherwise it
is the monotonic wall clock (not rospy's wall time, which jumps when the
system clock is set).  ROS-free: the node passes rospy's functions in.
"""
import time


def uses_sim_time(get_param):
    """Whether ``/use_sim_time`` is set (``get_param``: rospy.get_param)."""
    return bool(get_param("/use_sim_time", False))


def node_clock(get_param, get_time):
    """A callable () -> seconds: ``get_time`` (rospy.get_time) under /use_sim_time, else time.monotonic."""
    return get_time if uses_sim_time(get_param) else time.monotonic


def node_sleep(get_param, ros_sleep):
    """A callable (seconds) -> None on the same clock as :func:`node_clock` (rospy.sleep / time.sleep)."""
    return ros_sleep if uses_sim_time(get_param) else time.sleep
