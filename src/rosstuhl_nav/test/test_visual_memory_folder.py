"""Export / import between snapshots bags and the toolbox's visual memory folder."""
import csv
import os

import numpy as np
import pytest

from rosstuhl_nav import image_aligner, indexer, synthetic
from rosstuhl_nav import storage as st
from rosstuhl_nav.storage import Storage
from rosstuhl_nav.visual_memory_folder import (FolderError, export_memory, format_stamp, import_memory,
                                               parse_stamp)


@pytest.fixture(scope="module")
def taught(tmp_path_factory):
    s = Storage(str(tmp_path_factory.mktemp("store")))
    poses = synthetic.route([(0, 0), (3, 0)], step=0.1)
    world = synthetic.World(3, n_pillars=20, avoid=poses[:, :2])
    synthetic.write_session(s, "taught", world, poses, {0: "A", 15: "B", 30: "C"}, t0=1000.05)
    return s


def test_stamps_round_trip_exactly():
    for ns in (0, 1, 10**9, 1000 * 10**9 + 50_000_001):
        assert parse_stamp(format_stamp(ns)) == ns
    assert parse_stamp("12.5") == 12_500_000_000
    for bad in ("x", "1.2.3", "1.0000000001", ""):
        with pytest.raises(ValueError):
            parse_stamp(bad)


def test_export_then_import_gives_the_same_memory(taught, tmp_path):
    folder = str(tmp_path / "vm")
    assert export_memory(taught, "taught", folder) == 7
    files = sorted(os.listdir(folder))
    assert files[:7] == [f"{k:06d}.png" for k in range(7)]
    assert set(files[7:]) == {"odometry.csv", "places.csv", "camera.yaml"}
    with open(os.path.join(folder, "odometry.csv")) as f:
        rows = list(csv.DictReader(f))
    assert [float(r["x"]) for r in rows] == pytest.approx([0, 0.5, 1, 1.5, 2, 2.5, 3])
    assert import_memory(folder, taught, "copy") == 7
    a = image_aligner.read_snapshots(taught.bag_path(st.SNAPSHOTS, "taught"))
    b = image_aligner.read_snapshots(taught.bag_path(st.SNAPSHOTS, "copy"))
    assert [s for s, _, _ in a] == [s for s, _, _ in b]
    for (_, ia, fa), (_, ib, fb) in zip(a, b):
        assert bytes(ia.data) == bytes(ib.data) and ia.encoding == ib.encoding
        assert (fb.projection, fb.width, list(fb.pole)) == (fa.projection, fa.width, list(fa.pole))
        assert fb.fov == pytest.approx(fa.fov) and fb.radius == pytest.approx(fa.radius)
    memories = {m.name: m for m in indexer.Indexer(taught).scan()[0]}
    assert memories["copy"].places == memories["taught"].places
    assert memories["copy"].place_indexes == memories["taught"].place_indexes == [0, 3, 6]


def test_import_of_a_bare_folder_of_pngs(taught, tmp_path):
    import cv2
    for k in range(3):
        cv2.imwrite(str(tmp_path / f"img{k}.png"), np.full((4, 6), k, np.uint8))
    assert import_memory(str(tmp_path), taught, "bare") == 3
    snaps = image_aligner.read_snapshots(taught.bag_path(st.SNAPSHOTS, "bare"))
    assert [img.data[0] for _, img, _ in snaps] == [0, 1, 2]
    assert np.all(np.diff([s for s, _, _ in snaps]) == 10**9)


def test_bad_folders_are_refused_and_leave_nothing(taught, tmp_path):
    with pytest.raises(FolderError, match="no PNG"):
        import_memory(str(tmp_path), taught, "x")
    (tmp_path / "000000.png").write_bytes(b"not a png")
    with pytest.raises(FolderError, match="000000.png: not an image OpenCV can read"):
        import_memory(str(tmp_path), taught, "x")
    assert not os.path.exists(taught.bag_path(st.SNAPSHOTS, "x") + ".active")
    assert "x" not in taught.sessions(st.SNAPSHOTS)
    with pytest.raises(FolderError, match="already exists"):
        import_memory(str(tmp_path), taught, "taught")
    out = tmp_path / "again"
    export_memory(taught, "taught", str(out))
    with pytest.raises(FolderError, match="already holds PNG"):
        export_memory(taught, "taught", str(out))
    with open(out / "odometry.csv", "a") as f:
        f.write("000001.png,1.0,0,0,0,0,0,0,1\n")     # a stamp going backwards
    with pytest.raises(FolderError, match="stamps must increase"):
        import_memory(str(out), taught, "y")


def _odometry_count(storage, session):
    import rosbag
    with rosbag.Bag(storage.bag_path(st.SNAPSHOTS, session)) as bag:
        return bag.get_message_count(st.ODOM_TOPIC)


def test_a_folder_with_gps_keeps_its_odometry(taught, tmp_path):
    """gps.csv's rows once replaced odometry.csv's: every pose of such a folder was dropped without a word."""
    folder = tmp_path / "vm"
    export_memory(taught, "taught", str(folder))
    with open(folder / "gps.csv", "w") as f:
        f.write("file,stamp,latitude,longitude,altitude\n")
        f.writelines(f"{k:06d}.png,,52.5,13.3,40\n" for k in range(7))
    assert import_memory(str(folder), taught, "with_gps") == 7
    assert _odometry_count(taught, "with_gps") == _odometry_count(taught, "taught") == 7


@pytest.mark.parametrize("csv_name, change, message", [
    ("odometry.csv", lambda t: t.replace(",0.5,", ",nan,", 1),
     r"odometry.csv, '000001.png': x: must be a finite number"),
    ("odometry.csv", lambda t: t.replace(",0.5,", ",abc,", 1), r"'000001.png': x: must be a finite number, got 'abc'"),
    ("odometry.csv", lambda t: t + "000099.png,99.0,0,0,0,0,0,0,1\n", r"'000099.png' is not a snapshot"),
    ("odometry.csv", lambda t: t.replace(",y,", ",why,"), r"odometry.csv: needs columns file, stamp, x, y"),
    ("odometry.csv", lambda t: t[:40] + "\0" + t[40:], r"odometry.csv: not a CSV file \(NUL byte"),
    ("places.csv", lambda t: t + "000002.png\n", r"places.csv: 000002.png: no place name"),
])
def test_bad_csv_values_are_one_line_naming_file_snapshot_and_key(taught, tmp_path, csv_name, change, message):
    folder = tmp_path / "vm"
    export_memory(taught, "taught", str(folder))
    path = folder / csv_name
    path.write_text(change(path.read_text()))
    with pytest.raises(FolderError, match=message) as info:
        import_memory(str(folder), taught, "bad")
    assert "\n" not in str(info.value) and len(str(info.value)) < 600
    assert "bad" not in taught.sessions(st.SNAPSHOTS)


def test_localize_and_import_take_the_same_files_of_a_folder(taught, tmp_path):
    # Before: `omnicam localize` took JPEG folders that `memory import` refused ("no PNG snapshots").
    import cv2
    from omnicam.memory_folder import snapshot_files
    for k, name in enumerate(["b.JPG", "a.jpeg", "c.png", "d.Png"]):
        cv2.imwrite(str(tmp_path / name.lower()), np.full((8, 8), 40 * k, np.uint8))
        os.replace(tmp_path / name.lower(), tmp_path / name)
    for other in ("notes.txt", "x.gif", ".hidden.png"):
        (tmp_path / other).write_bytes(b"x")
    (tmp_path / "sub.png").mkdir()
    files = [os.path.basename(f) for f in snapshot_files(str(tmp_path))]
    assert files == ["a.jpeg", "b.JPG", "c.png", "d.Png"]
    assert import_memory(str(tmp_path), taught, "mixed") == 4
    snaps = image_aligner.read_snapshots(taught.bag_path(st.SNAPSHOTS, "mixed"))
    assert len(snaps) == 4 and snaps[2][1].data[0] == 80      # c.png, third by name; PNG exact
