"""rosstuhl_base.proc_stat on this very process and on one that is gone."""
import os
import subprocess
import sys

import pytest

from rosstuhl_base.proc_stat import cpu_seconds, parent_pid, stat_fields


def test_this_process():
    assert parent_pid(os.getpid()) == os.getppid()
    assert stat_fields(os.getpid())[0] in "RSDTtZXI"     # the state letter
    before = cpu_seconds(os.getpid())
    sum(i * i for i in range(2_000_000))
    assert cpu_seconds(os.getpid()) > before


def test_a_command_name_with_brackets_and_spaces():
    # The child names itself "a) b (c" (through its own /proc/self/comm), as a process may.
    code = "open('/proc/self/comm', 'w').write('a) b (c'); print('named', flush=True); input()"
    proc = subprocess.Popen([sys.executable, "-c", code], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline().strip() == "named"
        with open(f"/proc/{proc.pid}/stat") as f:
            assert "(a) b (c)" in f.read()
        assert parent_pid(proc.pid) == os.getpid()
    finally:
        proc.communicate("\n")


def test_a_process_that_is_gone():
    proc = subprocess.Popen([sys.executable, "-c", "pass"])
    proc.wait()
    with pytest.raises(OSError):
        parent_pid(proc.pid)
