"""sensor_msgs/Image <-> numpy arrays (no cv_bridge needed)."""
import numpy as np

_ENCODINGS = {"mono8": (np.uint8, 1), "8UC1": (np.uint8, 1), "bgr8": (np.uint8, 3), "rgb8": (np.uint8, 3),
              "mono16": (np.uint16, 1), "16UC1": (np.uint16, 1), "32FC1": (np.float32, 1)}


def image_to_array(msg):
    """Pixels of a sensor_msgs/Image as an (H, W) or (H, W, 3) array (a copy).

    Raises ValueError on unknown encodings or a data size that does not match.
    """
    if msg.encoding not in _ENCODINGS:
        raise ValueError(f"unsupported image encoding {msg.encoding!r}; one of {sorted(_ENCODINGS)}")
    base, channels = _ENCODINGS[msg.encoding]
    dtype = np.dtype(base).newbyteorder(">" if msg.is_bigendian else "<")
    itemsize = dtype.itemsize * channels
    if msg.step < msg.width * itemsize or len(msg.data) < msg.step * msg.height:
        raise ValueError(f"image data of {len(msg.data)} bytes does not hold {msg.height} rows of step "
                         f"{msg.step} ({msg.width} px {msg.encoding})")
    rows = np.frombuffer(bytes(msg.data), dtype=np.uint8, count=msg.step * msg.height).reshape(msg.height, msg.step)
    arr = rows[:, : msg.width * itemsize].copy().view(dtype).reshape(msg.height, msg.width, channels)
    # The canonical dtype object: pybind11 code (omnicam) compares dtypes by identity.
    arr = arr.astype(np.dtype(base))
    return arr[:, :, 0] if channels == 1 else arr


def array_to_image(arr, msg_class, encoding=None):
    """An (H, W) or (H, W, 3) array as a ``msg_class`` (sensor_msgs/Image) instance."""
    arr = np.ascontiguousarray(arr)
    if encoding is None:
        encoding = {(np.dtype(np.uint8), 2): "mono8", (np.dtype(np.uint8), 3): "bgr8",
                    (np.dtype(np.uint16), 2): "mono16", (np.dtype(np.float32), 2): "32FC1"}.get((arr.dtype, arr.ndim))
        if encoding is None:
            raise ValueError(f"no image encoding for a {arr.dtype} array of shape {arr.shape}")
    msg = msg_class()
    msg.height, msg.width = arr.shape[:2]
    msg.encoding = encoding
    msg.is_bigendian = 0
    msg.step = arr.strides[0]
    msg.data = arr.tobytes()
    return msg


def to_gray(arr):
    """Grey levels (H, W) of a mono or BGR image."""
    if arr.ndim == 2:
        return arr
    import cv2
    return cv2.cvtColor(arr, cv2.COLOR_BGR2GRAY)
