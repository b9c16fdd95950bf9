"""The one rule for a memory folder's snapshot files (omnicam.memory_folder)."""
import pytest

from omnicam.memory_folder import is_snapshot_name, snapshot_names


@pytest.mark.parametrize("name, expected", [
    ("000000.png", True), ("a.PNG", True), ("b.jpg", True), ("c.JPEG", True), ("d.Jpg", True),
    ("odometry.csv", False), ("camera.yaml", False), ("x.gif", False), ("png", False), (".hidden.png", False),
    ("x.png.bak", False),
])
def test_snapshot_names(name, expected):
    assert is_snapshot_name(name) is expected


def test_only_plain_files_sorted_by_name(tmp_path):
    for name in ("b.jpg", "a.png", "c.txt"):
        (tmp_path / name).write_bytes(b"")
    (tmp_path / "d.png").mkdir()
    assert snapshot_names(str(tmp_path)) == ["a.png", "b.jpg"]
