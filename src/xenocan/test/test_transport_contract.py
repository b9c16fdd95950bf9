"""Every transport keeps one contract (transport_contract.py): here over memory:// and udp://.

socketcan:// runs the same functions inside qemu (test_socketcan_qemu.py).
"""
import itertools
import sys
from pathlib import Path

import pytest

import xenocan

sys.path.insert(0, str(Path(__file__).resolve().parent))
from transport_contract import CONTRACTS  # noqa: E402

_names = itertools.count()


def memory_pair():
    name = f"contract{next(_names)}"
    return xenocan.open_transport(f"memory://{name}"), xenocan.open_transport(f"memory://{name}")


def udp_pair():
    a = xenocan.open_transport("udp://127.0.0.1:0")
    port_a = a.url.split(":")[-1]
    b = xenocan.open_transport(f"udp://127.0.0.1:0?peer=127.0.0.1:{port_a}")
    port_b = b.url.split("?")[0].split(":")[-1]
    a.close()   # the same port again, now with b as its peer
    a = xenocan.open_transport(f"udp://127.0.0.1:{port_a}?peer=127.0.0.1:{port_b}")
    return a, b


@pytest.fixture(params=[memory_pair, udp_pair], ids=["memory", "udp"])
def pair(request):
    a, b = request.param()
    yield a, b
    a.close()
    b.close()


@pytest.mark.parametrize("contract", CONTRACTS, ids=[c.__name__[len("contract_"):] for c in CONTRACTS])
def test_transport_contract(pair, contract):
    contract(*pair)


def test_the_contract_suite_is_not_empty():
    assert len(CONTRACTS) >= 6
