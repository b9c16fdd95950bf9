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


def test_depth_images_beside_snapshots_are_no_snapshots_and_load(tmp_path):
    import numpy as np
    from omnicam.errors import UserError
    from omnicam.memory_folder import depth_file, load_depth
    (tmp_path / "000000.png").write_bytes(b"")
    (tmp_path / "000001.png").write_bytes(b"")
    depth = np.array([[1.5, np.inf], [np.nan, 2.0]], np.float32)
    np.save(depth_file(str(tmp_path / "000000.png")), depth)
    assert snapshot_names(str(tmp_path)) == ["000000.png", "000001.png"]
    assert (tmp_path / "000000.depth.npy").is_file()
    np.testing.assert_array_equal(load_depth(str(tmp_path / "000000.png"), shape=(2, 2)), depth)
    assert load_depth(str(tmp_path / "000001.png")) is None  # an older folder: no depth, no error
    with pytest.raises(UserError, match=r"000000.depth.npy: expected a float32 \(3, 2\)"):
        load_depth(str(tmp_path / "000000.png"), shape=(3, 2))
    (tmp_path / "000001.depth.npy").write_bytes(b"not numpy")
    with pytest.raises(UserError, match="000001.depth.npy: not a NumPy depth image"):
        load_depth(str(tmp_path / "000001.png"))
