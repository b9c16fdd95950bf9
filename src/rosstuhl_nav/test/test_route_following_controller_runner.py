"""The controller node's triggering (RouteFollowingControllerRunner): a command per hypothesis, a timer for the rest."""
import threading

import pytest

from rosstuhl_nav.route_following_controller import (RouteFollowingController, RouteFollowingControllerParams,
                                                     RouteFollowingControllerRunner, velocity)

P = RouteFollowingControllerParams()
AHEAD = velocity(0.0, False, P)     # the steering law's command for a hypothesis straight ahead
LEFT = velocity(0.1, False, P)      # and one 0.1 rad to the left


def runner():
    sent = []
    return RouteFollowingControllerRunner(RouteFollowingController(P), sent.append), sent


def test_each_hypothesis_publishes_at_once_without_waiting_for_the_timer():
    r, sent = runner()
    assert r.on_hypothesis(1.000, 0.0, False) == AHEAD
    assert r.on_hypothesis(1.013, 0.1, False) == LEFT
    assert len(sent) == 2                          # two hypotheses 13 ms apart: two commands, no tick needed


def test_the_timer_stays_quiet_while_hypotheses_keep_coming():
    r, sent = runner()
    r.on_hypothesis(1.0, 0.0, False)
    period = 1.0 / P.rate
    assert r.on_timer(1.0 + 0.5 * period) is None  # a command went out within the period
    r.on_hypothesis(1.0 + 0.8 * period, 0.0, False)
    assert r.on_timer(1.0 + 1.5 * period) is None
    assert len(sent) == 2


def test_the_timer_repeats_a_fresh_command_when_hypotheses_are_slower_than_its_period():
    r, sent = runner()
    r.on_hypothesis(1.0, 0.1, False)
    period = 1.0 / P.rate
    assert r.on_timer(1.0 + period) == LEFT        # keep-alive for the velocity controller
    assert r.on_timer(1.0 + 2 * period) == LEFT
    assert len(sent) == 3


def test_the_stale_command_zero_comes_from_the_timer_once_then_silence():
    r, sent = runner()
    r.on_hypothesis(1.0, 0.0, False)
    t, period = 1.0, 1.0 / P.rate
    outputs = []
    while t < 1.0 + 3 * P.timeout:
        t += period
        outputs.append(r.on_timer(t))
    zeros = [o for o in outputs if o == (0.0, 0.0)]
    assert len(zeros) == 1                          # the chair is stopped once ...
    assert outputs[-1] is None and sent[-1] == (0.0, 0.0)   # ... then cmd_vel is free for other drivers
    drive = [o for o in outputs if o not in (None, (0.0, 0.0))]
    assert len(drive) == pytest.approx(P.timeout * P.rate, abs=1)   # repeated until the timeout


def test_idle_runner_publishes_nothing_and_a_failed_hypothesis_stops_at_once():
    r, sent = runner()
    assert r.on_timer(0.0) is None and r.on_timer(1.0) is None and sent == []
    r.on_hypothesis(2.0, 0.0, False)
    assert r.on_hypothesis(2.05, 0.0, False, localized=False) == (0.0, 0.0)   # not on the next tick: now
    assert r.on_hypothesis(2.10, float("nan"), False) is None                 # still stopped: silent


def test_hypotheses_and_ticks_from_two_threads_lose_nothing():
    r, sent = runner()
    n = 2000

    def hyps():
        for k in range(n):
            r.on_hypothesis(1.0 + k * 1e-4, 0.0, False)

    th = threading.Thread(target=hyps)
    th.start()
    for k in range(n):
        r.on_timer(1.0 + k * 1e-4)
    th.join(10)
    assert not th.is_alive()
    assert len(sent) >= n and all(s == AHEAD for s in sent)
