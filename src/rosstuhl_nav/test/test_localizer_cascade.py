"""The localizer's runtime cascade (localizer_cascade.py) with fake preprocessing and loading."""
import math

import numpy as np
import pytest

from omnicam import vca
from rosstuhl_nav.localizer import Localizer, LocalizerParams
from rosstuhl_nav.localizer_cascade import RuntimeCascade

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


def loaded(views=4):
    casc = RuntimeCascade(STAGES, make_preprocess, views=views)
    token = casc.begin_load()
    assert casc.load(token, 10, lambda prep: np.stack([prep(s, None) for s in SNAPSHOTS]))
    return casc


def test_a_deeper_stage_matches_the_view_of_that_stamp():
    casc = loaded()
    view = np.roll(SNAPSHOTS[6], 3, axis=1) * 2              # twice as bright, turned by 3 columns
    casc.add_view(1000, view, "bright")
    index, idf, heading = casc.deeper_for(1000)(np.arange(3, 9))
    assert (index, idf) == (6, 0.0)
    _, S = vca.localize(view / 2, SNAPSHOTS[6][None], "sad")   # the aligner's own convention
    assert heading == pytest.approx(vca.heading_from_shift(S[0], W)) and abs(heading) == pytest.approx(3 * 2 * math.pi / W)
    assert casc.accepted == {"half": 1}
    assert casc.deeper_for(1000)(np.arange(0, 4)) is None     # the true place not allowed: rejected
    assert casc.deeper_for(999) is None                       # no such view


def test_old_views_are_forgotten_and_a_new_layout_forgets_the_stages():
    casc = loaded(views=2)
    for stamp in (1, 2, 3):
        casc.add_view(stamp, SNAPSHOTS[0], None)
    assert casc.deeper_for(1) is None and casc.deeper_for(3) is not None
    old = casc.begin_load()
    new = casc.begin_load()
    assert not casc.ready and casc.deeper_for(3) is None
    assert casc.load(old, 10, lambda prep: np.stack(SNAPSHOTS)) is False and not casc.ready   # stale load
    assert casc.load(new, 10, lambda prep: np.stack(SNAPSHOTS)) and casc.ready
    with pytest.raises(ValueError, match="stage 'half': 9 snapshots, the aligner's memory 10"):
        casc.load(casc.begin_load(), 10, lambda prep: np.stack(SNAPSHOTS[:9]))


def test_the_localizer_follows_a_route_that_only_the_deeper_stage_recognises():
    """Stage 0 sees every view above its tau (a gain change); the cascade keeps the route localized."""
    casc = loaded(views=3)
    loc = Localizer(LocalizerParams(half_window=2, min_travel=0.0, tau=STAGES[0]["tau"], failure_time=0.5))
    loc.set_memory(10, ["A", "B"], [0, 9])
    window = loc.initial_window()
    got = []
    for k in range(10):
        view = SNAPSHOTS[k] * 2
        casc.add_view(k, view, "bright")
        idx = np.arange(*window)
        stage0 = np.array([np.abs(view - SNAPSHOTS[i]).mean() for i in idx])   # SAD of the raw views: large
        loc.on_odometry(0.5 * k, 0.0)
        u = loc.on_result(0.3 * k, idx, stage0, np.zeros(len(idx)), np.zeros(len(idx), bool),
                          deeper=casc.deeper_for(k))
        assert u.failure is None and stage0.min() > STAGES[0]["tau"]
        got.append(u.hypothesis.index)
        window = u.window
    assert got == list(range(10)) and u.places_reached == ["A", "B"]
