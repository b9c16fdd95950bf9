"""The image_aligner node's runner (services, camera infos, views) with fake publishers and clock."""
import threading
import time

import numpy as np
import pytest
from omnicam.image_msg import to_image_msg

from rosstuhl_nav import image_aligner, indexer, planner, synthetic
from rosstuhl_nav.image_aligner import ImageAlignerRunner, InfoCache, AlignerLayout, MemoryRange
from rosstuhl_nav.storage import Storage
from rosstuhl_nav.synthetic import tiny_image


def identity(image, info):
    return image


@pytest.fixture(scope="module")
def storage(tmp_path_factory):
    """A 6 m route with places A (0 m), B (3 m), C (6 m): 13 snapshots 0.5 m apart, grey level = x [dm]."""
    s = Storage(str(tmp_path_factory.mktemp("store")))
    synthetic.write_session(s, "m", None, synthetic.route([(0, 0), (6, 0)], step=0.1), {0: "A", 30: "B", 60: "C"},
                            image_fn=tiny_image)
    return s


class Fakes:
    """Publishers, clock and log of the runner: records everything."""

    def __init__(self):
        self.results, self.layouts, self.logs, self.released = [], [], [], 0
        self.now = 100

    def clock(self):
        self.now += 1
        return self.now

    def release(self):
        self.released += 1


def make_runner(storage, preprocess=identity, **kw):
    f = Fakes()
    runner = ImageAlignerRunner(image_aligner.ImageAligner(preprocess, off_route=False), storage, preprocess,
                                publish_result=lambda header, out, *stages: f.results.append((header, out, *stages)),
                                publish_layout=f.layouts.append, clock=f.clock,
                                log=lambda level, text: f.logs.append((level, text)), release=f.release, **kw)
    runner.start()
    return runner, f


def ranges(storage, itinerary):
    p = planner.plan(planner.build_graph(indexer.Indexer(storage).scan()[0]), itinerary)
    return [MemoryRange(s.memory, s.start, s.end, s.reverse) for s in p.segments], p.places


def view(x, stamp_ns):
    msg = to_image_msg(tiny_image(x, 0.0, 0.0))
    msg.header.stamp.secs, msg.header.stamp.nsecs = divmod(stamp_ns, 10**9)
    return msg


def test_runner_loads_publishes_the_layout_and_aligns_each_view(storage):
    runner, f = make_runner(storage)
    assert f.layouts == [AlignerLayout()]                              # start: nothing loaded
    assert runner.window(0, 5) == (False, "no memory loaded", 0, 0)
    segs, places = ranges(storage, ["C", "A"])
    reply = runner.load(segs, places)
    assert ((reply.success, reply.message, reply.size, reply.place_indexes, reply.stamp)
            == (True, "", 13, [0, 6, 12], 101))
    layout = f.layouts[-1]
    assert layout.travel == pytest.approx([0.5 * k for k in range(13)])    # the snapshots' odometry, 0.5 m apart
    assert layout.poses.shape == (13, 7)     # each snapshot's pose: route views draw the plan without the bags
    assert np.hypot(*np.diff(layout.poses[:, :2], axis=0).T) == pytest.approx(0.5)   # as the travel says
    msg_poses = image_aligner.layout_msg(layout).poses
    assert [(p.position.x, p.position.y, p.orientation.w) for p in msg_poses] == \
        [tuple(row) for row in layout.poses[:, [0, 1, 6]]]
    layout.travel = []
    assert layout.ranges == segs             # the localizer finds each memory's tau file by name
    layout.ranges = []
    assert layout == AlignerLayout(101, 13, ["C", "B", "A"], [0, 6, 12], [0, 7], [True, True])
    assert f.logs == [("info", "loaded 13 snapshots from 2 segments")]
    assert runner.window(-3, 99) == (True, "", 0, 13)
    msg = view(2.0, 5 * 10**9)
    runner.on_image(msg)
    header, (idx, headings, idfs, stamps, reverse, offsets, experiences) = f.results[-1]
    assert header is msg.header and reverse.all() and len(offsets) == 0 and not experiences.any()
    assert idx[int(np.argmin(idfs))] == 8                       # 2 m from A, travelled from C: 12 - 4


def test_a_plan_that_would_not_fit_in_memory_is_answered_and_nothing_is_loaded(storage):
    runner, f = make_runner(storage, available=lambda: 1000)
    reply = runner.load(*ranges(storage, ["C", "A"]))
    assert not reply.success and reply.size == 0
    assert reply.message.startswith("the plan's 13 snapshots need") and "only 0.0 MB are available" in reply.message
    assert runner.core.memory is None and f.layouts == [AlignerLayout()]


def test_runner_unload_empties_releases_and_says_so(storage):
    runner, f = make_runner(storage)
    runner.load(*ranges(storage, ["A", "C"]))
    reply = runner.load([], [])
    assert (reply.success, reply.message, reply.size, reply.stamp) == (True, "unloaded", 0, 102)
    assert f.layouts[-1] == AlignerLayout(102) and f.released == 1 and runner.core.memory is None
    runner.on_image(view(2.0, 1))
    assert f.results == []                                      # nothing loaded: no result


def test_runner_load_failures_are_answered_not_raised(storage):
    runner, f = make_runner(storage)
    segs, places = ranges(storage, ["A", "C"])
    segs[0].memory = "gone"
    reply = runner.load(segs, places)
    assert not reply.success and "memory 'gone' not found" in reply.message
    bad, f2 = make_runner(storage, preprocess=lambda image, info: 1 / 0)
    reply = bad.load(*ranges(storage, ["A", "C"]))
    assert (reply.success, reply.message) == (False, "preprocessing the snapshots failed: ZeroDivisionError: "
                                                     "division by zero")
    assert f.layouts == [AlignerLayout()] and f2.layouts == [AlignerLayout()]   # a failed load publishes no layout


def test_runner_unload_aborts_a_load_in_flight(storage):
    started = threading.Event()

    def slow(image, info):
        started.set()
        time.sleep(0.2)
        return image
    runner, f = make_runner(storage, preprocess=slow)
    box = {}
    t = threading.Thread(target=lambda: box.setdefault("reply", runner.load(*ranges(storage, ["A", "C"]))))
    t.start()
    assert started.wait(5.0)
    runner.load([], [])
    t.join(5.0)
    assert (box["reply"].success, box["reply"].message) == (False, "aborted by unload")
    assert ("info", "load aborted by unload") in f.logs and runner.core.memory is None


def test_runner_drops_bad_views_and_failed_alignments_with_a_warning(storage):
    runner, f = make_runner(storage)
    runner.load(*ranges(storage, ["A", "C"]))
    broken = view(1.0, 1)
    broken.data = broken.data[:10]
    runner.on_image(broken)
    assert f.results == [] and f.logs[-1][0] == "warn" and f.logs[-1][1].startswith("dropped an image: ")
    runner.on_image(to_image_msg(np.zeros((5, 5), np.uint8)))   # the wrong size for the memory
    assert f.results == [] and f.logs[-1][0] == "warn" and f.logs[-1][1].startswith("alignment failed: ")


def test_runner_passes_each_view_the_camera_info_of_its_stamp(storage):
    seen = []
    runner, f = make_runner(storage, preprocess=lambda image, info: seen.append(info) or image)
    runner.load(*ranges(storage, ["A", "C"]))
    seen.clear()
    runner.on_image(view(1.0, 7))
    runner.on_info(7, "info@7")
    runner.on_info(8, "info@8")
    runner.on_image(view(1.0, 7))
    runner.on_image(view(1.0, 9))                                # no info of its own: the newest
    assert seen == [None, "info@7", "info@8"]


def test_info_cache_keeps_the_newest_and_evicts_the_oldest_heard():
    cache = InfoCache(size=3)
    assert cache.get(1) is None
    for stamp in (5, 1, 9, 2):
        cache.put(stamp, f"i{stamp}")
    assert cache.get(5) == "i2"          # evicted: the newest instead
    assert [cache.get(s) for s in (1, 9, 2)] == ["i1", "i9", "i2"]


def test_converters_to_and_from_messages(storage):
    from rosstuhl_nav.msg import MemorySegment
    from rosstuhl_nav.stamps import ns_to_time
    from std_msgs.msg import Header
    msgs = [MemorySegment("m", ns_to_time(10**9 + 5), ns_to_time(3 * 10**9), True)]
    assert image_aligner.ranges_from_msgs(msgs) == [MemoryRange("m", 10**9 + 5, 3 * 10**9, True)]
    layout = image_aligner.layout_msg(AlignerLayout(ns_to_time(7), 3, ["A", "B"], [0, 2], [0], [False], [0, 1, 2.5],
                                                    image_aligner.ranges_from_msgs(msgs)))
    assert image_aligner.ranges_from_msgs(layout.segments) == image_aligner.ranges_from_msgs(msgs)
    assert (layout.header.stamp.to_nsec(), layout.size, layout.places, layout.place_indexes,
            layout.segment_starts, layout.segment_reverse, layout.travel) == (7, 3, ["A", "B"], [0, 2], [0], [False],
                                                                              [0, 1, 2.5])
    assert image_aligner.layout_msg(AlignerLayout()).header.stamp.to_nsec() == 0
    assert image_aligner.layout_msg(AlignerLayout()).poses == []
    header = Header(stamp=ns_to_time(42))
    out = (np.array([3, 4]), np.array([0.5, -0.25]), np.array([1.0, 2.0]), np.array([10**9 + 1, 2 * 10**9]),
           np.array([False, True]), np.array([0.1, -0.2]), np.array([0, 2]))
    r = image_aligner.result_msg(header, out)
    assert r.header is header and r.indexes == [3, 4] and r.headings == [0.5, -0.25] and r.idfs == [1.0, 2.0]
    assert [s.to_nsec() for s in r.stamps] == [10**9 + 1, 2 * 10**9] and r.reverse == [False, True]
    assert r.offsets == pytest.approx([0.1, -0.2]) and r.experiences == [0, 2]


def test_a_load_with_a_cascade_reads_each_bag_once_and_every_view_is_compared_in_every_stage(storage, monkeypatch):
    from rosstuhl_nav import bag_io
    from rosstuhl_nav.aligner_cascade import AlignerCascade
    reads = []
    real = bag_io.read_all
    monkeypatch.setattr(bag_io, "read_all", lambda path, *a, **kw: reads.append(path) or real(path, *a, **kw))
    stages = [dict(name="nav", pipeline=[], idf="sad", tau=1.0),
              dict(name="halved", pipeline=["h"], idf="sad", tau=2.0)]
    cascade = AlignerCascade(stages, lambda spec: lambda image, info: np.asarray(image, np.float32) / 2)
    runner, f = make_runner(storage, cascade=cascade)
    segs, places = ranges(storage, ["A", "C", "A"])          # the one memory twice, forward and back
    reads.clear()                                             # (the indexer's and planner's reads)
    assert runner.load(segs, places).success
    assert reads == [storage.bag_path("snapshots", "m")]      # one read of the goal's bag, for every stage
    runner.on_image(view(2.0, 5 * 10**9))
    header, out, (stage,) = f.results[-1]
    assert stage.name == "halved" and len(stage.idfs) == len(out[0])
    assert int(out[0][np.argmin(stage.idfs)]) == int(out[0][np.argmin(out[2])])   # both stages find the same place
    runner.load([], [])
    runner.on_image(view(2.0, 6 * 10**9))
    assert len(f.results) == 1 and not cascade.ready          # unloaded: no view compared, the stages forgotten


def test_one_read_of_the_bags_gives_navigation_pictures_and_taus(storage, monkeypatch):
    """The aligner is the one reader of a goal's snapshots: the GUI's pictures and the localizer's taus come from it."""
    from rosstuhl_nav import bag_io
    from rosstuhl_nav.aligner_pictures import SnapshotPictures
    reads = []
    real = bag_io.read_all
    monkeypatch.setattr(bag_io, "read_all", lambda path, *a, **kw: reads.append(path) or real(path, *a, **kw))
    asked = []

    def taus(names):
        asked.append(list(names))
        return [2.5] * len(names), ["m: tau 2.5 from m.tau.yaml", "x: no tau file"]
    runner, f = make_runner(storage, pictures=SnapshotPictures(width=4), memory_taus=taus)
    assert runner.picture(0)[:2] == (False, "no plan loaded")
    segs, places = ranges(storage, ["A", "C", "A"])
    reads.clear()
    assert runner.load(segs, places).success
    assert reads == [storage.bag_path("snapshots", "m")]
    layout = f.layouts[-1]
    assert asked == [["m"] * 4] and layout.segment_taus == [2.5] * 4        # A B C B A: four segments
    assert image_aligner.layout_msg(layout).segment_taus == [2.5] * 4
    assert ("info", "tau of memory m: tau 2.5 from m.tau.yaml") in f.logs
    assert ("notice", "tau of memory x: no tau file") in f.logs
    ok, message, stamp, reverse, image = runner.picture(20)     # 2 m back from C: 8 x 8 grey 20 -> 4 x 4
    assert (ok, message, stamp, reverse, image.shape) == (True, "", layout.stamp, True, (4, 4))
    assert (image == image.flat[0]).all()
    assert runner.picture(25)[:2] == (False, "snapshot 25 outside the loaded plan's 0..24")
    runner.load([], [])
    assert runner.picture(0)[:3] == (False, "no plan loaded", f.layouts[-1].stamp)


def test_the_memory_check_counts_what_is_kept_beside_the_navigation_snapshots(storage):
    from rosstuhl_nav.aligner_pictures import SnapshotPictures
    segs, places = ranges(storage, ["C", "A"])
    alone = image_aligner.plan_bytes(13, np.zeros((8, 8), np.uint8))
    runner, _ = make_runner(storage, available=lambda: alone)
    assert runner.load(segs, places).success
    runner, _ = make_runner(storage, available=lambda: alone, pictures=SnapshotPictures(width=64))  # 64 x 64 each
    reply = runner.load(segs, places)
    assert not reply.success and "4096 beside it (cascade stages, pictures)" in reply.message
