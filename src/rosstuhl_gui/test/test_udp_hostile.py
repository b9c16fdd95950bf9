"""Hostile clients of the UDP proxy: a replay at the clock-skew edge, a flood beside valid traffic,
bad parameters (NaN, strings, out of range), key files that are FIFOs, devices or too large.

Traffic goes to 127.0.0.1 only, bounded in count and time.
"""
import errno
import math
import os
import socket
import subprocess
import sys
import threading
import time

import pytest

sys.path.insert(0, os.path.dirname(__file__))
from fake_remote import FakeRemote  # noqa: E402

from rosstuhl_gui import udp_protocol as up  # noqa: E402
from rosstuhl_gui.remote import RemoteError  # noqa: E402
from rosstuhl_gui.udp_client import UdpClient  # noqa: E402
from rosstuhl_gui.udp_proxy import ProxyCore, ProxyParamError, ProxyParams  # noqa: E402
from rosstuhl_gui.udp_server import UdpServer, open_socket  # noqa: E402
from rosstuhl_gui.udp_sources import POOL_FACTOR, SourceFilter  # noqa: E402

KEY = b"k" * 32
T0 = 1_800_000_000.0
MAX_AGE = ProxyParams().max_age
FLOODER = os.path.join(os.path.dirname(__file__), "udp_flooder.py")


def signed(sid="phone", seq=1, ts=T0, cmd="follow", **args):
    return up.encode(KEY, {"v": 1, "sid": sid, "seq": seq, "ts": ts, "cmd": cmd, "args": args})


# --- replay -----------------------------------------------------------------------------------
def test_replay_at_the_clock_skew_edge_is_refused():
    """A datagram stamped max_age ahead of the proxy's clock is fresh until 2 * max_age after it came;
    its session silent all that time, a replay at every moment up to the very edge is refused."""
    remote = FakeRemote()
    core = ProxyCore(remote, KEY)
    d = signed(ts=T0 + MAX_AGE, itinerary=["door", "pond"])       # the largest skew allowed
    assert core.receive(d, "peer", T0, 0.0) is not None
    for later in (MAX_AGE + 0.001, 1.5 * MAX_AGE, 2 * MAX_AGE):    # the last one: exactly at the edge
        other = signed(sid=f"other{later}", ts=T0 + later)      # other traffic makes the proxy tidy its table
        assert core.receive(other, "peer2", T0 + later, 0.0) is not None
        assert core.receive(d, "peer", T0 + later, 0.0) is None, f"replay {later} s later obeyed"
    assert core.stats()["replayed"] == 3
    assert core.receive(d, "peer", T0 + 2 * MAX_AGE + 0.001, 0.0) is None     # past the edge: stale
    assert core.stats()["stale"] == 1


def test_sessions_are_forgotten_once_nothing_of_them_can_be_fresh():
    v = up.Verifier(KEY, max_sessions=3)
    v.check(signed(sid="ahead", ts=T0 + MAX_AGE), T0)
    v.check(signed(sid="behind", ts=T0 - MAX_AGE), T0)
    v.check(signed(sid="now", ts=T0), T0)
    v.check(signed(sid="now", seq=2, ts=T0 + 0.5), T0 + 0.5)
    assert set(v.sessions) == {"ahead", "behind", "now"}
    # The table is full; "behind" expired at T0 + 0 and "now" at T0 + 2.5, "ahead" lives until T0 + 4.
    v.check(signed(sid="new", ts=T0 + 3), T0 + 3)
    assert set(v.sessions) == {"ahead", "new"}
    with pytest.raises(up.Dropped, match="replayed"):
        v.check(signed(sid="ahead", ts=T0 + MAX_AGE), T0 + 3.9)


def test_verifier_refuses_nan_limits():
    for kwargs in ({"max_age": math.nan}, {"max_age": math.inf}, {"max_age": 0}, {"max_age": "2"},
                   {"window": 0}, {"window": 1.5}, {"max_sessions": True}):
        with pytest.raises(ValueError):
            up.Verifier(KEY, **kwargs)


# --- parameters -------------------------------------------------------------------------------
BAD_PARAMS = [
    ("max_age", math.nan), ("max_age", math.inf), ("max_age", -1.0), ("max_age", 0.0), ("max_age", "2.0"),
    ("keepalive_timeout", math.nan), ("keepalive_timeout", 0.0), ("keepalive_timeout", 1e9),
    ("keepalive_timeout", "0.2"), ("keepalive_timeout", True),
    ("stop_hold", math.nan), ("stop_hold", -0.1),
    ("rate", 0.0), ("rate", 0), ("rate", math.nan), ("rate", "20"),
    ("timeout", math.nan), ("timeout", 0.0),
    ("port", 70000), ("port", -1), ("port", 65536), ("port", 11530.0), ("port", "11530"),
    ("window", 0), ("source_rate", math.nan), ("source_rate", 0.0), ("source_burst", 0), ("source_burst", 2.5),
    ("address", ""), ("address", 127), ("key_file", None),
]


@pytest.mark.parametrize("name,value", BAD_PARAMS)
def test_every_parameter_is_checked(name, value):
    with pytest.raises(ProxyParamError) as e:
        ProxyParams(**{name: value}).check()
    text = str(e.value)
    assert text.startswith(f"~{name} ") and "\n" not in text, text
    with pytest.raises(ProxyParamError):
        ProxyCore(FakeRemote(), KEY, **{name: value})


def test_keepalive_timeout_must_span_two_ticks():
    with pytest.raises(ProxyParamError, match=r"~keepalive_timeout \(0.05 s\) must span at least two ticks"):
        ProxyParams(keepalive_timeout=0.05, rate=20.0).check()
    assert ProxyParams(port=0).check().port == 0 and ProxyParams(port=65535, rate=14).check()


# --- key files --------------------------------------------------------------------------------
def load_key_within(path, seconds=5.0):
    """load_key in a thread: (returned key or None, the KeyFileError text or None); fails if it blocks."""
    out = {}

    def run():
        try:
            out["key"] = up.load_key(path)
        except up.KeyFileError as exc:
            out["error"] = str(exc)

    t = threading.Thread(target=run, daemon=True)
    t.start()
    t.join(seconds)
    assert not t.is_alive(), f"load_key({path}) blocked for {seconds} s"
    return out.get("key"), out.get("error")


def test_fifo_key_file_is_refused_at_once(tmp_path):
    fifo = tmp_path / "key.fifo"
    os.mkfifo(fifo, 0o600)
    key, error = load_key_within(str(fifo))
    assert key is None and error == f"key file {fifo}: a FIFO, not a regular file"


def test_device_symlink_directory_and_huge_key_files_are_refused(tmp_path):
    assert load_key_within("/dev/zero")[1] == "key file /dev/zero: a character device, not a regular file"
    good = tmp_path / "good"
    good.write_bytes(b"0123456789abcdef\n")
    good.chmod(0o600)
    link = tmp_path / "link"
    link.symlink_to(good)
    assert load_key_within(str(link))[1] == f"key file {link}: a symbolic link, not a regular file"
    assert load_key_within(str(tmp_path))[1] == f"key file {tmp_path}: a directory, not a regular file"
    huge = tmp_path / "huge"
    huge.write_bytes(b"k" * (up.MAX_KEY_FILE + 1))
    huge.chmod(0o600)
    assert load_key_within(str(huge))[1] == f"key file {huge}: 4097 bytes, a key file has at most 4096"
    assert load_key_within(str(good)) == (b"0123456789abcdef", None)


def test_a_key_created_by_another_proxy_meanwhile_is_used(tmp_path, monkeypatch):
    path = str(tmp_path / "udp_proxy.key")
    original, theirs = up.create_key, []

    def create_after_the_other_proxy(p):
        theirs.append(original(p))        # a second proxy, started at the same moment, wins the race ...
        return original(p)                # ... so this one's O_EXCL create fails

    monkeypatch.setattr(up, "create_key", create_after_the_other_proxy)
    assert up.proxy_key("127.0.0.1", "", path) == (theirs[0], path)


# --- hold to run --------------------------------------------------------------------------------
def test_the_node_wakes_at_the_lapse_not_at_its_next_tick():
    core = ProxyCore(FakeRemote(), KEY)
    assert core.next_wake(5.0) == 5.0                                   # nothing held: the tick
    req = core.receive(signed(itinerary=["door", "pond"], hold_to_run=True), "peer", T0, 10.0)
    assert core.execute(req, T0, 10.0)
    assert core.next_wake(10.02) == 10.02                               # the lapse is later
    lapse = 10.0 + ProxyParams().keepalive_timeout
    wake = core.next_wake(lapse + 0.02)
    assert lapse < wake < lapse + 0.002 and core.tick(wake) == (True, True)   # woken just after the lapse


def test_default_hold_to_run_stops_within_the_stop_budget():
    """Default params: the lapse is declared keepalive_timeout after the last keep-alive, at the first tick past it."""
    remote = FakeRemote()
    core, tick = ProxyCore(remote, KEY), 1.0 / ProxyParams().rate
    req = core.receive(signed(itinerary=["door", "pond"], hold_to_run=True), "peer", T0, 10.0)
    assert core.execute(req, T0, 10.0)
    assert core.receive(signed(seq=2, cmd="keepalive"), "peer", T0, 10.1) is not None
    t = 10.1
    while not core.tick(t)[0]:
        t += tick
    lapse = ProxyParams().keepalive_timeout
    assert lapse < t - 10.1 <= lapse + tick + 1e-9
    assert ProxyParams().keepalive_timeout + 1.0 / ProxyParams().rate <= 0.25


def test_hold_to_run_lapse_through_the_sockets_is_declared_within_budget():
    """The proxy's share of the stop, measured through real sockets and threads: a client follows with
    hold-to-run and sends keep-alives every 0.05 s, then falls silent; a thread ticks the core at ~rate
    like the node (and wakes at the lapse).  From the last keep-alive sent to stop/udp_proxy true:
    keepalive_timeout (0.15 s) plus the thread's wake-up; then the stop path of a stop source saying
    true to standstill follows (docs/base.md, safety table: 0.22-0.25 s), within the 0.5 s of every
    stop path."""
    server, core, address, logs = start_server()
    params, stops, done = ProxyParams(), [], threading.Event()

    def node_loop():                               # what udp_proxy_node's main loop does
        next_tick = time.monotonic()
        while not done.is_set():
            now = time.monotonic()
            if core.tick(now)[0] and not stops:
                stops.append(now)
            if now >= next_tick:
                next_tick = max(next_tick + 1.0 / params.rate, now)
            time.sleep(max(0.0, core.next_wake(next_tick) - time.monotonic()))

    ticker = threading.Thread(target=node_loop, daemon=True)
    ticker.start()
    client = UdpClient(address, KEY, timeout=0.5)
    lapses = []
    try:
        for _ in range(3):
            stops.clear()
            assert client.call("follow", itinerary=["door", "pond"], hold_to_run=True)["snapshot_count"] > 0
            for _ in range(10):
                last = time.monotonic()
                client.call("keepalive")
                time.sleep(0.05)
            deadline = time.monotonic() + 3
            while not stops and time.monotonic() < deadline:
                time.sleep(0.01)
            assert stops, "no hold-to-run stop"
            lapses.append(stops[0] - last)
            while core.stopping and time.monotonic() < deadline + 3:     # the cancel, then stop_hold
                core.remote.cancel()
                time.sleep(0.05)
    finally:
        done.set()
        client.close()
        server.close()
    print(f"\nlast keep-alive -> stop/udp_proxy: {', '.join(f'{1000 * t:.0f}' for t in lapses)} ms "
          f"(keepalive_timeout {1000 * params.keepalive_timeout:.0f} ms, tick {1000 / params.rate:.0f} ms)")
    # The budget: 0.5 s - 0.25 s (the stop path's slowest trial) = 0.25 s; the median must keep it,
    # a single trial delayed by the shared machine may not exceed 0.35 s.
    assert all(params.keepalive_timeout < t < 0.35 for t in lapses) and sorted(lapses)[1] < 0.25, lapses
    assert core.stats()["keepalive_stops"] == 3 and logs == []


# --- flood --------------------------------------------------------------------------------------
def test_source_filter_budgets():
    f = SourceFilter(rate=100.0, burst=10, max_sources=4)
    assert sum(f.admit("flood", 0.0) for _ in range(1000)) == 10          # the burst, then nothing ...
    assert sum(f.admit("flood", 0.5) for _ in range(1000)) == 10          # ... and rate * 0.5 s (capped at burst)
    assert f.admit("client", 0.5)                                       # another source is not affected
    f.trust("client")
    # Many ports: each new one gets its burst, but together the unknown share POOL_FACTOR bursts.
    many = sum(f.admit(("many", i), 1.0) for i in range(10_000))
    assert many <= POOL_FACTOR * 10 + 1 and len(f.unknown) <= 4
    assert sum(f.admit("client", 1.0) for _ in range(5)) == 5           # trusted: its own bucket only


def start_server(start=True, **server_args):
    sock = open_socket("127.0.0.1", 0)
    core = ProxyCore(FakeRemote(), KEY)
    logs = []
    server = UdpServer(sock, core, log=logs.append, **server_args)
    return server.start() if start else server, core, sock.getsockname(), logs


def test_a_full_shared_buffer_does_not_cost_a_known_client_its_datagrams():
    """The kernel side of 'drain by source', step by step (no threads): the shared socket's buffer is
    full and the kernel drops what else arrives there, but a client whose datagram was accepted has a
    socket of its own; its request is read and answered in the next round, before the backlog."""
    server, core, address, logs = start_server(start=False)
    client = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    client.settimeout(2.0)
    client.bind(("127.0.0.1", 0))
    flood = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    flood.setblocking(False)
    try:
        c = up.encode(KEY, {"v": 1, "sid": "phone", "seq": 1, "ts": time.time(), "cmd": "progress", "args": {}})
        client.sendto(c, address)
        server._round({None})                          # accepted: the client gets a socket of its own
        assert up.Verifier(KEY).check(client.recv(9000), time.time())["ok"]
        assert list(server.clients) == [client.getsockname()]
        junk = os.urandom(100)
        for _ in range(50_000):                        # far more than the buffer holds (~10^4)
            try:
                flood.sendto(junk, address)
            except BlockingIOError:
                pass
        c = up.encode(KEY, {"v": 1, "sid": "phone", "seq": 2, "ts": time.time(), "cmd": "progress", "args": {}})
        client.sendto(c, address)
        before = core.stats()["received"]
        server._round({None, client.getsockname()})
        reply = up.Verifier(KEY).check(client.recv(9000), time.time())
        assert reply["ok"] and reply["re"] == 2
        assert core.stats()["received"] - before == 1 + server.batch      # the client's, then one batch
        assert core.stats()["accepted"] == 2 and logs == []
    finally:
        client.close()
        flood.close()
        server.close()


def test_valid_client_is_answered_during_a_flood():
    """A separate process floods the proxy with junk from one socket as fast as it can (at most 3 s and
    3 * 10^6 datagrams) while a client sends 14 status requests, one try each after its first (which
    may retry: a new client's first datagram competes with the flood): at least 13 answered (the
    target), the flood throttled before the HMAC, none of it obeyed.  The figures on a quiet machine:
    scripts/bench_udp_flood.py."""
    server, core, address, logs = start_server()
    flooder = subprocess.Popen([sys.executable, FLOODER, str(address[1]), "3.0", "3000000"],
                               stdout=subprocess.PIPE, text=True)
    client = UdpClient(address, KEY, timeout=0.5, retries=5)
    try:
        time.sleep(0.3)                                  # the flood is on
        assert client.call("status")["battery_percentage"] == 87
        client.retries = 0
        answered = 0
        for _ in range(14):
            try:
                answered += client.call("status")["battery_percentage"] == 87
            except RemoteError:
                pass
            time.sleep(0.05)
        clients, own = list(server.clients), ("127.0.0.1", client._sock.getsockname()[1])
        sent, seconds = flooder.communicate(timeout=30)[0].split()
    finally:
        if flooder.poll() is None:
            flooder.kill()
            flooder.wait()
        client.close()
    server.close()
    s = core.stats()
    print(f"\nflood: {sent} datagrams sent in {float(seconds):.1f} s, {s['received']} read, {s['throttled']} "
          f"throttled; {answered}/14 valid requests answered (one try each)")
    assert answered >= 13
    assert clients == [own]
    assert int(sent) >= 10_000 and s["throttled"] >= 0.9 * (s["received"] - s["accepted"])
    assert s["accepted"] >= 14 and logs == []
    dropped = sum(s[k] for k in up.DROP_KINDS)
    assert s["received"] == s["throttled"] + dropped + s["accepted"]


def test_clients_sockets_are_bounded_and_closed():
    server, core, address, logs = start_server(max_clients=2, client_idle=0.5)
    peers = [socket.socket(socket.AF_INET, socket.SOCK_DGRAM) for _ in range(3)]
    try:
        for i, p in enumerate(peers):
            p.bind(("127.0.0.1", 0))
            p.settimeout(2.0)
            p.sendto(up.encode(KEY, {"v": 1, "sid": f"p{i}", "seq": 1, "ts": time.time(), "cmd": "progress",
                                     "args": {}}), address)
            p.recv(9000)
        time.sleep(0.1)
        assert list(server.clients) == [p.getsockname() for p in peers[1:]]      # the oldest gave its up
        deadline = time.monotonic() + 3
        while server.clients and time.monotonic() < deadline:
            time.sleep(0.05)
        assert not server.clients                      # silent for longer than client_idle
    finally:
        for p in peers:
            p.close()
        server.close()
    assert logs == []


def test_a_second_proxy_on_the_same_port_is_refused():
    sock = open_socket("127.0.0.1", 0)
    try:
        with pytest.raises(OSError) as e:
            open_socket("127.0.0.1", sock.getsockname()[1]).close()
        assert e.value.errno == errno.EADDRINUSE
    finally:
        sock.close()
