"""Which files of a visual memory folder (toolbox format, dissertation 5.4) are its snapshots.

The one rule, for every reader of such a folder (``omnicam localize``,
the evaluation toolbox, ``memory import``): the plain files whose name
ends in ``.png``, ``.jpg`` or ``.jpeg`` (any case) and does not start with
a dot, in the order of their names.  Everything else (``odometry.csv``,
``camera.yaml``, notes, hidden files) is not a snapshot.

A snapshot may have a depth image beside it (rendered memories,
``sim_memory offsets --depth``): ``NNNNNN.depth.npy`` for ``NNNNNN.png``, a
NumPy float32 (H, W) array of the metric distance [m] from the camera centre
along each pixel's ray, ``inf`` where the sky shows, NaN outside the
camera's valid ring.  Its name does not end in an image suffix, so readers
that know nothing of depth never take it for a snapshot; folders without
depth images read as before.
"""
import os

import numpy as np

from omnicam.errors import UserError

SNAPSHOT_SUFFIXES = (".png", ".jpg", ".jpeg")
DEPTH_SUFFIX = ".depth.npy"


def is_snapshot_name(name):
    """True for a file name that the rule counts as a snapshot image."""
    return not name.startswith(".") and name.lower().endswith(SNAPSHOT_SUFFIXES)


def snapshot_names(folder):
    """The snapshot file names of ``folder`` (no path), sorted; raises OSError for a folder that cannot be listed."""
    return sorted(n for n in os.listdir(folder)
                  if is_snapshot_name(n) and os.path.isfile(os.path.join(folder, n)))


def snapshot_files(folder):
    """The snapshot images of ``folder`` (paths), sorted by name; UserError for a missing folder or none in it."""
    if not os.path.isdir(folder):
        raise UserError(f"{folder}: no such memory folder")
    files = [os.path.join(folder, n) for n in snapshot_names(folder)]
    if not files:
        raise UserError(f"{folder}: no PNG (or JPEG) snapshots in the memory folder")
    return files


def depth_file(snapshot):
    """Path of the depth image beside a snapshot (``a/000003.png`` -> ``a/000003.depth.npy``), present or not."""
    return os.path.splitext(snapshot)[0] + DEPTH_SUFFIX


def load_depth(snapshot, shape=None):
    """The depth image of a snapshot (float32 (H, W) [m], see the module doc), or None where it has none.

    ``shape`` (H, W), when given, must match.  UserError (one line naming
    the file) for a file that is not such an array.
    """
    path = depth_file(snapshot)
    if not os.path.isfile(path):
        return None
    try:
        depth = np.load(path, allow_pickle=False)
    except (OSError, ValueError) as e:
        raise UserError(f"{path}: not a NumPy depth image ({e})") from None
    if depth.dtype != np.float32 or depth.ndim != 2 or (shape is not None and depth.shape != tuple(shape)):
        raise UserError(f"{path}: expected a float32 {tuple(shape) if shape else '(H, W)'} depth image in metres, "
                        f"got {depth.dtype} {depth.shape}")
    return depth
