"""Unit tests of the keyboard teleop's key map (rosstuhl_base.teleop_key)."""
from rosstuhl_base.teleop_key import LIMIT, TeleopState


def test_keys_step_and_clamp():
    state = TeleopState()
    assert state.press("w") == "move" and state.linear == 0.1
    state.press("\x1b[A")
    state.press("a")
    assert (state.linear, state.angular) == (0.2, 0.1)
    for _ in range(30):
        state.press("d")
    assert state.angular == -LIMIT
    assert state.press("s") == "stop" and (state.linear, state.angular) == (0.0, 0.0)


def test_other_keys():
    state = TeleopState(linear=0.3)
    assert state.press("h") == "horn" and state.linear == 0.3
    assert state.press("z") is None and state.linear == 0.3
    assert state.press("q") == "quit" and state.linear == 0.0
