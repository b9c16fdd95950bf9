"""Frame sources, image message conversion, display scaling."""

import os

import cv2
import numpy as np
import pytest
from sensor_msgs.msg import Image

from omnicam.display import to_display
from omnicam.image_msg import from_image_msg, to_image_msg
from omnicam.sources import SourceError, open_source

FRAMES = os.path.join(os.path.dirname(__file__), "data", "frames")


@pytest.mark.parametrize("array", [np.arange(12, dtype=np.uint8).reshape(3, 4),
                                   np.arange(36, dtype=np.uint8).reshape(3, 4, 3),
                                   np.arange(12, dtype=np.uint16).reshape(3, 4) * 1000,
                                   np.linspace(-1, 1, 12, dtype=np.float32).reshape(3, 4)])
def test_image_msg_round_trip(array):
    msg = to_image_msg(array)
    assert msg.step == array.strides[0]
    msg2 = Image()
    msg2.deserialize(_serialize(msg))
    back = from_image_msg(msg2)
    np.testing.assert_array_equal(back, array)
    assert back.dtype == array.dtype


def _serialize(msg):
    import io
    buf = io.BytesIO()
    msg.serialize(buf)
    return buf.getvalue()


def test_malformed_image_msgs_are_refused():
    msg = to_image_msg(np.zeros((4, 5), np.uint8))
    msg.data = msg.data[:7]
    with pytest.raises(ValueError, match="too short"):
        from_image_msg(msg)
    msg = to_image_msg(np.zeros((4, 5), np.uint8))
    msg.encoding = "yuv422"
    with pytest.raises(ValueError, match="unsupported"):
        from_image_msg(msg)
    with pytest.raises(ValueError, match="no image encoding"):
        to_image_msg(np.zeros((2, 2), np.int64))


def test_folder_source_plays_sorted_and_loops(tmp_path):
    src = open_source("folder", path=FRAMES)
    frames = [src.read() for _ in range(4)]
    assert frames[3] is None and all(f.shape == (96, 96, 3) for f in frames[:3])
    np.testing.assert_array_equal(frames[0], cv2.imread(os.path.join(FRAMES, "frame_000.png"), cv2.IMREAD_UNCHANGED))
    looping = open_source("folder", path=FRAMES, loop=True)
    assert all(looping.read() is not None for _ in range(7))
    (tmp_path / "a.png").write_bytes(b"not a png")
    cv2.imwrite(str(tmp_path / "b.png"), np.zeros((2, 2), np.uint8))
    skip = open_source("folder", path=str(tmp_path))
    assert skip.read().shape == (2, 2) and skip.read() is None  # the corrupt file is skipped


def test_video_source(tmp_path):
    path = str(tmp_path / "v.avi")
    out = cv2.VideoWriter(path, cv2.VideoWriter_fourcc(*"MJPG"), 5.0, (32, 24))
    for i in range(3):
        out.write(np.full((24, 32, 3), 40 * i, np.uint8))
    out.release()
    with open_source("video", path=path) as v:
        frames = [v.read() for _ in range(4)]
        assert v.rate == pytest.approx(5.0)
    assert frames[3] is None and frames[2].shape == (24, 32, 3)


@pytest.mark.parametrize("kind,params,message", [
    ("folder", {"path": "/nonexistent"}, "no such folder"),
    ("video", {"path": "/nonexistent.avi"}, "no such video"),
    ("v4l2", {"device": "/dev/video97"}, "cannot open"),
    ("v4l2", {"preset": "hasselblad"}, "preset"),
    ("gige", {}, "unknown source"),
    ("folder", {"path": FRAMES, "colour": 1}, "unexpected keyword"),
])
def test_bad_sources(kind, params, message):
    with pytest.raises(SourceError, match=message):
        open_source(kind, **params)


def test_to_display():
    labels = np.array([[0, 5], [3, 1]], np.uint8)
    np.testing.assert_array_equal(to_display(labels, max_label=5), [[0, 255], [153, 51]])
    np.testing.assert_array_equal(to_display(np.array([[-1.0, 1.0]], np.float32)), [[0, 255]])
    np.testing.assert_array_equal(to_display(np.zeros((2, 2), np.float32)), np.zeros((2, 2)))


def test_decoded_messages_feed_the_kernels():
    """What from_image_msg returns goes through remap and the VCA without conversion."""
    from omnicam import models, unwrap, vca
    rng = np.random.default_rng(5)
    array = rng.integers(0, 255, (160, 200)).astype(np.uint8)
    msg = Image()
    msg.deserialize(_serialize(to_image_msg(array)))
    decoded = from_image_msg(msg)
    model = models.NaiveModel(width=200, height=160, pole=(99.5, 80.0), radius=75.0, border_radius=80.0,
                              fov_rad=np.radians(200), model="synthetic")
    pano, _ = unwrap.unwrap(decoded, model, 72)
    np.testing.assert_array_equal(pano, unwrap.unwrap(array, model, 72)[0])
    shift, d = vca.compare(pano, np.roll(pano, 5, axis=1))
    assert d == 0.0 and shift in (5, pano.shape[1] - 5)
