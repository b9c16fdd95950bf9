"""Lockstep core (rosstuhl_sim.lockstep): steps, frame and answer holds, timeouts, pause, rate cap; wall passed in."""
import pytest

from rosstuhl_sim.lockstep import (NS, FrameClock, Lockstep, LockstepError, LockstepParams, frame_index_at_or_after,
                                   frame_time_ns)

MS = 10**6


def run_until(lock, end_ns, wall=0.0):
    """Advance while nothing holds; returns the times stepped to."""
    times = []
    while lock.now_ns < end_ns and lock.hold(wall) is None:
        times.append(lock.advance(wall))
    return times


def test_steps_stop_on_every_frame_time_exactly():
    lock = Lockstep(LockstepParams(step=0.02, frame_rate=8.0))
    times = run_until(lock, NS)          # no camera heard yet: frames are not awaited
    assert times[:7] == [20 * MS, 40 * MS, 60 * MS, 80 * MS, 100 * MS, 120 * MS, 125 * MS]
    assert 250 * MS in times and NS in times
    assert all(b > a for a, b in zip(times, times[1:]))


def test_frame_times_are_exact_integers_at_any_rate():
    assert [frame_time_ns(k, 8.0) for k in range(3)] == [0, 125 * MS, 250 * MS]
    assert frame_time_ns(7, 7.0) == NS
    for rate in (7.0, 8.0, 30.0):
        for t in (0, 1, 142857142, 142857143, NS):
            k = frame_index_at_or_after(t, rate)
            assert frame_time_ns(k, rate) >= t and (k == 0 or frame_time_ns(k - 1, rate) < t)


def test_without_latency_the_clock_holds_on_a_frame_time_until_the_camera_published_it():
    lock = Lockstep(LockstepParams(step=0.01, frame_rate=8.0, answer_latency=0.0))
    lock.on_frame(0)                     # the camera is running
    run_until(lock, NS)
    assert lock.now_ns == 125 * MS and lock.frame_due
    assert lock.hold(1.0) == "camera"
    lock.on_frame(125 * MS)
    assert lock.hold(1.0) is None
    lock.advance(1.0)
    assert lock.now_ns == 135 * MS


def test_with_latency_the_frame_is_awaited_that_much_later_while_time_steps_on():
    lock = Lockstep(LockstepParams(step=0.02, frame_rate=8.0, answer_latency=0.05))
    lock.on_frame(0)
    run_until(lock, NS)
    assert lock.now_ns == 175 * MS and lock.hold(0.0) == "camera"   # frame 125 ms is due at 175 ms
    lock.on_frame(125 * MS)
    run_until(lock, NS)
    assert lock.now_ns == 300 * MS


def test_a_missing_frame_is_given_up_after_frame_timeout_wall_seconds_and_counted():
    lock = Lockstep(LockstepParams(frame_timeout=2.0, answer_latency=0.0))
    lock.on_frame(0)
    run_until(lock, NS, wall=10.0)
    assert lock.hold(10.0) == "camera"
    assert lock.hold(11.9) == "camera"
    assert lock.hold(12.0) is None
    assert lock.stats.frames_missed == 1
    assert lock.stats.held_camera_s == pytest.approx(2.0)


def test_a_frame_stamped_after_its_frame_time_passes_the_hold_but_is_counted_with_the_skipped_time():
    lock = Lockstep(LockstepParams(step=0.02, frame_rate=8.0, answer_latency=0.125))
    lock.on_frame(0)
    run_until(lock, NS)
    assert lock.now_ns == 250 * MS and lock.hold(0.0) == "camera"     # frame 125 ms is due at 250 ms
    lock.on_frame(270 * MS)          # the camera rendered a later pose: 125 and 250 ms get no frame of theirs
    assert lock.hold(0.0) is None
    run_until(lock, NS)
    assert lock.now_ns == 500 * MS and lock.hold(0.0) == "camera"
    assert (lock.stats.frames_skipped, lock.stats.frames_off_time) == (2, 1)
    lock.on_frame(375 * MS)          # on time again
    run_until(lock, NS)
    assert (lock.stats.frames_skipped, lock.stats.frames_off_time) == (2, 1)
    assert lock.stats.frames_missed == 0


def test_a_frame_given_up_is_missed_not_skipped():
    lock = Lockstep(LockstepParams(frame_timeout=1.0, answer_latency=0.0))
    lock.on_frame(0)
    run_until(lock, NS, wall=10.0)
    assert lock.hold(11.0) is None
    assert (lock.stats.frames_missed, lock.stats.frames_skipped) == (1, 0)


def test_answers_are_awaited_at_frame_time_plus_latency_only_while_expected():
    lock = Lockstep(LockstepParams(step=0.01, frame_rate=8.0, answer_latency=0.05))
    lock.on_frame(0)
    lock.on_frame(NS)                    # every frame is out at once: only answers can hold
    run_until(lock, 400 * MS)
    assert lock.now_ns >= 400 * MS       # not expecting answers: nothing held
    lock.set_expect_answers(True)
    run_until(lock, NS)
    assert lock.now_ns == 425 * MS and lock.hold(0.0) == "answer"    # frame 375 ms, due at 425 ms
    lock.on_answer(375 * MS)
    run_until(lock, NS)
    assert lock.now_ns == 550 * MS       # the next frame's (500 ms) answer
    lock.set_expect_answers(False)       # unloaded: nothing is awaited
    assert lock.hold(0.0) is None


def test_latency_of_one_frame_renders_the_next_frame_while_the_answer_is_awaited():
    lock = Lockstep(LockstepParams(step=0.01, frame_rate=8.0, answer_latency=0.125))
    lock.set_expect_answers(True)
    lock.on_frame(0)
    run_until(lock, NS)
    # At 250 ms the truth of frame 250 is out (the camera renders it) and frame 125 ms is due.
    assert lock.now_ns == 250 * MS and lock.frame_due and lock.hold(0.0) == "camera"
    lock.on_frame(125 * MS)
    assert lock.hold(0.0) == "answer"
    lock.on_answer(125 * MS)
    assert lock.hold(0.0) is None


def test_an_answer_that_never_comes_is_given_up_and_counted():
    lock = Lockstep(LockstepParams(answer_latency=0.0, answer_timeout=1.5))
    lock.set_expect_answers(True)
    lock.on_frame(NS)
    run_until(lock, NS, wall=3.0)
    assert lock.hold(3.0) == "answer"
    assert lock.hold(4.5) is None
    assert lock.stats.answers_missed == 1


def test_a_later_answer_answers_every_earlier_frame():
    lock = Lockstep(LockstepParams(answer_latency=0.4))
    lock.set_expect_answers(True)
    lock.on_frame(NS)
    run_until(lock, NS)
    assert len(lock.pending) == 4 and lock.hold(0.0) == "answer"   # 125..500 ms reached, 125 due at 525
    lock.on_answer(500 * MS)
    assert lock.hold(0.0) is None and len(lock.pending) == 3      # the due one went; the rest will pass


def test_pause_holds_for_any_wall_time_and_resumes():
    lock = Lockstep(LockstepParams())
    lock.advance(0.0)
    lock.pause(True)
    assert lock.hold(1.0) == "paused" and lock.hold(1000.0) == "paused"
    assert lock.stats.frames_missed == lock.stats.answers_missed == 0
    lock.pause(False)
    assert lock.hold(1000.0) is None
    assert lock.stats.held_paused_s == pytest.approx(999.0)   # from the first hold at 1 s


def test_rate_cap_keeps_simulated_time_at_most_factor_times_wall_time():
    lock = Lockstep(LockstepParams(step=0.01, rate_cap=2.0))
    lock.advance(100.0)                  # the cap's origin: (100 s wall, 0 s simulated); now at 10 ms
    assert lock.hold(100.0) == "rate"    # 20 ms would be ahead of 2 x 0 s of wall
    assert lock.hold(100.0099) == "rate"
    assert lock.hold(100.0101) is None   # 2 x 10 ms of wall allow 20 ms
    lock.advance(100.0101)
    assert lock.factor(100.0101) == pytest.approx(2.0, rel=0.02)


def test_factor_is_none_before_time_moved():
    lock = Lockstep(LockstepParams())
    assert lock.factor(5.0) is None


@pytest.mark.parametrize("field, value", [("step", 0.0), ("step", 0.2), ("frame_rate", -1.0),
                                          ("answer_latency", -0.1), ("rate_cap", float("nan")),
                                          ("frame_timeout", True), ("answer_timeout", "2")])
def test_bad_params_are_one_line_naming_them(field, value):
    with pytest.raises(LockstepError, match=f"sim_chair: {field}"):
        LockstepParams(**{field: value}).check("sim_chair")


def test_frame_clock_renders_each_frame_time_once_and_does_not_catch_up():
    frames = FrameClock(8.0)
    stamps = [0, 20 * MS, 125 * MS, 125 * MS, 140 * MS, 250 * MS, 600 * MS, 625 * MS]
    assert [frames.due(s) for s in stamps] == [True, False, True, False, False, True, True, True]
    with pytest.raises(LockstepError, match="rate"):
        FrameClock(0)


def test_the_camera_s_first_frame_is_the_first_frame_time_after_the_first_pose_heard():
    frames = FrameClock(8.0)           # started while the clock already ran: its first pose is between frames
    stamps = [3020 * MS, 3040 * MS, 3125 * MS, 3140 * MS, 3250 * MS]
    assert [frames.due(s) for s in stamps] == [False, False, True, False, True]


def test_a_live_input_holds_the_clock_until_it_is_fresh_and_gives_up_when_it_died():
    from rosstuhl_sim.lockstep import LiveInput
    live = LiveInput(lag_ns=40 * 10**6, wait_s=0.5, dead_after=3)
    assert not live.holds(5 * NS, 0.0)                      # never heard: never waited for
    live.heard(5 * NS)
    assert not live.holds(5 * NS + 40 * 10**6, 0.0)         # within the lag
    now = 5 * NS + 60 * 10**6
    assert live.holds(now, 1.0) and live.holds(now, 1.4)    # older than the lag: held ...
    live.heard(now - 20 * 10**6)
    assert not live.holds(now, 1.45)                        # ... until a fresh one came
    # A node that died: each step waits wait_s once, and after dead_after give-ups no more.
    wall, t = 2.0, now
    for k in range(3):
        t += 60 * 10**6
        assert live.holds(t, wall)
        wall += 0.5
        assert not live.holds(t, wall)
    assert live.missed == 3 and not live.holds(t + 20 * 10**6, wall + 0.1)
    live.heard(t + 20 * 10**6)                               # heard again: waited for again
    assert live.gave_up == 0 and live.holds(t + 100 * 10**6, wall + 0.2)
