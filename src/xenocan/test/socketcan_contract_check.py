#!/usr/bin/env python3
"""The transport contract (transport_contract.py) over socketcan://vcan0, run inside the qemu guest.

vcan_qemu.sh runs it chrooted into this machine's root (shared read-only
over virtio-9p) after the C++ check, with vcan0 up.  Each contract function
gets two fresh raw CAN sockets on vcan0.  Prints ``FAIL - name: why`` per
failed contract and one line ``xenocan-socketcan-contract: N passed, M failed``.
"""
import sys
import time
import traceback
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))


def main():
    start = time.monotonic()
    import xenocan
    from transport_contract import CONTRACTS
    passed = failed = 0
    for contract in CONTRACTS:
        a = xenocan.open_transport("socketcan://vcan0")
        b = xenocan.open_transport("socketcan://vcan0")
        try:
            contract(a, b)
            passed += 1
            print(f"ok - {contract.__name__}", flush=True)
        except Exception as e:  # report every contract, then fail
            failed += 1
            print(f"FAIL - {contract.__name__}: {type(e).__name__}: {e}", flush=True)
            traceback.print_exc(file=sys.stdout)
        finally:
            a.close()
            b.close()
    print(f"xenocan-socketcan-contract: {passed} passed, {failed} failed ({time.monotonic() - start:.1f} s)",
          flush=True)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
