"""The CPU lens pass on synthetic atlases: sampling, sky, tone, noise and the faces it needs (no GL)."""

import os

import numpy as np
import pytest

from omnicam import models
from rosstuhl_sim.lens_pass import LensPass, NoiseBank, Tone, faces_in_use
from rosstuhl_sim.sim_render import lookup_table

CONFIG = os.path.join(os.path.dirname(__file__), "..", "config")
S = 64


@pytest.fixture(scope="module", params=["sim_fisheye.yaml", "sim_scaramuzza.yaml"])
def lut(request):
    model = models.load_calibration(os.path.join(CONFIG, request.param))
    return lookup_table(model, S)


def sky_image(h=32, w=64):
    """A sky whose blue channel says the column and green the row."""
    img = np.zeros((h, w, 3), np.uint8)
    img[..., 2] = (np.arange(w) * 4)[None, :]
    img[..., 1] = (np.arange(h) * 8)[:, None]
    img[..., 0] = 50
    return img


def test_a_drawn_atlas_shows_its_colour_inside_the_ring_and_black_outside(lut):
    lens = LensPass(lut, S)
    lens.set_sky(sky_image())
    atlas = np.zeros((S, 6 * S, 4), np.uint8)
    atlas[...] = (10, 20, 30, 255)            # RGBA: everything drawn
    out = lens.apply(atlas, 0.0, Tone())
    valid = lut[..., 0] >= 0
    assert out.shape == lut.shape[:2] + (3,) and out.dtype == np.uint8
    assert np.all(out[valid] == (30, 20, 10))   # BGR
    assert np.all(out[~valid] == 0)


def test_undrawn_texels_show_the_sky_turned_against_the_chair(lut):
    lens = LensPass(lut, S)
    sky = sky_image()
    lens.set_sky(sky)
    atlas = np.zeros((S, 6 * S, 4), np.uint8)   # alpha 0: nothing drawn
    valid = lut[..., 0] >= 0
    a = lens.apply(atlas, 0.0, Tone()).astype(int)
    b = lens.apply(atlas, 0.25, Tone()).astype(int)
    assert np.all(a[valid][:, 2] == 50)        # the sky's R channel: written last (BGR)
    # A quarter turn shifts every pixel's sky column by a quarter of the photograph (64 / 4 = 16 columns,
    # 4 grey levels each), modulo the wrap.
    shift = (a[valid][:, 0] - b[valid][:, 0]) % 256   # the sky's B channel (its column), written first
    assert np.mean(np.isin(shift, (64, 192))) > 0.9


def test_tone_is_gain_then_gamma():
    t = Tone(gain=0.5, gamma=2.0).table
    v = np.arange(256) / 255.0
    assert np.array_equal(t, np.round(255 * (0.5 * v) ** 2).astype(np.uint8))
    assert np.array_equal(Tone().table, np.arange(256, dtype=np.uint8))
    assert Tone(gain=3.0).table[200] == 255


def test_noise_has_its_sigma_is_seeded_and_fresh_each_frame():
    shape = (40, 50, 3)
    a, b = NoiseBank(4.0, 7, 6000), NoiseBank(4.0, 7, 6000)
    first, again = a.next(shape).copy(), b.next(shape).copy()
    assert np.array_equal(first, again)                   # the same seed, the same sequence
    second = a.next(shape)
    assert not np.array_equal(first, second)
    assert 3.6 < np.std(np.concatenate([first.ravel(), second.ravel()])) < 4.4
    assert abs(np.mean(first)) < 0.3
    assert not np.array_equal(NoiseBank(4.0, 8, 6000).next(shape), first)
    with pytest.raises(ValueError, match="sigma"):
        NoiseBank(0.0, 1, 10)
    with pytest.raises(ValueError, match="made for"):
        a.next((100, 100, 3))


def test_noise_saturates_instead_of_wrapping(lut):
    lens = LensPass(lut, S)
    lens.set_sky(sky_image())
    atlas = np.full((S, 6 * S, 4), 255, np.uint8)
    out = lens.apply(atlas, 0.0, Tone(), NoiseBank(20.0, 1, lut.shape[0] * lut.shape[1] * 3))
    valid = lut[..., 0] >= 0
    assert out[valid].min() < 230 and out[valid].max() == 255
    assert np.mean(out[valid] == 255) > 0.4            # + noise above 255 stays white, never wraps to black


def test_the_faces_left_out_never_reach_the_image(lut):
    boxes = faces_in_use(lut, S)
    assert len(boxes) == 6
    rng = np.random.default_rng(0)
    atlas = rng.integers(0, 256, (S, 6 * S, 4), dtype=np.uint8)
    atlas[..., 3] = np.where(rng.random((S, 6 * S)) < 0.3, 0, 255)
    cut = np.zeros_like(atlas)
    for f, box in enumerate(boxes):
        if box is not None:
            x, y, w, h = box
            cut[y:y + h, f * S + x:f * S + x + w] = atlas[y:y + h, f * S + x:f * S + x + w]
    lens = LensPass(lut, S)
    lens.set_sky(sky_image())
    assert np.array_equal(lens.apply(cut, 0.1, Tone()), lens.apply(atlas, 0.1, Tone()))


def test_an_upward_fisheye_never_samples_the_bottom_face():
    model = models.load_calibration(os.path.join(CONFIG, "sim_fisheye.yaml"))
    boxes = faces_in_use(lookup_table(model, 256), 256)
    assert boxes[5] is None                                # -z: below the fisheye's field of view
    assert all(b is not None for b in boxes[:5])
    assert all(b[1] > 0 for b in boxes[:4])                # the side faces' lowest rows are below it too


def test_bad_arrays_are_refused(lut):
    with pytest.raises(ValueError, match="lookup table"):
        LensPass(np.zeros((4, 4, 3), np.float32), S)
    lens = LensPass(lut, S)
    with pytest.raises(ValueError, match="set_sky"):
        lens.apply(np.zeros((S, 6 * S, 4), np.uint8), 0.0, Tone())
    lens.set_sky(sky_image())
    with pytest.raises(ValueError, match="atlas"):
        lens.apply(np.zeros((S, 5 * S, 4), np.uint8), 0.0, Tone())
