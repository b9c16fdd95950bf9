"""The representation pipeline: each element against a numpy reference,
construction-time validation, YAML loading."""

import os

import cv2
import numpy as np
import pytest
import yaml
from hypothesis import given, settings, strategies as st
from hypothesis.extra.numpy import arrays

import reference
from rosstuhl_testdata import real_data
from omnicam import models
from omnicam.models import PanoramaModel
from omnicam.pipeline import ELEMENTS, Pipeline, PipelineError

CONFIG = os.path.join(os.path.dirname(__file__), "..", "config")
PANO = PanoramaModel(width=0, height=0, min_fov_deg=-45.0, max_fov_deg=45.0)


def panorama_pipeline(*elements):
    """A pipeline on a ready panorama: Unwrap is checked at construction only."""
    p = Pipeline.from_list([{"Unwrap": None}, *elements])
    p.elements = p.elements[1:]
    return p


def wrapped_rows_clamped(img, pad_r, pad_c):
    return np.pad(np.pad(img, ((0, 0), (pad_c, pad_c)), mode="wrap"), ((pad_r, pad_r), (0, 0)), mode="edge")


def test_figure_3_11_on_a_real_image():
    model = models.load_calibration(real_data("fisheye_matsuren", "calib_results_0.txt"))
    img = cv2.imread(real_data("fisheye_matsuren", "img0.jpg"))
    assert len(Pipeline.from_yaml(os.path.join(CONFIG, "figure_3_11.yaml")).elements) == 4
    with open(os.path.join(CONFIG, "figure_3_11.yaml")) as f:
        definition = yaml.safe_load(f)
    out, pm = Pipeline.from_list([{"Grayscale": None}] + definition).apply(img, model)
    lo, hi = model.valid_elevation_range_deg()
    assert pm.min_fov_deg == pytest.approx(max(-40, lo)) and pm.max_fov_deg == 50
    assert out.shape == (round((50 - max(-40, lo)) / 2.5), 144) and out.dtype == np.uint8
    assert out.max() <= 15
    # The labels are those of the numpy reference LBP on the pipeline's own low-resolution
    # panorama (P = 4 at R = 20 samples whole pixels: no interpolation ties), ...
    pano, _ = Pipeline.from_list([{"Grayscale": None}] + definition[:-1]).apply(img, model)
    lbp = definition[-1]["LBP"]
    np.testing.assert_array_equal(out, reference.lbp(pano, lbp["points"], lbp["radius"], lbp["type"].lower()))
    # ... and a real scene uses most of the 16 labels, not a degenerate few.
    assert len(np.unique(out)) >= 12, np.unique(out)


@settings(max_examples=20, deadline=None)
@given(img=arrays(np.uint8, st.tuples(st.integers(4, 12), st.integers(8, 30))),
       points=st.sampled_from([4, 8]), kind=st.sampled_from(["DEFAULT", "RI", "U2", "RIU2"]),
       n=st.integers(1, 3), s=st.integers(1, 7))
def test_lbp_and_pchl_match_reference(img, points, kind, n, s):
    p = panorama_pipeline({"LBP": {"points": points, "radius": 1.5, "type": kind}}, {"PCHL": {"n": n, "s": s}})
    labels, _ = p.elements[0].apply(img, PANO)
    np.testing.assert_array_equal(labels, reference.lbp(img, points, 1.5, kind.lower()))
    out, _ = p.apply(img, PANO)
    c = p.elements[0].params["points"]
    n_labels = {"DEFAULT": 2 ** c, "RI": 2 ** c, "U2": 2 ** c + 1, "RIU2": c + 2}[kind]
    np.testing.assert_array_equal(out, reference.pchl(labels, n_labels, n, s))
    assert out.shape == (n_labels * n, img.shape[1])


@settings(max_examples=20, deadline=None)
@given(img=arrays(np.uint8, st.tuples(st.integers(3, 12), st.integers(3, 25))), k=st.sampled_from([1, 2, 3, 4, 5]))
def test_local_zero_mean_matches_reference(img, k):
    out, _ = panorama_pipeline({"LocalZeroMean": {"k": k}}).apply(img, PANO)
    pad = wrapped_rows_clamped(img.astype(np.float64), k // 2, k // 2)
    h, w = img.shape
    mean = np.array([[pad[i:i + k, j:j + k].mean() for j in range(w)] for i in range(h)])
    np.testing.assert_allclose(out, img - mean, atol=1e-3)


@pytest.mark.parametrize("dx,dy", [(1, 0), (0, 1), (1, 1)])
def test_sobel_matches_reference_and_wraps(dx, dy):
    rng = np.random.default_rng(dx * 2 + dy)
    img = rng.integers(0, 256, (9, 17)).astype(np.uint8)
    out, _ = panorama_pipeline({"Sobel": {"dx": dx, "dy": dy, "ksize": 3}}).apply(img, PANO)
    deriv = {0: np.array([1, 2, 1.0]), 1: np.array([-1, 0, 1.0])}
    kernel = np.outer(deriv[dy], deriv[dx])  # rows x columns
    pad = wrapped_rows_clamped(img.astype(np.float64), 1, 1)
    ref = np.array([[np.sum(pad[i:i + 3, j:j + 3] * kernel) for j in range(17)] for i in range(9)])
    np.testing.assert_allclose(out, ref, atol=1e-3)


def test_zero_mean_and_low_resolution():
    rng = np.random.default_rng(9)
    img = rng.integers(0, 256, (36, 144)).astype(np.uint8)
    out, _ = panorama_pipeline({"ZeroMean": None}).apply(img, PANO)
    np.testing.assert_allclose(out, img - img.mean(), atol=1e-3)
    pm = PanoramaModel(144, 36, -45.0, 45.0)
    low, m2 = panorama_pipeline({"LowResolution": {"azimuth_resolution": 5.0,
                                                   "elevation_resolution": 5.0}}).apply(img, pm)
    assert (m2.width, m2.height) == (72, 18) and low.shape == (18, 72)
    block = img.reshape(18, 2, 72, 2).astype(float).mean(axis=(1, 3))
    assert np.abs(low.astype(float) - block).max() <= 0.5 + 1e-9


def test_grayscale():
    img = np.zeros((4, 5, 3), np.uint8)
    img[..., 2] = 200  # red in BGR
    bgr, _ = Pipeline.from_list([{"Grayscale": None}]).apply(img, None)
    rgb, _ = Pipeline.from_list([{"Grayscale": {"order": "rgb"}}]).apply(img, None)
    assert bgr[0, 0] == round(0.299 * 200) and rgb[0, 0] == round(0.114 * 200)


@pytest.mark.parametrize("definition,element,param", [
    ([{"Blur": None}], "Blur", None),
    ([{"LBP": {"points": 4, "radius": 2.0}}], "LBP", None),  # before Unwrap
    ([{"Unwrap": None}, {"LBP": {"radius": 2.0}}], "LBP", "points"),
    ([{"Unwrap": None}, {"LBP": {"points": 4, "radius": -1.0}}], "LBP", "radius"),
    ([{"Unwrap": None}, {"LBP": {"points": 4, "radius": 2.0, "type": "FANCY"}}], "LBP", "type"),
    ([{"Unwrap": None}, {"LBP": {"points": "four", "radius": 2.0}}], "LBP", "points"),
    ([{"Unwrap": None}, {"LBP": {"points": 4, "radius": 2.0, "colour": 1}}], "LBP", "colour"),
    ([{"ReducedVerticalFOV": {"max_fov": 50.0, "min_fov": -40.0}}, {"Unwrap": None},
      {"LowResolution": {"azimuth_resolution": 2.5, "elevation_resolution": 2.5}},
      {"LBP": {"points": 4, "radius": 40.0}}], "LBP", "radius"),  # 36 rows cannot hold R = 40
    ([{"ReducedVerticalFOV": {"max_fov": 10.0, "min_fov": 40.0}}], "ReducedVerticalFOV", "min_fov"),
    ([{"ReducedVerticalFOV": {"max_fov": 100.0, "min_fov": 40.0}}], "ReducedVerticalFOV", "max_fov"),
    ([{"Unwrap": None}, {"ReducedVerticalFOV": {"max_fov": 10.0, "min_fov": 0.0}}], "ReducedVerticalFOV", None),
    ([{"Unwrap": None}, {"LowResolution": {"azimuth_resolution": 0, "elevation_resolution": 2.5}}],
     "LowResolution", "azimuth_resolution"),
    ([{"Unwrap": None}, {"LowResolution": {"azimuth_resolution": 2.5}}], "LowResolution", "elevation_resolution"),
    ([{"Unwrap": None}, {"Sobel": {"ksize": 4}}], "Sobel", "ksize"),
    ([{"Unwrap": None}, {"LocalZeroMean": {"k": 0}}], "LocalZeroMean", "k"),
    ([{"Unwrap": None}, {"PCHL": {"n": 2, "s": 5}}], "PCHL", None),  # no LBP before
    ([{"Unwrap": None}, {"LBP": {"points": 4, "radius": 1.0}}, {"PCHL": {"n": 0, "s": 5}}], "PCHL", "n"),
    ([{"Unwrap": None}, {"Unwrap": None}], "Unwrap", None),
    ([{"Unwrap": [1, 2]}], "Unwrap", None),
])
def test_bad_pipeline_fails_at_construction_naming_element_and_parameter(definition, element, param):
    with pytest.raises(PipelineError) as e:
        Pipeline.from_list(definition)
    assert f"({element})" in str(e.value)
    if param:
        assert f"parameter '{param}'" in str(e.value)


@pytest.mark.parametrize("definition", [{"Unwrap": None}, [{"Unwrap": None, "LBP": None}], [42]])
def test_malformed_pipeline_lists(definition):
    with pytest.raises(PipelineError):
        Pipeline.from_list(definition)


def test_lbp_radius_checked_again_when_running():
    p = panorama_pipeline({"LBP": {"points": 4, "radius": 20.0}})
    with pytest.raises(PipelineError, match=r"\(LBP\): parameter 'radius'"):
        p.apply(np.zeros((10, 144), np.uint8), PANO)


def test_from_yaml_errors(tmp_path):
    bad = tmp_path / "p.yaml"
    bad.write_text("- Unwrap: None\n- LBP: {points: 4\n")
    with pytest.raises(PipelineError, match="not valid YAML"):
        Pipeline.from_yaml(str(bad))
    with pytest.raises(PipelineError, match="cannot read"):
        Pipeline.from_yaml(str(tmp_path / "missing.yaml"))
    bad.write_text("pipeline:\n- Unwrap: None\n- Nope: None\n")
    with pytest.raises(PipelineError, match=r"p.yaml: pipeline element 1 \(Nope\)"):
        Pipeline.from_yaml(str(bad))


def test_every_element_is_documented():
    doc = open(os.path.join(os.path.dirname(__file__), "..", "..", "..", "docs", "omnicam.md")).read()
    for name in ELEMENTS:
        assert f"`{name}`" in doc


@pytest.mark.parametrize("ksize", [5, 9])
def test_sobel_beyond_opencvs_seven_uses_the_binomial_kernels(ksize):
    """Sobel k = 9 (5.6's grid) continues OpenCV's kernels.

    Smoothing binomial(k-1), derivative binomial(k-2) * [-1, 1].
    """
    from math import comb
    rng = np.random.default_rng(ksize)
    img = rng.integers(0, 256, (12, 23)).astype(np.uint8)
    out, _ = panorama_pipeline({"Sobel": {"dx": 1, "dy": 0, "ksize": ksize}}).apply(img, PANO)
    smooth = np.array([comb(ksize - 1, i) for i in range(ksize)], float)
    deriv = np.convolve([comb(ksize - 2, i) for i in range(ksize - 1)], [-1, 1])   # -1 ... +1 (correlation)
    kernel = np.outer(smooth, deriv)
    p = ksize // 2
    pad = wrapped_rows_clamped(img.astype(np.float64), p, p)
    ref = np.array([[np.sum(pad[i:i + ksize, j:j + ksize] * kernel) for j in range(23)] for i in range(12)])
    np.testing.assert_allclose(out, ref, rtol=1e-5, atol=1e-2)


@pytest.mark.parametrize("channels", [2, 5])
def test_images_of_2_or_5_channels_are_a_value_error(channels):
    from omnicam.pipeline import to_gray
    with pytest.raises(ValueError, match="channels"):
        to_gray(np.zeros((4, 4, channels), np.uint8))


@pytest.mark.parametrize("shape", [(160, 200, 2), (160, 200, 5), (160, 200, 3, 1), (0, 200)])
def test_pipeline_apply_refuses_an_image_of_the_wrong_shape_at_its_entry(shape):
    """A 5-channel image reached OpenCV's resize (an assertion traceback); a 2-channel one was refused
    only after the unwrap, with the unwrapped shape (issue 21.7)."""
    m = models.NaiveModel(width=200, height=160, pole=(99.5, 80.0), radius=75.0, border_radius=80.0,
                          fov_rad=np.radians(200))
    p = Pipeline([{"Unwrap": None}, {"LowResolution": {"azimuth_resolution": 10.0, "elevation_resolution": 10.0}}])
    with pytest.raises(PipelineError, match=r"an image is \(H, W\) or \(H, W, 1\|3\|4\) channels, got shape "
                       + repr(shape).replace("(", r"\(").replace(")", r"\)")):
        p.apply(np.zeros(shape, np.uint8), m)


@pytest.mark.parametrize("definition, param", [
    ([{"Unwrap": {"width": 1000000, "height": 100}}], "width"),
    ([{"Unwrap": {"width": 10000, "height": 10000}}], "width"),
    ([{"Unwrap": None}, {"LowResolution": {"azimuth_resolution": 1e-6, "elevation_resolution": 1.0}}],
     "azimuth_resolution"),
    ([{"Unwrap": None}, {"LowResolution": {"azimuth_resolution": 0.03, "elevation_resolution": 0.012}}],
     "azimuth_resolution"),
])
def test_absurd_sizes_are_refused_at_construction(definition, param):
    with pytest.raises(PipelineError, match=param):
        Pipeline.from_list(definition)


def test_elements_are_complete_at_construction():
    """Derived attributes exist as soon as an element is built, alone or in a pipeline."""
    from omnicam.pipeline import LBP, PCHL, _Stage

    def panorama():
        stage = _Stage()
        stage.unwrapped = True
        return stage

    with pytest.raises(PipelineError, match=r"pipeline element 0 \(LBP\): needs a panorama"):
        LBP(0, {"points": 4, "radius": 1.0})                     # a raw camera image by default
    lbp = LBP(0, {"points": 4, "radius": 1.0, "type": "RIU2"}, panorama())
    assert lbp.kind == "riu2" and lbp.labels == 6 and lbp.params == {"points": 4, "radius": 1.0, "type": "RIU2"}
    with pytest.raises(PipelineError, match=r"pipeline element 3 \(PCHL\): needs labels: put LBP before it"):
        PCHL(3, {"n": 1, "s": 1}, panorama())
    with pytest.raises(PipelineError, match=r"pipeline element 0 \(LBP\): parameter 'type': unknown LBP kind 'xx'"):
        LBP(0, {"points": 4, "radius": 1.0, "type": "XX"}, panorama())
    p = Pipeline([{"Unwrap": None}, {"LBP": {"points": 8, "radius": 1.0, "type": "U2"}}, {"PCHL": {"n": 2, "s": 3}}])
    assert p.elements[2].labels == p.elements[1].labels == 2 ** 8 + 1


@pytest.mark.parametrize("definition, count, idf", [
    ([], None, "sad"),
    ([{"Unwrap": None}, {"Sobel": None}], None, "sad"),
    ([{"Unwrap": None}, {"LBP": {"points": 4, "radius": 1.0}}], 16, "pld"),
    ([{"Unwrap": None}, {"LBP": {"points": 4, "radius": 1.0, "type": "RIU2"}}], 6, "pld"),
    ([{"Unwrap": None}, {"LBP": {"points": 4, "radius": 1.0}}, {"PCHL": {"n": 1, "s": 1}}], None, "sad"),
])
def test_label_count_and_default_idf(definition, count, idf):
    p = Pipeline(definition)
    assert p.label_count == count and p.default_idf == idf
    assert repr(Pipeline.from_list(definition)) == repr(p)          # one constructor path
