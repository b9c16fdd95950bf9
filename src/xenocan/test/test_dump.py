"""``python3 -m xenocan dump``: candump-format logs written by python-can's writer."""
import subprocess
import sys
import time

import can

import xenocan
from xenocan.candump import message_from_frame, read_log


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
    assert "listening on" in proc.stderr.readline()  # the dump process has bound its port
    raw = __import__("socket").socket(2, 2)
    raw.sendto(b"garbage", ("127.0.0.1", port))
    for frame in frames:
        assert sender.send(frame)
        time.sleep(0.05)
    out, err = proc.communicate(timeout=20)
    assert proc.returncode == 0, err
    assert [line.split()[-1] for line in out.splitlines()] == [str(f) for f in frames]
    assert "3 frames, 1 ignored" in err, err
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


def test_replay_sends_a_log_dump_records_it(tmp_path):
    log = tmp_path / "in.log"
    codec = xenocan.Codec()
    frames = [codec.joystick(0x084, i, 2 * i) for i in range(20)] + [xenocan.Frame(0x02000100, b"\x05", extended=True)]
    with can.io.CanutilsLogWriter(str(log), channel="can0") as writer:
        for i, frame in enumerate(frames):
            writer.on_message_received(message_from_frame(frame, 1000.0 + 0.01 * i))
    listener = xenocan.open_transport("udp://127.0.0.1:0")
    port = int(listener.url.rsplit(":", 1)[1])
    t0 = time.monotonic()
    proc = subprocess.run([sys.executable, "-m", "xenocan", "replay", str(log),
                           f"udp://127.0.0.1:0?peer=127.0.0.1:{port}"], capture_output=True, text=True, timeout=30)
    assert proc.returncode == 0, proc.stderr
    assert "21 frames sent" in proc.stderr
    got = []
    while True:
        r = listener.receive(0.5)
        if r.status != xenocan.ReceiveStatus.frame:
            break
        got.append(r.frame)
    assert got == frames
    assert time.monotonic() - t0 >= 0.2  # the log's 0.2 s spacing was kept


def test_replay_reports_a_bad_log(tmp_path):
    bad = tmp_path / "bad.log"
    bad.write_text("(1.0) can0 081#00\nnonsense\n")
    proc = subprocess.run([sys.executable, "-m", "xenocan", "replay", str(bad), "udp://127.0.0.1:0?peer=127.0.0.1:9"],
                          capture_output=True, text=True, timeout=30)
    assert proc.returncode == 2 and "bad.log" in proc.stderr
