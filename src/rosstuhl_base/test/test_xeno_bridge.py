"""Unit tests of xeno_interface's input checks (rosstuhl_base.xeno_bridge)."""
import math

import pytest

from rosstuhl_base.xeno_bridge import StopWatch, joy_command


def test_joy_command_takes_angular_then_linear():
    assert joy_command([0.25, -0.5, 9.0]) == (0.25, -0.5)
    assert joy_command((1.0005, -1.0)) == (1.0, -1.0)   # rounding noise is clipped


@pytest.mark.parametrize("axes", [[], [0.1], [math.nan, 0.0], [0.0, math.inf], [0.0, 1.5], [-2.0, 0.0]])
def test_joy_command_refuses_bad_axes(axes):
    with pytest.raises(ValueError):
        joy_command(axes)


def test_stop_watch():
    watch = StopWatch(timeout=0.5)
    assert watch.stopped(0.0)                 # nothing heard yet
    watch.report(False, 1.0)
    assert not watch.stopped(1.4)
    assert watch.stopped(1.6)                 # the multiplexer went silent
    watch.report(True, 2.0)
    assert watch.stopped(2.1)
    assert not StopWatch(timeout=None).stopped(0.0)
