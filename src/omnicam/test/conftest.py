import os
import sys

import pytest

sys.path.insert(0, os.path.dirname(__file__))


def shared_data(*parts):
    """Path below $ROSSTUHL_SHARED_DATA, or skip the test saying why."""
    root = os.environ.get("ROSSTUHL_SHARED_DATA", "")
    path = os.path.join(root, *parts)
    if not root or not os.path.exists(path):
        pytest.skip(f"real test data {os.path.join(*parts)} not found (set ROSSTUHL_SHARED_DATA)")
    return path


@pytest.fixture(scope="module")
def simd_paths():
    """Every instruction-set path this CPU runs; restores the best one after."""
    from omnicam import vca
    yield vca.simd_levels()
    vca.set_simd_level("auto")
