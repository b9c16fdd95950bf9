#!/usr/bin/env python3
"""Benchmark: how fast the interface answers a 0x084 joystick frame with its 0x081, over UDP,
with the interface's Python process idle and with two of its threads keeping the GIL busy,
side by side in one run.  The controller side runs in a separate process, so only the
interface's process is loaded.

The I/O loop is C++ and never takes the GIL, so the ratio busy/idle should stay near 1.

    python3 src/xenocan/scripts/bench_answer_latency.py [--frames N]
"""
import argparse
import socket
import statistics
import subprocess
import sys
import threading
import time

import xenocan
from xenocan.dump import OneLineUsageParser, number_type


def measure(peer, port, frames):
    wire = xenocan.Codec().joystick(0x084, 1, 1).to_wire()
    latencies = []
    for _ in range(frames):
        start = time.perf_counter()
        peer.sendto(wire, ("127.0.0.1", port))
        while xenocan.Frame.from_wire(peer.recvfrom(64)[0]).can_id != 0x081:
            pass
        latencies.append(time.perf_counter() - start)
        time.sleep(0.001)
    latencies.sort()
    return statistics.median(latencies), latencies[int(0.99 * (len(latencies) - 1))]


def spin(stop):
    x = 0
    while not stop.is_set():
        x = (x * 31 + 7) % 1000003  # pure Python: holds the GIL between switches


def controller(port, frames):
    """Child process: the controller side; prints median and p99 latency [s]."""
    peer = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    peer.bind(("127.0.0.1", port))
    peer.settimeout(2.0)
    median, p99 = measure(peer, int(sys.stdin.readline()), frames)
    print(median, p99)


def run_controller(port, nav_port, frames):
    child = subprocess.Popen([sys.executable, __file__, "--controller", str(port), "--frames", str(frames)],
                             stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    time.sleep(0.5)  # the child binds its port
    out, _ = child.communicate(f"{nav_port}\n", timeout=600)
    return tuple(float(v) for v in out.split())


def main():
    parser = OneLineUsageParser(prog="bench_answer_latency.py", description=__doc__.splitlines()[0])
    # 0 or a negative count measured nothing for minutes (the controller waited for frames never sent).
    parser.add_argument("--frames", type=number_type(int, 1, "--frames"), default=1000,
                        help="frames per measurement (>= 1, default 1000)")
    parser.add_argument("--controller", type=int, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.controller:
        return controller(args.controller, args.frames)
    probe = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    probe.bind(("127.0.0.1", 0))
    port = probe.getsockname()[1]
    probe.close()
    nav = xenocan.open_transport(f"udp://127.0.0.1:0?peer=127.0.0.1:{port}")
    nav_port = int(nav.url.split("?")[0].rsplit(":", 1)[1])
    with xenocan.XenoInterface(nav) as interface:
        interface.set_stop(False)
        idle = run_controller(port, nav_port, args.frames)
        stop = threading.Event()
        hogs = [threading.Thread(target=spin, args=(stop,)) for _ in range(2)]
        for hog in hogs:
            hog.start()
        try:
            busy = run_controller(port, nav_port, args.frames)
        finally:
            stop.set()
            for hog in hogs:
                hog.join()
    print(f"idle Python : median {idle[0] * 1e6:7.0f} us   p99 {idle[1] * 1e6:7.0f} us")
    print(f"busy Python : median {busy[0] * 1e6:7.0f} us   p99 {busy[1] * 1e6:7.0f} us")
    print(f"ratio busy/idle: median {busy[0] / idle[0]:.2f}   p99 {busy[1] / idle[1]:.2f}")


if __name__ == "__main__":
    main()
