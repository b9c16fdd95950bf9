"""``xenocan dump URL [--log FILE]``: show or record the traffic on a transport;
``xenocan replay FILE URL``: send a recorded candump log to a transport.

Frames are printed in candump style (``(1700000000.123456) udp 084#0A32006400030000``) and,
with ``--log``, written to FILE in ``candump -L`` format by python-can's
:class:`can.io.CanutilsLogWriter`, so ``canplayer`` and python-can read it back.
Datagrams that are no CAN frame are reported on stderr and counted, never written.
"""
import argparse
import math
import sys
import time

import can

import xenocan
from xenocan.candump import message_from_frame, read_log
from xenocan.errors import XenocanError


def dump(url, log=None, count=None, duration=None, out=sys.stdout, err=sys.stderr, channel=None):
    """Receive from `url` until `count` frames or `duration` s (or Ctrl-C).

    Returns
    -------
    (frames, garbage) : tuple of int
    """
    transport = xenocan.open_transport(url)
    print(f"xenocan dump: listening on {transport.url}", file=err, flush=True)
    channel = channel or url.split("://", 1)[0]
    writer = can.io.CanutilsLogWriter(log, channel=channel) if log else None
    frames = garbage = 0
    end = None if duration is None else time.monotonic() + duration
    try:
        while (count is None or frames < count) and (end is None or time.monotonic() < end):
            r = transport.receive(0.1)
            stamp = time.time()
            if r.status == xenocan.ReceiveStatus.frame:
                frames += 1
                print(f"({stamp:.6f}) {channel} {r.frame}", file=out, flush=True)
                if writer:
                    writer.on_message_received(message_from_frame(r.frame, stamp, channel))
            elif r.status in (xenocan.ReceiveStatus.malformed, xenocan.ReceiveStatus.rejected):
                garbage += 1
                print(f"xenocan dump: ignored: {r.error}", file=err, flush=True)
            elif r.status == xenocan.ReceiveStatus.error:
                print(f"xenocan dump: {r.error}; reopening", file=err, flush=True)
                time.sleep(0.5)
                transport.reopen()
    except KeyboardInterrupt:
        pass
    finally:
        if writer:
            writer.stop()
        transport.close()
    return frames, garbage


class ReplayError(XenocanError, RuntimeError):
    """Frames that could not be sent (the message says how many and the first reason)."""


def replay(path, url, speed=1.0, err=sys.stderr):
    """Send the frames of a candump log to `url`, keeping their spacing (divided by `speed`;
    0 = as fast as possible).  Returns the number of frames sent.

    Raises
    ------
    ValueError
        A UDP URL without ``peer=`` (nobody to send to), a negative or NaN speed.
    ReplayError
        Some frames could not be sent: each distinct error is printed once.
    """
    if not (math.isfinite(speed) and speed >= 0.0):
        raise ValueError(f"speed must be a finite number >= 0, got {speed}")
    if url.startswith("udp://") and "peer=" not in url:
        raise ValueError(f"{url}: replay needs a receiver: udp://HOST:PORT?peer=HOST:PORT")
    transport = xenocan.open_transport(url)
    sent = failed = 0
    errors = set()
    start = first = None
    try:
        for stamp, frame in read_log(path):
            if speed > 0:
                if first is None:
                    first, start = stamp, time.monotonic()
                delay = start + (stamp - first) / speed - time.monotonic()
                if delay > 0:
                    time.sleep(delay)
            if not transport.send(frame):
                failed += 1
                if transport.last_error not in errors and len(errors) < 10:
                    errors.add(transport.last_error)
                    print(f"xenocan replay: {transport.last_error}", file=err, flush=True)
                continue
            sent += 1
    finally:
        transport.close()
    if failed:
        raise ReplayError(f"{failed} of {failed + sent} frames not sent")
    return sent


def number_type(kind, lower, name):
    """An argparse type: a finite ``kind`` >= ``lower``."""
    def parse(text):
        try:
            value = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name}: not a number: {text!r}") from None
        if not (math.isfinite(value) and value >= lower):
            raise argparse.ArgumentTypeError(f"{name} must be a finite number >= {lower}, got {text!r}")
        return value
    return parse


class OneLineUsageParser(argparse.ArgumentParser):
    """argparse, but a usage mistake is one line (``prog: error: ...``) and status 2.

    For the CLIs of xenocan and the packages on it that do not use omnicam
    (rosstuhl_base's safety_table); the others use omnicam.cli_args.OneLineParser.  A message quoting
    a huge argument is cut in the middle to about 400 characters.
    """

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {cut_message(message)}\n")


def cut_message(message, limit=400):
    """``message`` on one line, its middle cut when longer than ``limit`` characters (as omnicam.cli_args's)."""
    message = " ".join(str(message).split())
    if len(message) <= limit:
        return message
    return f"{message[:limit // 2]}... ({len(message)} characters) ...{message[-limit // 4:]}"


def main(argv=None):
    parser = OneLineUsageParser(prog="xenocan", description="Tools for the Xeno chair's CAN bus.")
    sub = parser.add_subparsers(dest="command", required=True)
    d = sub.add_parser("dump", help="print (and log) the frames on a transport")
    d.add_argument("url", help="socketcan://can0, udp://127.0.0.1:47001, ...")
    d.add_argument("--log", help="also write a candump -L log file (python-can's CanutilsLogWriter)")
    d.add_argument("--count", type=number_type(int, 1, "--count"), help="stop after this many frames")
    d.add_argument("--duration", type=number_type(float, 0.0, "--duration"), help="stop after this many seconds")
    r = sub.add_parser("replay", help="send the frames of a candump log to a transport")
    r.add_argument("log", help="candump -L or classic candump file")
    r.add_argument("url", help="udp://127.0.0.1:0?peer=127.0.0.1:47000, socketcan://vcan0, ...")
    r.add_argument("--speed", type=number_type(float, 0.0, "--speed"), default=1.0,
                   help="time scale (2: twice as fast; 0: no pauses)")
    args = parser.parse_args(argv)
    try:
        if args.command == "dump":
            frames, garbage = dump(args.url, args.log, args.count, args.duration)
            print(f"xenocan dump: {frames} frames, {garbage} ignored datagrams", file=sys.stderr)
        else:
            sent = replay(args.log, args.url, args.speed)
            print(f"xenocan replay: {sent} frames sent", file=sys.stderr)
    except (ValueError, RuntimeError, OSError) as exc:  # LogFormatError is a ValueError
        print(cut_message(f"xenocan {args.command}: {exc}"), file=sys.stderr)
        return 2
    return 0
