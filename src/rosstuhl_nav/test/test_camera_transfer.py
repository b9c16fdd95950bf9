"""Knowledge transfer while driving (4.5.2): the pipeline equalized for two cameras, and the image aligner
loading a memory taught with one camera for views of another."""
import math
import os

import numpy as np
import pytest
import yaml

from omnicam import models
from omnicam.image_msg import to_image_msg
from omnicam.msg import OmniCameraInfo
from rosstuhl_nav import camera_transfer as ct
from rosstuhl_nav import synthetic
from rosstuhl_nav.camera_transfer import CameraView, TransferError, transfer_pipeline
from rosstuhl_nav.image_aligner import ImageAligner, ImageAlignerRunner, MemoryRange
from rosstuhl_nav.preprocessing import make_preprocessor
from rosstuhl_nav.storage import Storage

HERE = os.path.dirname(os.path.abspath(__file__))
with open(os.path.join(HERE, "..", "config", "pipeline_lbp.yaml")) as f:
    NAV = yaml.safe_load(f)["pipeline"]           # ReducedVerticalFOV [-40, 50], Unwrap, LowResolution 2.5, LBP
OMNICAM_CONFIG = os.path.join(HERE, "..", "..", "omnicam", "config")
SP360 = CameraView(-17.0, 69.5, 0.152)
LORENAV = CameraView(-90.0, 14.8, 0.437)


def rvf(spec):
    return [e["ReducedVerticalFOV"] for e in spec if isinstance(e, dict) and "ReducedVerticalFOV" in e]


def test_one_camera_or_cameras_that_see_the_whole_request_leave_the_pipeline_as_it_is():
    assert transfer_pipeline(NAV, [SP360]) == (NAV, None)
    assert transfer_pipeline(NAV, [SP360, SP360, None]) == (NAV, None)
    wide = [CameraView(-45.0, 90.0, 0.3), CameraView(-60.0, 80.0, 0.5)]    # both see [-40, 50] whole
    assert transfer_pipeline(NAV, wide) == (NAV, None)


def test_an_sp360_memory_repeated_with_a_lorenav_compares_the_elevations_both_see():
    spec, common = transfer_pipeline(NAV, [SP360, LORENAV])
    assert common == (-17.0, 14.8)
    assert rvf(spec) == [{"min_fov": -17.0, "max_fov": 14.8}]
    assert spec[1:] == NAV[1:] and rvf(NAV) == [{"min_fov": -40.0, "max_fov": 50.0}]   # the input is untouched


def test_the_shipped_calibrations_give_the_same_common_view():
    views = [ct.camera_view(models.load_calibration(os.path.join(OMNICAM_CONFIG, f)))
             for f in ("sp360_usb_1440.yaml", "lorenav_640x480.yaml")]
    spec, (lo, hi) = transfer_pipeline(NAV, views)
    assert lo == pytest.approx(-17.0, abs=0.1) and hi == pytest.approx(14.8, abs=0.1)


def test_without_reduced_vfov_one_is_put_before_unwrap_and_unwrap_gets_the_coarser_size():
    spec, common = transfer_pipeline(["Unwrap", {"LBP": {"points": 8}}], [SP360, LORENAV])
    assert common == (-17.0, 14.8)
    assert spec[0] == {"ReducedVerticalFOV": {"min_fov": -17.0, "max_fov": 14.8}}
    # No LowResolution: Unwrap's own size from the coarser camera (0.437 deg/px), the same for both cameras.
    assert spec[1] == {"Unwrap": {"width": round(360 / 0.437), "height": round(31.8 / 0.437)}}
    assert spec[2] == {"LBP": {"points": 8}}


def test_cameras_of_one_field_but_two_resolutions_get_one_unwrap_size():
    a, b = CameraView(-45.0, 90.0, 0.3), CameraView(-45.0, 90.0, 0.5)
    spec, common = transfer_pipeline([{"ReducedVerticalFOV": {"min_fov": -30.0, "max_fov": 30.0}}, "Unwrap"], [a, b])
    assert common == (-30.0, 30.0) and spec[1] == {"Unwrap": {"width": 720, "height": 120}}


@pytest.mark.parametrize("spec, cameras, message", [
    (NAV, [CameraView(20.0, 90.0, 0.2), LORENAV], "share no elevations"),
    ([{"LBP": {"points": 8}}], [SP360, LORENAV], "no Unwrap"),
])
def test_cameras_that_cannot_be_equalized_are_one_line(spec, cameras, message):
    with pytest.raises(TransferError, match=message):
        transfer_pipeline(spec, cameras)


def test_a_message_and_its_model_give_one_view_and_headers_do_not_count():
    model = models.load_calibration(os.path.join(OMNICAM_CONFIG, "lorenav_640x480.yaml"))
    a, b = model.to_msg(), model.to_msg()
    b.header.stamp.secs = 99
    assert ct.camera_view(a) == ct.camera_view(b) == ct.camera_view(model)
    assert ct.camera_view(a).lo_deg == pytest.approx(-90.0) and ct.camera_view(a).hi_deg == pytest.approx(14.8, 0.01)
    assert ct.camera_view(None) is None


# -- the aligner: a memory of one camera, views of another -------------------------------------------------
WIDE, NARROW = 270.0, 190.0         # the synthetic cameras' fields: [-45, 90] and [-5, 90] deg of elevation
PIPE = [{"ReducedVerticalFOV": {"min_fov": -40.0, "max_fov": 50.0}}, "Unwrap",
        {"LowResolution": {"azimuth_resolution": 5.0, "elevation_resolution": 5.0}}]
T0 = 1000 * 10 ** 9


@pytest.fixture(scope="module")
def wide_memory(tmp_path_factory):
    """A 6 m route taught with the wide camera."""
    s = Storage(str(tmp_path_factory.mktemp("wide")))
    poses = synthetic.route([(0, 0), (6, 0)], step=0.1)
    world = synthetic.World(7, avoid=poses[:, :2])
    synthetic.write_session(s, "wide", world, poses, {}, image_fn=lambda x, y, yaw: world.omni_image(x, y, yaw),
                            camera=synthetic.omni_model(fov_deg=WIDE))
    return s, world, [MemoryRange("wide", T0, T0 + len(poses) * 10 ** 8, False)]


def info(fov_deg, stamp_ns=0):
    msg = OmniCameraInfo(**synthetic.omni_model(fov_deg=fov_deg))
    msg.header.stamp.secs, msg.header.stamp.nsecs = divmod(stamp_ns, 10 ** 9)
    return msg


def make_runner(storage, transfer, packed=False):
    logs, results = [], []
    pre = make_preprocessor(PIPE)
    r = ImageAlignerRunner(ImageAligner(pre, idf="sad", off_route=False), storage, pre,
                           publish_result=lambda header, out, *stages: results.append(out),
                           publish_layout=lambda layout: None, clock=lambda: 1,
                           log=lambda level, text: logs.append((level, text)), release=lambda: None,
                           pipeline=PIPE, pack_pipeline=PIPE if packed else None, knowledge_transfer=transfer)
    r.start()
    return r, logs, results


def align(runner, results, world, x, yaw_deg, fov_deg, stamp_ns):
    runner.on_info(stamp_ns, info(fov_deg, stamp_ns))
    msg = to_image_msg(world.omni_image(x, 0.05, math.radians(yaw_deg), fov_deg=fov_deg))
    msg.header.stamp.secs, msg.header.stamp.nsecs = divmod(stamp_ns, 10 ** 9)
    runner.on_image(msg)
    idx, headings, idfs = results[-1][:3]
    best = int(np.argmin(idfs))
    return int(idx[best]), math.degrees(headings[best]), float(idfs[best])


def test_views_of_a_narrower_camera_find_their_snapshot_only_with_knowledge_transfer(wide_memory):
    storage, world, plan = wide_memory
    views = [(1.5, 20.0), (3.0, -35.0), (4.5, 60.0)]     # (x [m], yaw [deg]) 0.05 m beside the route
    for transfer in (True, False):
        runner, logs, results = make_runner(storage, transfer)
        runner.on_info(1, info(NARROW, 1))                     # the live camera, heard before the goal
        assert runner.load(plan, []).success
        notes = [t for _, t in logs if "knowledge transfer" in t]
        runner.window(0, -1)
        if transfer:
            assert len(notes) == 1 and "comparing elevations [-5.0, 50.0] deg" in notes[0], logs
            assert runner.core.memory.images.shape[1] == 11            # (50 - -5) / 5 rows
            for k, (x, yaw) in enumerate(views):
                snapshot, heading, _ = align(runner, results, world, x, yaw, NARROW, 10 ** 9 * (k + 2))
                assert abs(0.5 * snapshot - x) <= 0.5 and heading == pytest.approx(-yaw, abs=5.0)
        else:
            # The wide camera's snapshots cover [-40, 50] deg in 18 rows, the narrow one's views [-5, 50] in 11:
            # no view can be compared at all.
            assert not notes and runner.core.memory.images.shape[1] == 18
            for k, (x, yaw) in enumerate(views):
                with pytest.raises(IndexError):
                    align(runner, results, world, x, yaw, NARROW, 10 ** 9 * (k + 2))
            assert [t for lv, t in logs if lv == "warn"] == \
                ["alignment failed: ValueError: memory images are (18, 72) but the query is (11, 72)"] * 3


def test_views_of_the_taught_camera_load_as_without_knowledge_transfer(wide_memory):
    storage, world, plan = wide_memory
    on, logs, _ = make_runner(storage, True)
    off, _, _ = make_runner(storage, False)
    on.on_info(1, info(WIDE, 1))
    assert on.load(plan, []).success and off.load(plan, []).success
    assert not [t for _, t in logs if "knowledge transfer" in t]
    a, b = on.core.memory.images, off.core.memory.images
    assert a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()


def test_the_equalized_snapshots_have_a_pack_of_their_own(wide_memory):
    storage, world, plan = wide_memory
    loads = []
    for live in (WIDE, NARROW, NARROW):
        runner, logs, _ = make_runner(storage, True, packed=True)
        runner.on_info(1, info(live, 1))
        assert runner.load(plan, []).success
        loads.append((runner, logs))
    packs = sorted(f for f in os.listdir(storage.folder("snapshots")) if f.endswith(".pack"))
    assert len(packs) == 2, packs                          # the pipeline's own and the equalized one
    assert any("1 memories read from packs" in t for _, t in loads[2][1]), loads[2][1]
    assert loads[1][0].core.memory.images.shape == loads[2][0].core.memory.images.shape
    assert loads[1][0].core.memory.images.tobytes() == loads[2][0].core.memory.images.tobytes()


def test_a_view_of_another_camera_than_the_loaded_one_is_said(wide_memory):
    storage, world, plan = wide_memory
    runner, logs, results = make_runner(storage, True)
    runner.on_info(1, info(WIDE, 1))
    assert runner.load(plan, []).success
    runner.window(0, -1)
    align(runner, results, world, 2.0, 0.0, WIDE, 2 * 10 ** 9)
    assert not [t for lv, t in logs if lv == "warn"]
    runner.on_info(3 * 10 ** 9, info(NARROW, 3 * 10 ** 9))
    msg = to_image_msg(world.omni_image(2.0, 0.0, 0.0, fov_deg=NARROW))
    msg.header.stamp.secs = 3
    runner.on_image(msg)
    assert any(lv == "warn" and "not the one the plan was loaded for" in t for lv, t in logs), logs
