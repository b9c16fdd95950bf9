"""The preflight as a user interface sees it, and the rule that lets a repeat start (issue 18.3, 18.5).

``rosstuhl_bringup``'s preflight_node publishes its checks on ``/diagnostics``
(diagnostic_msgs/DiagnosticArray, docs/bringup.md): one status named
``preflight: CHECK`` per check, level OK / WARN / ERROR for ok / warn / fail,
and ``preflight: safe_to_drive``.  This module holds that report as a frozen
:class:`Preflight` (no ROS, no bringup import: bringup sits above the GUI) and
:func:`repeat_gate`, the one rule every front end obeys through the Remote:

- a check that fails (ERROR, or STALE: a check that could not say) refuses a
  repeat, naming the failing check and what it said;
- no preflight ever heard ("no preflight running") allows it, with a warning,
  so a simulation or a bench setup without preflight_node keeps working;
- a report older than ``stale_s`` whose checks were ok allows it with a
  warning; one whose checks failed still refuses (the preflight may have died,
  the failure has not been cleared).
"""
from dataclasses import dataclass
from typing import Optional, Tuple

__all__ = ["PreflightCheck", "Preflight", "Gate", "repeat_gate", "preflight_from_statuses",
           "PREFIX", "VERDICT", "STALE_S", "LEVELS"]

PREFIX = "preflight: "
#: the status that carries the preflight's own verdict, not a check
VERDICT = "safe_to_drive"
#: diagnostic_msgs/DiagnosticStatus levels (OK, WARN, ERROR, STALE) -> our words
LEVELS = {0: "ok", 1: "warn", 2: "fail", 3: "fail"}
#: preflight_node publishes every ``window_s`` (4 s by default); three missed reports make it stale [s]
STALE_S = 15.0


@dataclass(frozen=True)
class PreflightCheck:
    name: str                         # "camera", "can", ... (without the "preflight: " prefix)
    level: str                        # "ok", "warn" or "fail"
    message: str
    action: str = ""                  # what to do about a warn or fail

    def text(self):
        return f"{self.name}: {self.message}"


@dataclass(frozen=True)
class Preflight:
    """The latest preflight report: its checks in order, its verdict, and its age."""
    checks: Tuple[PreflightCheck, ...]
    safe: bool                        # the preflight's own safe_to_drive
    age_s: float                      # seconds since it was heard

    @property
    def failing(self):
        return tuple(c for c in self.checks if c.level == "fail")

    @property
    def warnings(self):
        return tuple(c for c in self.checks if c.level == "warn")

    def summary(self):
        """One line for a status badge: ``preflight: all ok`` / ``preflight: 2 failing: camera: ...``."""
        fails, warns = self.failing, self.warnings
        if fails:
            return f"preflight: {len(fails)} failing: {fails[0].text()}"
        if not self.safe:
            return "preflight: NOT safe to drive"
        if warns:
            return f"preflight: ok, {len(warns)} warning: {warns[0].text()}"
        return "preflight: all ok"


@dataclass(frozen=True)
class Gate:
    """Whether a repeat may start: ``allowed``, ``level`` ("ok", "warn", "fail") and one line saying why."""
    allowed: bool
    level: str
    text: str


def repeat_gate(preflight: Optional[Preflight], stale_s=STALE_S) -> Gate:
    """The rule: refuse while a check fails; allow (warn) without a preflight; see the module doc."""
    if preflight is None:
        return Gate(True, "warn", "no preflight running: repeat allowed without the preflight checks")
    fails = preflight.failing
    if fails:
        names = ", ".join(c.name for c in fails)
        first = fails[0]
        tail = f" -> {first.action}" if first.action else ""
        old = f" (report {preflight.age_s:.0f} s old)" if preflight.age_s > stale_s else ""
        return Gate(False, "fail", f"repeat refused: preflight check {names} "
                                   f"{'fails' if len(fails) == 1 else 'fail'}{old}: {first.text()}{tail}")
    if not preflight.safe:
        return Gate(False, "fail", "repeat refused: the preflight says NOT safe to drive")
    if preflight.age_s > stale_s:
        return Gate(True, "warn", f"preflight silent for {preflight.age_s:.0f} s (its last report was ok)")
    return Gate(True, "ok", preflight.summary())


def preflight_from_statuses(statuses, age_s=0.0) -> Optional[Preflight]:
    """A Preflight from (name, level, message, action) tuples of one DiagnosticArray, or None without any.

    Statuses not named ``preflight: ...`` (other nodes share /diagnostics) are
    ignored; an unknown level counts as a fail.  Without a ``safe_to_drive``
    status the verdict is "no check fails".
    """
    checks, safe = [], None
    for name, level, message, action in statuses:
        if not str(name).startswith(PREFIX):
            continue
        name = str(name)[len(PREFIX):]
        word = LEVELS.get(int(level), "fail")
        if name == VERDICT:
            safe = word == "ok"
            continue
        checks.append(PreflightCheck(name, word, str(message), str(action)))
    if not checks and safe is None:
        return None
    if safe is None:
        safe = not any(c.level == "fail" for c in checks)
    return Preflight(tuple(checks), safe, float(age_s))
