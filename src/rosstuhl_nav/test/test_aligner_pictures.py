"""The aligner's pictures of the loaded snapshots (for the GUI), made in its one pass over the bags."""
import math

import numpy as np
import pytest

from rosstuhl_nav import synthetic
from rosstuhl_nav.aligner_pictures import SnapshotPictures, picture


def test_an_omnidirectional_image_with_its_camera_info_becomes_a_panorama_of_the_width():
    from omnicam.msg import OmniCameraInfo
    world = synthetic.World(3)
    image = world.omni_image(0.0, 0.0, 0.0)
    out = picture(image, OmniCameraInfo(**synthetic.omni_model()), width=180)
    assert out.dtype == np.uint8 and out.shape[1] == 180 and 5 < out.shape[0] < 180
    turned = picture(world.omni_image(0.0, 0.0, math.pi / 2), OmniCameraInfo(**synthetic.omni_model()), width=180)
    # a quarter turn of the chair is a quarter of the panorama's columns, as the aligner's panoramas
    shifts = [np.abs(np.roll(out.astype(int), s, axis=1) - turned).mean() for s in range(180)]
    assert min(range(180), key=lambda s: shifts[s]) in (44, 45, 46, 134, 135, 136)


def test_an_image_without_camera_info_is_a_panorama_already_and_only_scaled():
    pano = np.tile(np.arange(720, dtype=np.float32), (120, 1))
    out = picture(pano, None, width=360)
    assert out.shape == (60, 360) and out.dtype == np.uint8
    assert out[0, 0] < out[0, 180] < out[0, -1]          # min-max spread, order kept
    assert picture(np.zeros((10, 4000), np.uint8), None, width=4).shape == (1, 4)   # at least one row


def test_pictures_are_served_by_index_for_their_load_only():
    pics = SnapshotPictures(width=16)
    with pytest.raises(IndexError, match="no plan loaded"):
        pics.get(0)
    pre, out = pics.collecting(lambda image, info: image[:2])
    frames = [np.full((8, 32), v, np.uint8) for v in (10, 20, 30)]
    assert [pre(f, None).shape for f in frames] == [(2, 32)] * 3      # the navigation output is untouched
    pics.install(out, [False, True, True], stamp=7)
    image, reverse, stamp = pics.get(1)
    assert image.shape == (4, 16) and reverse and stamp == 7 and (image == 20).all()
    with pytest.raises(IndexError, match=r"snapshot 3 outside the loaded plan's 0..2"):
        pics.get(3)
    pics.unload(stamp=8)
    assert pics.stamp == 8
    with pytest.raises(IndexError):
        pics.get(0)
    with pytest.raises(ValueError, match="3 pictures for 2 snapshots"):
        pics.install(out, [False, True], stamp=9)
    with pytest.raises(ValueError, match="picture_width"):
        SnapshotPictures(width=0)
