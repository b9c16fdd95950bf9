"""The inotify counter that the launch tests use to prove who reads a bag."""
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))   # the rostests import it as a script's neighbour
from file_opens import FileOpens  # noqa: E402


def test_opens_are_counted_per_file_from_any_process(tmp_path):
    (tmp_path / "a.bag").write_bytes(b"x")
    (tmp_path / "b.bag").write_bytes(b"y")
    watch = FileOpens(str(tmp_path))
    try:
        (tmp_path / "a.bag").read_bytes()
        subprocess.run([sys.executable, "-c", f"open({str(tmp_path / 'a.bag')!r}).read()"], check=True, timeout=30)
        (tmp_path / "a.bag").stat()                      # not an open
        assert watch.take() == {"a.bag": 2}
        (tmp_path / "b.bag").read_bytes()
        assert watch.take() == {"a.bag": 2, "b.bag": 1}
        with open(tmp_path / "b.bag") as held:          # two readers at once are two opens too
            subprocess.run([sys.executable, "-c", f"open({str(tmp_path / 'b.bag')!r}).read()"], check=True,
                           timeout=30)
            assert held.read() == "y"
        assert watch.take() == {"a.bag": 2, "b.bag": 3}
    finally:
        watch.close()
