"""The generic stop (dissertation 3.1.2): many stop sources combined into one.

Any node can stop the chair by publishing ``True`` on ``stop/<source>``.  The
original ROSStuhl held a global "no news" timer; here liveness is tracked per
source, so one silent source cannot hide behind another that talks:

* a source that has spoken at least once is *live*; if it falls silent for
  longer than ``timeout`` it is stopping (no news is a stop);
* a *required* source (e.g. the emergency button) stops the chair from the
  start, until it has reported ``False`` once;
* a source that stopped (by ``True`` or by silence) keeps the chair stopped
  until it reports ``False`` again and, after that, for ``hold`` seconds more
  (the original's 1 s hold, so a flickering source cannot pulse the motors);
* the chair moves only when no source is stopping.

Times are plain floats in seconds from any monotonic clock; the class does no
I/O and reads no clock itself.
"""
import math
from dataclasses import dataclass, field
from typing import Dict, Iterable, List, Optional

from .node_params import check_range, check_texts

DEFAULT_SOURCES = ("emergency_button", "system_stop", "obstacle_stop", "user_stop", "remote_stop")


@dataclass
class SourceState:
    """What the multiplexer knows about one stop source."""

    last_seen: Optional[float] = None   # time of the last message; None: never heard
    stop: bool = True                   # the last value it reported (True until it speaks)
    released_at: Optional[float] = None  # when it last went from stopping to released
    messages: int = 0


class StopMultiplexer:
    """Combine per-source stop requests into one stop decision.

    Parameters
    ----------
    timeout : float
        A live source silent for longer than this [s] is a stop.
    hold : float
        A stop lasts at least this long [s] after its source released it.
    required : iterable of str
        Sources that stop the chair until they have reported ``False`` once.
    """

    def __init__(self, timeout: float = 0.15, hold: float = 1.0, required: Iterable[str] = ()):
        if not (math.isfinite(timeout) and timeout > 0.0 and math.isfinite(hold) and hold >= 0.0):
            raise ValueError(f"timeout must be > 0 and hold >= 0, got {timeout}, {hold}")
        self.timeout = float(timeout)
        self.hold = float(hold)
        self.sources: Dict[str, SourceState] = {name: SourceState() for name in required}

    def report(self, source: str, stop: bool, now: float) -> None:
        """Record a message ``stop`` from ``source`` received at ``now``."""
        # A source heard for the first time was not stopping before it spoke.
        state = self.sources.setdefault(source, SourceState(stop=False))
        if state.last_seen is not None and self._silent(state, now):
            # It was stopping by silence; this message ends the silence.
            state.stop = True
        if state.stop and not stop:
            state.released_at = now
        state.stop = bool(stop)
        state.last_seen = now
        state.messages += 1

    def _silent(self, state: SourceState, now: float) -> bool:
        return state.last_seen is not None and now - state.last_seen > self.timeout

    def stopping(self, source: str, now: float) -> bool:
        """Whether ``source`` holds the chair stopped at ``now``."""
        state = self.sources[source]
        if state.last_seen is None or state.stop or self._silent(state, now):
            return True
        return state.released_at is not None and now - state.released_at < self.hold

    def stopping_sources(self, now: float) -> List[str]:
        """Names of the sources that hold the chair stopped at ``now``, sorted."""
        return sorted(name for name in self.sources if self.stopping(name, now))

    def stopped(self, now: float) -> bool:
        """The combined decision: True while any source is stopping."""
        return any(self.stopping(name, now) for name in self.sources)


@dataclass(frozen=True)
class StopMultiplexerNodeParams:
    """The stop_multiplexer node's parameters (``~<field>``; docs/base.md, stop_multiplexer).

    ``timeout`` 0.15 s is three periods of the 20 Hz stop sources (route following,
    the emergency button; udp_proxy speaks at 50 Hz) and 1.5 of a 10 Hz one: a 10 Hz
    source stops the chair at its first missed message.
    """
    timeout: float = 0.15               # [s] a live source silent this long is a stop
    hold: float = 1.0                   # [s] a stop lasts this long after its source released it
    required: List[str] = field(default_factory=list)     # stop until they said false once
    sources: List[str] = field(default_factory=lambda: list(DEFAULT_SOURCES))   # subscribed from the start
    discovery_rate: float = 20.0        # [Hz] asking the master for new stop/* topics
    rate: float = 20.0                  # [Hz] global_stop publication (and at once when a stop begins)
    check_rate: float = 50.0            # [Hz] silence checks

    def check(self):
        """Raise ParamError (one line naming the parameter) on a bad value; returns self."""
        check_range("timeout", self.timeout, 0.01, 10.0, unit="s")
        check_range("hold", self.hold, 0.0, 60.0, unit="s")
        check_texts("required", self.required)
        check_texts("sources", self.sources)
        check_range("discovery_rate", self.discovery_rate, 0.1, 100.0, unit="Hz")
        check_range("rate", self.rate, 1.0, 1000.0, unit="Hz")
        check_range("check_rate", self.check_rate, 1.0, 1000.0, unit="Hz")
        return self
