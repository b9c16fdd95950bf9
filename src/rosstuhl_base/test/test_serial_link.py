"""Unit tests of the self-reopening serial port (rosstuhl_base.serial_link)."""
import pytest

from rosstuhl_base.pty_port import PtyPort
from rosstuhl_base.serial_link import SerialLink


def test_serial_link_survives_a_missing_port(tmp_path):
    reader = SerialLink(str(tmp_path / "nothing"), reconnect_s=0.0, read_timeout=0.01)
    assert reader.read() == b"" and not reader.connected
    assert "nothing" in reader.last_error


def test_modem_lines():
    link = SerialLink("loop://", read_timeout=0.0)
    assert link.modem_line("cd") is True          # pyserial's loop:// reports carrier
    with pytest.raises(ValueError):
        link.modem_line("dtr")
    link.close()


def test_a_pty_has_no_modem_lines():
    port = PtyPort()
    try:
        link = SerialLink(port.path, read_timeout=0.0, reconnect_s=0.0)
        with pytest.raises(OSError):
            link.modem_line("cd")
        assert not link.connected                   # closed, to be reopened on the next call
    finally:
        port.close()
