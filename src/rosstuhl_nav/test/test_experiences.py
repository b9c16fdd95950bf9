"""Multi-experience memories: the planner's experiences, lining them up, the best per view, and the aligner,
localizer and server carrying them (rosstuhl_nav.experiences; docs/navigation.md, "Multi-experience memories")."""
import math

import numpy as np
import pytest

from rosstuhl_nav import experiences as ex
from rosstuhl_nav import image_aligner, indexer, planner, synthetic
from rosstuhl_nav.image_aligner import ImageAligner, ImageAlignerRunner, MemoryRange
from rosstuhl_nav.localizer import Localizer, LocalizerParams, LocalizerRunner
from rosstuhl_nav.storage import Storage


# -- lining an experience up with its segment -----------------------------------------------------------
@pytest.mark.parametrize("starts, size, segment, span", [
    ([0], 5, 0, (0, 0, 4)),
    ([0, 7], 13, 0, (0, 0, 6)),
    ([0, 7], 13, 1, (6, 7, 12)),     # the junction (6) is where segment 1 starts along the route
    ([0, 3, 4], 9, 1, (2, 3, 3)),    # a segment of one snapshot beyond its junction
    ([], 4, 0, (0, 0, 3)),           # no segment starts: one segment
])
def test_segment_span(starts, size, segment, span):
    assert ex.segment_span(starts, size, segment) == span


@pytest.mark.parametrize("starts, size, segment", [([0, 7], 13, 2), ([0, 7], 13, -1), ([0, 5], 5, 1)])
def test_segment_span_refuses_what_is_not_a_segment(starts, size, segment):
    with pytest.raises(ValueError):
        ex.segment_span(starts, size, segment)


@pytest.mark.parametrize("travel, ref, indexes, expected", [
    ([0.0, 0.5, 1.0, 2.0], 0, [0, 1, 2, 3], [0, 0.25, 0.5, 1]),
    ([0.0, 0.5, 1.0, 2.0], 1, [1, 2, 3], [0, 1 / 3, 1]),
    ([], 0, [0, 1, 2, 3, 4], [0, 0.25, 0.5, 0.75, 1]),            # no odometry: snapshot counts
    ([3.0, 3.0, 3.0], 0, [0, 1, 2], [0, 0, 1]),                    # a chair that stood: no length
    ([0.0], 0, [0], [1]),                                          # one snapshot
])
def test_fractions_along_a_span(travel, ref, indexes, expected):
    assert ex.fractions(travel, ref, indexes) == pytest.approx(expected)


@pytest.mark.parametrize("plan, experience, expected", [
    ([0, 0.5, 1], [0, 0.5, 1], [0, 1, 2]),                         # the same spacing: one to one
    ([0, 0.25, 0.5, 0.75, 1], [0, 0.5, 1], [0, 0, 1, 1, 2]),      # ties go to the earlier snapshot
    ([0, 0.3, 1], [0, 0.2, 0.45, 1], [0, 1, 3]),
    ([0, 1], [0], [0, 0]),                                         # a one-snapshot experience
    ([0, 0.6, 1], [0, 0.1, 0.2, 0.9, 1], [0, 3, 4]),
])
def test_match_fractions_takes_the_nearest(plan, experience, expected):
    assert ex.match_fractions(plan, experience).tolist() == expected


def test_experience_mapping_uses_each_teachings_own_odometry():
    # Plan: two segments of 0.5 m snapshots (junction 4 shared); the experience of segment 1 was taught with
    # odometry 10 % long (0.55 m per snapshot): fractions line it up where raw metres would drift.
    plan_travel = 0.5 * np.arange(9)
    lo, hi, mapping = ex.experience_mapping(plan_travel, [0, 5], 9, 1, 0.55 * np.arange(5), 5)
    assert (lo, hi, mapping.tolist()) == (5, 8, [1, 2, 3, 4])
    # A longer experience drive of the same segment (7 snapshots for the plan's 5, from 4 to 8).
    lo, hi, mapping = ex.experience_mapping(plan_travel, [0, 5], 9, 1, 0.35 * np.arange(7), 7)
    assert (lo, hi, mapping.tolist()) == (5, 8, [1, 3, 4, 6])    # 0.25 lies between 1/6 and 2/6: the earlier
    # Odometry unknown on either side: snapshot counts for both.
    lo, hi, mapping = ex.experience_mapping([], [0, 5], 9, 0, 0.5 * np.arange(9), 9)
    assert (lo, hi, mapping.tolist()) == (0, 4, [0, 2, 4, 6, 8])
    with pytest.raises(ValueError):
        ex.experience_mapping(plan_travel, [0, 5], 9, 1, [], 0)


# -- the best experience of a view ----------------------------------------------------------------------
def comparison(number, name, entries, idfs, headings=None, offsets=()):
    entries = np.asarray(entries)
    headings = np.full(len(entries), 0.1 * number) if headings is None else headings
    return ex.Comparison(number, name, entries, np.asarray(idfs, float), np.asarray(headings, float),
                         np.asarray(offsets, float))


PLAN_IDFS, PLAN_HEADINGS, PLAN_OFFSETS = [30.0, 20.0, 25.0, 40.0], [0.0, 0.0, 0.0, 0.0], [1.0, 1.0, 1.0, 1.0]


@pytest.mark.parametrize("comparisons, idfs, numbers", [
    ([], PLAN_IDFS, [0, 0, 0, 0]),                                                  # the plan alone
    ([comparison(1, "dusk", [0, 1, 2, 3], [12, 8, 14, 30])], [12, 8, 14, 30], [1, 1, 1, 1]),   # dusk wins
    ([comparison(1, "dusk", [0, 1, 2, 3], [22, 21, 24, 30])], PLAN_IDFS, [0, 0, 0, 0]),  # the plan's best is lower
    ([comparison(1, "dusk", [0, 1, 2, 3], [20, 25, 26, 30])], PLAN_IDFS, [0, 0, 0, 0]),  # a tie: the plan's
    # Two experiences: the lower best wins, whole; the other leaves no entry.
    ([comparison(1, "dusk", [0, 1, 2, 3], [15, 12, 16, 20]), comparison(2, "night", [0, 1, 2, 3], [14, 9, 18, 19])],
     [14, 9, 18, 19], [2, 2, 2, 2]),
    # A winner that covers part of the window (its segment ends): the rest stays the plan's.
    ([comparison(1, "dusk", [2, 3], [5, 9])], [30, 20, 5, 9], [0, 0, 1, 1]),
    # Two segments' experiences of one memory compete together.
    ([comparison(1, "dusk", [0, 1], [18, 19]), comparison(2, "dusk", [2, 3], [10, 11]),
      comparison(3, "night", [0, 1, 2, 3], [12, 13, 14, 15])], [18, 19, 10, 11], [1, 1, 2, 2]),
    ([comparison(1, "dusk", [], [])], PLAN_IDFS, [0, 0, 0, 0]),                     # covers nothing here
    # Equal bests of two experiences: the earlier one.
    ([comparison(2, "night", [0, 1, 2, 3], [9, 9, 9, 9]), comparison(1, "dusk", [0, 1, 2, 3], [9, 10, 10, 10])],
     [9, 10, 10, 10], [1, 1, 1, 1]),
])
def test_best_experience_of_a_view(comparisons, idfs, numbers):
    out_idfs, out_headings, out_offsets, out_numbers = ex.best_experience(PLAN_IDFS, PLAN_HEADINGS, PLAN_OFFSETS,
                                                                          comparisons)
    assert out_idfs.tolist() == idfs and out_numbers.tolist() == numbers
    assert out_headings.tolist() == pytest.approx([0.1 * n for n in numbers])   # headings come with their IDFs
    assert out_offsets.tolist() == PLAN_OFFSETS            # these comparisons carry no off-route directions


def test_best_experience_takes_the_winners_offsets_and_leaves_the_inputs_alone():
    idfs = np.array(PLAN_IDFS)
    out = ex.best_experience(idfs, PLAN_HEADINGS, PLAN_OFFSETS, [comparison(1, "d", [1, 2], [3, 4], offsets=[-2, -3])])
    assert out[2].tolist() == [1.0, -2.0, -3.0, 1.0] and idfs.tolist() == PLAN_IDFS
    out = ex.best_experience(idfs, PLAN_HEADINGS, [], [comparison(1, "d", [1, 2], [3, 4], offsets=[-2, -3])])
    assert len(out[2]) == 0                                 # off-route off: stays empty


# -- the planner's experiences --------------------------------------------------------------------------
def session(storage, name, corners, places, t0, step=0.1):
    poses = synthetic.route(corners, step=step)
    marks = {(k if k >= 0 else len(poses) + k): p for k, p in places.items()}
    synthetic.write_session(storage, name, None, poses, marks, t0=t0, image_fn=synthetic.tiny_image)


def graph_of(storage):
    memories, problems = indexer.Indexer(storage).scan()
    assert problems == []
    return planner.build_graph(memories)


@pytest.fixture(scope="module")
def taught_twice(tmp_path_factory):
    """'day' A-B-C (4 m), 'dusk' the same again, 'rev' C-B-A taught the other way, 'detour' A-B by 9 m."""
    s = Storage(str(tmp_path_factory.mktemp("twice")))
    session(s, "day", [(0, 0), (4, 0)], {0: "A", 20: "B", -1: "C"}, 1000.0)
    session(s, "dusk", [(0, 0.05), (4, 0.05)], {0: "A", 20: "B", -1: "C"}, 2000.0)
    session(s, "rev", [(4, 0), (0, 0)], {0: "C", 20: "B", -1: "A"}, 3000.0)
    session(s, "detour", [(0, 0), (0, 3.5), (2, 3.5), (2, 0)], {0: "A", -1: "B"}, 4000.0)
    return s


def test_the_same_route_taught_again_is_an_experience_of_each_segment(taught_twice):
    p = planner.plan(graph_of(taught_twice), ["A", "C"])
    assert [s.memory for s in p.segments] == ["day", "day"]      # equal counts: the first name is the plan's
    # Taught the same way round and about as long: 'dusk'; not 'rev' (taught C-B-A: its views face the other
    # way) nor the detour (A-B by 9 m for 2 m).
    assert [(i, e.memory) for i, e in p.experiences] == [(0, "dusk"), (1, "dusk")]
    for i, e in p.experiences:
        seg = p.segments[i]
        assert (e.from_place, e.to_place, e.reverse) == (seg.from_place, seg.to_place, seg.reverse)
        assert e.start < e.end and e.snapshot_count == seg.snapshot_count


def test_experiences_travelled_backwards_and_none_wanted(taught_twice):
    g = graph_of(taught_twice)
    p = planner.plan(g, ["C", "A"])         # 'day' reversed: 'dusk' reversed too is its experience, 'rev' is not
    assert [(s.memory, s.reverse) for s in p.segments] == [("day", True), ("day", True)]
    assert [(i, e.memory, e.reverse) for i, e in p.experiences] == [(0, "dusk", True), (1, "dusk", True)]
    assert planner.plan(g, ["A", "C"], max_experiences=0).experiences == []
    assert [e.memory for e in planner.experiences_of(g, "A", "B", max_experiences=1)] == ["dusk"]


def test_the_plan_service_carries_the_experiences(taught_twice):
    memories, _ = indexer.Indexer(taught_twice).scan()
    a = planner.answer_plan(lambda: [indexer.memory_msg(m) for m in memories], ["A", "C"])
    p = planner.plan(planner.build_graph(memories), ["A", "C"])
    assert a.success and a.experience_of == [i for i, _ in p.experiences]
    assert [(m.memory, m.start.to_nsec(), m.end.to_nsec(), m.reverse) for m in a.experiences] == \
        [(e.memory, e.start, e.end, e.reverse) for _, e in p.experiences]


@pytest.mark.parametrize("value", [-1, 101])
def test_max_experiences_out_of_range_is_refused(value):
    with pytest.raises(ValueError, match="max_experiences"):
        planner.PlannerNodeParams(max_experiences=value).check()


# -- the aligner with a day and a dusk teaching -----------------------------------------------------------
WORLD = synthetic.World(11, avoid=synthetic.route([(0, 0), (6, 0)])[:, :2])


def day(x, y, yaw):
    return WORLD.panorama(x, y, yaw, width=72, height=24, el_min_deg=-40, el_max_deg=50).astype(np.uint8)


def dusk(x, y, yaw):
    """The same view darker and flatter, as at dusk: SAD on raw grey sees it far from the day's."""
    return (40 + 0.35 * day(x, y, yaw)).astype(np.uint8)


def identity(image, info):
    return image


@pytest.fixture(scope="module")
def day_and_dusk(tmp_path_factory):
    """'day' and 'dusk' teachings of one 6 m route, places A (0 m), B (3 m), C (6 m); dusk's odometry reads 10 %
    long (its images are those of the same places)."""
    s = Storage(str(tmp_path_factory.mktemp("daydusk")))
    synthetic.write_session(s, "day", WORLD, synthetic.route([(0, 0), (6, 0)], step=0.1), {0: "A", 30: "B", 60: "C"},
                            image_fn=day)
    synthetic.write_session(s, "dusk", WORLD, synthetic.route([(0, 0), (6.6, 0)], step=0.11),
                            {0: "A", 30: "B", 60: "C"}, t0=5000.0, image_fn=lambda x, y, yaw: dusk(x / 1.1, y, yaw))
    return s


def make_runner(storage, logs):
    results, layouts = [], []
    runner = ImageAlignerRunner(ImageAligner(identity, off_route=False), storage, identity,
                                publish_result=lambda header, out, *stages: results.append(out),
                                publish_layout=layouts.append, clock=lambda: 7,
                                log=lambda level, text: logs.append((level, text)),
                                release=lambda: None, memory_taus=lambda names: ([{"day": 80.0, "dusk": 30.0}[n]
                                                                                  for n in names], []))
    runner.start()
    return runner, results, layouts


def day_plan(storage):
    """The plan A -> C on 'day' and 'dusk' as its experience (whichever the planner made the plan's)."""
    p = planner.plan(graph_of(storage), ["A", "C"])
    ranges = {s.memory: [] for s in p.segments}
    for s in p.segments:
        ranges[s.memory].append(MemoryRange(s.memory, s.start, s.end, s.reverse))
    for i, e in p.experiences:
        ranges.setdefault(e.memory, []).append(MemoryRange(e.memory, e.start, e.end, e.reverse))
    return ranges["day"], ranges["dusk"], p.places


def view_msg(image):
    from omnicam.image_msg import to_image_msg
    return to_image_msg(image)


def test_a_dusk_view_is_steered_by_the_dusk_experience(day_and_dusk):
    day_ranges, dusk_ranges, places = day_plan(day_and_dusk)
    logs = []
    runner, results, layouts = make_runner(day_and_dusk, logs)
    reply = runner.load(day_ranges, places, [(0, dusk_ranges[0]), (1, dusk_ranges[1])])
    assert reply.success and reply.size == 13
    layout = layouts[-1]
    assert [r.memory for r in layout.experiences] == ["dusk", "dusk"] and layout.experience_segments == [0, 1]
    assert layout.segment_taus == [80.0, 80.0] and layout.experience_taus == [30.0, 30.0]   # each keeps its own
    assert ("info", "loaded 13 snapshots from 2 segments and 2 other experiences of them") in logs
    runner.window(0, -1)
    # At dusk, 4.0 m along (plan snapshot 8, in segment 1 = experience 2), turned 30 deg left.
    runner.on_image(view_msg(dusk(4.0, 0.05, math.radians(30))))
    idx, headings, idfs, _, _, _, numbers = results[-1]
    best = int(np.argmin(idfs))
    assert idx[best] == 8 and numbers[best] == 2 and set(numbers.tolist()) == {1, 2}
    assert headings[best] == pytest.approx(math.radians(-30), abs=math.radians(5.1))
    # The day memory alone sees the same view much worse; the plan's own snapshot in the day is still nearest.
    alone, _, _ = make_runner(day_and_dusk, [])
    alone.load(day_ranges, places)
    alone.window(0, -1)
    alone_results = []
    alone.publish_result = lambda header, out, *stages: alone_results.append(out)
    alone.on_image(view_msg(dusk(4.0, 0.05, math.radians(30))))
    day_idfs = alone_results[-1][2]
    assert idfs[best] < 0.5 * day_idfs.min() and not alone_results[-1][6].any()
    # A day view: the plan's own memory wins, every entry is experience 0.
    runner.on_image(view_msg(day(2.0, 0.0, 0.0)))
    idx, _, idfs, _, _, _, numbers = results[-1]
    assert idx[int(np.argmin(idfs))] == 4 and not numbers.any()


def test_experiences_that_cannot_be_used_are_left_out_or_refuse_the_load(day_and_dusk):
    day_ranges, dusk_ranges, places = day_plan(day_and_dusk)
    logs = []
    runner, _, layouts = make_runner(day_and_dusk, logs)
    backwards = MemoryRange("dusk", dusk_ranges[0].start, dusk_ranges[0].end, True)
    missing = MemoryRange("nowhere", 0, 10 ** 9, False)
    reply = runner.load(day_ranges, places, [(0, backwards), (1, missing), (1, dusk_ranges[1])])
    assert reply.success and [r.memory for r in layouts[-1].experiences] == ["dusk"]
    assert layouts[-1].experience_segments == [1]
    notes = [text for level, text in logs if level == "notice"]
    assert len(notes) == 2 and "travelled the other way round" in notes[0] and "'nowhere'" in notes[1]
    reply = runner.load(day_ranges, places, [(2, dusk_ranges[1])])
    assert not reply.success and "the plan has 2 segments" in reply.message
    assert layouts[-1].experience_segments == [1]          # the refused load installed nothing
    with pytest.raises(image_aligner.PlanLoadError, match="1 experiences but 2 experience_of"):
        image_aligner.experience_pairs([0, 1], [dusk_ranges[0]])
    assert image_aligner.experience_pairs([1], [dusk_ranges[1]]) == [(1, dusk_ranges[1])]


def test_the_layout_message_lists_the_experiences():
    layout = image_aligner.AlignerLayout(5, 3, ["A", "B"], [0, 2], [0], [False], [], [], [40.0], None,
                                         [MemoryRange("dusk", 10 ** 9, 3 * 10 ** 9, False)], [0], [25.0])
    msg = image_aligner.layout_msg(layout)
    assert [(e.memory, e.start.to_nsec(), e.end.to_nsec(), e.reverse) for e in msg.experiences] == \
        [("dusk", 10 ** 9, 3 * 10 ** 9, False)]
    assert list(msg.experience_segments) == [0] and list(msg.experience_taus) == [25.0]


# -- the localizer: each experience's own tau -----------------------------------------------------------
@pytest.mark.parametrize("idfs, experiences, above", [
    ([40.0, 30.0, 45.0], [], True),            # the plan's own memory: IDF 30 is above its tau 20
    ([40.0, 30.0, 45.0], [0, 0, 0], True),
    ([40.0, 30.0, 45.0], [1, 1, 1], False),    # from the dusk experience, whose own tau is 50
    ([30.0, 60.0, 45.0], [0, 1, 0], True),     # the best entry (0) is the plan's own
    ([60.0, 30.0, 45.0], [0, 1, 0], False),    # the best entry (1) is the experience's
    ([40.0, 30.0, 45.0], [2, 2, 2], True),     # a number the layout gave no tau for: its segment's
])
def test_the_best_entry_is_judged_by_its_experiences_tau(idfs, experiences, above):
    loc = Localizer(LocalizerParams(half_window=1))
    loc.set_memory(3, ["A", "B"], [0, 2], [0], [False], [], [20.0], [50.0])
    update = loc.on_result(0.0, [0, 1, 2], idfs, [0.0, 0.1, 0.2], [False] * 3, experiences=experiences)
    h = update.hypothesis
    assert h.index == int(np.argmin(idfs)) and h.experience == (experiences[h.index] if experiences else 0)
    # Above tau alone slows the chair (docs/navigation.md, "When the chair is lost").
    assert (update.verdict.speed_scale < 1) == above


def test_experience_numbers_in_a_result_are_checked():
    loc = Localizer(LocalizerParams(half_window=1))
    loc.set_memory(3, ["A", "B"], [0, 2], [0], [False], [], [20.0], [50.0])
    for bad in ([1, 1], [0, -1, 0]):
        with pytest.raises(ValueError, match="experience"):
            loc.on_result(0.0, [0, 1, 2], [1.0, 2.0, 3.0], [0.0] * 3, [False] * 3, experiences=bad)
    with pytest.raises(ValueError, match="experience_taus"):
        loc.set_memory(3, ["A", "B"], [0, 2], [0], [False], [], [20.0], [math.nan])
    # Without per-memory taus (one tau for all) the numbers only ride along.
    loc.set_memory(3, ["A", "B"], [0, 2])
    h = loc.on_result(0.0, [0, 1, 2], [1.0, 2.0, 3.0], [0.0] * 3, [False] * 3, experiences=[4, 4, 4]).hypothesis
    assert (h.index, h.experience, h.localized) == (0, 4, True)


def test_the_runner_counts_the_hypotheses_of_each_experience():
    logs = []
    runner = LocalizerRunner(Localizer(LocalizerParams(half_window=1)), lambda header, h: None,
                             lambda stamp, places: None, lambda stamp, update: None, lambda a, b: True,
                             log=logs.append)
    runner.on_layout(1, 3, ["A", "B"], [0, 2], [0], [False], [], [20.0], [50.0])
    for k, numbers in enumerate(([0, 0, 0], [1, 1, 1], [1, 1, 1])):
        runner.on_result(None, float(k), [0, 1, 2], [1.0, 2.0, 3.0], [0.0] * 3, [False] * 3, experiences=numbers)
    runner.on_layout(2, 0, [], [])
    assert "hypotheses by experience (0: the plan's own memory): {0: 1, 1: 2}" in logs


def test_the_hypothesis_message_says_its_experience():
    from std_msgs.msg import Header
    from rosstuhl_nav.localizer import Hypothesis, hypothesis_msg
    assert hypothesis_msg(Header(), Hypothesis(3, 0.5, 1.25, False, True, 0.0, 2)).experience == 2
