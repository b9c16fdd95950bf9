"""Unit tests of the generic stop's combination rules (rosstuhl_base.stop_multiplexer)."""
import pytest

from rosstuhl_base.stop_multiplexer import StopMultiplexer


def feed(mux, source, stop, start, end, period=0.05):
    """Report ``stop`` from ``source`` every ``period`` s over [start, end]."""
    n = int(round((end - start) / period))
    for i in range(n + 1):
        mux.report(source, stop, start + i * period)


def test_no_sources_means_free_to_move():
    assert not StopMultiplexer().stopped(0.0)


def test_a_stop_holds_until_released_plus_hold():
    mux = StopMultiplexer(timeout=0.2, hold=1.0)
    mux.report("user_stop", False, 0.0)
    assert not mux.stopped(0.05)  # a new source saying "go" does not pause the chair
    mux.report("user_stop", True, 0.1)
    assert mux.stopped(0.1)
    feed(mux, "user_stop", False, 0.2, 1.15)
    assert mux.stopped(1.15)       # released at 0.2: held until 1.2
    feed(mux, "user_stop", False, 1.2, 1.25)
    assert not mux.stopped(1.25)


def test_silence_of_a_live_source_is_a_stop():
    mux = StopMultiplexer(timeout=0.2, hold=0.0)
    mux.report("obstacle_stop", False, 0.0)
    assert not mux.stopped(0.19)
    assert mux.stopped(0.21)
    assert mux.stopping_sources(0.21) == ["obstacle_stop"]
    mux.report("obstacle_stop", False, 0.5)  # it came back saying "go"
    assert not mux.stopped(0.5)


def test_silence_then_return_is_held():
    mux = StopMultiplexer(timeout=0.2, hold=1.0)
    mux.report("remote_stop", False, 0.0)
    mux.report("remote_stop", False, 5.0)  # silent from 0.2 to 5.0: it was stopping
    assert mux.stopped(5.5)
    feed(mux, "remote_stop", False, 5.05, 6.05)
    assert not mux.stopped(6.05)


def test_liveness_is_per_source():
    # One chatty source must not keep a dead one alive (the original's global timer did).
    mux = StopMultiplexer(timeout=0.2, hold=0.0)
    mux.report("a", False, 0.0)
    mux.report("b", False, 0.0)
    for i in range(1, 10):
        mux.report("a", False, i * 0.05)
    assert mux.stopping_sources(0.45) == ["b"]


def test_every_source_that_stopped_must_release():
    mux = StopMultiplexer(timeout=10.0, hold=0.0)
    mux.report("a", True, 0.0)
    mux.report("b", True, 0.0)
    mux.report("a", False, 1.0)
    assert mux.stopped(1.0)
    assert mux.stopping_sources(1.0) == ["b"]
    mux.report("b", False, 2.0)
    assert not mux.stopped(2.0)


def test_required_source_stops_until_heard():
    mux = StopMultiplexer(timeout=0.2, hold=0.5, required=["emergency_button"])
    assert mux.stopped(0.0)
    mux.report("emergency_button", True, 1.0)
    assert mux.stopped(1.1)
    feed(mux, "emergency_button", False, 1.15, 1.6)
    assert mux.stopped(1.6)          # released at 1.15, held 0.5 s
    feed(mux, "emergency_button", False, 1.65, 1.7)
    assert not mux.stopped(1.7)


@pytest.mark.parametrize("timeout, hold", [(0.0, 1.0), (-1.0, 1.0), (0.2, -0.1), (float("nan"), 1.0),
                                           (0.2, float("nan")), (float("inf"), 1.0)])
def test_bad_parameters_are_refused(timeout, hold):
    with pytest.raises(ValueError):
        StopMultiplexer(timeout=timeout, hold=hold)
