"""candump log files <-> xenocan frames, through python-can's log readers and writers.

Two input formats:

- ``candump -L``: ``(1471406415.587276) can0 00E#50C01C8F00000000`` (read by
  python-can's :class:`can.io.CanutilsLogReader`);
- classic ``candump -t``: ``(000.000969)  can0  03C30F0F   [7]  87 87 87 ...``
  (python-can has no reader for it; parsed here).

Lines that are neither are reported with their file and line number.
"""
import os
import re

import can

from xenocan._native import Frame
from xenocan.errors import XenocanError

_CLASSIC = re.compile(r"^\s*\((?P<t>[0-9.]+)\)\s+(?P<chan>\S+)\s+(?P<id>[0-9A-Fa-f]{1,8})\s+"
                      r"\[(?P<dlc>[0-8])\]\s*(?P<data>(?:[0-9A-Fa-f]{2}\s*)*)$")
_LOG = re.compile(r"^\s*\([0-9.]+\)\s+\S+\s+[0-9A-Fa-f]{1,8}#")
# A whole candump -L line: data of up to 8 bytes, or R[dlc] (remote), an optional rx/tx flag.
_LOG_LINE = re.compile(r"^\s*\([0-9]+(\.[0-9]+)?\)\s+\S+\s+[0-9A-Fa-f]{1,8}#"
                       r"(R[0-8]?|(?:[0-9A-Fa-f]{2}){0,8})(\s+[RT])?\s*$")


class LogFormatError(XenocanError, ValueError):
    """A log line in no candump format (the message names file and line)."""


def frame_from_message(msg):
    """can.Message -> Frame (classic CAN only; CAN FD is refused with ValueError)."""
    if msg.is_fd:
        raise ValueError("CAN FD frames are not classic CAN frames")
    frame = Frame(msg.arbitration_id, bytes(msg.data), msg.is_extended_id,
                  remote=msg.is_remote_frame, error=msg.is_error_frame)
    return frame


def message_from_frame(frame, timestamp=0.0, channel="can0", is_rx=True):
    """Frame -> can.Message (for python-can's log writers)."""
    return can.Message(timestamp=timestamp, arbitration_id=frame.can_id, is_extended_id=frame.extended,
                       is_remote_frame=frame.remote, is_error_frame=frame.error, dlc=frame.dlc,
                       data=frame.data, channel=channel, is_rx=is_rx)


def read_log(path):
    """Yield (timestamp [s], Frame) from a candump log in either format.

    Raises
    ------
    LogFormatError
        For a line in neither format (file and line number in the message).
    """
    if os.path.exists(path) and not os.path.isfile(path):     # a FIFO would block the open, a device never end
        raise LogFormatError(f"{path}: not a regular file")
    try:
        with open(path, "r", encoding="ascii", errors="replace") as stream:
            first = next((line for line in stream if line.strip()), "")
    except OSError as exc:
        raise LogFormatError(f"{path}: cannot read ({exc.strerror})") from None
    if _LOG.match(first):
        # python-can's reader names no line: check every line first, with its number.
        numbers = []
        with open(path, "r", encoding="ascii", errors="replace") as stream:
            for number, line in enumerate(stream, 1):
                if not line.strip():
                    continue
                if not _LOG_LINE.match(line):
                    raise LogFormatError(f"{path}:{number}: not a candump -L line: {line.strip()[:80]!r}")
                numbers.append(number)
        reader = can.io.CanutilsLogReader(str(path))
        index = 0
        try:
            for index, msg in enumerate(reader):
                yield msg.timestamp, frame_from_message(msg)
        except (ValueError, IndexError) as exc:
            where = numbers[min(index + 1, len(numbers) - 1)] if numbers else 1
            raise LogFormatError(f"{path}:{where}: {exc}") from None
        finally:
            reader.stop()
        return
    with open(path, "r", encoding="ascii", errors="replace") as stream:
        for number, line in enumerate(stream, 1):
            if not line.strip():
                continue
            m = _CLASSIC.match(line)
            if not m:
                raise LogFormatError(f"{path}:{number}: not a candump line: {line.strip()[:80]!r}")
            data = bytes.fromhex(m["data"])
            if len(data) != int(m["dlc"]):
                raise LogFormatError(f"{path}:{number}: [{m['dlc']}] but {len(data)} data bytes")
            yield float(m["t"]), Frame(int(m["id"], 16), data, len(m["id"]) > 3)
