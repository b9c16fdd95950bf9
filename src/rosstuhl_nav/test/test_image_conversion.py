"""Image messages to arrays and back."""
import numpy as np
import pytest
from sensor_msgs.msg import Image

from rosstuhl_nav.image_conversion import array_to_image, image_to_array, to_gray


@pytest.mark.parametrize("arr", [np.arange(12, dtype=np.uint8).reshape(3, 4),
                                 np.arange(36, dtype=np.uint8).reshape(3, 4, 3),
                                 np.arange(12, dtype=np.uint16).reshape(3, 4) * 1000])
def test_round_trip_with_canonical_dtypes(arr):
    out = image_to_array(array_to_image(arr, Image))
    assert np.array_equal(out, arr)
    assert out.dtype is np.dtype(arr.dtype.type)    # what pybind11 code accepts


def test_malformed_messages_raise_value_error():
    msg = array_to_image(np.zeros((4, 4), np.uint8), Image)
    msg.data = msg.data[:5]
    with pytest.raises(ValueError):
        image_to_array(msg)
    msg.encoding = "yuv422"
    with pytest.raises(ValueError, match="encoding"):
        image_to_array(msg)


def test_to_gray():
    assert to_gray(np.zeros((2, 3, 3), np.uint8)).shape == (2, 3)
