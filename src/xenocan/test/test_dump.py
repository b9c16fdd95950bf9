"""``python3 -m xenocan dump``: candump-format logs written by python-can's writer."""
import subprocess
import sys
import time

import can

import xenocan
from xenocan.candump import read_log


def test_dump_writes_a_candump_log_python_can_reads_back(tmp_path):
    probe = xenocan.open_transport("udp://127.0.0.1:0")
    port = int(probe.url.rsplit(":", 1)[1])
    probe.close()
    log = tmp_path / "traffic.log"
    proc = subprocess.Popen([sys.executable, "-m", "xenocan", "dump", f"udp://127.0.0.1:{port}",
                             "--log", str(log), "--count", "3", "--duration", "20"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    sender = xenocan.open_transport(f"udp://127.0.0.1:0?peer=127.0.0.1:{port}")
    codec = xenocan.Codec()
    frames = [codec.joystick(0x084, 10, 50), codec.battery(87, 25.9, True),
              xenocan.Frame(0x02000100, b"\x01\x02", extended=True)]
    time.sleep(0.5)  # the dump process binds its port
    raw = __import__("socket").socket(2, 2)
    raw.sendto(b"garbage", ("127.0.0.1", port))
    for frame in frames:
        assert sender.send(frame)
        time.sleep(0.05)
    out, err = proc.communicate(timeout=20)
    assert proc.returncode == 0, err
    assert [line.split()[-1] for line in out.splitlines()] == [str(f) for f in frames]
    assert "3 frames, 1 ignored" in err
    messages = list(can.io.CanutilsLogReader(str(log)))
    assert [m.arbitration_id for m in messages] == [0x084, 0x7A0, 0x02000100]
    assert messages[2].is_extended_id and bytes(messages[0].data) == frames[0].data
    assert [f for _, f in read_log(log)] == frames


def test_dump_reports_a_bad_url():
    proc = subprocess.run([sys.executable, "-m", "xenocan", "dump", "udp://10.0.0.1:1"],
                          capture_output=True, text=True, timeout=20)
    assert proc.returncode == 2 and "loopback" in proc.stderr


def test_read_log_names_a_bad_line(tmp_path):
    import pytest
    from xenocan.candump import LogFormatError

    bad = tmp_path / "bad.txt"
    bad.write_text(" (000.000000)  can0  081   [2]  00 00\n (000.1)  can0  zz\n")
    with pytest.raises(LogFormatError, match=r"bad.txt:2"):
        list(read_log(bad))
    short = tmp_path / "short.txt"
    short.write_text(" (000.000000)  can0  081   [3]  00 00\n")
    with pytest.raises(LogFormatError, match=r"\[3\] but 2"):
        list(read_log(short))


def test_python_can_messages_round_trip_with_flags():
    from xenocan.candump import frame_from_message, message_from_frame

    for frame in (xenocan.Frame(0x081, b"\x01\x02"), xenocan.Frame(0x1ABCDEF0, b"", extended=True),
                  xenocan.Frame(0x7A0, b"", remote=True), xenocan.Frame(0x0004, bytes(8), error=True)):
        assert frame_from_message(message_from_frame(frame)) == frame
