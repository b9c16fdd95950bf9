"""numpy <-> sensor_msgs/Image, without cv_bridge (not in Debian 12).

Only the encodings omnicam uses: ``mono8``, ``bgr8``, ``rgb8``, ``mono16``,
``32FC1``.  The message class is passed in or imported lazily, so the
conversion itself needs no ROS.
"""

import numpy as np

__all__ = ["to_image_msg", "from_image_msg", "ENCODINGS"]

ENCODINGS = {"mono8": (np.uint8, 1), "bgr8": (np.uint8, 3), "rgb8": (np.uint8, 3), "bgra8": (np.uint8, 4),
             "mono16": (np.uint16, 1), "32FC1": (np.float32, 1)}


def to_image_msg(image, header=None, encoding=None, msg_class=None):
    """A sensor_msgs/Image of an (H, W) or (H, W, C) array (BGR order for colour)."""
    if msg_class is None:
        from sensor_msgs.msg import Image as msg_class
    image = np.ascontiguousarray(image)
    if encoding is None:
        channels = 1 if image.ndim == 2 else image.shape[2]
        encoding = {(np.dtype(np.uint8), 1): "mono8", (np.dtype(np.uint8), 3): "bgr8",
                    (np.dtype(np.uint8), 4): "bgra8", (np.dtype(np.uint16), 1): "mono16",
                    (np.dtype(np.float32), 1): "32FC1"}.get((image.dtype, channels))
        if encoding is None:
            raise ValueError(f"no image encoding for dtype {image.dtype} with {channels} channels")
    msg = msg_class()
    if header is not None:
        msg.header = header
    msg.height, msg.width = image.shape[:2]
    msg.encoding = encoding
    msg.is_bigendian = 0
    msg.step = image.strides[0]
    msg.data = image.tobytes()
    return msg


def from_image_msg(msg):
    """The (H, W[, C]) array of a sensor_msgs/Image; ValueError for a malformed one."""
    if msg.encoding not in ENCODINGS:
        raise ValueError(f"unsupported image encoding {msg.encoding!r} (supported: {', '.join(ENCODINGS)})")
    dtype, channels = ENCODINGS[msg.encoding]
    dtype = np.dtype(dtype).newbyteorder(">" if msg.is_bigendian else "<")
    row = msg.width * channels * dtype.itemsize
    if msg.step < row or len(msg.data) < msg.step * msg.height:
        raise ValueError(f"image data too short: {len(msg.data)} bytes for {msg.height} rows of step {msg.step}")
    buf = np.frombuffer(bytes(msg.data), dtype=np.uint8)[:msg.step * msg.height].reshape(msg.height, msg.step)
    a = buf[:, :row].copy().view(dtype).astype(dtype.newbyteorder("="))
    return a.reshape(msg.height, msg.width) if channels == 1 else a.reshape(msg.height, msg.width, channels)
