"""Image files as omnicam's CLIs and toolbox read and write them: OpenCV, with one-line errors.

``read_image`` keeps the file's own depth and channels
(``cv2.IMREAD_UNCHANGED``: (H, W) grey or (H, W, C) colour, uint8 or
uint16).  Every failure is a :class:`omnicam.errors.UserError` naming the
file.
"""
import os

import cv2

from omnicam.errors import UserError

__all__ = ["read_image", "write_image"]


# A PNG ends with its IEND chunk, a JPEG with its EOI marker (a few writers pad after them).
_ENDS = ((b"\x89PNG\r\n\x1a\n", b"IEND", "PNG"), (b"\xff\xd8", b"\xff\xd9", "JPEG"))
_TAIL = 64          # [bytes] searched for the end mark


def _check_complete(path):
    """UserError for a PNG or JPEG file cut short.  OpenCV would print libpng's own error line before it
    gives up (a second line on stderr) or decode a cut JPEG halfway with a warning."""
    with open(path, "rb") as f:
        head = f.read(8)
        f.seek(max(0, os.fstat(f.fileno()).st_size - _TAIL))
        tail = f.read(_TAIL)
    for magic, end, name in _ENDS:
        if head.startswith(magic) and end not in tail:
            raise UserError(f"{path}: a {name} file cut short (no {name} end marker): not a whole image")


def read_image(path):
    """The image at ``path`` as OpenCV reads it; UserError for a missing, cut or unreadable file."""
    if not os.path.isfile(path):
        raise UserError(f"{path}: no such image file")
    try:
        _check_complete(path)
    except OSError as exc:
        raise UserError(f"{path}: cannot read the image ({exc.strerror})") from None
    img = cv2.imread(path, cv2.IMREAD_UNCHANGED)
    if img is None:
        raise UserError(f"{path}: not an image OpenCV can read")
    return img


def write_image(path, image):
    """Write ``image`` to ``path`` (its extension picks the format); UserError for a folder or a failed write."""
    if os.path.isdir(path):
        raise UserError(f"{path}: is a folder, give an image file name")
    try:
        written = cv2.imwrite(path, image)
    except cv2.error:   # OpenCV 4.6 raises on an unknown extension instead of returning False
        written = False
    if not written:
        raise UserError(f"{path}: cannot write the image (unknown extension or missing folder?)")
