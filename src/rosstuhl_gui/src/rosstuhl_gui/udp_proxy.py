"""UDP proxy core: authenticated high-level commands -> a Remote, and the hold-to-run stop.

No sockets and no clock here: the node passes datagrams and times in
(``wall`` = UNIX time for the freshness check, ``mono`` = a monotonic
clock for the keep-alive).  The protocol is in :mod:`udp_protocol` and
docs/gui.md.

Commands (``cmd``, ``args``) and their ``result``:

==============  ==============================  ===========================================
``status``      {}                              battery_percentage, gear, autonomous, can_connected, stopped, age_s
``places``      {rescan: bool}                  list of place names
``plan``        {itinerary: [str]}              itinerary, places, legs, snapshot_count, length_m
``follow``      {itinerary: [str], hold_to_run}  the plan, as ``plan``
``progress``    {}                              following, progress (or null), result (or null)
``keepalive``   {}                              following
``cancel``      {}                              the result (or null)
``teach_start`` {prefix: str}                   session
``teach_mark``  {place: str}                    null
``teach_stop``  {}                              session, snapshot_count, places
==============  ==============================  ===========================================

There is no velocity command: a client can only ask for routes the
planner accepts, and the chair's own safety chain stays in charge.
"""
import dataclasses
import math
import secrets
import threading

from .errors import RosstuhlGuiError
from .remote import RemoteError
from .udp_protocol import DROP_KINDS, VERSION, Dropped, Verifier, encode
from .udp_sources import SourceFilter

__all__ = ["ProxyCore", "ProxyParams", "ProxyParamError", "Request", "COMMANDS", "SLOW_COMMANDS"]

#: Commands answered at once from the proxy's state; the others call the Remote (a worker runs them).
FAST_COMMANDS = ("progress", "keepalive")
SLOW_COMMANDS = ("status", "places", "plan", "follow", "cancel", "teach_start", "teach_mark", "teach_stop")
COMMANDS = FAST_COMMANDS + SLOW_COMMANDS


class ProxyParamError(RosstuhlGuiError, ValueError):
    """A udp_proxy parameter out of its range or of the wrong type; the message names it."""


# name -> (kind, lowest, highest, unit): the range of each numeric parameter (both ends included).
_RANGES = {
    "port": (int, 0, 65535, ""),                    # 0: a free port, written to ~bound_port
    "max_age": (float, 0.01, 60.0, "s"),
    "keepalive_timeout": (float, 0.02, 5.0, "s"),
    "stop_hold": (float, 0.0, 60.0, "s"),
    "rate": (float, 10.0, 1000.0, "Hz"),
    "timeout": (float, 0.1, 3600.0, "s"),
    "window": (int, 1, 1024, ""),
    "source_rate": (float, 1.0, 100000.0, "datagrams/s"),
    "source_burst": (int, 1, 100000, "datagrams"),
    "max_sources": (int, 1, 1000000, ""),
}


@dataclasses.dataclass(frozen=True)
class ProxyParams:
    """The udp_proxy node's parameters (``~name``), defaults in the fields; :meth:`check` them.

    The node reads them with rosstuhl_base.node_params (types, NaN), then this
    check judges types again (for ProxyCore's callers) and ranges.

    The hold-to-run chain from the client's last keep-alive to a chair at
    rest is ``keepalive_timeout`` (the node wakes at the lapse, not at its
    next tick: :meth:`ProxyCore.next_wake`) + the stop path of a stop source
    saying true (docs/base.md's safety table, about 0.25 s from 0.5 m/s): 0.15 s + 0.25 s
    stays within issue 21.1's 0.5 s for hold-to-run (the 0.25 s of every stop path is out of
    reach with the simulated chair's 0.2 s of braking, see that table).
    """
    address: str = "127.0.0.1"
    port: int = 11530
    key_file: str = ""
    max_age: float = 2.0               # [s] freshness limit of datagrams, either way (the allowed clock skew)
    keepalive_timeout: float = 0.15    # [s] a hold-to-run client silent this long: a stop (3 keep-alive periods)
    stop_hold: float = 1.0             # [s] the stop stays this long after the cancelled goal ended
    rate: float = 50.0                 # [Hz] hold-to-run check and stop/udp_proxy publication
    timeout: float = 10.0              # [s] the Remote's call timeout
    window: int = 64                   # replay window: sequence numbers behind the newest still accepted once
    source_rate: float = 200.0         # [datagrams/s] per source address read before any HMAC work
    source_burst: int = 50             # [datagrams] a source's burst above source_rate
    max_sources: int = 4096            # source addresses tracked by the flood filter

    def check(self):
        """Raise ProxyParamError (one line naming the parameter) on a bad value; returns self."""
        for name in ("address", "key_file"):
            value = getattr(self, name)
            if not isinstance(value, str):
                raise ProxyParamError(f"~{name} must be a string, got {value!r}")
        if not self.address:
            raise ProxyParamError("~address must not be empty")
        for name, (kind, low, high, unit) in _RANGES.items():
            value = getattr(self, name)
            what = "an integer" if kind is int else "a number"
            span = f"{low}..{high}" + (f" [{unit}]" if unit else "")
            good_type = not isinstance(value, bool) and isinstance(value, (int,) if kind is int else (int, float))
            if not good_type:
                raise ProxyParamError(f"~{name} must be {what} in {span}, got {value!r}")
            if not (math.isfinite(value) and low <= value <= high):
                raise ProxyParamError(f"~{name} must be {what} in {span}, got {value!r}")
        if self.keepalive_timeout * self.rate < 2.0:
            raise ProxyParamError(f"~keepalive_timeout ({self.keepalive_timeout} s) must span at least two "
                                  f"ticks of ~rate ({self.rate} Hz)")
        return self


_LAPSE_MARGIN = 0.001      # [s] a wake this long after the deadline finds the lapse (tick compares with >)


@dataclasses.dataclass
class Request:
    sid: str
    seq: int
    cmd: str
    args: dict
    peer: object


def _jsonable(value):
    """A Remote dataclass as JSON-ready dict, with its derived fields (length_m, current_place)."""
    d = dataclasses.asdict(value)
    for name in ("length_m", "current_place"):
        if isinstance(getattr(type(value), name, None), property):
            d[name] = getattr(value, name)
    return d


def _strings(args, name, minimum=1):
    value = args.get(name)
    if not isinstance(value, list) or len(value) < minimum or not all(isinstance(v, str) and v for v in value):
        raise ValueError(f"args.{name} must be a list of at least {minimum} non-empty strings")
    if len(value) > 64:
        raise ValueError(f"args.{name}: at most 64 places")
    return value


def _string(args, name, allow_empty=False):
    value = args.get(name, "" if allow_empty else None)
    if not isinstance(value, str) or (not value and not allow_empty) or len(value) > 200:
        raise ValueError(f"args.{name} must be a {'' if allow_empty else 'non-empty '}string of at most 200 characters")
    return value


class ProxyCore:
    """Verifies datagrams, runs their commands on a Remote, signs replies, watches keep-alives.

    Parameters
    ----------
    remote : Remote
    key : bytes
    params : ProxyParams
        Checked here; ``max_age`` (freshness [s]), ``window`` (replay window),
        ``keepalive_timeout`` (a hold-to-run follow stops when its client is
        silent this long [s]) and ``stop_hold`` (the stop stays asserted this
        long after the cancelled goal ended [s]) are used.
    **overrides
        Fields of ``params`` to replace (``ProxyCore(remote, key, keepalive_timeout=0.5)``).
    """

    def __init__(self, remote, key, params=None, **overrides):
        self.params = dataclasses.replace(params or ProxyParams(), **overrides).check()
        self.remote = remote
        self.key = key
        self.verifier = Verifier(key, max_age=self.params.max_age, window=self.params.window)
        self.sources = SourceFilter(self.params.source_rate, self.params.source_burst, self.params.max_sources)
        self.keepalive_timeout = self.params.keepalive_timeout
        self.stop_hold = self.params.stop_hold
        self.sid = "proxy-" + secrets.token_hex(8)
        self._seq = 0
        self._lock = threading.Lock()
        self.counters = dict.fromkeys(("received", "throttled", "accepted", "refused", "keepalive_stops")
                                      + DROP_KINDS, 0)
        self._holder = None            # sid whose keep-alives hold the running follow
        self._last_alive = 0.0
        self._stopping_since = None    # mono time of the lapse
        self._stop_until = None        # mono time the stop ends (after the goal ended)
        self._result = None            # the last follow's result, for `progress`

    # --- datagrams ------------------------------------------------------------
    def receive(self, datagram, peer, wall, mono):
        """A verified Request, or None (dropped and counted).

        ``peer`` is the source address: a source over its budget (udp_sources) is dropped
        before any HMAC work.  Called from one thread only (the receiving one).
        """
        # No lock for these two: only this thread writes them, and a flood's datagram must cost little.
        self.counters["received"] += 1
        if not self.sources.admit(peer, mono):
            self.counters["throttled"] += 1
            return None
        try:
            msg = self.verifier.check(datagram, wall)
            cmd, args = msg.get("cmd"), msg.get("args", {})
            if not isinstance(cmd, str) or not isinstance(args, dict):
                raise Dropped("malformed", "cmd must be a string and args an object")
        except Dropped as exc:
            with self._lock:
                self.counters[exc.kind] += 1
            return None
        self.sources.trust(peer)
        with self._lock:
            self.counters["accepted"] += 1
            if msg["sid"] == self._holder:
                self._last_alive = mono
        return Request(msg["sid"], msg["seq"], cmd, args, peer)

    def is_slow(self, request):
        return request.cmd in SLOW_COMMANDS

    def reply(self, request, ok, value, wall):
        """The signed reply datagram to ``request``."""
        with self._lock:
            self._seq += 1
            seq = self._seq
        payload = {"v": VERSION, "sid": self.sid, "seq": seq, "ts": wall, "re": request.seq, "ok": bool(ok)}
        payload["result" if ok else "error"] = value
        return encode(self.key, payload)

    def execute(self, request, wall, mono):
        """Run a verified request; returns the signed reply, stamped ``wall`` (a command that takes no
        time; a slow one is :meth:`answer` + :meth:`reply` stamped when it is sent)."""
        return self.reply(request, *self.answer(request, mono), wall)

    def answer(self, request, mono):
        """Run a verified request: (ok, the result or the error text) for :meth:`reply`.

        The reply must be stamped when it is sent, not when the request came: a teach_stop that
        filters a long recording can take longer than the client's freshness window (2 s), and a
        reply stamped with the request's time is then refused by the client as stale.
        """
        try:
            value = self._run(request, mono)
            ok = True
        except (ValueError, KeyError, TypeError) as exc:
            with self._lock:
                self.counters["refused"] += 1
            value, ok = f"{request.cmd}: {exc}", False
        except RemoteError as exc:
            value, ok = str(exc), False
        except Exception as exc:         # a Remote failing in an unexpected way still gets an answer
            value, ok = f"{request.cmd}: internal error: {type(exc).__name__}: {exc}", False
        return ok, value

    def _run(self, request, mono):
        cmd, args, r = request.cmd, request.args, self.remote
        if cmd not in COMMANDS:
            raise ValueError(f"unknown command (known: {', '.join(COMMANDS)})")
        if cmd == "keepalive":
            return {"following": r.is_following()}
        if cmd == "progress":
            p = r.progress()
            return {"following": r.is_following(), "progress": _jsonable(p) if p else None,
                    "result": _jsonable(self._result) if self._result and not r.is_following() else None}
        if cmd == "status":
            return _jsonable(r.status())
        if cmd == "places":
            rescan = args.get("rescan", False)
            if not isinstance(rescan, bool):
                raise ValueError("args.rescan must be true or false")
            return r.places(rescan=rescan)
        if cmd == "plan":
            return _jsonable(r.plan(_strings(args, "itinerary", 2)))
        if cmd == "follow":
            itinerary = _strings(args, "itinerary", 2)
            hold = args.get("hold_to_run", False)
            if not isinstance(hold, bool):
                raise ValueError("args.hold_to_run must be true or false")
            with self._lock:
                if self._stopping_since is not None:
                    raise RemoteError("follow", "a hold-to-run stop is still active; try again in a second")
            self._result = None
            preview = r.start_follow(itinerary, on_done=self._on_done)
            with self._lock:
                self._holder = request.sid if hold else None
                self._last_alive = mono
            return _jsonable(preview)
        if cmd == "cancel":
            result = r.cancel()
            return _jsonable(result) if result else None
        if cmd == "teach_start":
            return {"session": r.start_teach(_string(args, "prefix", allow_empty=True))}
        if cmd == "teach_mark":
            r.mark_place(_string(args, "place"))
            return None
        if cmd == "teach_stop":
            return _jsonable(r.stop_teach())
        raise ValueError("unhandled command")   # pragma: no cover (COMMANDS is checked above)

    def _on_done(self, result):
        self._result = result
        with self._lock:
            self._holder = None

    # --- hold to run ----------------------------------------------------------------
    def tick(self, mono):
        """(stop, cancel_now): the value of ``stop/udp_proxy`` now, and whether to cancel the goal.

        Call it at ``rate`` (its lateness adds to the stop's).  ``cancel_now`` is true once per lapse.
        """
        with self._lock:
            cancel = False
            if self._holder is not None and mono - self._last_alive > self.keepalive_timeout:
                self._holder = None
                self._stopping_since, self._stop_until = mono, None
                self.counters["keepalive_stops"] += 1
                cancel = True
            if self._stopping_since is not None:
                if self._stop_until is None and not self.remote.is_following():
                    self._stop_until = mono + self.stop_hold
                if self._stop_until is not None and mono >= self._stop_until:
                    self._stopping_since = self._stop_until = None
            return self._stopping_since is not None, cancel

    def next_wake(self, next_tick):
        """[s, mono] when to call :meth:`tick` next: ``next_tick``, or just after the running
        hold-to-run follow lapses if that comes first (so the stop does not wait up to a tick)."""
        with self._lock:
            if self._holder is None:
                return next_tick
            return min(next_tick, self._last_alive + self.keepalive_timeout + _LAPSE_MARGIN)

    @property
    def stopping(self):
        with self._lock:
            return self._stopping_since is not None

    def stats(self):
        with self._lock:
            out = dict(self.counters)
        out["sessions"] = len(self.verifier.sessions)
        out["sources"] = len(self.sources)
        out["stopping"] = self.stopping
        return out
