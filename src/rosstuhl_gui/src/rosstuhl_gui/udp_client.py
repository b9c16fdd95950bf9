"""Python client of the UDP proxy (no ROS needed): ``UdpClient`` and the ``UdpRemote`` built on it.

::

    from rosstuhl_gui.udp_client import UdpClient
    from rosstuhl_gui.udp_protocol import load_key
    c = UdpClient(("127.0.0.1", 11530), load_key("/home/me/.ros/rosstuhl/udp_proxy.key"))
    c.call("status")
    with c.hold():                      # keep-alives every 0.05 s while following
        c.call("follow", itinerary=["door", "pond"], hold_to_run=True)
        while c.call("progress")["following"]:
            time.sleep(0.2)

Replies are verified like requests (HMAC, freshness, replay) and matched to
their request by ``re``; a lost datagram is re-sent with a new sequence
number (``retries``) for idempotent commands only.
"""
import contextlib
import secrets
import socket
import threading
import time

from .remote import ChairStatus, FollowResult, Leg, MemorySummary, PlanPreview, Progress, Remote, RemoteError
from .udp_protocol import VERSION, Dropped, Verifier, encode

__all__ = ["UdpClient", "UdpRemote"]

# Commands that may be sent twice without harm (a lost reply is retried).
_IDEMPOTENT = {"status", "places", "plan", "progress", "keepalive", "cancel"}
LOST_AFTER_S = 10.0     # [s] a follow without one progress reply for this long ends as "lost the proxy"


class UdpClient:
    """Signed request/reply over UDP.

    Parameters
    ----------
    address : (host, port)
    key : bytes
    timeout : float
        Per try [s].
    retries : int
        Extra tries of idempotent commands when no valid reply came.
    """

    def __init__(self, address, key, timeout=2.0, retries=2):
        self.address = (address[0], int(address[1]))
        self.key, self.timeout, self.retries = key, timeout, retries
        self.sid = "client-" + secrets.token_hex(8)
        self._seq = 0
        self._verifier = Verifier(key)
        self._lock = threading.Lock()
        family = socket.AF_INET6 if ":" in self.address[0] else socket.AF_INET
        self._sock = socket.socket(family, socket.SOCK_DGRAM)
        self.dropped = 0
        self.last_sent = None      # [s, UNIX time] when the last request left (for measurements)

    def close(self):
        self._sock.close()

    def _next(self):
        self._seq += 1
        return self._seq

    def call(self, cmd, timeout=None, **args):
        """The ``result`` of a command; RemoteError with the proxy's message, or on no reply."""
        timeout = self.timeout if timeout is None else timeout
        tries = 1 + (self.retries if cmd in _IDEMPOTENT else 0)
        with self._lock:
            for _ in range(tries):
                seq = self._next()
                self._sock.sendto(encode(self.key, {"v": VERSION, "sid": self.sid, "seq": seq, "ts": time.time(),
                                                    "cmd": cmd, "args": args}), self.address)
                self.last_sent = time.time()
                reply = self._await(seq, time.monotonic() + timeout)
                if reply is not None:
                    break
            else:
                raise RemoteError(cmd, f"no valid reply from the proxy at {self.address[0]}:{self.address[1]} "
                                       f"within {timeout:.1f} s ({tries} tries)")
        if not reply.get("ok"):
            raise RemoteError("proxy", str(reply.get("error")))
        return reply.get("result")

    def _await(self, seq, deadline):
        while True:
            left = deadline - time.monotonic()
            if left <= 0:
                return None
            self._sock.settimeout(left)
            try:
                data, _ = self._sock.recvfrom(65536)
            except socket.timeout:
                return None
            try:
                msg = self._verifier.check(data, time.time())
            except Dropped:
                self.dropped += 1
                continue
            if msg.get("re") == seq:
                return msg
            # A late reply to an earlier try: skip it.

    @contextlib.contextmanager
    def hold(self, period=0.05):
        """Send keep-alives every ``period`` seconds while the block runs ("hold to run").

        The proxy stops the chair after ``keepalive_timeout`` (0.15 s by default) of silence: 0.05 s
        leaves two lost keep-alives in a row before that.
        """
        stop = threading.Event()

        def run():
            while not stop.wait(period):
                try:
                    self.call("keepalive", timeout=period)
                except RemoteError:
                    pass            # the proxy counts silence: nothing to do but keep trying

        t = threading.Thread(target=run, daemon=True)
        t.start()
        try:
            yield self
        finally:
            stop.set()
            t.join()


def _progress(d):
    return Progress(tuple(d["places"]), tuple(d["places_reached"]), d["snapshot_index"], d["heading"], d["idf"],
                    str(d.get("lost", "")))


def _result(d):
    return FollowResult(d["success"], d["reason"], tuple(d["places_reached"]))


def _plan(d):
    legs = tuple(Leg(**leg) for leg in d["legs"])
    return PlanPreview(tuple(d["itinerary"]), tuple(d["places"]), legs, d["snapshot_count"])


class UdpRemote(Remote):
    """The Remote over the UDP proxy, so any Remote user (the CLI too) can drive a chair from afar.

    Progress arrives by polling ``progress`` every ``poll`` seconds; with
    ``hold_to_run`` the poll doubles as the keep-alive, so the chair stops
    when this process stops polling.  ``poll`` must stay well below the
    proxy's ``keepalive_timeout`` (0.15 s by default); a poll whose reply is
    lost is re-sent after ``2 * poll`` (at least 0.1 s), so a lost reply
    does not silence the keep-alive for longer than that.
    """

    def __init__(self, client, timeout=10.0, poll=0.05, hold_to_run=True):
        super().__init__(timeout)
        self.client, self.poll, self.hold_to_run = client, poll, hold_to_run
        self._thread = None
        self._done = threading.Event()
        self._result = None
        self._progress = None

    def memories(self, rescan=False, timeout=None):
        # The proxy lists place names only: one pseudo-memory holds them.
        return [MemorySummary("(via proxy)", 0, tuple(self.client.call("places", timeout=self._timeout(timeout))))]

    def places(self, rescan=False, timeout=None):
        return sorted(self.client.call("places", timeout=self._timeout(timeout), rescan=bool(rescan)))

    def plan(self, itinerary, timeout=None):
        return _plan(self.client.call("plan", timeout=self._timeout(timeout), itinerary=list(itinerary)))

    def _start_follow(self, itinerary, on_progress=None, on_done=None, timeout=None):
        if self.is_following():
            raise RemoteError("follow", "a route is already being followed: cancel it first")
        preview = _plan(self.client.call("follow", timeout=self._timeout(timeout), itinerary=list(itinerary),
                                         hold_to_run=self.hold_to_run))
        self._done.clear()
        self._result = self._progress = None

        def run():
            last = None
            heard = time.monotonic()
            while True:
                try:
                    state = self.client.call("progress", timeout=max(2 * self.poll, 0.1))
                    heard = time.monotonic()
                except RemoteError:
                    if time.monotonic() - heard > LOST_AFTER_S:
                        self._finish(FollowResult(False, "lost the proxy", ()), on_done)
                        return
                    continue
                if state["progress"] is not None:
                    p = _progress(state["progress"])
                    self._progress = p
                    if p != last and on_progress is not None:
                        on_progress(p)
                    last = p
                if not state["following"]:
                    r = _result(state["result"]) if state["result"] else FollowResult(False, "ended", ())
                    self._finish(r, on_done)
                    return
                time.sleep(self.poll)

        self._thread = threading.Thread(target=run, daemon=True)
        self._thread.start()
        return preview

    def _finish(self, result, on_done):
        self._result = result
        self._done.set()
        if on_done is not None:
            on_done(result)

    def cancel(self, timeout=None):
        d = self.client.call("cancel", timeout=self._timeout(timeout))
        if self._thread is not None:
            self._done.wait(self._timeout(timeout))
        return _result(d) if d else None

    def is_following(self):
        return self._thread is not None and not self._done.is_set()

    def wait(self, timeout=None):
        if self._thread is None:
            return None
        self._done.wait(self._timeout(timeout) if timeout is None else timeout)
        return self._result

    def progress(self):
        return self._progress

    def _start_recording(self, prefix, timeout):
        return self.client.call("teach_start", timeout=timeout, prefix=prefix or "")["session"]

    def _mark_place(self, place, timeout):
        self.client.call("teach_mark", timeout=timeout, place=place)

    def _stop_recording(self, timeout):
        d = self.client.call("teach_stop", timeout=max(timeout, 60.0))
        return d["session"], d["snapshot_count"]

    def status(self, timeout=None):
        return ChairStatus(**self.client.call("status", timeout=self._timeout(timeout)))

    def close(self):
        self.client.close()
