"""Panorama datasets as input: images with no calibration are panoramas, and every element that needs a
panorama works on them (docs/omnicam.md, "Pipeline input").

Panoramas here: unwrapped by omnicam from the real MIT-licensed fisheye image (carried), synthetic
ones (evaluation_data), and the real unwrapped Kodak PixPro panoramas of pixpro_bob (GPL, read from
$ROSSTUHL_SHARED_DATA, skipped where absent).
"""
import json
import os
import subprocess
import sys

import cv2
import numpy as np
import pytest
import yaml

from rosstuhl_testdata import real_data
from omnicam import models, vca
from omnicam.errors import UserError
from omnicam.models import PanoramaModel
from omnicam.pipeline import ELEMENTS, Pipeline, PipelineError, assumed_panorama_model
from omnicam.process_files import load_pipeline, process_file

LOW = {"LowResolution": {"azimuth_resolution": 2.5, "elevation_resolution": 2.5}}
LBP = {"LBP": {"points": 8, "radius": 1.0}}
#: every element that needs a panorama, each as the tail of a pipeline (PCHL needs labels: LBP first)
NEEDS_PANORAMA = {
    "LowResolution": [LOW],
    "Sobel": [{"Sobel": {"dx": 1, "dy": 0, "ksize": 3}}],
    "ZeroMean": [{"ZeroMean": None}],
    "LocalZeroMean": [{"LocalZeroMean": {"k": 5}}],
    "LBP": [{"LBP": {"points": 8, "radius": 2.0, "type": "RIU2"}}],
    "PCHL": [LBP, {"PCHL": {"n": 2, "s": 3}}],
}
CAMERA_ONLY = ("Unwrap", "ReducedVerticalFOV")


def test_the_list_is_every_element_that_needs_a_panorama():
    assert set(NEEDS_PANORAMA) == set(ELEMENTS) - {"Grayscale", *CAMERA_ONLY}
    for name, tail in NEEDS_PANORAMA.items():
        with pytest.raises(PipelineError, match=r"needs a panorama: put Unwrap before it"):
            Pipeline([{"Grayscale": None}, *tail])            # camera images (a calibration): refused
        Pipeline([{"Grayscale": None}, *tail], "panorama")     # panoramas: fine
        Pipeline([{"Grayscale": None}, *tail], "any")


@pytest.mark.parametrize("definition, element", [
    ([{"Unwrap": None}], "Unwrap"),
    ([{"ReducedVerticalFOV": {"min_fov": -10.0, "max_fov": 40.0}}], "ReducedVerticalFOV"),
    ([{"Grayscale": None}, LBP, {"Unwrap": None}], "Unwrap"),
])
def test_elements_that_need_a_camera_model_are_refused_for_panoramas(definition, element):
    with pytest.raises(PipelineError, match=rf"\({element}\): needs a camera model, but the input images are "
                                            r"panoramas \(no calibration given\)"):
        Pipeline(definition, "panorama")


def test_any_source_builds_for_cameras_first_and_keeps_the_camera_error_when_neither_fits():
    assert Pipeline([{"Unwrap": None}, LBP], "any").source == "camera"
    assert Pipeline([LBP], "any").source == "panorama"
    with pytest.raises(PipelineError, match=r"element 1 \(Unwrap\): the image is already a panorama"):
        Pipeline([{"Unwrap": None}, {"Unwrap": None}], "any")
    with pytest.raises(PipelineError, match="pipeline source must be one of camera, panorama, any"):
        Pipeline([], "fisheye")


@pytest.fixture(scope="module")
def unwrapped(tmp_path_factory):
    """A grey panorama unwrapped from the real fisheye image, its model, and its PNG file."""
    model = models.load_calibration(real_data("fisheye_matsuren", "calib_results_0.txt"))
    img = cv2.imread(real_data("fisheye_matsuren", "img0.jpg"))
    pano, pmodel = Pipeline([{"Grayscale": None}, {"ReducedVerticalFOV": {"min_fov": 0.0, "max_fov": 60.0}},
                             {"Unwrap": {"width": 720}}]).apply(img, model)
    path = str(tmp_path_factory.mktemp("pano") / "pano.png")
    assert cv2.imwrite(path, pano)
    return img, model, pano, pmodel, path


@pytest.mark.parametrize("name", sorted(NEEDS_PANORAMA))
def test_each_element_on_a_panorama_equals_it_after_unwrap(unwrapped, name):
    """[Grayscale, RVFOV, Unwrap, X] on the fisheye image == [X] on its panorama with no calibration."""
    img, model, pano, pmodel, path = unwrapped
    tail = NEEDS_PANORAMA[name]
    head = [{"Grayscale": None}, {"ReducedVerticalFOV": {"min_fov": 0.0, "max_fov": 60.0}},
            {"Unwrap": {"width": 720}}]
    want, _ = Pipeline(head + tail).apply(img, model)
    got, _ = Pipeline(tail, "panorama").apply(pano, pmodel)           # the true panorama model
    np.testing.assert_array_equal(got, want)
    from_file = process_file(Pipeline(tail, "panorama"), None, path)   # a PNG, no model: the assumed one
    if name == "LowResolution":
        h, w = pano.shape
        assert from_file.shape == (round(360.0 * h / w / 2.5), 144)    # VFOV 360 H / W deg at 2.5 deg/px
    else:
        np.testing.assert_array_equal(from_file, want)


def test_the_assumed_model_is_square_pixels_with_the_horizon_at_the_bottom():
    m = assumed_panorama_model(np.zeros((150, 720, 3), np.uint8))
    assert m == PanoramaModel(720, 150, 0.0, 75.0)
    assert m.azimuth_resolution_deg == m.elevation_resolution_deg == 0.5
    with pytest.raises(PipelineError, match="built for panoramas .* got a ScaramuzzaModel"):
        Pipeline([LBP], "panorama").apply(np.zeros((150, 720), np.uint8),
                                          models.load_calibration(real_data("fisheye_matsuren",
                                                                            "calib_results_0.txt")))


def test_load_pipeline_picks_the_source_from_the_calibration(tmp_path, unwrapped):
    p = tmp_path / "lbp.yaml"
    p.write_text(yaml.safe_dump([{"Grayscale": None}, LBP]))
    pipeline, model = load_pipeline(str(p))
    assert pipeline.source == "panorama" and model is None
    with pytest.raises(PipelineError, match="needs a panorama: put Unwrap before it"):
        load_pipeline(str(p), real_data("fisheye_matsuren", "calib_results_0.txt"))
    p.write_text(yaml.safe_dump([{"Unwrap": None}, LBP]))
    with pytest.raises(UserError, match="the pipeline unwraps, so --calib is needed"):
        load_pipeline(str(p))


def omnicam(*args):
    return subprocess.run([sys.executable, "-m", "omnicam", *args], capture_output=True, text=True, timeout=120)


def pipeline_file(folder, name, tail):
    path = os.path.join(str(folder), f"{name}.yaml")
    with open(path, "w") as f:
        yaml.safe_dump({"pipeline": [{"Grayscale": None}, *tail]}, f)
    return path


def rolled(folder, image_path, columns):
    """The panorama turned: `columns` columns rolled to the right, written as PNG."""
    img = cv2.imread(image_path)
    out = os.path.join(str(folder), f"rolled{columns}.png")
    assert cv2.imwrite(out, np.roll(img, columns, axis=1))
    return out


@pytest.mark.parametrize("name", sorted(NEEDS_PANORAMA))
def test_cli_compare_without_calibration_finds_the_turn(unwrapped, tmp_path, name):
    *_, path = unwrapped
    turned = rolled(tmp_path, path, 60)                          # 60 of 720 columns = 30 deg
    r = omnicam("compare", "--pipeline", pipeline_file(tmp_path, name, NEEDS_PANORAMA[name]), turned, path)
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert abs(abs(out["heading_deg"]) - 30.0) < 1e-6, out


PIXPRO = ("library1.jpg", "library2.jpg")


@pytest.fixture(scope="module")
def pixpro():
    return [real_data("pixpro_bob", f) for f in PIXPRO]


@pytest.mark.parametrize("name", sorted(NEEDS_PANORAMA))
def test_real_pixpro_panoramas_through_every_element(pixpro, tmp_path, name):
    """The real 720 x 150 PixPro panoramas, no calibration: each element runs; turned views are found."""
    pipeline = Pipeline([{"Grayscale": None}, *NEEDS_PANORAMA[name]], "panorama")
    a, b = (process_file(pipeline, None, f) for f in pixpro)
    assert a.shape == b.shape and a.ndim == 2
    if name == "LowResolution":
        assert a.shape == (30, 144)                                # 75 deg assumed VFOV at 2.5 deg/px
    else:
        assert a.shape == (150, 720) or name == "PCHL" and a.shape == (2 * 256, 720)
    turned = process_file(pipeline, None, rolled(tmp_path, pixpro[0], 100))
    idf = pipeline.default_idf
    D, S = vca.localize(turned.astype(a.dtype), np.stack([a, b]), idf)
    columns = a.shape[1]
    assert int(np.argmin(D)) == 0
    if "LBP" in str(pipeline):
        # LBP labels are not bit-exactly equivariant to a column roll: at ties (flat JPEG areas) the
        # bilinear samples at col + R cos(a) round differently in other columns (0.1 - 1 % of the labels).
        assert D[0] < 0.05 * D[1]
    else:
        assert D[0] == pytest.approx(0.0, abs=1e-6)
    k = 100 * columns // 720                                       # 100 of 720 columns
    assert int(S[0]) % columns == -k % columns                     # rolled right = the VCA's shift -k
    # the other time of day, turned: every element finds the turn to the column
    later = process_file(pipeline, None, rolled(tmp_path, pixpro[1], 250))
    D, S = vca.localize(later.astype(a.dtype), a[None], idf)
    assert int(S[0]) % columns == -(250 * columns // 720) % columns, (name, int(S[0]))


def test_real_pixpro_experiment_without_calibration_and_two_column_ground_truth(pixpro, tmp_path):
    """`evaluate run` on memory folders of real panoramas (no camera.yaml) with a two-column CSV."""
    from omnicam.evaluation import experiment
    from omnicam.evaluation.results import Result
    mem, cur = tmp_path / "mem", tmp_path / "cur"
    mem.mkdir()
    cur.mkdir()
    for i, f in enumerate(pixpro):                                  # in tmp only: GPL data stays out of the repo
        cv2.imwrite(str(mem / f"{i:06d}.png"), cv2.imread(f))
        cv2.imwrite(str(cur / f"{1 - i:06d}.png"), np.roll(cv2.imread(f), 40 * (i + 1), axis=1))
    (tmp_path / "g.csv").write_text("query,memory\n1,0\n0,1\n")
    spec = dict(name="pixpro", configurations=[dict(name=n, pipeline=[{"Grayscale": None}, *t])
                                               for n, t in sorted(NEEDS_PANORAMA.items())],
                pairs=[dict(name="library", memory="mem", current="cur", ground_truth={"file": "g.csv"})])
    (tmp_path / "exp.yaml").write_text(yaml.safe_dump(spec))
    experiment.run(str(tmp_path / "exp.yaml"), str(tmp_path / "r.h5"), progress=False)
    with Result(str(tmp_path / "r.h5")) as res:
        assert res.g("library").tolist() == [1, 0]
        for c in res.configurations:
            assert res.pipeline(c, pair="library").source == "panorama"
            D = res.D(c, "library")
            assert np.argmin(D, axis=0).tolist() == [1, 0], c


def test_a_calibrated_pair_keeps_the_error_and_unwrap_needs_a_calibration(tmp_path):
    """The ambiguous case: a calibration (camera images) and a pipeline that does not unwrap."""
    from evaluation_data import smooth_panorama, write_memory
    from omnicam.evaluation import experiment
    rng = np.random.default_rng(3)
    write_memory(tmp_path / "mem", [smooth_panorama(rng) for _ in range(3)])
    cam = dict(projection="naive", width=48, height=12, pole=[23.5, 5.5], radius=5.0, border_radius=5.5, fov=3.0)
    (tmp_path / "cam.yaml").write_text(yaml.safe_dump(cam))
    spec = dict(name="x", configurations=[dict(name="lbp", pipeline=[LBP])],
                pairs=[dict(name="plain", memory="mem", current="mem", ground_truth={"same_index": True}),
                       dict(name="calibrated", memory="mem", current="mem", calibration="cam.yaml",
                            ground_truth={"same_index": True})])
    (tmp_path / "exp.yaml").write_text(yaml.safe_dump(spec))
    with pytest.raises(UserError, match=r"configuration lbp on pair calibrated: pipeline element 0 \(LBP\): "
                                        r"needs a panorama: put Unwrap before it"):
        experiment.Experiment(str(tmp_path / "exp.yaml"))
    spec["pairs"] = spec["pairs"][:1]
    spec["configurations"] = [dict(name="unwrap", pipeline=[{"Unwrap": None}])]
    (tmp_path / "exp.yaml").write_text(yaml.safe_dump(spec))
    with pytest.raises(UserError, match=r"on pair plain: the pipeline unwraps, but there is no calibration"):
        experiment.Experiment(str(tmp_path / "exp.yaml"))


def test_calibrate_and_cascade_on_a_panorama_memory(tmp_path, capsys):
    """`evaluate calibrate` on a memory of panoramas with an LBP pipeline, and its tau file as a runtime cascade."""
    from evaluation_data import route_views, write_memory
    from omnicam import cascade, cli
    views = route_views(np.random.default_rng(4), 12)
    write_memory(tmp_path / "mem", views)
    (tmp_path / "lbp.yaml").write_text(yaml.safe_dump({"pipeline": [{"Grayscale": None}, LBP], "idf": "pld"}))
    capsys.readouterr()
    rc = cli.main(["evaluate", "calibrate", "--memory", str(tmp_path / "mem"), "--pipeline",
                   str(tmp_path / "lbp.yaml"), "--epsilon", "4", "-o", str(tmp_path / "tau.yaml")])
    assert rc in (0, None), capsys.readouterr().err
    casc = cascade.Cascade.from_tau_file(str(tmp_path / "tau.yaml"), views)        # no model: panoramas
    assert casc.localize(views[5]).index == 5
    with pytest.raises(cascade.TauFileError, match=r"stages\[0\].pipeline: pipeline element 1 \(LBP\): needs a "
                                                   r"panorama: put Unwrap before it"):
        cascade.Cascade.from_tau_file(str(tmp_path / "tau.yaml"), views,
                                      models.load_calibration(real_data("fisheye_matsuren", "calib_results_0.txt")))
