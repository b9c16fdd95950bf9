"""Camera models, calibration files and unwrapping."""

import math
import os

import cv2
import numpy as np
import pytest
import yaml

import reference
from rosstuhl_testdata import real_data
from omnicam import models, unwrap, vca

CONFIG = os.path.join(os.path.dirname(__file__), "..", "config")


def naive():
    return models.NaiveModel(width=200, height=160, pole=(99.5, 80.0), radius=75.0, border_radius=80.0,
                             fov_rad=math.radians(200), model="synthetic")


@pytest.fixture(scope="module")
def matsuren():
    return models.load_calibration(real_data("fisheye_matsuren", "calib_results_0.txt"))


def test_ocamcalib_file_is_read_field_by_field():
    m = models.load_calibration(real_data("ocamcalib_fisheye2", "calib_results_Fisheye2.txt"))
    assert isinstance(m, models.ScaramuzzaModel)
    assert (m.width, m.height) == (748, 480)
    assert m.pole == pytest.approx((385.783141, 241.019976))  # (x = column, y = row)
    assert m.poly == pytest.approx((-206.3866, 0.0, 2.165610e-03, -4.495456e-06, 1.810639e-08))
    assert len(m.inv_poly) == 12
    assert (m.c, m.d, m.e) == pytest.approx((0.998881, -0.042038, 0.045079))


@pytest.mark.parametrize("calib", [("fisheye_matsuren", "calib_results_0.txt"),
                                   ("ocamcalib_fisheye2", "calib_results_Fisheye2.txt")])
def test_piecewise_inverse_agrees_with_ocamcalib_world2cam(calib):
    m = models.load_calibration(real_data(*calib))
    lo, hi = m.valid_elevation_range_deg()
    az = np.radians(np.linspace(-180, 179, 37))[None, :]
    el = np.radians(np.linspace(lo + 1, min(hi, 89.0), 15))[:, None]
    x, y = m.project(az + 0 * el, el + 0 * az)
    # Rays back through OCamCalib's cam2world, forward again with its world2cam (inv_poly).
    rays = m.image_to_ray(x, y)
    x2, y2 = m.ray_to_image_invpoly(rays)
    assert np.nanmax(np.hypot(x - x2, y - y2)) < 0.5
    # And the ray's angle to the axis is the elevation we asked for.
    off = np.arctan2(np.hypot(rays[..., 0], rays[..., 1]), -rays[..., 2])
    np.testing.assert_allclose(np.pi / 2 - off, np.broadcast_to(el, off.shape), atol=1e-3)


def test_naive_projection_follows_eq_4_18():
    # Mounted as in eq. 4.18-4.19 (mount_yaw_deg 180): straight ahead (azimuth 0) lies below the pole.
    m = models.NaiveModel(**{**naive().__dict__, "mount_yaw_deg": 180.0})
    x, y = m.project(np.array([0.0, np.pi / 2]), np.radians([0.0, 0.0]))
    rho = 80.0 * 90 / 100  # horizon: 90 deg off axis, fov/2 = 100 deg at border radius 80
    np.testing.assert_allclose([x[0], y[0]], [99.5, 80.0 + rho], atol=1e-9)
    np.testing.assert_allclose([x[1], y[1]], [99.5 - rho, 80.0], atol=1e-9)
    down = models.NaiveModel(**{**m.__dict__, "orientation": "downward"})
    xd, yd = down.project(np.array([np.pi / 2]), np.radians([0.0]))
    np.testing.assert_allclose([xd[0], yd[0]], [99.5 + rho, 80.0], atol=1e-9)  # mirrored
    assert m.valid_elevation_range_deg() == pytest.approx((90 - 75 * 100 / 80, 90))


def test_yaml_and_message_round_trips(tmp_path, matsuren):
    for m in (naive(), matsuren.with_vfov(-10, 40)):
        path = tmp_path / "cam.yaml"
        path.write_text(yaml.safe_dump(m.to_dict()))
        back = models.load_calibration(str(path))
        assert type(back) is type(m)
        assert back.pole == pytest.approx(m.pole) and back.radius == pytest.approx(m.radius)
        assert back.elevation_range_deg() == pytest.approx(m.elevation_range_deg())
        msg = m.to_msg()
        assert msg.projection == m.projection and msg.width == m.width
        again = models.from_msg(msg)
        assert type(again) is type(m)
        np.testing.assert_allclose(again.project(np.array([0.3]), np.array([0.2])),
                                   m.project(np.array([0.3]), np.array([0.2])), rtol=1e-5)


def test_zhang_table_5_3_parameters():
    m = models.load_calibration(os.path.join(CONFIG, "zhang_table_5_3.yaml"))
    assert m.optics == "hyperbolic"
    lo, hi = m.valid_elevation_range_deg()
    assert lo < 0 < hi  # a catadioptric camera sees below and above the horizon
    pano, pm = unwrap.unwrap(np.full((480, 640), 7, np.uint8), m, 144)
    assert pano.shape == (pm.height, 144) and pano.min() == 7


# common_view's knowledge transfer is tested for correspondence (not only shapes) in
# test_evaluation_transfer.py, on two simulated cameras at the same poses.


def test_remap_matches_cv2_with_the_same_tables(matsuren):
    img = cv2.imread(real_data("fisheye_matsuren", "img0.jpg"))
    mx, my = unwrap.remap_tables(matsuren, 360, 64)
    pano, _ = unwrap.unwrap(img, matsuren, 360, 64)
    ref = cv2.remap(img, np.nan_to_num(mx, nan=-10), np.nan_to_num(my, nan=-10), cv2.INTER_LINEAR,
                    borderMode=cv2.BORDER_CONSTANT, borderValue=0)
    assert pano.shape == ref.shape
    assert np.abs(pano.astype(int) - ref.astype(int)).max() <= 1  # cv2 rounds weights to 1/32 px
    f = img[:, :, 0].astype(np.float32)
    pf, _ = unwrap.unwrap(f, matsuren, 360, 64)
    rf = cv2.remap(f, np.nan_to_num(mx, nan=-10), np.nan_to_num(my, nan=-10), cv2.INTER_LINEAR,
                   borderMode=cv2.BORDER_CONSTANT, borderValue=0)
    assert np.abs(pf - rf).max() < 2.0
    np.testing.assert_allclose(pf, reference.remap_bilinear(f, mx, my), atol=0.1)  # 1/2048 px steps


@pytest.mark.parametrize("degrees", [30.0, -45.0, 90.0])
def test_rotation_about_the_pole_gives_the_heading(matsuren, degrees):
    """A camera turned right by phi sees the world turned left: heading +phi."""
    img = cv2.imread(real_data("fisheye_matsuren", "img0.jpg"), cv2.IMREAD_GRAYSCALE)
    # Image angle is psi + pi/2 with y pointing down, so psi + phi is a clockwise
    # turn on screen, i.e. a negative angle for OpenCV.
    rot = cv2.getRotationMatrix2D(matsuren.pole, -degrees, 1.0)
    turned = cv2.warpAffine(img, rot, (img.shape[1], img.shape[0]), flags=cv2.INTER_LINEAR)
    m = matsuren.with_vfov(0, 60)
    snapshot, _ = unwrap.unwrap(img, m, 360, 60)
    current, _ = unwrap.unwrap(turned, m, 360, 60)
    shift, _ = vca.compare(current, snapshot, "sad")
    assert math.degrees(vca.heading_from_shift(shift, 360)) == pytest.approx(degrees, abs=1.0)


@pytest.mark.parametrize("content,message", [
    ("5 1 2 3\n", "5 data lines"),
    ("4 -70 0 0.001\n2 1 1\n1 2\n1 0 0\n480 640\n", "coefficients"),
    ("3 -70 0 0.001\n2 1 1\n1 x\n1 0 0\n480 640\n", "not a number"),
    ("3 -70 0 0.001\n2 1 1\n240 320\n1 0\n480 640\n", "affine"),
    ("3 -70 0 0.001\n2 1 1\n240 320\n1 0 0\n480 -640\n", "width/height"),
    ("3 -70 0 -0.01\n2 1 1\n240 320\n1 0 0\n480 640\n", "monotonic"),
    ("3 -70 0 0.001\n2 1 1\n240 320\n0 1 0\n480 640\n", "singular"),
])
def test_bad_ocamcalib_files(tmp_path, content, message):
    path = tmp_path / "calib_results.txt"
    path.write_text(content)
    with pytest.raises(models.CalibrationError, match=message) as e:
        models.load_calibration(str(path))
    assert str(path) in str(e.value)


@pytest.mark.parametrize("content,message", [
    ("projection: naive\nwidth: 10\n", "missing field 'height'"),
    ("projection: fancy\nwidth: 10\nheight: 10\npole: [1, 1]\n", "unknown projection"),
    ("[1, 2\n", "not valid YAML"),
    ("- a\n- b\n", "mapping"),
    ("projection: naive\nwidth: 10\nheight: 10\npole: [5, 5]\nradius: 4\nborder_radius: 5\nfov: 3\n"
     "orientation: sideways\n", "orientation"),
    ("projection: naive\nwidth: 10\nheight: 10\npole: [5, nan]\nradius: 4\nborder_radius: 5\nfov: 3\n", "pole"),
    ("projection: naive\nwidth: ten\nheight: 10\npole: [5, 5]\nradius: 4\nborder_radius: 5\nfov: 3\n", "bad field"),
])
def test_bad_yaml_files(tmp_path, content, message):
    path = tmp_path / "cam.yaml"
    path.write_text(content)
    with pytest.raises(models.CalibrationError, match=message):
        models.load_calibration(str(path))


def test_missing_file_and_binary_file(tmp_path):
    with pytest.raises(models.CalibrationError, match="no such"):
        models.load_calibration(str(tmp_path / "nope.txt"))
    (tmp_path / "bin.txt").write_bytes(b"\xff\xfe\x00\x01" * 10)
    with pytest.raises(models.CalibrationError):
        models.load_calibration(str(tmp_path / "bin.txt"))


def test_unwrap_refuses_wrong_image():
    m = naive()
    with pytest.raises(ValueError, match="does not match"):
        unwrap.unwrap(np.zeros((10, 10), np.uint8), m)
    with pytest.raises(ValueError, match="NaN"):
        unwrap.unwrap(np.full((160, 200), np.nan, np.float32), m)
    with pytest.raises(ValueError, match="outside"):
        unwrap.unwrap(np.zeros((160, 200), np.uint8), m.with_vfov(-80, -60))


@pytest.mark.parametrize("vfov", [(float("nan"), 40.0), (-10.0, float("nan")), (float("-inf"), 40.0)])
def test_a_vfov_must_be_finite(vfov):
    """``with_vfov(nan, ...)`` was accepted (NaN fails no comparison; issue 21.7)."""
    with pytest.raises(models.CalibrationError, match="min_fov_deg, max_fov_deg: must be finite"):
        naive().with_vfov(*vfov)


@pytest.mark.parametrize("dtype", ["<u1", "=u1", "<f4", "=f4"])
def test_unwrap_takes_equivalent_byte_order_tagged_dtypes(dtype):
    """Images decoded from messages carry '<u1'-style dtypes: equal to the native ones, other objects."""
    m = naive()
    rng = np.random.default_rng(3)
    native = rng.integers(0, 255, (160, 200)).astype(np.dtype(dtype).newbyteorder("="))
    tagged = native.astype(np.dtype(dtype))
    assert tagged.dtype == native.dtype
    np.testing.assert_array_equal(unwrap.unwrap(tagged, m, 72)[0], unwrap.unwrap(native, m, 72)[0])


@pytest.mark.parametrize("mount", [0.0, 180.0, -37.0])
@pytest.mark.parametrize("orientation", ["upward", "downward"])
def test_directions_invert_project_for_every_mounting(matsuren, mount, orientation):
    az = np.radians(np.linspace(-179, 179, 41))[None, :]
    for m in (naive(), matsuren):
        m = models.NaiveModel(**{**m.__dict__, "mount_yaw_deg": mount, "orientation": orientation}) \
            if isinstance(m, models.NaiveModel) else \
            models.ScaramuzzaModel(**{**{k: v for k, v in m.__dict__.items() if k != "_grid"},
                                      "mount_yaw_deg": mount, "orientation": orientation})
        lo, hi = m.valid_elevation_range_deg()
        el = np.radians(np.linspace(lo + 1, hi - 1, 9))[:, None]
        x, y = m.project(az + 0 * el, el + 0 * az)
        a, e, valid = m.directions(x, y)
        assert valid.all()
        np.testing.assert_allclose(np.angle(np.exp(1j * (a - az))), 0, atol=1e-6)
        np.testing.assert_allclose(e, np.broadcast_to(el, e.shape), atol=1e-4)


def test_mounting_puts_the_front_at_the_image_top_and_the_left_to_the_right():
    """mount_yaw_deg 0 (default, the SP360 of dissertation 4.5.1): an unmirrored upward camera."""
    m = naive()
    assert m.mount_yaw_deg == 0.0
    x, y = m.project(np.radians([0.0, 90.0, -90.0]), np.radians([0.0, 0.0, 0.0]))
    rho = 80.0 * 90 / 100
    np.testing.assert_allclose(x, [99.5, 99.5 + rho, 99.5 - rho], atol=1e-9)
    np.testing.assert_allclose(y, [80.0 - rho, 80.0, 80.0], atol=1e-9)
    # Whatever the mounting, unwrap puts the robot's front at column W/2 and its left at W/4.
    for mount in (0.0, 180.0, 65.0):
        mm = models.NaiveModel(**{**m.__dict__, "mount_yaw_deg": mount})
        mx, my = unwrap.remap_tables(mm, 360, 40)
        fx, fy = mm.project(np.array([0.0, np.pi / 2]), np.radians([10.0, 10.0]))
        row = int(np.argmin(np.abs(unwrap.elevations_deg(*mm.elevation_range_deg(), 40) - 10.0)))
        for col, px, py in ((180, fx[0], fy[0]), (90, fx[1], fy[1])):
            assert math.hypot(mx[row, col] - px, my[row, col] - py) < 2.0


def test_mount_yaw_round_trips_and_old_messages_mean_the_old_layout(tmp_path):
    m = models.NaiveModel(**{**naive().__dict__, "mount_yaw_deg": 90.0})
    path = tmp_path / "cam.yaml"
    path.write_text(yaml.safe_dump(m.to_dict()))
    assert models.load_calibration(str(path)).mount_yaw_deg == 90.0
    assert models.from_msg(m.to_msg()).mount_yaw_deg == 90.0

    class OldMessage:  # an OmniCameraInfo read from a bag recorded before the field existed
        def __init__(self, msg):
            self.__dict__.update({k: getattr(msg, k) for k in msg.__slots__ if k != "mount_yaw_deg"})
    assert models.from_msg(OldMessage(m.to_msg())).mount_yaw_deg == 180.0
    path.write_text(path.read_text().replace("mount_yaw_deg: 90.0", "mount_yaw_deg: .nan"))
    with pytest.raises(models.CalibrationError, match="mount_yaw_deg"):
        models.load_calibration(str(path))
