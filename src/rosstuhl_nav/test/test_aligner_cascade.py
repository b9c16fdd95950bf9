"""The runtime cascade (aligner_cascade.py): the aligner compares each view in the deeper stages, the localizer
picks."""
import math

import numpy as np
import pytest

from omnicam import vca
from rosstuhl_nav.aligner_cascade import (AlignerCascade, CascadeError, StageResult, stage_fields,
                                          stages_from_fields)
from rosstuhl_nav.localizer import Localizer, LocalizerParams

W = 36


def panorama(k):
    """Snapshot k: a smooth panorama unlike its neighbours'."""
    az = np.linspace(0, 2 * np.pi, W, endpoint=False)
    return np.stack([100 + 40 * np.sin(az + k) + 30 * np.sin(az * (2 + k % 4) + 2 * k) + 10 * r
                     for r in range(6)]).astype(np.float32)


SNAPSHOTS = [panorama(k) for k in range(10)]
STAGES = [dict(name="nav", pipeline=["nav"], idf="sad", tau=1.0),
          dict(name="half", pipeline=["half"], idf="sad", tau=2.0)]


def make_preprocess(spec):
    """'half': the view's grey levels halved (a representation that shrugs off a gain change by 2)."""
    assert spec == ["half"], spec
    return lambda image, info: np.asarray(image, np.float32) / (2.0 if info == "bright" else 1.0)


def loaded():
    """A cascade loaded as the aligner loads it: one pass over the snapshots for every stage."""
    casc = AlignerCascade(STAGES, make_preprocess, threads=1)
    stage0 = []
    both, outputs = casc.collecting(lambda image, info: stage0.append(image) or image)
    for s in SNAPSHOTS:
        both(s, None)
    casc.install(outputs, len(SNAPSHOTS))
    assert len(stage0) == 10 and casc.ready
    return casc


def test_a_deeper_stage_compares_the_view_with_the_same_snapshots():
    casc = loaded()
    view = np.roll(SNAPSHOTS[6], 3, axis=1) * 2              # twice as bright, turned by 3 columns
    (half,) = casc.compare(view, "bright", np.arange(3, 9))
    assert half.name == "half" and half.tau == 2.0 and len(half.idfs) == 6
    assert int(np.argmin(half.idfs)) == 3 and half.idfs[3] == 0.0
    _, S = vca.localize(view / 2, SNAPSHOTS[6][None], "sad")   # the aligner's own convention
    assert half.headings[3] == pytest.approx(vca.heading_from_shift(S[0], W))
    assert abs(half.headings[3]) == pytest.approx(3 * 2 * math.pi / W)
    casc.unload()
    assert casc.compare(view, "bright", np.arange(3, 9)) == [] and not casc.ready


def test_a_stage_whose_snapshots_do_not_fit_is_refused():
    casc = AlignerCascade(STAGES, make_preprocess)
    _, outputs = casc.collecting(lambda image, info: image)
    with pytest.raises(CascadeError, match="stage 'half': 0 snapshots, the aligner's memory 10"):
        casc.install(outputs, 10)


def test_stage_fields_round_trip_and_bad_lengths():
    stages = [StageResult("a", 1.5, np.array([1.0, 2.0]), np.array([0.1, -0.2])),
              StageResult("b", 3.0, np.array([4.0, 5.0]), np.array([0.3, 0.4]))]
    fields = stage_fields(stages)
    assert fields[0] == ["a", "b"] and fields[2] == [1.0, 2.0, 4.0, 5.0]
    back = stages_from_fields(*fields, count=2)
    assert [s.name for s in back] == ["a", "b"] and list(back[1].headings) == [0.3, 0.4]
    assert stages_from_fields([], [], [], [], count=5) == []
    with pytest.raises(ValueError, match="2 stages, 2 taus, 4 IDFs and 4 headings for 3 snapshots"):
        stages_from_fields(*fields, count=3)


def test_the_localizer_follows_a_route_that_only_the_deeper_stage_recognises():
    """Stage 0 sees every view above its tau (a gain change); the cascade keeps the route localized."""
    casc = loaded()
    loc = Localizer(LocalizerParams(half_window=2, min_travel=0.0, tau=STAGES[0]["tau"], failure_time=0.5))
    loc.set_memory(10, ["A", "B"], [0, 9])
    window = loc.initial_window()
    got = []
    for k in range(10):
        view = SNAPSHOTS[k] * 2
        idx = np.arange(*window)
        stage0 = np.array([np.abs(view - SNAPSHOTS[i]).mean() for i in idx])   # SAD of the raw views: large
        loc.on_odometry(0.5 * k, 0.0)
        u = loc.on_result(0.3 * k, idx, stage0, np.zeros(len(idx)), np.zeros(len(idx), bool),
                          stages=casc.compare(view, "bright", idx))
        assert u.failure is None and stage0.min() > STAGES[0]["tau"] and u.stage == "half"
        got.append(u.hypothesis.index)
        window = u.window
    assert got == list(range(10)) and u.places_reached == ["A", "B"]


def test_the_deeper_stage_chooses_among_the_localizers_candidates_only():
    # The deeper stage's best snapshot overall is 0, behind the hypothesis' segment bound: not a candidate.
    loc = Localizer(LocalizerParams(half_window=3, min_travel=0.0, tau=1.0, failure_time=10.0))
    loc.set_memory(10, ["A", "B", "C"], [0, 4, 9], segment_starts=[0, 5], segment_reverse=[False, False])
    loc.on_result(0.0, np.arange(4, 9), np.array([9, 9, 0.5, 9, 9.0]), np.zeros(5), np.zeros(5, bool))
    assert loc.hypothesis.index == 6
    idx = np.arange(3, 10)
    deeper = StageResult("half", 2.0, np.array([0.1, 9, 9, 1.5, 9, 9, 9]), np.linspace(-0.3, 0.3, 7))
    u = loc.on_result(0.1, idx, np.full(7, 5.0), np.zeros(7), np.zeros(7, bool), stages=[deeper])
    assert u.stage == "half" and u.hypothesis.index == 6 and u.hypothesis.idf == 1.5 and u.hypothesis.localized
    rejected = StageResult("half", 1.0, deeper.idfs, deeper.headings)
    u = loc.on_result(0.2, idx, np.full(7, 5.0), np.zeros(7), np.zeros(7, bool), stages=[rejected])
    # Not the deeper stage's match; a view like every snapshot (no contrast) is doubtful: slow down first ...
    assert u.stage == "" and u.verdict.state == "slowing" and u.verdict.speed_scale < 1
    u = loc.on_result(1.2, idx, np.full(7, 5.0), np.zeros(7), np.zeros(7, bool), stages=[rejected])
    assert u.stage == "" and not u.hypothesis.localized     # ... and stop while it stays doubtful
