"""A process's line of ``/proc/<pid>/stat`` (Linux, proc(5)): its parent and its CPU time.

For the tools that watch nodes from outside (the latency probe's CPU shares, the demo's check that the
master on its port is its own).  The command name is in parentheses and may hold spaces and ")": the
fields are read after its last ")".
"""
import os

__all__ = ["cpu_seconds", "parent_pid", "stat_fields"]


def stat_fields(pid):
    """The fields after the command name: ``[0]`` is the state (proc(5) field 3), ``[1]`` the parent's pid.

    Raises OSError when the process is gone, ValueError on a line that is not a stat line.
    """
    with open(f"/proc/{int(pid)}/stat") as f:
        _, bracket, rest = f.read().rpartition(")")
    fields = rest.split()
    if not bracket or len(fields) < 13:
        raise ValueError(f"/proc/{int(pid)}/stat: not a stat line")
    return fields


def parent_pid(pid):
    """The parent's pid of process ``pid`` (OSError when it is gone)."""
    return int(stat_fields(pid)[1])


def cpu_seconds(pid):
    """User + system CPU time [s] process ``pid`` has used (OSError when it is gone)."""
    fields = stat_fields(pid)
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
