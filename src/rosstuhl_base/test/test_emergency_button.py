"""Unit tests of the emergency button's stop decision (rosstuhl_base.emergency_button)."""
import serial

from rosstuhl_base.emergency_button import EmergencyButton


class Line:
    def __init__(self, level=False):
        self.level, self.error = level, None

    def __call__(self):
        if self.error:
            raise self.error
        return self.level


def test_pressed_is_a_stop_and_release_is_debounced():
    line = Line(False)
    button = EmergencyButton(line, pressed_level=True, release_s=0.1)
    assert button.stop(0.0)             # released only since now
    assert not button.stop(0.15)
    line.level = True
    assert button.stop(0.2)
    line.level = False
    assert button.stop(0.25)            # bounce window
    line.level = True
    assert button.stop(0.27)
    line.level = False
    assert button.stop(0.3) and not button.stop(0.41)


def test_inverted_wiring():
    line = Line(True)
    button = EmergencyButton(line, pressed_level=False, release_s=0.0)
    assert not button.stop(0.0)
    line.level = False
    assert button.stop(0.1)


def test_a_failing_line_is_a_stop():
    line = Line(False)
    button = EmergencyButton(line, release_s=0.0)
    assert not button.stop(0.0)
    line.error = serial.SerialException("device reports readiness to read but returned no data")
    assert button.stop(0.1) and "SerialException" in button.last_error
    line.error = None
    assert not button.stop(0.2) and button.last_error is None
