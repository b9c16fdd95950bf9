"""Fixtures for xenocan's tests: a scripted controller on the other end of a transport."""
import itertools

import pytest

import xenocan
from xenocan.testing import Controller

_names = itertools.count()


@pytest.fixture
def fast_profile():
    """The default profile with shorter bus timings (the tests wait less)."""
    p = xenocan.Profile()
    p.bus_silence_timeout = 0.3
    p.reconnect_period = 0.05
    p.status_period = 0.02
    return p


@pytest.fixture
def controller_on():
    """Factory: a Controller on memory://NAME."""
    return lambda bus: Controller(xenocan.open_transport(f"memory://{bus}"))


@pytest.fixture
def memory_bus():
    return f"test{next(_names)}"


@pytest.fixture
def chair_on_memory(memory_bus, fast_profile):
    """(XenoInterface, Controller) on one memory bus; the interface is started and stopped."""
    controller = Controller(xenocan.open_transport(f"memory://{memory_bus}"))
    interface = xenocan.XenoInterface(xenocan.open_transport(f"memory://{memory_bus}"), fast_profile)
    interface.start()
    yield interface, controller
    interface.stop()
