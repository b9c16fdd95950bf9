"""omnicam.lbp against the numpy reference and scikit-image."""

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from hypothesis.extra.numpy import arrays
from skimage.feature import local_binary_pattern

import reference
from omnicam import lbp


@settings(max_examples=30, deadline=None)
@given(img=arrays(np.uint8, st.tuples(st.integers(3, 14), st.integers(5, 30))),
       points=st.sampled_from([2, 3, 4, 8]), kind=st.sampled_from(lbp.KINDS),
       radius=st.sampled_from([1.0, 1.5, 2.0, 2.4]))
def test_matches_reference(img, points, radius, kind):
    if radius >= img.shape[0] or radius >= img.shape[1] / 2:
        with pytest.raises(ValueError, match="radius"):
            lbp.lbp(img, points, radius, kind)
        return
    np.testing.assert_array_equal(lbp.lbp(img, points, radius, kind), reference.lbp(img, points, radius, kind))


@pytest.mark.parametrize("points,radius", [(8, 1.0), (4, 20.0), (8, 3.0), (16, 2.0), (12, 5.5)])
@pytest.mark.parametrize("kind", ["default", "ri", "riu2"])
def test_same_labels_as_skimage_away_from_borders(points, radius, kind):
    rng = np.random.default_rng(points * 100 + int(radius))
    img = rng.integers(0, 256, (64, 90)).astype(np.float64)
    img[10:30, 20:40] = 128  # flat patch: ties between samples and centre
    ours = lbp.lbp(img, points, radius, kind)
    theirs = local_binary_pattern(img, points, radius, lbp.SKIMAGE_METHOD[kind])
    m = int(np.ceil(radius))
    np.testing.assert_array_equal(ours[m:-m, m:-m], theirs[m:-m, m:-m])


@pytest.mark.parametrize("points", [4, 8])
def test_u2_is_nri_uniform_up_to_renumbering(points):
    rng = np.random.default_rng(points)
    img = rng.integers(0, 256, (50, 60)).astype(np.float64)
    ours = lbp.lbp(img, points, 2.0, "u2")[2:-2, 2:-2].ravel()
    theirs = local_binary_pattern(img, points, 2.0, "nri_uniform")[2:-2, 2:-2].ravel()
    pairs = set(zip(ours.tolist(), theirs.tolist()))
    assert len({a for a, _ in pairs}) == len(pairs) == len({b for _, b in pairs})  # a bijection
    assert (ours == 2 ** points).sum() == (theirs == points * (points - 1) + 2).sum()


def test_wraps_around_in_azimuth():
    rng = np.random.default_rng(5)
    img = rng.integers(0, 256, (20, 40)).astype(np.uint8)
    a = lbp.lbp(img, 8, 3.0)
    b = lbp.lbp(np.roll(img, 11, axis=1), 8, 3.0)
    np.testing.assert_array_equal(np.roll(a, 11, axis=1), b)


def test_label_tables():
    assert lbp.max_label(8, "default") == 255 and lbp.max_label(8, "u2") == 256
    assert lbp.max_label(8, "riu2") == 9
    t = lbp.label_table(8, "riu2")
    assert len(np.unique(t)) == 10
    assert len(np.unique(lbp.label_table(8, "u2"))) == 59  # 58 uniform + 1
    assert len(np.unique(lbp.label_table(8, "ri"))) == 36
    assert lbp.lbp(np.zeros((5, 9)), 8, 1.0, "u2").dtype == np.uint16
    assert lbp.lbp(np.zeros((5, 9)), 8, 1.0, "riu2").dtype == np.uint8


@pytest.mark.parametrize("args,message", [
    ((np.zeros((5, 9)), 8, 5.0, "default"), "radius"),
    ((np.zeros((5, 9)), 8, 0.0, "default"), "radius"),
    ((np.zeros((5, 9)), 1, 1.0, "default"), "points"),
    ((np.zeros((5, 9)), 8, 1.0, "uniform"), "kind"),
    ((np.zeros((5, 9, 3)), 8, 1.0, "default"), "2-D"),
    ((np.full((5, 9), np.nan), 8, 1.0, "default"), "NaN"),
    ((np.zeros((0, 9)), 8, 1.0, "default"), "empty"),
])
def test_bad_input(args, message):
    with pytest.raises(ValueError, match=message):
        lbp.lbp(*args)
