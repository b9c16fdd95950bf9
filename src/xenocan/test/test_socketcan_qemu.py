"""SocketCAN for real: xenocan's C++ check on vcan0 in a stock Debian kernel under qemu (TCG).

Our kernel has no AF_CAN; vcan_qemu.sh boots one that has (docs/xenocan.md, Tests)
with the static test binary socketcan_check as the guest's only program:
redirection, user and autonomous mode, a stop, a stale command, bus down and
recovery, and the hand-back on shutdown, all compared byte for byte; then,
in the same boot, the transport contract of transport_contract.py over
socketcan://vcan0 (socketcan_contract_check.py, run on this machine's
Python through a read-only 9p share of its root).  The
test skips, saying why, only where qemu (or the kernel download) cannot run.
"""
import os
import re
import sys
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from qemu_guest import assert_says_why_without_qemu, run_guest  # noqa: E402

ROOT = HERE.parents[2]
DEVEL = Path(os.environ.get("ROSSTUHL_DEVEL_DIR", ROOT / "devel"))
BUILD = Path(os.environ.get("ROSSTUHL_BUILD_DIR", ROOT / "build"))
BINARY = DEVEL / "lib" / "xenocan" / "xenocan_socketcan_check"
CHECKS = 19


@pytest.mark.slow
def test_socketcan_on_vcan_in_qemu():
    """The C++ check, then in the same boot the transport contract over socketcan://vcan0."""
    assert BINARY.is_file(), f"{BINARY} not built (scripts/setup)"
    pythonpath = os.pathsep.join(p for p in [str(HERE), os.environ.get("PYTHONPATH", "")] if p)
    console = run_guest([HERE / "vcan_qemu.sh", BINARY, BUILD / "xenocan_qemu", HERE / "socketcan_contract_check.py",
                         pythonpath], "xenocan-socketcan", CHECKS, "qemu SocketCAN test", timeout=240)
    from transport_contract import CONTRACTS
    result = re.search(r"^xenocan-socketcan-contract: (\d+) passed, (\d+) failed", console, re.M)
    assert result, f"no contract result line from the guest:\n{console[-3000:]}"
    assert (int(result[1]), int(result[2])) == (len(CONTRACTS), 0), console[-3000:]


def test_the_script_says_why_it_cannot_run(tmp_path):
    """Where qemu is missing the script exits 77 with a reason (the test above then skips)."""
    assert_says_why_without_qemu([HERE / "vcan_qemu.sh", BINARY, tmp_path / "cache"], tmp_path)
