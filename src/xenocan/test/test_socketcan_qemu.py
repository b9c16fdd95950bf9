"""SocketCAN for real: xenocan's C++ check on vcan0 in a stock Debian kernel under qemu (TCG).

Our kernel has no AF_CAN; vcan_qemu.sh boots one that has (spec/vcan-qemu.md)
with the static test binary socketcan_check as the guest's only program:
redirection, user and autonomous mode, a stop, a stale command, bus down and
recovery, and the hand-back on shutdown, all compared byte for byte.  The
test skips, saying why, only where qemu (or the kernel download) cannot run.
"""
import os
import re
import subprocess
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[2]
DEVEL = Path(os.environ.get("ROSSTUHL_DEVEL_DIR", ROOT / "devel"))
BUILD = Path(os.environ.get("ROSSTUHL_BUILD_DIR", ROOT / "build"))
BINARY = DEVEL / "lib" / "xenocan" / "xenocan_socketcan_check"
CHECKS = 19


@pytest.mark.slow
def test_socketcan_on_vcan_in_qemu():
    assert BINARY.is_file(), f"{BINARY} not built (scripts/setup)"
    proc = subprocess.run([str(HERE / "vcan_qemu.sh"), str(BINARY), str(BUILD / "xenocan_qemu")],
                          capture_output=True, text=True, timeout=170)
    console = proc.stdout
    if proc.returncode == 77:
        reason = re.search(r"^SKIP: (.*)$", console, re.M)
        pytest.skip(f"qemu SocketCAN test cannot run here: {reason[1] if reason else console[-300:]}")
    failures = re.findall(r"^FAIL - .*$", console, re.M)
    result = re.search(r"^xenocan-socketcan: (\d+) passed, (\d+) failed$", console, re.M)
    assert result, f"no result line from the guest (exit {proc.returncode}):\n{console[-3000:]}\n{proc.stderr[-2000:]}"
    assert not failures and proc.returncode == 0, "\n".join(failures) + "\n" + console[-3000:]
    assert int(result[1]) == CHECKS, console[-3000:]


def test_the_script_says_why_it_cannot_run(tmp_path):
    """Where qemu is missing the script exits 77 with a reason (the test above then skips)."""
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    for tool in ("bash", "dirname"):  # all the script needs before it looks for qemu
        (bin_dir / tool).symlink_to(subprocess.run(["which", tool], capture_output=True, text=True,
                                                   check=True).stdout.strip())
    proc = subprocess.run([str(HERE / "vcan_qemu.sh"), str(BINARY), str(tmp_path / "cache")],
                          capture_output=True, text=True, timeout=30, env={"PATH": str(bin_dir)})
    assert proc.returncode == 77, proc.stdout + proc.stderr
    assert "SKIP: qemu-system-x86_64 not found" in proc.stdout
