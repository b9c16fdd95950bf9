"""The loaded plan's snapshots as pictures for people: grey panoramas made in the aligner's one pass.

The image aligner is the one reader of a plan's snapshots bags (one owner
per datum).  Front ends that show the matched snapshot beside the camera's
view (the GUI's live picture) ask the aligner for it by index
(``visual_navigation/aligner/picture``) instead of reading the bags again.
The pictures are made while the aligner preprocesses each snapshot for
navigation, from the same decoded image: a grey panorama (Unwrap with the
snapshot's own camera info; an image without one is taken as a panorama
already) scaled to ``width`` pixels, uint8 spread for viewing
(:func:`omnicam.display.to_display`).  A snapshot its camera info does
not fit is pictured as it was taken: pictures never fail a load.

No ROS.
"""
import cv2
import numpy as np

from omnicam.display import to_display
from omnicam.pipeline import to_gray

from .preprocessing import make_preprocessor

#: [px] width of a picture: the GUI shows it at about 440 px on an 800 px screen;
#: 1444 snapshots (the 5.6 route) take 1444 x 360 x 60 bytes, about 31 MB.
DEFAULT_WIDTH = 360
_UNWRAPS = {}      # width -> the Unwrap preprocessor (its lookup tables are cached per camera inside)


def picture(image, info, width=DEFAULT_WIDTH):
    """(h, ``width``) uint8 grey panorama of a raw ``image`` (H0, W0[, C]) with its OmniCameraInfo ``info``.

    ``info`` None: the image is a panorama already and is only scaled.
    The aspect ratio is kept (height at least 1 px).
    """
    if info is not None:
        if width not in _UNWRAPS:
            _UNWRAPS[width] = make_preprocessor([{"Unwrap": {"width": int(width)}}])
        out = np.asarray(_UNWRAPS[width](image, info))
    else:
        out = np.asarray(to_gray(np.asarray(image)))
        h = max(1, round(out.shape[0] * width / out.shape[1]))
        if out.shape[1] != width:   # grey levels of a uint8 camera stay as they are; others are spread
            src = out if out.dtype == np.uint8 else out.astype(np.float32)
            out = cv2.resize(src, (int(width), h), interpolation=cv2.INTER_AREA)
    return np.ascontiguousarray(to_display(out))


class SnapshotPictures:
    """One picture per snapshot of the loaded plan.

    Parameters
    ----------
    width : int [px], the pictures' width (1..4096)
    """

    def __init__(self, width=DEFAULT_WIDTH):
        if not 1 <= int(width) <= 4096:
            raise ValueError(f"picture_width must be in 1..4096 px, got {width}")
        self.width = int(width)
        # (pictures: list of (h, width) uint8 or None, reverse: (N,) bool, the load's stamp), replaced
        # whole so that a service thread never sees half of a new load
        self._state = (None, None, None)

    def collecting(self, preprocess):
        """(preprocess that also makes each snapshot's picture, the pictures list) for one load.

        Pass the first to :func:`rosstuhl_nav.image_aligner.load_synthetic_memory`
        and the second to :meth:`install` once the load succeeded.
        """
        out = []

        def both(image, info):
            out.append(self.make(image, info))
            return preprocess(image, info)
        return both, out

    def make(self, image, info):
        """The picture of one snapshot (raw ``image``, its camera ``info``): :func:`picture`, or as it was taken."""
        try:
            return picture(image, info, self.width)
        except ValueError:   # a picture must never cost the navigation its load: shown as it was taken
            return picture(image, None, self.width)

    def install(self, pictures, reverse, stamp):
        """The pictures of a loaded plan (``reverse``: (N,) bool per snapshot) and the load's stamp."""
        if len(pictures) != len(reverse):
            raise ValueError(f"{len(pictures)} pictures for {len(reverse)} snapshots")
        self._state = (list(pictures), np.asarray(reverse, dtype=bool), stamp)

    def unload(self, stamp=None):
        self._state = (None, None, stamp)

    @property
    def stamp(self):
        """The stamp of the last load or unload (None: none yet)."""
        return self._state[2]

    def get(self, index):
        """(picture (h, width) uint8, reverse bool, the load's stamp) of snapshot ``index``.

        Raises IndexError naming the count when nothing is loaded or ``index`` is outside.
        """
        pictures, reverse, stamp = self._state
        if pictures is None:
            raise IndexError("no plan loaded")
        if not 0 <= index < len(pictures):
            raise IndexError(f"snapshot {index} outside the loaded plan's 0..{len(pictures) - 1}")
        return pictures[index], bool(reverse[index]), stamp
