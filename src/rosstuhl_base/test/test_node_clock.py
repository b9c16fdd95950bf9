"""node_clock: the node's clock is ROS time under /use_sim_time, the monotonic wall clock otherwise."""
import time

from rosstuhl_base.node_clock import node_clock, node_sleep, uses_sim_time


def params(**values):
    return lambda name, default=None: values.get(name.lstrip("/"), default)


def test_sim_time_gives_the_ros_clock_and_sleep():
    ros_time, ros_sleep = (lambda: 42.0), (lambda s: None)
    assert uses_sim_time(params(use_sim_time=True))
    assert node_clock(params(use_sim_time=True), ros_time)() == 42.0
    assert node_sleep(params(use_sim_time=True), ros_sleep) is ros_sleep


def test_without_sim_time_the_monotonic_wall_clock():
    assert not uses_sim_time(params())
    assert node_clock(params(), lambda: 42.0) is time.monotonic
    assert node_clock(params(use_sim_time=False), lambda: 42.0) is time.monotonic
    assert node_sleep(params(), lambda s: None) is time.sleep
