"""Image aligner core on memories the tests write (panoramas rendered in a seeded world)."""
import math

import numpy as np
import pytest

from rosstuhl_nav import image_aligner, indexer, planner, synthetic
from rosstuhl_nav.storage import Storage

WORLD = synthetic.World(7, avoid=synthetic.route([(0, 0), (6, 0)])[:, :2])


def pano(x, y, yaw):
    """Low-resolution panorama (5 deg/px) stored directly as the 'omnidirectional' image."""
    return WORLD.panorama(x, y, yaw, width=72, height=24, el_min_deg=-40, el_max_deg=50).astype(np.uint8)


def identity(image, info):
    return image


@pytest.fixture(scope="module")
def storage(tmp_path_factory):
    s = Storage(str(tmp_path_factory.mktemp("store")))
    poses = synthetic.route([(0, 0), (6, 0)], step=0.1)
    synthetic.write_session(s, "m", WORLD, poses, {0: "A", 30: "B", 60: "C"}, image_fn=pano)
    return s


def planned(storage, itinerary):
    p = planner.plan(planner.build_graph(indexer.Indexer(storage).scan()[0]), itinerary)
    return image_aligner.load_synthetic_memory(storage, p.segments, p.places, identity), p


def test_segments_concatenate_with_the_junction_once(storage):
    mem, p = planned(storage, ["A", "C"])
    assert p.places == ["A", "B", "C"] and mem.size == 13
    assert mem.place_indexes == [0, 6, 12] and mem.segment_starts == [0, 7]
    assert np.all(np.diff(mem.stamps) > 0) and not mem.reverse.any()
    assert mem.images.shape == (13, 24, 72)


def test_reversed_segments_are_loaded_in_reverse_order(storage):
    fwd, _ = planned(storage, ["A", "C"])
    rev, p = planned(storage, ["C", "A"])
    assert p.places == ["C", "B", "A"] and rev.reverse.all()
    assert np.array_equal(rev.stamps, fwd.stamps[::-1])
    assert np.array_equal(rev.images, fwd.images[::-1])


def test_travel_is_the_odometry_distance_along_the_memory_in_either_direction(storage):
    for itinerary in (["A", "C"], ["C", "A"]):
        mem, _ = planned(storage, itinerary)
        np.testing.assert_allclose(mem.travel(), 0.5 * np.arange(13), atol=0.051)   # a snapshot per 0.5 m
    assert mem.poses[0, :2] == pytest.approx((6.0, 0.0), abs=0.051)
    mem.poses[3] = np.nan                              # a snapshot without odometry: distances unknown
    assert len(mem.travel()) == 0


def test_align_finds_the_snapshot_and_the_heading(storage):
    mem, _ = planned(storage, ["A", "C"])
    al = image_aligner.ImageAligner(identity, idf="sad")
    assert al.load(mem) == (0, 11)
    assert al.set_window(0, -1) == (0, 13)
    # 2.1 m along the route, turned 20 deg to the left of the snapshots.
    idx, headings, idfs, stamps, reverse, offsets, experiences = al.align(pano(2.1, 0.0, math.radians(20)), None)
    assert offsets.shape == idfs.shape and experiences.tolist() == [0] * len(idfs)   # no other experiences
    best = int(np.argmin(idfs))
    assert idx[best] == 4
    assert headings[best] == pytest.approx(math.radians(-20), abs=math.radians(5.1))
    assert stamps[best] == mem.stamps[4]


def test_a_whole_memory_view_of_a_large_memory_goes_through_the_global_index(storage):
    """Above ~global_index_above snapshots the global view sees only the index's candidates; same top-1."""
    mem, _ = planned(storage, ["A", "C"])
    view = pano(2.1, 0.2, math.radians(-65))
    brute = image_aligner.ImageAligner(identity, idf="sad")
    fast = image_aligner.ImageAligner(identity, idf="sad", global_index_above=10, global_candidates=4)
    for al in (brute, fast):
        al.load(mem)
        al.set_window(0, -1)
    assert brute.global_index is None and len(fast.global_index) == 13
    b_idx, b_head, b_idfs, *_ = brute.align(view, None)
    f_idx, f_head, f_idfs, f_stamps, f_rev, f_off, _ = fast.align(view, None)
    assert len(b_idx) == 13 and len(f_idx) == len(f_off) == 4 and np.all(np.diff(f_idx) > 0)
    assert f_idx[np.argmin(f_idfs)] == b_idx[np.argmin(b_idfs)] == 4
    np.testing.assert_allclose(f_idfs, b_idfs[f_idx])
    np.testing.assert_allclose(f_head, b_head[f_idx])
    assert np.array_equal(f_stamps, mem.stamps[f_idx])
    fast.set_window(2, 7)                             # a window, not the whole memory: as before
    assert fast.align(view, None)[0].tolist() == [2, 3, 4, 5, 6]
    fast.unload()
    assert fast.global_index is None


def test_offsets_are_the_per_snapshot_off_route_directions(storage):
    """The batch Tx of every window snapshot is what omnicam.off_route.off_route_direction gives each (the old loop)."""
    from omnicam.off_route import off_route_direction
    mem, _ = planned(storage, ["A", "C"])
    view = pano(2.1, 0.3, math.radians(20))      # beside the route and turned
    for idf, threads in (("sad", 1), ("ssd", 2), ("pld", 1)):
        al = image_aligner.ImageAligner(identity, idf=idf, threads=threads)
        al.load(mem)
        al.set_window(0, -1)
        idx, headings, idfs, stamps, reverse, offsets, _ = al.align(view, None)
        shifts = np.rint(np.asarray(headings) * 72 / (2 * math.pi)).astype(int) % 72
        old = [off_route_direction(view, mem.images[i], int(k), idf=idf, half_width_deg=45.0).tx
               for i, k in zip(idx, shifts)]
        assert offsets.tolist() == old and np.count_nonzero(offsets) > 0
    assert image_aligner.ImageAligner(identity, off_route=False).off_route is False


def test_window_is_clamped_and_bad_plans_are_refused(storage):
    mem, p = planned(storage, ["A", "C"])
    al = image_aligner.ImageAligner(identity)
    assert al.align(np.zeros((24, 72), np.uint8), None) is None      # nothing loaded
    al.load(mem)
    assert al.set_window(-5, 99) == (0, 13)
    assert al.set_window(10, 3) == (10, 13)
    idx, *_ = al.align(pano(5.0, 0, 0), None)
    assert idx.tolist() == [10, 11, 12]
    with pytest.raises(image_aligner.PlanLoadError, match="not found"):
        seg = p.segments[0]
        seg.memory = "gone"
        image_aligner.load_synthetic_memory(storage, [seg], ["A", "B"], identity)
    with pytest.raises(image_aligner.PlanLoadError, match="places"):
        image_aligner.load_synthetic_memory(storage, p.segments, ["A"], identity)
    with pytest.raises(ValueError, match="unknown IDF"):
        image_aligner.ImageAligner(identity, idf="xyz")


def test_a_time_range_outside_every_snapshot_is_refused(storage):
    # Before: LoadMemory answered success with 1 snapshot.
    _, p = planned(storage, ["A", "B"])
    seg = p.segments[0]
    for start, end in ((seg.end + 10 ** 12, seg.end + 2 * 10 ** 12), (0, 10 ** 9)):
        seg.start, seg.end = start, end
        with pytest.raises(image_aligner.PlanLoadError, match="outside its snapshots"):
            image_aligner.load_synthetic_memory(storage, [seg], ["A", "B"], identity)


def test_plans_beyond_the_snapshot_limit_are_refused_before_preprocessing(storage):
    _, p = planned(storage, ["A", "C"])
    calls = []
    with pytest.raises(image_aligner.PlanLoadError, match="more than 10 snapshots"):
        image_aligner.load_synthetic_memory(storage, p.segments, p.places,
                                            lambda im, info: calls.append(1) or im, max_snapshots=10)
    assert calls == []


def test_the_number_of_snapshots_has_no_fixed_limit():
    assert image_aligner.MAX_SNAPSHOTS == 0 and planner.MAX_SNAPSHOTS == 0   # was 20000 in both
    assert image_aligner.available_memory() > 0                               # Linux: MemAvailable


def test_a_plan_beyond_the_available_memory_is_refused_after_one_snapshot(storage):
    _, p = planned(storage, ["A", "C"])
    need = image_aligner.plan_bytes(13, np.zeros((24, 72), np.uint8))
    assert need == 13 * (24 * 72 + 8 * 72 + image_aligner.SNAPSHOT_OVERHEAD_BYTES)
    calls = []
    with pytest.raises(image_aligner.PlanLoadError,
                       match=rf"the plan's 13 snapshots need 0.0 MB of memory \(13 x {need // 13} bytes: "
                             r"\(24, 72\) uint8 preprocessed.* only 0.0 MB are available") as exc:
        image_aligner.load_synthetic_memory(storage, p.segments, p.places, lambda im, info: calls.append(1) or im,
                                            available=lambda: need - 1)
    assert calls == [1] and "\n" not in str(exc.value)
    mem = image_aligner.load_synthetic_memory(storage, p.segments, p.places, identity, available=lambda: need)
    assert mem.size == 13
    unknown = image_aligner.load_synthetic_memory(storage, p.segments, p.places, identity, available=lambda: None)
    assert np.array_equal(unknown.images, mem.images)


def test_a_pipeline_making_snapshots_of_different_sizes_is_refused(storage):
    _, p = planned(storage, ["A", "C"])
    sizes = iter(range(13))
    with pytest.raises(image_aligner.PlanLoadError, match=r"different sizes or types: \(24, 72\) uint8 and "
                                                          r"\(24, 71\) uint8"):
        image_aligner.load_synthetic_memory(storage, p.segments, p.places,
                                            lambda im, info: im[:, :72 - next(sizes)])


def test_an_unload_aborts_a_load_in_flight_within_a_second(storage):
    import threading
    import time
    _, p = planned(storage, ["A", "C"])
    gate = image_aligner.LoadGate()
    outcome = {}

    def slow(image, info):
        time.sleep(0.3)        # 13 snapshots: ~4 s without the abort
        return image

    def load():
        token = gate.begin()
        try:
            image_aligner.load_synthetic_memory(storage, p.segments, p.places, slow, cancelled=gate.cancelled(token))
        except image_aligner.LoadAborted as exc:
            outcome["message"] = str(exc)
        outcome["current"] = gate.current(token)
        outcome["end"] = time.monotonic()

    thread = threading.Thread(target=load)
    thread.start()
    time.sleep(0.5)
    gate.abort("aborted by unload")
    aborted_at = time.monotonic()
    thread.join(5.0)
    assert outcome["message"] == "aborted by unload" and not outcome["current"]
    assert outcome["end"] - aborted_at < 1.0
    # The next load goes through.
    token = gate.begin()
    mem = image_aligner.load_synthetic_memory(storage, p.segments, p.places, identity, cancelled=gate.cancelled(token))
    assert mem.size == 13 and gate.current(token)
