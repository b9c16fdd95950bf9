"""omnicam.relocalize: rotation-invariant descriptors, the coarse index, the exact VCA on its candidates."""
import cv2
import numpy as np
import pytest

from omnicam import lbp, vca
from omnicam.relocalize import GlobalIndex, IndexParams, descriptors


def smooth_panoramas(n, seed=0, h=36, w=144):
    rng = np.random.default_rng(seed)
    return cv2.GaussianBlur(rng.integers(0, 256, (n * h, w), dtype=np.uint8), (7, 7), 0).reshape(n, h, w)


@pytest.mark.parametrize("idf", ["sad", "ssd", "pld"])
def test_a_rolled_panorama_has_the_same_descriptor(idf):
    img = smooth_panoramas(3, seed=1)
    if idf == "pld":
        img = np.stack([lbp.lbp(i, 8, 1.0) for i in img])
    rolled = np.stack([np.roll(i, d, axis=1) for i, d in zip(img, (1, 37, 143))])
    a, b = descriptors(img, idf), descriptors(rolled, idf)
    assert a.shape == (3, 9 * 16) and a.dtype == np.float32
    np.testing.assert_allclose(a, b, rtol=1e-4, atol=1e-4)
    assert not np.allclose(a[0], a[1], atol=1e-2)   # other places differ


def test_descriptor_distance_is_a_lower_bound_of_the_ssd_at_every_shift():
    mem = smooth_panoramas(20, seed=2)
    q = smooth_panoramas(1, seed=3)[0]
    d = descriptors(mem)
    dq = descriptors(q[None])[0]
    curves = vca.rotational_idfs(q, mem, "ssd")          # (20, 144) mean squared differences
    bound = ((d - dq) ** 2).sum(axis=1)
    assert np.all(bound <= mem.shape[1] * curves.min(axis=1) * (1 + 1e-5))


@pytest.mark.parametrize("idf", ["sad", "pld"])
def test_index_top1_equals_brute_force_on_turned_noisy_views(idf):
    mem = smooth_panoramas(300, seed=4)
    if idf == "pld":
        mem = np.stack([lbp.lbp(i, 8, 1.0) for i in mem])
    rng = np.random.default_rng(5)
    index = GlobalIndex.build(mem, idf, IndexParams(k=16))
    for i in rng.choice(len(mem), 20, replace=False):
        view = np.roll(mem[i], int(rng.integers(144)), axis=1).copy()
        if idf == "sad":
            view = np.clip(view + rng.normal(0, 4, view.shape), 0, 255).astype(np.uint8)
        D, S = vca.localize(view, mem, idf)
        r = index.query(view, threads=1)
        assert r.index == int(np.argmin(D)) == i
        assert r.shift == int(S[i]) and r.idf == pytest.approx(D[i])
        assert len(r.candidates) == 16 and np.all(np.diff(r.candidates) > 0)


def test_k_at_least_n_is_brute_force_and_ties_go_to_the_lowest_index():
    mem = np.concatenate([smooth_panoramas(5, seed=6)] * 2)      # snapshot i + 5 equals snapshot i
    index = GlobalIndex.build(mem)
    r = index.query(mem[7], k=100)
    assert r.index == 2 and r.idf == 0.0 and len(r.candidates) == 10


def test_bad_input_is_a_clear_error():
    mem = smooth_panoramas(4)
    with pytest.raises(ValueError, match="unknown IDF"):
        GlobalIndex.build(mem, "bogus")
    with pytest.raises(ValueError, match=r"\(N, H, W\)"):
        GlobalIndex.build(mem[0])
    with pytest.raises(ValueError, match="IndexParams.k"):
        GlobalIndex.build(mem, params=IndexParams(k=0))
    with pytest.raises(ValueError, match="float dtype"):
        GlobalIndex.build(mem.astype(np.float32), "pld")
    index = GlobalIndex.build(mem)
    with pytest.raises(ValueError, match="view is"):
        index.query(mem[0, :10])
    with pytest.raises(ValueError, match="k must be"):
        index.candidates(mem[0], 0)
