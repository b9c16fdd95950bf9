"""A memory straight from a recorder's snapshots bag: the toolbox reads it like its folder (memories.py)."""
import os

import numpy as np
import pytest
import yaml

from omnicam import cascade, cli
from omnicam.evaluation import experiment
from omnicam.evaluation.memories import Memory
from omnicam.evaluation.results import Result

from evaluation_data import route_views, write_memory

vmf = pytest.importorskip("rosstuhl_nav.visual_memory_folder", reason="reading bags needs rosstuhl_nav (catkin)")
from rosstuhl_nav.storage import Storage  # noqa: E402


@pytest.fixture
def bag(tmp_path, monkeypatch):
    """A real snapshots bag written by rosstuhl_nav's `memory import` from a folder of 16 route views."""
    monkeypatch.setenv("OMNICAM_CACHE", str(tmp_path / "cache"))
    views = route_views(np.random.default_rng(3), 16)
    write_memory(tmp_path / "mem", views, np.stack([np.arange(16) * 0.5, np.zeros(16)], 1))
    storage = Storage(str(tmp_path / "root"))
    assert vmf.import_memory(str(tmp_path / "mem"), storage, "taught") == 16
    (tmp_path / "p.yaml").write_text("pipeline: []\nidf: sad\n")
    return tmp_path, storage.bag_path("snapshots", "taught"), views


def test_a_bag_reads_as_its_folder(bag):
    tmp, path, views = bag
    m = Memory(path)
    assert m.source == path and m.bag == path and len(m) == 16
    for i, v in enumerate(views):
        np.testing.assert_array_equal(m.image(i), v)
    np.testing.assert_allclose(m.positions("odometry"), Memory(str(tmp / "mem")).positions("odometry"))
    again = Memory(path)                                   # unpacked once, then read from the cache
    assert again.folder == m.folder and again.digest() == m.digest()
    assert m.side_file("tau.yaml") == path[:-4] + ".tau.yaml"


def run(*argv):
    return cli.main(list(argv))


def test_calibrate_and_an_experiment_on_a_bag(bag, capsys):
    tmp, path, _ = bag
    assert run("evaluate", "calibrate", "--memory", path, "--pipeline", str(tmp / "p.yaml")) == 0
    assert run("evaluate", "calibrate", "--memory", str(tmp / "mem"), "--pipeline", str(tmp / "p.yaml")) == 0
    from_bag = yaml.safe_load(open(path[:-4] + ".tau.yaml"))
    assert from_bag["memory"] == path
    assert from_bag["tau"] == cascade.load_tau_file(str(tmp / "mem" / "tau.yaml")) > 0
    spec = dict(name="bag", configurations=[dict(name="raw", pipeline=[], idf="sad")],
                pairs=[dict(name="p", memory=path, current=str(tmp / "mem"), ground_truth={"same_index": True})])
    (tmp / "exp.yaml").write_text(yaml.safe_dump(spec))
    experiment.run(str(tmp / "exp.yaml"), str(tmp / "r.h5"), progress=False)
    with Result(str(tmp / "r.h5")) as res:
        assert res.pair_attrs("p")["memory"] == path          # provenance names the bag
        assert np.argmin(res.D("raw", "p"), axis=0).tolist() == list(range(16))
        assert res.panoramas("raw", "p", "memory").shape[0] == 16   # reopened from the bag


@pytest.mark.parametrize("damage, message", [
    (lambda p: open(p, "r+b").truncate(os.path.getsize(p) // 2), "not a readable snapshots bag"),
    (lambda p: open(p, "wb").write(b"#ROSBAG V2.0\n" + b"\0" * 64), "not a readable snapshots bag"),
    (lambda p: open(p, "wb").write(b"not a bag at all"), "not a readable snapshots bag"),
])
def test_a_corrupt_bag_is_one_line_naming_the_file(bag, capsys, damage, message):
    tmp, path, _ = bag
    damage(path)
    capsys.readouterr()
    assert run("evaluate", "calibrate", "--memory", path, "--pipeline", str(tmp / "p.yaml")) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and path in err and message in err, err
    assert not os.path.exists(path[:-4] + ".tau.yaml")
    assert os.listdir(tmp / "cache" / "bag-memories") == []     # nothing half unpacked is left


def test_a_bag_without_images_and_a_missing_memory(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("OMNICAM_CACHE", str(tmp_path / "cache"))
    import rosbag
    from std_msgs.msg import String
    with rosbag.Bag(str(tmp_path / "empty.bag"), "w") as b:
        b.write("place", String("A"))
    (tmp_path / "p.yaml").write_text("[]\n")
    assert run("evaluate", "calibrate", "--memory", str(tmp_path / "empty.bag"), "--pipeline",
               str(tmp_path / "p.yaml")) == 2
    assert "empty.bag: no images on topic sensors/omnicamera/image_raw" in capsys.readouterr().err
    assert run("evaluate", "calibrate", "--memory", str(tmp_path / "nothing"), "--pipeline",
               str(tmp_path / "p.yaml")) == 2
    assert "nothing: no such memory folder or snapshots bag" in capsys.readouterr().err
