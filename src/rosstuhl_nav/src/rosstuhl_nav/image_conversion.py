"""sensor_msgs/Image <-> numpy arrays, on top of :mod:`omnicam.image_msg` (no cv_bridge)."""
import numpy as np
from omnicam.image_msg import from_image_msg, to_image_msg


def image_to_array(msg):
    """Pixels of a sensor_msgs/Image as an (H, W) or (H, W, C) array; ValueError if malformed.

    The array carries numpy's canonical dtype object: pybind11 code
    (omnicam's remap) compares dtypes by identity and refuses the
    equivalent byte-order-tagged descriptor a decoded message has.
    """
    arr = from_image_msg(msg)
    return arr.view(np.dtype(arr.dtype.type))


def array_to_image(arr, msg_class, encoding=None):
    """An (H, W) or (H, W, C) array (BGR for colour) as a ``msg_class`` (sensor_msgs/Image)."""
    return to_image_msg(arr, encoding=encoding, msg_class=msg_class)


def to_gray(arr):
    """Grey levels (H, W) of a mono or BGR image."""
    if arr.ndim == 2:
        return arr
    import cv2
    return cv2.cvtColor(arr, cv2.COLOR_BGR2GRAY)
