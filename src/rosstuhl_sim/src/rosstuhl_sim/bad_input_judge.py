"""Judging one bad input: the kinds of ending (see rosstuhl_sim.bad_inputs) and the cases that tell them apart.

:func:`loader_case` calls a loader in-process; :func:`process_case` runs a
command or node as its own process.  Both give a :class:`Case` whose
``judge()`` returns (kind, detail).
"""
import os
import signal
import subprocess
import traceback
from dataclasses import dataclass
from typing import Callable, Tuple

from .errors import SimError

MAX_LINE = 600                 # the longest error line still called clean [characters]
MEMORY_LIMIT = 1 << 30         # more address space than the worker had after its imports [bytes]
CASE_TIMEOUT = 10.0            # [s] per in-process case
GOOD = ("clean", "valid")
SLOW_MARKS = ("512 KB", "10^4 elements", "8 MB", "1 MB string")
KINDS = ("clean", "valid", "accepted", "unclear", "traceback", "hang", "memory", "crash")


class Hang(SimError):
    """Raised by the worker's alarm inside a case that runs too long.  A loader's ``except Exception`` may
    swallow it: the worker also keeps ``FIRED`` and counts the case as a hang whatever the loader made of it."""


FIRED = []     # the alarm went off during the current case


@dataclass
class Case:
    """One bad variant: ``judge()`` -> (kind, detail); see the module docstring."""
    fmt: str
    name: str
    judge: Callable[[], Tuple[str, str]]
    process: bool = False          # runs subprocesses itself: judged in the parent, a few at a time
    timeout: float = CASE_TIMEOUT

    @property
    def slow(self):
        """A case whose input alone takes seconds to parse (PyYAML reads 512 KB or 10^4 items slowly)."""
        return any(mark in self.name for mark in SLOW_MARKS)


@dataclass
class Result:
    fmt: str
    name: str
    kind: str
    detail: str = ""
    seconds: float = 0.0       # how long an in-process case took (the slow ones are worth a look)


def short(text, limit=160):
    """``text`` on one line, cut to ``limit`` characters (for the table and the failure list)."""
    text = " ".join(str(text).split())
    return text if len(text) <= limit else text[:limit - 3] + "..."


def judge_message(message, names=()):
    """'clean' when ``message`` is one line of at most MAX_LINE characters containing every one of ``names``."""
    if "\n" in message.strip():
        return "unclear", f"{message.count(chr(10)) + 1} lines: {short(message)}"
    if len(message) > MAX_LINE:
        return "unclear", f"{len(message)} characters: {short(message)}"
    # A name may be a tuple of alternatives (an option's "--cube-size" or "cube_size").
    missing = [n for n in names if not any(a in message for a in (n if isinstance(n, tuple) else (n,)))]
    if missing:
        return "unclear", f"does not name {short(str(missing[0]), 60)!r}: {short(message)}"
    return "clean", short(message)


def loader_case(fmt, name, call, errors, names=(), probe=False, accepted_check=None, files=(), timeout=CASE_TIMEOUT):
    """A Case calling ``call()``; an exception of ``errors`` (a class or tuple) is a refusal.

    ``names``: what a clean message must contain; ``probe``: acceptance is
    fine; ``accepted_check(result)``: for an accepted value, a problem text
    (e.g. a status echoing a 1 MB string) or None; ``files``: the variant
    files to write first (bad_input_variants.realize).
    """
    def judge():
        from .bad_input_variants import realize
        realize(*files)
        try:
            result = call()
        except errors as exc:
            return judge_message(str(exc), names)
        except (Hang, MemoryError):
            raise
        except Exception as exc:
            tb = traceback.extract_tb(exc.__traceback__)
            where = f"{os.path.basename(tb[-1].filename)}:{tb[-1].lineno}" if tb else "?"
            return "traceback", f"{type(exc).__name__} at {where}: {short(exc, 120)}"
        problem = accepted_check(result) if accepted_check else None
        if problem:
            return "accepted", problem
        return ("valid", "") if probe else ("accepted", "no error")
    return Case(fmt, name, judge, timeout=timeout)


def reap(marker):
    """SIGKILL every process whose command line holds ``marker`` (a case's own folder): what a command that
    took a bad value started in a session of its own (sim_demo's roslaunch) outlives the command's group."""
    for pid in os.listdir("/proc"):
        try:
            with open(f"/proc/{pid}/cmdline", "rb") as f:
                if marker.encode() in f.read() and int(pid) != os.getpid():
                    os.kill(int(pid), signal.SIGKILL)
        except (OSError, ValueError):
            continue


def judge_process(argv, names=(), probe=False, timeout=60.0, env=None, node=False, alive_ok_s=None, marker=None):
    """See :func:`_judge_process`; then :func:`reap` ``marker``."""
    try:
        return _judge_process(argv, names, probe, timeout, env, node, alive_ok_s)
    finally:
        if marker:
            reap(marker)


def _judge_process(argv, names=(), probe=False, timeout=60.0, env=None, node=False, alive_ok_s=None):
    """Run ``argv``; clean = status 2 and one line on stderr (for a node: one line with ``[FATAL]``).

    A process still running after ``alive_ok_s`` [s] (a node that took the
    value) is 'accepted' (or 'valid' for a probe) and is stopped.
    """
    proc = subprocess.Popen(argv, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            env=env, start_new_session=True)
    try:
        out, err = proc.communicate(timeout=alive_ok_s or timeout)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
        if alive_ok_s:
            return ("valid", "") if probe else ("accepted", f"still running after {alive_ok_s:.0f} s")
        return "hang", f"still running after {timeout:.0f} s"
    err = err.decode("utf-8", "replace")
    lines = [line for line in err.splitlines() if line.strip()]
    if node:
        # rospy's own start-up chatter is not the node's message: only its fatal line counts.
        lines = [line for line in lines if not line.startswith(("[INFO]", "[DEBUG]"))]
    if "Traceback (most recent call last)" in err:
        return "traceback", short(lines[-1] if lines else err)
    if proc.returncode == 0:
        return ("valid", "") if probe else ("accepted", "status 0")
    if proc.returncode < 0:
        return "crash", f"signal {-proc.returncode}"
    if proc.returncode != 2:
        if probe and len(lines) == 1:      # took the value, then stopped for another reason in one line
            return "valid", short(lines[0])
        return "unclear", f"status {proc.returncode}: {short(err)}"
    if len(lines) != 1:
        return "unclear", f"{len(lines)} lines on stderr: {short(err)}"
    return judge_message(lines[0], names)


def process_case(fmt, name, argv, names=(), probe=False, timeout=60.0, env=None, node=False, alive_ok_s=None,
                 marker=None):
    return Case(fmt, name, lambda: judge_process(argv, names, probe, timeout, env, node, alive_ok_s, marker),
                process=True, timeout=timeout + 10)
