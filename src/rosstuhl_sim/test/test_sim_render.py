"""The camera simulator held to the camera models: rendered landmarks land where unwrap says they should."""

import math
import os

import numpy as np
import pytest

from omnicam import models, unwrap, vca
from rosstuhl_sim.sim_render import Appearance, OmniRenderer, RendererUnavailable
from rosstuhl_sim.sim_world import SimWorld

CONFIG = os.path.join(os.path.dirname(__file__), "..", "config")
HEIGHT = 1.3
PANO_W = 720  # 0.5 deg per column

# (x, y, z) [m] and BGR colour of balls around the camera at the origin.
LANDMARKS = [
    ((5.0, 0.0, HEIGHT), (0, 0, 255)),          # straight ahead, on the horizon
    ((0.0, 5.0, HEIGHT), (0, 255, 0)),          # the chair's left
    ((-3.0, -4.0, HEIGHT + 2.0), (255, 0, 0)),  # behind on the right, above
    ((2.5, -3.0, 0.75), (0, 255, 255)),         # front right, below the horizon
    ((1.2, 1.6, HEIGHT + 4.0), (255, 0, 255)),  # high up
]


def calibration(name):
    return models.load_calibration(os.path.join(CONFIG, name))


@pytest.fixture(scope="module")
def world():
    # Nothing but the landmarks within 8 m of the camera.
    w = SimWorld.generate(seed=3, paths=[np.array([[-40.0, 0.0], [40.0, 0.0]])], clearance=8.0, margin=40.0)
    for pos, colour in LANDMARKS:
        w.add_landmark(*pos, size=0.35, color=colour, shape="ball")
    return w


@pytest.fixture(scope="module", params=["sim_fisheye.yaml", "sim_scaramuzza.yaml"])
def renderer(request, world):
    r = OmniRenderer(world, calibration(request.param), camera_height=HEIGHT, cube_size=256,
                     appearance=Appearance(sky="city"))
    yield r
    r.close()


def true_direction(pos, x, y, yaw):
    """Azimuth (chair frame, + left) and elevation [deg] of a point seen from the camera at pose (x, y, yaw)."""
    dx, dy, dz = pos[0] - x, pos[1] - y, pos[2] - HEIGHT
    az = math.degrees(math.atan2(dy, dx) - yaw)
    return (az + 180) % 360 - 180, math.degrees(math.atan2(dz, math.hypot(dx, dy)))


def find(pano, colour, pm, near=None, window_deg=8.0):
    """Centroid (azimuth, elevation) [deg] and (column, row) of the pixels of one landmark colour.

    ``near`` (azimuth, elevation) [deg] limits the search to a window around
    it (the sky photographs hold a few pixels of similar colours).
    """
    mask = np.abs(pano.astype(int) - np.array(colour)).max(axis=-1) < 60
    if near is not None:
        az = unwrap.azimuths_deg(pano.shape[1])
        el = unwrap.elevations_deg(pm.min_fov_deg, pm.max_fov_deg, pano.shape[0])
        mask &= (np.abs((az[None, :] - near[0] + 180) % 360 - 180) < window_deg) & \
            (np.abs(el[:, None] - near[1]) < window_deg)
    assert mask.sum() >= 4, f"landmark {colour} not visible"
    rows, cols = np.nonzero(mask)
    # Average columns as angles: a blob may straddle the panorama's seam.
    ang = cols * 2 * np.pi / pano.shape[1]
    col = (math.atan2(np.sin(ang).mean(), np.cos(ang).mean()) % (2 * np.pi)) * pano.shape[1] / (2 * np.pi)
    row = rows.mean()
    az = -(col - pano.shape[1] / 2) * 360.0 / pano.shape[1]
    el = pm.max_fov_deg - (row + 0.5) * (pm.max_fov_deg - pm.min_fov_deg) / pano.shape[0]
    return (az + 180) % 360 - 180, el, col, row


@pytest.mark.parametrize("pose", [(0.0, 0.0, 0.0), (0.3, -0.2, 0.7)])
def test_landmarks_land_at_their_true_azimuth_and_elevation(renderer, pose):
    img = renderer.render(*pose)
    assert img.shape == (renderer.model.height, renderer.model.width, 3) and img.dtype == np.uint8
    pano, pm = unwrap.unwrap(img, renderer.model, PANO_W)
    res_az, res_el = 360.0 / pm.width, pm.elevation_resolution_deg
    for pos, colour in LANDMARKS:
        az, el = true_direction(pos, *pose)
        got_az, got_el, _, _ = find(pano, colour, pm, near=(az, el))
        assert abs((got_az - az + 180) % 360 - 180) < res_az, (colour, got_az, az)
        assert abs(got_el - el) < res_el, (colour, got_el, el)


def test_mounting_front_at_the_centre_column_left_at_a_quarter(renderer):
    img = renderer.render(0.0, 0.0, 0.0)
    pano, pm = unwrap.unwrap(img, renderer.model, PANO_W)
    _, _, col_front, _ = find(pano, LANDMARKS[0][1], pm, near=(0.0, 0.0), window_deg=30.0)
    _, _, col_left, _ = find(pano, LANDMARKS[1][1], pm, near=(90.0, 0.0), window_deg=30.0)
    assert col_front == pytest.approx(PANO_W / 2, abs=1.0)
    assert col_left == pytest.approx(PANO_W / 4, abs=1.0)  # azimuth +90 deg
    # In the raw image of an unmirrored upward camera mounted as the SP360: front up, left to the right.
    m = renderer.model
    for (pos, colour), (dx, dy) in zip(LANDMARKS[:2], [(0, -1), (1, 0)]):
        ys, xs = np.nonzero(np.abs(img.astype(int) - np.array(colour)).max(axis=-1) < 60)
        v = np.array([xs.mean() - m.pole[0], ys.mean() - m.pole[1]])
        assert np.dot(v / np.linalg.norm(v), [dx, dy]) > 0.99


@pytest.mark.parametrize("turn_deg", [25.0, -70.0])
def test_a_turned_chair_gives_that_vca_heading(renderer, turn_deg):
    # Away from the landmarks' clearing, among real objects.
    x, y = 12.0, 1.0
    snapshot, _ = unwrap.unwrap(renderer.render(x, y, 0.0)[..., 1], renderer.model, 360)
    current, _ = unwrap.unwrap(renderer.render(x, y, math.radians(turn_deg))[..., 1], renderer.model, 360)
    shift, _ = vca.compare(current, snapshot, "sad")
    # The chair turned left by turn_deg: the snapshot's front now lies turn_deg to its right.
    assert math.degrees(vca.heading_from_shift(shift, 360)) == pytest.approx(-turn_deg, abs=1.0)


def test_appearance_changes_the_image_not_the_geometry(renderer):
    pose = (0.3, -0.2, 0.7)
    base = renderer.render(*pose)
    pano0, pm = unwrap.unwrap(base, renderer.model, PANO_W)
    try:
        for app in (Appearance(sky="sunset", sky_yaw_deg=40.0, gain=1.25, gamma=0.8),
                    Appearance(sky="night"), Appearance(sky="city", noise_sigma=6.0, seed=4)):
            renderer.set_appearance(app)
            img = renderer.render(*pose)
            assert np.abs(img.astype(int) - base.astype(int)).mean() > 2.0, app
            if app.noise_sigma:
                continue
            pano, _ = unwrap.unwrap(img, renderer.model, PANO_W)
            for pos, colour in LANDMARKS:
                # Landmarks are unlit: their colour changes only by gain and gamma.
                seen = 255 * np.clip(app.gain * np.array(colour) / 255.0, 0, 1) ** app.gamma
                a0, e0, _, _ = find(pano0, colour, pm, near=true_direction(pos, *pose))
                a1, e1, _, _ = find(pano, seen, pm, near=true_direction(pos, *pose))
                assert abs(a1 - a0) < 360.0 / PANO_W and abs(e1 - e0) < pm.elevation_resolution_deg
        # Noise is fresh each frame and seeded.
        a, b = renderer.render(*pose), renderer.render(*pose)
        assert np.any(a != b)
        assert 4.0 < np.std(a.astype(int) - base.astype(int)) < 8.0
        # Removing objects changes the view but keeps the landmarks.
        renderer.set_appearance(Appearance(sky="city", removed_fraction=0.5, seed=1))
        img = renderer.render(12.0, 1.0, 0.0)
        renderer.set_appearance(Appearance(sky="city"))
        assert np.abs(img.astype(int) - renderer.render(12.0, 1.0, 0.0).astype(int)).mean() > 1.0
    finally:
        renderer.set_appearance(Appearance(sky="city"))
    assert np.array_equal(renderer.render(*pose), base)  # deterministic


def test_missing_egl_backend_is_one_clear_error(world):
    with pytest.raises(RendererUnavailable, match="glcontext"):
        OmniRenderer(world, calibration("sim_fisheye.yaml"), backend="no-such-backend")


def test_unknown_sky_names_the_available_ones(renderer):
    with pytest.raises(RendererUnavailable, match="available: .*city"):
        renderer.set_appearance(Appearance(sky="mars"))


def test_bad_arguments(world):
    with pytest.raises(ValueError, match="gain"):
        Appearance(gain=0)
    with pytest.raises(ValueError, match="removed_fraction"):
        Appearance(removed_fraction=1.5)
    with pytest.raises(ValueError, match="camera model"):
        OmniRenderer(world, "sim_fisheye.yaml")


def test_missing_moderngl_is_one_clear_error(world, monkeypatch):
    import sys
    monkeypatch.setitem(sys.modules, "moderngl", None)  # import moderngl now raises ImportError
    with pytest.raises(RendererUnavailable, match="python3-moderngl"):
        OmniRenderer(world, calibration("sim_fisheye.yaml"))


def test_objects_added_after_the_renderer_was_made_show_up():
    w = SimWorld()
    w.add_ground((-20, -20, 20, 20))
    model = calibration("sim_fisheye.yaml")
    with OmniRenderer(w, model, cube_size=64) as r:
        before = r.render(0.0, 0.0, 0.0)
        w.add_landmark(4.0, 0.0, HEIGHT, size=0.6, color=(255, 0, 255))
        after = r.render(0.0, 0.0, 0.0)
        x, y = model.project(np.array([0.0]), np.array([0.0]))
        px = after[int(round(y[0])), int(round(x[0]))]
        assert np.abs(px.astype(int) - (255, 0, 255)).max() < 10
        assert not np.array_equal(before, after)
    with pytest.raises(RendererUnavailable, match="closed"):
        r.render(0.0, 0.0, 0.0)


def test_mipmaps_are_built_even_where_moderngl_refuses_with_invalid_base(world, monkeypatch):
    """moderngl 5.7 leaves TextureArray.max_level uninitialised: build_mipmaps() fails at random."""
    import moderngl
    from rosstuhl_sim import sim_render
    model = calibration("sim_fisheye.yaml")
    with OmniRenderer(world, model, cube_size=64) as r:
        normal = r.render(1.0, 0.5, 0.3)
    calls = []

    def refuse(self, base=0, max_level=1000):
        calls.append(base)
        raise moderngl.Error("invalid base")

    monkeypatch.setattr(moderngl.TextureArray, "build_mipmaps", refuse)
    with OmniRenderer(world, model, cube_size=64) as r:
        assert calls == [0]
        assert sim_render.build_mipmaps(r._textures) == "libOpenGL"
        fallback = r.render(1.0, 0.5, 0.3)
    np.testing.assert_array_equal(fallback, normal)


def test_another_camera_on_the_same_renderer_renders_as_a_renderer_made_for_it(world):
    """set_model (sim/camera_calibration: a repeat with another camera) gives that camera's image, and its
    landmarks where its own model puts them; the LoReNav looks down at a mirror: [-90, 15] deg.  The two
    renderers one after the other: GL calls go to the current context, so two at once would mix."""
    lorenav = models.load_calibration(os.path.join(CONFIG, "..", "..", "omnicam", "config", "lorenav_640x480.yaml"))
    with OmniRenderer(world, calibration("sim_fisheye.yaml"), camera_height=HEIGHT, cube_size=256,
                      appearance=Appearance(sky="city")) as swapped:
        assert swapped.render(0.3, 0.1, 0.2).shape == (640, 640, 3)
        swapped.set_model(lorenav)
        image = swapped.render(0.3, 0.1, 0.2)
        assert image.shape == (480, 640, 3) and swapped.model is lorenav
        with pytest.raises(ValueError, match="camera model"):
            swapped.set_model("lorenav_640x480.yaml")
    with OmniRenderer(world, lorenav, camera_height=HEIGHT, cube_size=256, appearance=Appearance(sky="city")) as own:
        assert np.array_equal(image, own.render(0.3, 0.1, 0.2))
    pano, pm = unwrap.unwrap(image, lorenav.with_vfov(-30.0, 14.0), PANO_W, 88)
    true_az, true_el = true_direction(LANDMARKS[0][0], 0.3, 0.1, 0.2)
    az, el, _, _ = find(pano, (0, 0, 255), pm, near=(true_az, true_el))
    assert abs(az - true_az) < 1.0 and abs(el - true_el) < 1.0
