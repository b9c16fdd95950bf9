"""Time to standstill from ground-truth rows (rosstuhl_sim.fault_trials.standstill_time)."""
import math

import pytest

from rosstuhl_sim.fault_trials import FaultResult, path_length, standstill_time, wait_for_standstill


def rows(*segments):
    """Rows every 0.1 s from (duration [s], speed [m/s]) segments, driving along x."""
    out, t, x = [], 0.0, 0.0
    for duration, speed in segments:
        for _ in range(int(round(duration / 0.1))):
            out.append((round(t, 3), x, 0.0, 0.0, speed))
            t += 0.1
            x += 0.1 * speed
    return out


@pytest.mark.parametrize("track, t0, expected", [
    # Drives 1 s, then still for 2 s: the row at 1.0 s still has the last step, 1.1 s is the first still one.
    (rows((1.0, 0.5), (2.0, 0.0)), 0.0, 1.1),
    (rows((1.0, 0.5), (2.0, 0.0)), 0.5, 0.6),               # from the injection at 0.5 s
    (rows((1.0, 0.5), (0.5, 0.0)), 0.0, math.inf),          # still for only 0.5 s: not yet a standstill
    (rows((0.2, 0.0), (1.0, 0.3), (2.0, 0.0)), 0.0, 1.3),   # a kidnap's momentary rest is no standstill
    (rows((3.0, 0.5)), 0.0, math.inf),                      # never stops
    ([], 0.0, math.inf),
])
def test_standstill_time(track, t0, expected):
    assert standstill_time(track, t0, hold=1.0) == pytest.approx(expected)


def test_turning_on_the_spot_is_no_standstill():
    track = [(0.1 * k, 0.0, 0.0, 0.05 * k if k < 10 else 0.5, 0.0) for k in range(30)]
    assert standstill_time(track, 0.0) == pytest.approx(1.1)


def test_path_length_and_result_line():
    assert path_length(rows((1.0, 0.5))) == pytest.approx(0.45)
    r = FaultResult("kidnap", 9.0, 1.234, True, "localization failure: x", 0.31)
    assert r.line() == "kidnap after 9.0 m: standstill 1.23 s, aborted (localization failure: x), 0.31 m after"
    assert "standstill never, NOT aborted" in FaultResult("cover", 9.0, math.inf, False, "reached C", 3.0).line()


class SimTimeChair:
    """A chair client on simulated time far from the wall clock: each poll adds a ground-truth row."""

    def __init__(self, segments, start=40.0):
        self.rows = [(start + t, x, y, yaw, v) for t, x, y, yaw, v in rows(*segments)]
        self.track, self.now = [], start

    def clock(self):
        return self.now

    def step(self, _seconds):
        if self.rows:
            self.track.append(self.rows.pop(0))
            self.now = self.track[-1][0]


def test_the_standstill_is_timed_on_the_tracks_own_clock():
    """Under /use_sim_time the rows carry simulated seconds: the injection time must be simulated too."""
    chair = SimTimeChair([(1.0, 0.5), (2.0, 0.0)])
    t0, _ = wait_for_standstill(chair, 0, timeout=5.0, hold=1.0, sleep=chair.step)
    assert t0 == 40.0 and standstill_time(chair.track, t0, hold=1.0) == pytest.approx(1.1)
