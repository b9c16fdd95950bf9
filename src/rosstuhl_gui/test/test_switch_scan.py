"""Single-switch scanning's core: presses, releases and ticks -> step and select, in both modes."""
from rosstuhl_gui.switch_scan import SELECT, STEP, SwitchScanner


def run(scanner, events):
    """events: (time, "press" | "release" | "tick") -> [(time, action)]."""
    out = []
    for t, what in events:
        out += [(t, a) for a in getattr(scanner, what)(t)]
    return out


def ticks(start, end, dt=0.05):
    n = int(round((end - start) / dt))
    return [(round(start + k * dt, 3), "tick") for k in range(n + 1)]


def test_step_mode_short_press_steps_long_press_selects_once():
    s = SwitchScanner("step", dwell=1.0, long_press=0.8)
    assert run(s, [(0.0, "press"), (0.2, "tick"), (0.3, "release")]) == [(0.3, STEP)]
    got = run(s, [(1.0, "press")] + ticks(1.05, 2.5) + [(2.6, "release")])
    assert got == [(1.8, SELECT)]                 # at the threshold, not at the release
    assert run(s, ticks(3.0, 10.0)) == []         # no auto steps in step mode


def test_key_repeat_is_one_press():
    s = SwitchScanner("step", dwell=1.0, long_press=0.8)
    assert run(s, [(0.0, "press"), (0.1, "press"), (0.2, "press"), (0.3, "release")]) == [(0.3, STEP)]


def test_a_long_press_without_ticks_selects_at_the_release():
    s = SwitchScanner("step", dwell=1.0, long_press=0.8)
    assert run(s, [(0.0, "press"), (1.0, "release")]) == [(1.0, SELECT)]


def test_auto_mode_steps_every_dwell_and_rests_while_held():
    s = SwitchScanner("auto", dwell=1.0, long_press=0.5)
    got = run(s, ticks(0.05, 3.0))
    assert got == [(1.0, STEP), (2.0, STEP), (3.0, STEP)]
    got = run(s, [(3.2, "press")] + ticks(3.25, 5.0) + [(5.0, "release")] + ticks(5.05, 6.0))
    assert got == [(3.7, SELECT), (6.0, STEP)]    # no step while held; the dwell restarts at the release


def test_restart_and_off():
    s = SwitchScanner("auto", dwell=1.0, long_press=0.5)
    s.restart(0.9)
    assert run(s, ticks(0.95, 1.85)) == []
    off = SwitchScanner("off", dwell=1.0, long_press=0.5)
    assert run(off, [(0.0, "press"), (2.0, "tick"), (3.0, "release")] + ticks(3, 6)) == []
