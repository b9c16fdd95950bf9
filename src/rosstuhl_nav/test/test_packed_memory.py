"""Packed memories: the aligner's loads from packs give the snapshots, pictures and IDFs of a load from the bags,
bit for bit, on the real fisheye image and on rendered views; damaged, stale and old packs."""
import json
import os

import cv2
import numpy as np
import pytest
import yaml

from omnicam import models, vca
from omnicam.image_msg import to_image_msg
from rosstuhl_testdata import real_data
from rosstuhl_nav import packed_memory, synthetic
from rosstuhl_nav import storage as st
from rosstuhl_nav.aligner_cascade import AlignerCascade
from rosstuhl_nav.aligner_pictures import SnapshotPictures
from rosstuhl_nav.image_aligner import ImageAligner, ImageAlignerRunner, MemoryRange
from rosstuhl_nav.preprocessing import make_preprocessor
from rosstuhl_nav.stamps import ns_to_time
from rosstuhl_nav.storage import Storage

HERE = os.path.dirname(os.path.abspath(__file__))
with open(os.path.join(HERE, "..", "config", "pipeline_lbp.yaml")) as f:
    DEFAULT = yaml.safe_load(f)["pipeline"]          # the navigation default: LBP P = 7, labels 0 .. 127
FRONT = DEFAULT[:3]                                    # ReducedVerticalFOV, Unwrap, LowResolution
PIPELINES = {
    "lbp_default": (DEFAULT, "pld"),
    "lbp_riu2_p8": (FRONT + [{"LBP": {"points": 8, "radius": 1.0, "type": "RIU2"}}], "pld"),
    "pchl": (FRONT + [{"LBP": {"points": 8, "radius": 1.0, "type": "RIU2"}}, {"PCHL": {"n": 2, "s": 3}}], "sad"),
}
T0 = 1000 * 10 ** 9


def real_views():
    """The real fisheye image (1600 x 1600, OCamCalib) turned about its pole and relit: (images, info msg)."""
    model = models.load_calibration(real_data("fisheye_matsuren", "calib_results_0.txt"))
    grey = cv2.cvtColor(cv2.imread(real_data("fisheye_matsuren", "img0.jpg")), cv2.COLOR_BGR2GRAY)
    pole = tuple(float(c) for c in model.to_msg().pole)
    out = []
    for k, (angle, gain) in enumerate([(0, 1.0), (7, 0.9), (15, 1.1), (31, 1.0), (48, 0.8), (3, 1.2)]):
        turned = cv2.warpAffine(grey, cv2.getRotationMatrix2D(pole, angle, 1.0), grey.shape[::-1])
        out.append(np.clip(turned * gain, 0, 255).astype(np.uint8))
    return out, model.to_msg()


def write_bag(storage, name, images, info):
    """snapshots/<name>.bag of ``images`` 1 s apart from T0 with ``info`` and odometry 0.5 m apart."""
    import rosbag
    from nav_msgs.msg import Odometry
    storage.ensure()
    with rosbag.Bag(storage.bag_path(st.SNAPSHOTS, name), "w") as bag:
        for k, image in enumerate(images):
            t = ns_to_time(T0 + k * 10 ** 9)
            msg = to_image_msg(image)
            msg.header.stamp = t
            bag.write(st.IMAGE_TOPIC, msg, t)
            if info is not None:
                info.header.stamp = t
                bag.write(st.INFO_TOPIC, info, t)
            odom = Odometry()
            odom.header.stamp = t
            odom.pose.pose.position.x, odom.pose.pose.orientation.w = 0.5 * k, 1.0
            bag.write(st.ODOM_TOPIC, odom, t)


@pytest.fixture(scope="module")
def real(tmp_path_factory):
    images, info = real_views()
    s = Storage(str(tmp_path_factory.mktemp("real")))
    write_bag(s, "real", images[:5], info)
    return s, [MemoryRange("real", T0, T0 + 4 * 10 ** 9, False)], images[5], info


@pytest.fixture(scope="module")
def rendered(tmp_path_factory):
    s = Storage(str(tmp_path_factory.mktemp("rendered")))
    poses = synthetic.route([(0, 0), (4, 0), (6, 2)], step=0.1)
    world = synthetic.World(3, avoid=poses[:, :2])
    synthetic.write_session(s, "m", world, poses, {})
    from omnicam.msg import OmniCameraInfo
    view = world.omni_image(2.2, 0.3, 0.1)
    ranges = [MemoryRange("m", 1000 * 10 ** 9, 1000 * 10 ** 9 + len(poses) * 10 ** 8, False),
              MemoryRange("m", 1000 * 10 ** 9, 1000 * 10 ** 9 + 20 * 10 ** 8, True)]   # there and back
    return s, ranges, view, OmniCameraInfo(**synthetic.omni_model())


def runner(storage, spec, idf, packed, cascade=None):
    pre = make_preprocessor(spec)
    logs = []
    r = ImageAlignerRunner(ImageAligner(pre, idf=idf, off_route=True), storage, pre, publish_result=lambda *a: None,
                           publish_layout=lambda layout: None, clock=lambda: 1, log=lambda lv, t: logs.append((lv, t)),
                           release=lambda: None, pictures=SnapshotPictures(120), cascade=cascade,
                           pack_pipeline=spec if packed else None)
    r.start()
    return r, logs


def loaded(storage, ranges, spec, idf, packed, cascade=None):
    r, logs = runner(storage, spec, idf, packed, cascade)
    reply = r.load(ranges, [])
    assert reply.success, reply.message
    r.window(0, -1)
    return r, logs


def same_bits(a, b):
    a, b = np.asarray(a), np.asarray(b)
    return a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()


def assert_same_loads(a, b, view, info, idf):
    """Two runners loaded the same: snapshots, pictures, and every IDF of a view (whole curves too), bit for bit."""
    ma, mb = a.core.memory, b.core.memory
    assert same_bits(ma.images, mb.images) and same_bits(ma.stamps, mb.stamps)
    assert same_bits(ma.poses, mb.poses) and same_bits(ma.reverse, mb.reverse)
    assert ma.memories == mb.memories and ma.segment_starts == mb.segment_starts
    for k in range(ma.size):
        assert same_bits(a.picture(k)[4], b.picture(k)[4])
    out_a, out_b = a.core.align(view, info), b.core.align(view, info)
    for x, y in zip(out_a, out_b):   # indexes, headings, IDFs, stamps, reverse, off-route directions
        assert same_bits(x, y)
    query = a.core.preprocess(view, info)
    curves = vca.rotational_idfs(query, mb.images, idf)
    assert curves.shape == (ma.size, query.shape[1])
    assert np.array_equal(vca.rotational_idfs(query, ma.images, idf), curves)
    return curves


@pytest.mark.parametrize("name", sorted(PIPELINES))
@pytest.mark.parametrize("data", ["real", "rendered"])
def test_packed_loads_give_the_bags_idfs_bit_for_bit(name, data, request):
    storage, ranges, view, info = request.getfixturevalue(data)
    spec, idf = PIPELINES[name]
    from_bag, _ = loaded(storage, ranges, spec, idf, packed=False)
    first, logs = loaded(storage, ranges, spec, idf, packed=True)     # makes the pack
    assert any("0 memories read from packs, 1 packed now" in t for _, t in logs), logs
    again, logs = loaded(storage, ranges, spec, idf, packed=True)     # reads it
    assert any("1 memories read from packs, 0 packed now" in t for _, t in logs), logs
    for packed in (first, again):
        curves = assert_same_loads(from_bag, packed, view, info, idf)
    assert np.ptp(curves) > 0          # the views differ: equal curves are not all one number
    pack = packed_memory.pack_path(storage, ranges[0].memory, again.packs.key)
    header = json.loads(open(pack, "rb").read().split(b"\n")[1])
    nav = header["layers"][0]["codec"]
    stack = from_bag.core.memory.images
    assert nav["dtype"] == stack.dtype.name and tuple(nav["shape"]) == stack.shape[1:]
    if name == "lbp_default":
        assert nav["encoding"] == "planes" and nav["bits"] <= 7
    elif name == "lbp_riu2_p8":
        assert nav["encoding"] == "planes" and nav["bits"] <= 4
    else:   # PCHL's float32 counts: a quarter of their bytes at most
        assert nav["encoding"] == "planes" and nav["bits"] <= 8


def test_a_cascade_stage_is_packed_too(rendered):
    storage, ranges, view, info = rendered
    spec, idf = PIPELINES["lbp_default"]
    stages = [dict(name="nav", pipeline=spec, idf=idf, tau=10.0),
              dict(name="pchl", pipeline=PIPELINES["pchl"][0], idf="sad", tau=5.0)]
    runs = [loaded(storage, ranges, spec, idf, packed, AlignerCascade(stages, make_preprocessor))[0]
            for packed in (False, True, True)]
    for r in runs[1:]:
        assert_same_loads(runs[0], r, view, info, idf)
        for x, y in zip(runs[0].cascade.compare(view, info, np.arange(5)), r.cascade.compare(view, info, np.arange(5))):
            assert same_bits(x.idfs, y.idfs) and same_bits(x.headings, y.headings)


def test_old_memories_load_and_damaged_or_stale_packs_are_rebuilt(tmp_path, rendered):
    _, ranges, view, info = rendered
    storage = Storage(str(tmp_path))
    images, binfo = real_views()
    write_bag(storage, "old", images[:3], binfo)     # a memory recorded before packs: a bag alone
    rng = [MemoryRange("old", T0, T0 + 2 * 10 ** 9, False)]
    spec, idf = PIPELINES["lbp_default"]
    from_bag, _ = loaded(storage, rng, spec, idf, packed=False)
    r, logs = loaded(storage, rng, spec, idf, packed=True)
    path = packed_memory.pack_path(storage, "old", r.packs.key)
    assert os.path.isfile(path)
    data = bytearray(open(path, "rb").read())
    header = json.loads(data.split(b"\n")[1])
    data[len(data) - (header["count"] - 1) * header["record_bytes"] + 100] ^= 1   # a bit of snapshot 1's payload
    open(path, "wb").write(bytes(data))
    with pytest.raises(packed_memory.PackError, match=rf"{path}: snapshot 1 \(stamp 1001.000000000 s\): checksum"):
        packed_memory.read_pack(path, r.packs.key, packed_memory.bag_stamp(storage.bag_path(st.SNAPSHOTS, "old")))
    r, logs = loaded(storage, rng, spec, idf, packed=True)
    assert any(lv == "notice" and "snapshot 1" in t and "rebuilding it from the bag" in t for lv, t in logs), logs
    assert_same_loads(from_bag, r, images[5], binfo, idf)
    # Truncated, another version, another state of the bag: read from the bag again, the same snapshots.
    for change, notice in [(lambda d: d[:-10], "truncated"),
                           (lambda d: d.replace(b'"version": 1', b'"version": 2', 1), None)]:
        changed = change(open(path, "rb").read())
        open(path, "wb").write(changed)
        r, logs = loaded(storage, rng, spec, idf, packed=True)
        notices = [t for lv, t in logs if lv == "notice"]
        assert (notice in notices[0]) if notice else not notices, notices
        assert any("1 packed now" in t for _, t in logs)
        assert_same_loads(from_bag, r, images[5], binfo, idf)
    os.utime(storage.bag_path(st.SNAPSHOTS, "old"), ns=(1, 1))
    r, logs = loaded(storage, rng, spec, idf, packed=True)
    assert any("1 packed now" in t for _, t in logs) and not [t for lv, t in logs if lv == "notice"]


def test_a_pack_that_cannot_be_written_costs_no_load(tmp_path):
    storage = Storage(str(tmp_path))
    images, info = real_views()
    write_bag(storage, "m", images[:2], info)
    rng = [MemoryRange("m", T0, T0 + 10 ** 9, False)]
    spec, idf = PIPELINES["lbp_riu2_p8"]
    r, _ = runner(storage, spec, idf, packed=True)
    os.makedirs(os.path.join(packed_memory.pack_path(storage, "m", r.packs.key), "in-the-way"))
    reply = r.load(rng, [])
    assert reply.success and reply.size == 2
    from_bag, _ = loaded(storage, rng, spec, idf, packed=False)
    r, logs = loaded(storage, rng, spec, idf, packed=True)
    assert any(lv == "notice" and "not written" in t for lv, t in logs), logs
    assert_same_loads(from_bag, r, images[5], info, idf)


def test_snapshots_of_different_sizes_load_from_the_bag_with_a_notice(tmp_path):
    storage = Storage(str(tmp_path))
    images, _ = real_views()
    write_bag(storage, "m", [images[0][:400, :400], images[1][:300, :500]], None)   # panoramas of two sizes
    r, logs = runner(storage, [], "sad", packed=True)
    reply = r.load([MemoryRange("m", T0, T0 + 10 ** 9, False)], [])
    assert not reply.success and "different sizes" in reply.message   # what a load from the bag says
    assert any(lv == "notice" and "loading from the bags" in t for lv, t in logs), logs


@pytest.mark.parametrize("header,why", [
    (b"NOT-A-PACK\n{}\n", "not a packed memory"),
    (packed_memory.MAGIC + b"{nope\n", "not JSON"),
    (packed_memory.MAGIC + b'{"version": 1}\n', "bad header"),
    (packed_memory.MAGIC + b"{}", "header line missing")])
def test_a_broken_header_is_one_line_naming_the_file(tmp_path, header, why):
    path = str(tmp_path / "x.pack")
    open(path, "wb").write(header)
    with pytest.raises(packed_memory.PackError, match=why) as e:
        packed_memory.read_pack(path, "k", (0, 0))
    assert str(e.value).startswith(path) and "\n" not in str(e.value)


def test_every_bad_file_is_a_pack_error_or_a_rebuild(tmp_path):
    """Not a regular file (a directory, a FIFO with no writer, /dev/zero), garbage, flipped bytes, padding."""
    storage = Storage(str(tmp_path))
    images, info = real_views()
    write_bag(storage, "m", images[:2], info)
    spec, idf = PIPELINES["lbp_riu2_p8"]
    r, _ = loaded(storage, [MemoryRange("m", T0, T0 + 10 ** 9, False)], spec, idf, packed=True)
    path = packed_memory.pack_path(storage, "m", r.packs.key)
    good = open(path, "rb").read()
    bag = packed_memory.bag_stamp(storage.bag_path(st.SNAPSHOTS, "m"))
    flipped = bytes(b ^ 0xFF if k % 16 == 5 else b for k, b in enumerate(good))
    for content in (b"\x00" * 4096, os.urandom(4096), good[:len(good) // 2], flipped, good + b" " * (8 << 20)):
        open(path, "wb").write(content)
        with pytest.raises(packed_memory.PackError) as e:
            packed_memory.read_pack(path, r.packs.key, bag)
        assert str(e.value).startswith(path) and "\n" not in str(e.value)
    for make in (os.mkdir, os.mkfifo, lambda p: os.symlink("/dev/zero", p)):
        os.remove(path) if not os.path.isdir(path) or os.path.islink(path) else os.rmdir(path)
        make(path)
        with pytest.raises(packed_memory.PackError, match="not a regular file"):
            packed_memory.read_pack(path, r.packs.key, bag)
        reply = r.load([MemoryRange("m", T0, T0 + 10 ** 9, False)], [])   # from the bag, with a notice
        assert reply.success and reply.size == 2


def test_memory_pack_makes_the_pack_the_aligner_reads(tmp_path, capsys):
    from rosstuhl_nav import cli
    storage = Storage(str(tmp_path))
    images, info = real_views()
    write_bag(storage, "m", images[:3], info)
    pipeline_file = os.path.join(HERE, "..", "config", "pipeline_lbp.yaml")
    assert cli.main(["--storage", storage.root, "pack", "--pipeline", pipeline_file, "m"]) == 0
    line = capsys.readouterr().out
    assert line.startswith("m: 3 snapshots packed in "), line
    assert "2646 bytes per snapshot (3024 as loaded, uint8 (21, 144), planes 7 bits)" in line, line
    assert cli.main(["--storage", storage.root, "pack", "--pipeline", pipeline_file, "m"]) == 0
    assert "already packed" in capsys.readouterr().out
    spec, idf = PIPELINES["lbp_default"]
    pre = make_preprocessor(spec)
    logs = []
    r = ImageAlignerRunner(ImageAligner(pre, idf=idf), storage, pre, publish_result=lambda *a: None,
                           publish_layout=lambda layout: None, clock=lambda: 1, log=lambda lv, t: logs.append(t),
                           pictures=SnapshotPictures(), pack_pipeline=spec)   # the node's defaults
    assert r.load([MemoryRange("m", T0, T0 + 2 * 10 ** 9, False)], []).success
    assert any("1 memories read from packs, 0 packed now" in t for t in logs), logs
    assert cli.main(["--storage", storage.root, "pack", "--pipeline", pipeline_file, "nothing"]) == 2
    assert "nothing.bag: no such snapshots bag" in capsys.readouterr().err


def test_calibrating_a_memory_packs_it_for_the_aligner(tmp_path):
    """What the recorder does after a demonstration (memory_tau) leaves the pack the default aligner reads."""
    from rosstuhl_nav import memory_tau
    storage = Storage(str(tmp_path))
    images, info = real_views()
    write_bag(storage, "m", images[:5], info)
    spec, idf = PIPELINES["lbp_default"]
    views, positions = memory_tau.taught_views(storage, "m", spec)
    from_bag, _ = loaded(storage, [MemoryRange("m", T0, T0 + 4 * 10 ** 9, False)], spec, idf, packed=False)
    assert same_bits(views, from_bag.core.memory.images) and same_bits(positions, from_bag.core.memory.poses[:, :2])
    pre = make_preprocessor(spec)
    logs = []
    r = ImageAlignerRunner(ImageAligner(pre, idf=idf), storage, pre, publish_result=lambda *a: None,
                           publish_layout=lambda layout: None, clock=lambda: 1, log=lambda lv, t: logs.append(t),
                           pictures=SnapshotPictures(), pack_pipeline=spec)
    assert r.load([MemoryRange("m", T0, T0 + 4 * 10 ** 9, False)], []).success
    assert any("1 memories read from packs, 0 packed now" in t for t in logs), logs


@pytest.fixture(scope="module")
def taught_twice(tmp_path_factory):
    """Memories 'a' and 'b' of one 5 m route (b's views 0.1 m to the left); the plan is on 'a', 'b' is its
    experience, so 'b' is loaded only as an experience."""
    s = Storage(str(tmp_path_factory.mktemp("twice")))
    poses = synthetic.route([(0, 0), (5, 0)], step=0.1)
    world = synthetic.World(5, avoid=poses[:, :2])
    synthetic.write_session(s, "a", world, poses, {})
    shifted = poses.copy()
    shifted[:, 1] += 0.1
    synthetic.write_session(s, "b", world, shifted, {}, t0=5000.0)
    plan = [MemoryRange("a", 1000 * 10 ** 9, 1000 * 10 ** 9 + len(poses) * 10 ** 8, False)]
    experience = (0, MemoryRange("b", 5000 * 10 ** 9, 5000 * 10 ** 9 + len(poses) * 10 ** 8, False))
    return s, plan, experience


def test_an_experience_loads_from_its_pack_bit_for_bit(taught_twice):
    """An experience is read through the pack store too (a bag load of it costs about 50 times the CPU)."""
    storage, plan, experience = taught_twice
    spec, idf = PIPELINES["lbp_default"]
    loads = {}
    for packed in (False, True, True):        # from the bags; packs made now; packs read
        r, logs = runner(storage, spec, idf, packed)
        reply = r.load(plan, [], [experience])
        assert reply.success, reply.message
        loads.setdefault(packed, []).append((r, logs))
    (bag, _), = loads[False]
    (first, _), (again, logs) = loads[True]
    assert os.path.exists(packed_memory.pack_path(storage, "b", first.packs.key))   # packed by the experience load
    assert not [t for lv, t in logs if lv == "notice"], logs
    for r in (first, again):
        [eb], [ep] = bag.core.experiences, r.core.experiences
        assert (ep.number, ep.name, ep.segment, ep.lo, ep.hi) == (eb.number, eb.name, eb.segment, eb.lo, eb.hi)
        assert np.array_equal(ep.mapping, eb.mapping)
        assert same_bits(ep.memory.images, eb.memory.images) and same_bits(ep.memory.poses, eb.memory.poses)
        assert same_bits(ep.memory.stamps, eb.memory.stamps)
    assert np.ptp(bag.core.experiences[0].memory.images) > 0


def test_a_pack_keeps_each_snapshots_camera_and_refuses_a_bad_cameras_field(rendered):
    """The camera infos (knowledge transfer checks them) come back from the pack as the bag has them."""
    storage, ranges, view, info = rendered
    spec, idf = PIPELINES["lbp_riu2_p8"]
    r, _ = loaded(storage, ranges, spec, idf, packed=True)
    path = packed_memory.pack_path(storage, "m", r.packs.key)
    pack = packed_memory.read_pack(path, r.packs.key, packed_memory.bag_stamp(storage.bag_path(st.SNAPSHOTS, "m")))
    records = pack.records("m")
    assert len(pack.cameras) == 1 and all(rec[2] is not None for rec in records)
    assert all(rec[2].header.stamp.to_nsec() == rec[0] for rec in records)
    from rosstuhl_nav.image_aligner import read_snapshots
    from_bag = read_snapshots(storage.bag_path(st.SNAPSHOTS, "m"))
    assert [packed_memory.info_fields(rec[2]) for rec in records] == [packed_memory.info_fields(b[2]) for b in from_bag]
    data = open(path, "rb").read()
    head, body = data[len(packed_memory.MAGIC):].split(b"\n", 1)
    header = json.loads(head)
    for field, value in [("cameras", "one"), ("camera_of", [5] * header["count"]), ("camera_of", [0]),
                         ("cameras", [{"no_such_field": 1}])]:
        bad = dict(header, **{field: value})
        with open(path, "wb") as f:
            f.write(packed_memory.MAGIC + json.dumps(bad).encode() + b"\n" + body)
        with pytest.raises(packed_memory.PackError, match="bad header"):
            packed_memory.read_pack(path, r.packs.key, packed_memory.bag_stamp(storage.bag_path(st.SNAPSHOTS, "m")))
    os.remove(path)
