"""Workspace-wide pytest configuration: run rostest launch files as pytest items.

Every ``test/*.test`` file of a package becomes one test item that runs
``rostest --text`` in a subprocess (rostest starts its own master on a free
port, so nothing collides with a roscore the developer has running).  This
way a single pytest run, with a single summary line, covers unit and
integration tests, and ``scripts/test src/omnicam`` selects both for one
package.

A launch file may raise its wall-clock limit with a comment
``<!-- pytest-timeout: 300 -->``; the default is 180 s.  A comment
``<!-- pytest-long -->`` marks it ``long`` (minutes of closed loop that CI
leaves to ``scripts/test-long``; docs/testing.md).

It also puts ``testdata/`` on ``sys.path`` for ``rosstuhl_testdata`` (the
real third-party data, docs/testing.md).
"""
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path
from xml.etree import ElementTree

import pytest

# Test files of every package import the real-data locator by its own name (not from a
# conftest, whose module name each package's conftest.py would claim).
sys.path.insert(0, str(Path(__file__).resolve().parent / "testdata"))

DEFAULT_TIMEOUT_S = 180.0
_TIMEOUT_RE = re.compile(r"<!--\s*pytest-timeout:\s*([0-9.]+)\s*-->")
_LONG_RE = re.compile(r"<!--\s*pytest-long\s*-->")
_TAIL_CHARS = 6000


def pytest_collect_file(parent, file_path):
    if file_path.suffix == ".test" and file_path.parent.name == "test":
        return RostestFile.from_parent(parent, path=file_path)
    return None


def _count_test_tags(path):
    """How many <test> nodes a launch file starts (its own, not its includes')."""
    count = sum(1 for _ in ElementTree.parse(path).getroot().iter("test"))
    if count == 0:
        raise RostestFailure(f"{path} has no <test> element")
    return count


class RostestFile(pytest.File):
    def collect(self):
        yield RostestItem.from_parent(self, name=self.path.stem)


class RostestFailure(Exception):
    pass


class RostestItem(pytest.Item):
    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.add_marker(pytest.mark.rostest)
        if _LONG_RE.search(self.path.read_text()):
            self.add_marker(pytest.mark.long)

    def runtest(self):
        if shutil.which("rostest") is None:
            raise RostestFailure("rostest is not on PATH: run the tests through scripts/test")
        match = _TIMEOUT_RE.search(self.path.read_text())
        timeout = float(match.group(1)) if match else DEFAULT_TIMEOUT_S
        env = dict(os.environ)
        results = Path(env.get("ROS_TEST_RESULTS_DIR", "/tmp/rosstuhl-test-results"))
        env["ROS_TEST_RESULTS_DIR"] = str(results)
        try:
            proc = subprocess.run(["rostest", "--text", str(self.path)], env=env,
                                  stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                  timeout=timeout, text=True, errors="replace")
        except subprocess.TimeoutExpired as exc:
            out = exc.stdout or ""
            if isinstance(out, bytes):
                out = out.decode(errors="replace")
            raise RostestFailure(f"rostest ran past {timeout:.0f} s\n{out[-_TAIL_CHARS:]}") from None
        if proc.returncode != 0:
            raise RostestFailure(f"rostest exited {proc.returncode}\n{proc.stdout[-_TAIL_CHARS:]}")
        # With --text rostest exits 0 even when a test fails ("overall test
        # result is not accurate"), so read each test node's own summary:
        # every <test> must report success and none may report failure.
        expected = _count_test_tags(self.path)
        passed = proc.stdout.count("* RESULT: SUCCESS")
        if "* RESULT: FAIL" in proc.stdout or passed < expected:
            raise RostestFailure(f"{passed} of {expected} test nodes reported success\n"
                                 f"{proc.stdout[-_TAIL_CHARS:]}")

    def repr_failure(self, excinfo):
        if isinstance(excinfo.value, RostestFailure):
            return f"{self.path}:\n{excinfo.value}"
        return super().repr_failure(excinfo)

    def reportinfo(self):
        return self.path, 0, f"rostest {self.path.name}"
