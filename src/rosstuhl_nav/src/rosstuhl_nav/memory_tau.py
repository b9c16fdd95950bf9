"""A taught memory's own failure threshold tau (dissertation 4.1, 5.2) and how the localizer finds it.

After a demonstration the recorder (and ``memory calibrate SESSION``)
calibrates tau from the taught views themselves: every snapshot, through
the navigation pipeline exactly as the image aligner preprocesses it, is
localized among the memory's other snapshots (its own left out), so its
best match is a neighbour 0.5 m or 15 deg away (correct when within
``epsilon`` snapshots), the same place passed again (correct: the
snapshots' odometry positions lie within ``SAME_PLACE_M`` plus the drift
``SAME_PLACE_PER_M`` per metre driven in between; a loop's entry matches
its exit) or an aliased place (incorrect).  Where the snapshots bag holds
the IMU's orientation (the recorder records ``imu/data``), those positions
are the odometry's steps turned by the IMU's heading instead of the wheels'
(:func:`imu_corrected`): a chair whose wheels differ by 2 % in radius turns
its odometry by about 1 deg per metre, 8 m off after a 44 m loop, and the
loop's exit was then counted as an aliased place.  Identical snapshots (IDF 0)
are one snapshot, and a tau that is not positive is refused.  tau is the r@p1
threshold of these matches (precision 1, recall maximal;
:func:`omnicam.evaluation.calibrate.calibrate_taught`) times ``margin``.
It is written beside the snapshots bag as ``snapshots/<session>.tau.yaml``
(the tau file format of ``omnicam evaluate calibrate``), and the localizer
reads the tau of each memory of a loaded plan from there.

No ROS: storage, pipeline and IDF are passed in.
"""
import hashlib
import math
import os

import numpy as np
from rosstuhl_base.quaternion import yaw_from_quaternion

from . import bag_io
from . import storage as st
from .errors import NavError
from .route_following_controller import path_yaws
from .stamps import stamp_ns

TAU_SUFFIX = ".tau.yaml"
IMU_TOPIC = "imu/data"     # the recorder's IMU topic (recorder.DEFAULT_TOPICS)
#: tau = MARGIN * the taught views' r@p1 threshold.  The threshold is the
#: worst IDF of a correct neighbour match 0.5 m away; a repeat sees its
#: nearest snapshot from up to 0.25 m along the route and a few decimetres
#: beside it, under other light: the margin keeps those matches accepted
#: (docs/navigation.md gives the figures this was chosen on).
MARGIN = 2.0
EPSILON = 2
#: [m] two snapshots whose odometry positions lie closer are of the same place
#: (EPSILON neighbours at the 0.5 m snapshot distance reach as far).
SAME_PLACE_M = 1.0
#: [m per m] ... plus this much per metre of odometry travel between them:
#: odometry drifts with the distance driven, so the two passes of a loop
#: are metres apart in odometry after tens of metres (the localizer's gate
#: grows the same way, ``gate_per_m``).  Neighbours along the route are
#: never the same place by it: their odometry distance is about their
#: travel, far above 1 m + 5 % of it.
SAME_PLACE_PER_M = 0.05


class MemoryTauError(NavError):
    """A memory whose tau cannot be calibrated (too few snapshots, no precision 1); names the session."""


class PipelineFileError(NavError, ValueError):
    """A pipeline file (``memory calibrate --pipeline``) that cannot be read; names the file and key."""


def read_pipeline_file(path):
    """(pipeline list, idf) of a pipeline YAML as navigation.launch loads it; PipelineFileError (a ValueError)
    naming file and key."""
    from omnicam import vca
    from omnicam.pipeline import Pipeline, PipelineError
    from omnicam.text_files import load_yaml, short
    data = load_yaml(path, 1 << 20, PipelineFileError, "pipeline file")
    if not isinstance(data, dict) or not isinstance(data.get("pipeline", []), list):
        raise PipelineFileError(f"{path}: expected a mapping with pipeline (a list) and idf")
    unknown = sorted(str(k) for k in set(data) - {"pipeline", "idf"})
    if unknown:
        raise PipelineFileError(f"{path}: unknown key {short(unknown[0])} (pipeline, idf)")
    idf = data.get("idf", "sad")
    if not isinstance(idf, str) or idf not in vca.IDFS:
        raise PipelineFileError(f"{path}: idf: unknown IDF {short(idf)} (one of {', '.join(vca.IDFS)})")
    try:
        Pipeline.from_list(data.get("pipeline") or [])
    except PipelineError as exc:
        raise PipelineFileError(f"{path}: pipeline: {exc}") from None
    return data.get("pipeline") or [], idf


def tau_path(storage, session):
    """``<root>/snapshots/<session>.tau.yaml``."""
    st.check_session_name(session)
    return os.path.join(storage.folder(st.SNAPSHOTS), session + TAU_SUFFIX)


def _bag_digest(path):
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def calibrate_session(storage, session, pipeline, idf, margin=MARGIN, epsilon=EPSILON, threads=0):
    """Calibrate one session's tau on its taught views and write its tau file.

    Parameters
    ----------
    pipeline : list
        The navigation pipeline (``visual_navigation/pipeline``), run as the
        image aligner runs it (:func:`rosstuhl_nav.preprocessing.make_preprocessor`).
    idf : str

    Returns
    -------
    (path, content) : the tau file written and its content (dict)

    Raises
    ------
    MemoryTauError, rosstuhl_nav.bag_io.BagError, rosstuhl_nav.preprocessing.PipelineError
    """
    from omnicam import vca
    from omnicam.evaluation import metrics
    from omnicam.evaluation.calibrate import TAU_FORMAT, calibrate_taught, write_tau_file
    from omnicam.evaluation.experiment import _now
    if not (margin > 0 and math.isfinite(margin)):
        raise ValueError(f"margin must be a finite number > 0, got {margin}")
    bag = storage.bag_path(st.SNAPSHOTS, session)
    if not os.path.exists(bag):
        raise MemoryTauError(f"session {session!r}: no snapshots bag {bag}")
    views, poses, stamps = taught_views(storage, session, pipeline, with_stamps=True)
    positions = imu_corrected(poses, imu_yaw_at(bag, stamps))
    if len(views) <= epsilon + 1:
        raise MemoryTauError(f"session {session!r}: {len(views)} snapshots, too few to calibrate tau")
    D, _ = vca.localize_matrix(views, views, idf, threads=threads)
    r = calibrate_taught(D, epsilon=epsilon, same_place=same_place(positions))
    if not r.possible:
        raise MemoryTauError(f"session {session!r}: no tau gives precision 1 on its taught views (an aliased "
                             "place matches better than every neighbour); failure detection needs an explicit tau")
    if not (r.tau * margin > 0 and math.isfinite(r.tau * margin)):
        raise MemoryTauError(f"session {session!r}: the taught views give tau {r.tau * margin:.6g}, not a positive "
                             "number (identical views?); failure detection needs an explicit tau")
    content = dict(format=TAU_FORMAT, format_version=1, memory=bag, memory_digest=_bag_digest(bag),
                   pipeline=list(pipeline or []), idf=idf, tau=float(r.tau * margin), epsilon=int(epsilon),
                   margin=float(margin), source="taught-views", recall=float(r.recall),
                   cases={k: getattr(r, k) for k in metrics.CASES}, created_utc=_now())
    path = tau_path(storage, session)
    try:
        write_tau_file(path, content)
    except Exception as exc:   # omnicam's UserError: the message names the file
        raise MemoryTauError(str(exc)) from None
    return path, content


def taught_views(storage, session, pipeline, with_stamps=False):
    """(views (N, H, W), odometry positions (N, 2) [m]) of a session's snapshots through the navigation pipeline;
    with ``with_stamps``, (views, odometry poses (N, 7): x, y, z [m], qx, qy, qz, qw, stamps (N,) ns).

    Read through the image aligner's pack for its default configuration
    (pictures of the default width, no cascade; :mod:`rosstuhl_nav.packed_memory`),
    which is written here when missing: after a demonstration the aligner's
    first load of the new memory then reads its pack.  The views are the
    ones the aligner loads, bit for bit; a memory whose snapshots cannot be
    packed is preprocessed from the bag.
    """
    from omnicam.image_msg import from_image_msg
    from .aligner_pictures import SnapshotPictures
    from .image_aligner import ImageAlignerNodeParams, aligner_pack_store, read_snapshots
    from .packed_memory import PackError
    from .preprocessing import make_preprocessor
    preprocess = make_preprocessor(pipeline)
    store = aligner_pack_store(storage, list(pipeline or []), preprocess, None,
                               SnapshotPictures(ImageAlignerNodeParams.picture_width))
    try:
        packed, _ = store.get(session)
        views, poses, stamps = packed.layers[0], np.asarray(packed.poses, dtype=float), np.asarray(packed.stamps)
    except PackError:
        snaps = read_snapshots(storage.bag_path(st.SNAPSHOTS, session), odom_topic=st.ODOM_TOPIC)
        views = [np.asarray(preprocess(from_image_msg(img), info)) for _, img, info, _ in snaps]
        views = np.stack(views) if views else np.zeros((0, 1, 1))
        poses = np.array([p for *_, p in snaps], dtype=float).reshape(-1, 7)
        stamps = np.array([s for s, *_ in snaps], dtype=np.int64)
    return (views, poses, stamps) if with_stamps else (views, poses[:, :2])


def imu_yaw_at(bag, stamps, max_gap_s=1.0):
    """(N,) [rad] the IMU's heading at each of ``stamps`` (ns) from the bag's ``imu/data``, NaN where unknown.

    Interpolated (unwrapped) between the two nearest messages; NaN where the
    nearest message is over ``max_gap_s`` away, or where the bag has no IMU
    orientation (none recorded, or an IMU that reports none: covariance[0] = -1).
    """
    stamps = np.asarray(stamps, dtype=np.int64)
    rows = []
    for _, msg, t in bag_io.read_all(bag, topics=[IMU_TOPIC]):
        q = msg.orientation
        if msg.orientation_covariance[0] == -1 or not any((q.x, q.y, q.z, q.w)):
            continue
        rows.append((stamp_ns(msg, t), yaw_from_quaternion(q)))
    if len(rows) < 2:
        return np.full(len(stamps), np.nan)
    rows.sort()
    t_imu = np.array([r[0] for r in rows], dtype=np.int64)
    yaw = np.unwrap([r[1] for r in rows])
    out = np.interp(stamps.astype(float), t_imu.astype(float), yaw)
    after = np.clip(np.searchsorted(t_imu, stamps), 0, len(t_imu) - 1)
    before = np.clip(after - 1, 0, len(t_imu) - 1)
    gap = np.minimum(np.abs(t_imu[after] - stamps), np.abs(t_imu[before] - stamps))
    out[gap > max_gap_s * 1e9] = np.nan
    return out


def imu_corrected(poses, imu_yaw):
    """(N, 2) [m] snapshot positions: the odometry's steps between snapshots turned by the IMU's heading.

    ``poses`` (N, 7) odometry poses (x, y, z, qx, qy, qz, qw) in taught order;
    ``imu_yaw`` (N,) [rad] the IMU's heading at each.  Each step from one
    snapshot to the next keeps its length and its direction relative to the
    chair, but the chair's heading change since the first snapshot is the
    IMU's, not the wheels' (over a 0.5 m step the two differ by little; over a
    loop the wheels' error adds up).  The odometry positions as they are
    where any heading is unknown (no IMU recorded) or a pose is NaN.
    """
    poses = np.asarray(poses, dtype=float).reshape(-1, 7)
    xy = poses[:, :2].copy()
    imu_yaw = np.asarray(imu_yaw, dtype=float)
    if len(xy) < 2 or len(imu_yaw) != len(xy) or not np.isfinite(imu_yaw).all() or not np.isfinite(poses).all():
        return xy
    odom_yaw = np.unwrap(path_yaws(poses)[:, 2])
    correction = np.unwrap(imu_yaw - odom_yaw)
    correction -= correction[0]
    turn = (correction[1:] + correction[:-1]) / 2
    step = np.diff(xy, axis=0)
    c, s = np.cos(turn), np.sin(turn)
    turned = np.c_[c * step[:, 0] - s * step[:, 1], s * step[:, 0] + c * step[:, 1]]
    return np.vstack([xy[:1], xy[0] + np.cumsum(turned, axis=0)])


def same_place(xy, radius=SAME_PLACE_M, per_m=SAME_PLACE_PER_M):
    """(N, N) bool: snapshot pairs of the same place by their odometry positions ``xy`` ((N, 2) m, in taught
    order; NaN: unknown).

    Within ``radius`` plus ``per_m`` times the odometry travel between the two (the path length along
    ``xy``): the drift odometry may have gathered in between.  An unknown position is never the same place.
    """
    xy = np.asarray(xy, dtype=float)
    steps = np.hypot(*np.diff(xy, axis=0).T) if len(xy) > 1 else np.zeros(0)
    travel = np.r_[0.0, np.cumsum(np.nan_to_num(steps))]
    allowed = radius + per_m * np.abs(travel[:, None] - travel[None, :])
    with np.errstate(invalid="ignore"):
        return np.hypot(*(xy[:, None, :] - xy[None, :, :]).transpose(2, 0, 1)) < allowed


def after_demonstration(storage, pipeline, idf, margin=MARGIN, log=lambda level, text: None):
    """The recorder's ``after_stop``: calibrate the new session's tau; returns the StopRecording message.

    A memory without a tau is still a memory: the reason is logged and returned, never raised.
    """
    def calibrate(session):
        try:
            path, content = calibrate_session(storage, session, pipeline, idf, margin=margin)
        except Exception as exc:   # too few snapshots, no precision 1, a pipeline error: keep the session
            log("warn", f"no tau for {session}: {exc}")
            return f"no tau calibrated: {exc}"
        log("info", f"tau {content['tau']:.6g} (recall {content['recall']:.2f} on the taught views) written to {path}")
        return f"tau {content['tau']:.6g} calibrated into {path}"
    return calibrate


def memory_taus(storage, memories, pipeline, idf):
    """tau of each memory from its tau file.

    Returns
    -------
    taus : list of float, one per memory (``inf``: none usable, detection off there)
    notes : list of str, one per distinct memory, saying which tau is used or why none
        (a file made for another pipeline or IDF, malformed, unknown keys: the
        error names file and key)
    """
    from omnicam.cascade import TauFileError, load_tau_file
    found, notes = {}, []
    for name in memories:
        if name in found:
            continue
        try:
            path = tau_path(storage, name)
        except ValueError as exc:
            found[name] = math.inf
            notes.append(f"{name}: {exc}")
            continue
        if not os.path.exists(path):
            found[name] = math.inf
            notes.append(f"{name}: no tau file ({path}): failure detection off on its segments "
                         f"(`memory calibrate {name}` writes one)")
            continue
        try:
            found[name] = load_tau_file(path, pipeline, idf)
            notes.append(f"{name}: tau {found[name]:.6g} from {path}")
        except TauFileError as exc:
            found[name] = math.inf
            notes.append(f"{name}: {exc}: failure detection off on its segments")
    return [found[name] for name in memories], notes
