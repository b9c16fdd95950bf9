"""A dataset of already unwrapped panoramas, rendered in the simulator, evaluated by omnicam's toolbox with
no calibration (issue 22.4, docs/evaluation.md "Panorama datasets").

The same views twice: as fisheye images with the camera's calibration (pipelines that unwrap) and as
panoramas unwrapped once and saved, with no camera.yaml and a two-column ground truth CSV (pipelines
without Unwrap).  Every element that needs a panorama must give the same D from both, bit for bit.
For LowResolution that holds because its output size depends on the VFOV's span only, and a bare
panorama is taken as square pixels (horizon at the bottom row): the span Unwrap's square-pixel
panorama really has.
"""
import os
import shutil

import cv2
import numpy as np
import pytest
import yaml

from omnicam import models
from omnicam.evaluation import experiment, metrics
from omnicam.evaluation.results import Result
from omnicam.pipeline import Pipeline

CONFIG = os.path.join(os.path.dirname(__file__), "..", "config")
STATIONS = np.arange(0.0, 6.0, 0.5)
UNWRAP = [{"Grayscale": None}, {"Unwrap": {"width": 360}}]
TAILS = {
    "low": [{"LowResolution": {"azimuth_resolution": 2.5, "elevation_resolution": 2.5}}],
    "sobel": [{"Sobel": {"dx": 1, "dy": 0, "ksize": 3}}],
    "zero-mean": [{"ZeroMean": None}],
    "n5": [{"LocalZeroMean": {"k": 5}}],
    "lbp": [{"LBP": {"points": 8, "radius": 1.0, "type": "RIU2"}}],
    "pchl": [{"LBP": {"points": 8, "radius": 1.0, "type": "RIU2"}}, {"PCHL": {"n": 1, "s": 3}}],
}


@pytest.fixture(scope="module")
def folders(tmp_path_factory):
    """Route and repeat (0.2 m to the left, turned up to 20 deg) as fisheye memories and as panorama memories."""
    from rosstuhl_sim import sim_render, sim_world
    calib = os.path.join(CONFIG, "sim_fisheye.yaml")
    model = models.load_calibration(calib)
    world = sim_world.SimWorld.generate(seed=5, paths=[np.array([[-20.0, 0.0], [30.0, 0.0]])])
    try:
        renderer = sim_render.OmniRenderer(world, model, cube_size=128)
    except sim_render.RendererUnavailable as e:
        pytest.skip(f"no headless OpenGL here: {e}")
    root = tmp_path_factory.mktemp("panorama_dataset")
    unwrap = Pipeline(UNWRAP)
    yaws = np.radians(np.random.default_rng(2).uniform(-20, 20, STATIONS.size))
    with renderer:
        for name, y, turns in (("route", 0.0, np.zeros(STATIONS.size)), ("repeat", 0.2, yaws)):
            for kind in ("fisheye", "panorama"):
                os.makedirs(root / kind / name)
            shutil.copy(calib, root / "fisheye" / name / "camera.yaml")
            for i, (x, yaw) in enumerate(zip(STATIONS, turns)):
                img = renderer.render(float(x), y, float(yaw))
                assert cv2.imwrite(str(root / "fisheye" / name / f"{i:06d}.png"), img)
                assert cv2.imwrite(str(root / "panorama" / name / f"{i:06d}.png"), unwrap.apply(img, model)[0])
    # the other toolbox's ground truth: query (repeat view), memory (route snapshot), in any order
    rows = "".join(f"{j},{j}\n" for j in reversed(range(STATIONS.size)))
    (root / "panorama" / "gt.csv").write_text("query,memory\n" + rows)
    return root


def run(folder, name, configurations, ground_truth):
    spec = dict(name=name, configurations=configurations,
                pairs=[dict(name="left0.2", memory="route", current="repeat", ground_truth=ground_truth)])
    path = folder / f"{name}.yaml"
    path.write_text(yaml.safe_dump(spec))
    experiment.run(str(path), str(folder / f"{name}.h5"), progress=False)
    return str(folder / f"{name}.h5")


def test_every_element_on_rendered_panoramas_without_calibration(folders):
    cam = run(folders / "fisheye", "fisheye", [dict(name=n, pipeline=UNWRAP + t) for n, t in TAILS.items()],
              {"same_index": True})
    pano = run(folders / "panorama", "panorama", [dict(name=n, pipeline=t) for n, t in TAILS.items()],
               {"file": "gt.csv"})
    assert not os.path.exists(folders / "panorama" / "route" / "camera.yaml")
    with Result(cam) as a, Result(pano) as b:
        assert b.pair_attrs("left0.2")["calibration"] == ""
        np.testing.assert_array_equal(a.g("left0.2"), b.g("left0.2"))
        for name in TAILS:
            Da, Db = a.D(name, "left0.2"), b.D(name, "left0.2")
            e = metrics.errors(Db, b.g("left0.2"))
            print(f"{name}: {a.cell_attrs(name, 'left0.2')['image_shape']} with the calibration, "
                  f"{b.cell_attrs(name, 'left0.2')['image_shape']} without; |e| <= 1: {np.mean(np.abs(e) <= 1):.2f}")
            if name == "low":
                # A 360 x h panorama is taken as elevations 0 .. h deg; Unwrap's default height makes square
                # pixels, so that span is the camera's VFOV (to within a pixel) and LowResolution's size the same.
                h, w = cv2.imread(str(folders / "panorama" / "route" / "000000.png"), cv2.IMREAD_UNCHANGED).shape
                assert list(b.cell_attrs(name, "left0.2")["image_shape"]) == [round(360.0 * h / w / 2.5), 144]
            assert np.all(np.abs(e) <= 1), name
            np.testing.assert_array_equal(Da, Db, err_msg=name)
