"""The image representation pipeline (dissertation 3.2.4, 5.4.1).

A pipeline is a list of one-key mappings, the rosparam form of Figure 3.11::

    - ReducedVerticalFOV: {max_fov: 50.0, min_fov: -40.0}
    - Unwrap: None
    - LowResolution: {azimuth_resolution: 2.5, elevation_resolution: 2.5}
    - LBP: {points: 4, radius: 20.0, type: DEFAULT}

Every element maps ``(image, model) -> (image, model)``.  Before ``Unwrap``
the model is a :class:`omnicam.models.CameraModel`, after it a
:class:`omnicam.models.PanoramaModel`.

What the pipeline's input is, ``source``, is fixed at construction:

* ``"camera"`` (the default; the nodes, where every frame has its camera
  info): raw camera images.  The elements that need a panorama
  (LowResolution, Sobel, ZeroMean, LocalZeroMean, LBP, PCHL) need an
  ``Unwrap`` before them; without one the pipeline is refused ("needs a
  panorama: put Unwrap before it"), since an image with a calibration is a
  camera image, not a panorama.
* ``"panorama"`` (a file or memory with no calibration): already unwrapped
  panoramas.  Every element that needs a panorama takes them as they are;
  with no model given, :meth:`Pipeline.apply` assumes
  :func:`assumed_panorama_model` (square pixels, horizon at the bottom row).
  ``Unwrap`` and ``ReducedVerticalFOV`` need a camera model and are refused.
* ``"any"``: where the input is not known yet (an experiment's
  configuration before its pairs, a tau file): valid when it is valid for
  one of the two; the pipeline is then built for camera images if it can
  be, else for panoramas.  Build it again with the real source before
  running it.

Panoramas wrap around in azimuth:
every neighbourhood operation (Sobel, LocalZeroMean, LBP, PCHL) treats
columns circularly; at the top and bottom rows the edge row is repeated
(OpenCV's BORDER_REPLICATE), so the outermost rows see a folded
neighbourhood.

A bad pipeline (unknown element, missing, unknown or invalid parameter, an
element before its input exists, an LBP radius the panorama cannot hold)
raises :class:`PipelineError` at construction, naming the element and the
parameter.
"""

import numbers
from dataclasses import dataclass
from typing import Any

import cv2
import numpy as np

from omnicam import lbp as lbp_mod
from omnicam.models import CameraModel, PanoramaModel
from omnicam.unwrap import MAX_PANORAMA_PIXELS, MAX_PANORAMA_SIDE, unwrap
from omnicam.errors import OmnicamError
from omnicam.text_files import load_yaml, one_line, short
from rosstuhl_base.node_params import ParamError, check_text

__all__ = ["PipelineError", "Pipeline", "ELEMENTS", "SOURCES", "to_gray", "assumed_panorama_model"]


MAX_PIPELINE_BYTES = 1 << 20   # a pipeline file is a few lines; more is a mistake
SOURCES = ("camera", "panorama", "any")
#: why a panorama input refuses the elements that need a camera model
_NO_CALIBRATION = "the input images are panoramas (no calibration given)"
MAX_ELEMENTS = 64              # the longest shipped pipeline has 6


class PipelineError(OmnicamError, ValueError):
    """A pipeline definition that cannot work; the message names element and parameter."""


class _Stage:
    """What construction knows about the data flowing between elements."""

    def __init__(self, source="camera"):
        self.source = source
        self.unwrapped = source == "panorama"  # the image is a panorama (input, or after Unwrap)
        self.vfov = None  # (min, max) deg when ReducedVerticalFOV set it
        self.size = None  # (H, W) when it is known before running
        self.labels = None  # number of labels after LBP
        self.gray = False


class Element:
    """One pipeline element, built complete: parameters parsed, derived attributes worked out and
    checked against what the earlier elements produce (``stage``) in __init__; work in apply.

    ``params`` holds the parsed parameter values (every key of ``schema``, defaults filled in).
    """

    name = ""
    schema = {}  # parameter -> (type, required, default)

    def __init__(self, index, params, stage=None):
        self.index = index
        self.params = self._parse(params)
        stage = _Stage() if stage is None else stage
        self.derive(stage)
        self.check(stage)

    def _parse(self, params):
        values = {}
        if params is None:
            params = {}
        if not isinstance(params, dict):
            self.fail(None, f"parameters must be a mapping or None, got {short(params)}")
        for key in params:
            if key not in self.schema:
                self.fail(key, f"unknown parameter (known: {', '.join(self.schema) or 'none'})")
        for key, (kind, required, default) in self.schema.items():
            if key not in params:
                if required:
                    self.fail(key, "missing")
                values[key] = default
                continue
            value = params[key]
            if kind is float and (isinstance(value, bool) or not isinstance(value, numbers.Real)
                                  or not np.isfinite(value)):
                self.fail(key, f"must be a number, got {short(value)}")
            if kind is int and (isinstance(value, bool) or not isinstance(value, numbers.Integral)):
                self.fail(key, f"must be an integer, got {short(value)}")
            if kind is str and not isinstance(value, str):
                self.fail(key, f"must be a string, got {short(value)}")
            values[key] = kind(value)
        return values

    def fail(self, param, why):
        where = f"pipeline element {self.index} ({self.name})"
        raise PipelineError(f"{where}: parameter '{param}': {why}" if param else f"{where}: {why}")

    def derive(self, stage):
        """Work out the attributes that follow from the parameters and the input (`stage`); sets no stage field."""

    def check(self, stage):
        """Validate against what earlier elements produce; update `stage` to what this one produces."""

    def needs_panorama(self, stage):
        if not stage.unwrapped:
            self.fail(None, "needs a panorama: put Unwrap before it (with a calibration given the images are "
                      "camera images; without one they are taken as panoramas)")

    def needs_camera_model(self, stage):
        if stage.source == "panorama":
            self.fail(None, f"needs a camera model, but {_NO_CALIBRATION}: give a calibration or leave it out")

    def apply(self, image, model):
        raise NotImplementedError

    def __repr__(self):
        return f"{self.name}({self.params})"


def _wrap_columns(image, pad):
    """The image with `pad` columns of the other side glued on each side."""
    if pad == 0:
        return image
    reps = -(-pad // image.shape[1])  # more than one full turn for tiny widths
    tiled = np.concatenate([image] * (2 * reps + 1), axis=1)
    start = reps * image.shape[1] - pad
    return tiled[:, start:start + image.shape[1] + 2 * pad]


def assumed_panorama_model(image):
    """The :class:`PanoramaModel` taken for a panorama given without a calibration.

    Square pixels over the full turn (360 / W deg per pixel, both ways) with
    the horizon at the bottom row: elevations 0 .. 360 H / W deg.  Only
    LowResolution reads it (its output size follows the VFOV).
    """
    h, w = np.shape(image)[:2]
    return PanoramaModel(w, h, 0.0, 360.0 * h / w)


def to_gray(image):
    """Grey levels (H, W) of a mono (H, W[, 1]), BGR or BGRA (H, W, 3|4) image."""
    if image.ndim not in (2, 3) or (image.ndim == 3 and image.shape[2] not in (1, 3, 4)):
        raise ValueError(f"an image is (H, W) or (H, W, 1|3|4) channels, got shape {image.shape}")
    if image.ndim == 3:
        if image.shape[2] == 1:
            return image[:, :, 0]
        return cv2.cvtColor(image, cv2.COLOR_BGR2GRAY if image.shape[2] == 3 else cv2.COLOR_BGRA2GRAY)
    return image


class Grayscale(Element):
    name = "Grayscale"
    schema = {"order": (str, False, "bgr")}

    def check(self, stage):
        if self.params["order"] not in ("bgr", "rgb"):
            self.fail("order", f"must be 'bgr' or 'rgb', got {short(self.params['order'])}")
        stage.gray = True

    def apply(self, image, model):
        if image.ndim == 3 and image.shape[2] == 3 and self.params["order"] == "rgb":
            return cv2.cvtColor(image, cv2.COLOR_RGB2GRAY), model
        return to_gray(image), model


class ReducedVerticalFOV(Element):
    name = "ReducedVerticalFOV"
    schema = {"min_fov": (float, True, None), "max_fov": (float, True, None)}

    def check(self, stage):
        self.needs_camera_model(stage)
        if stage.unwrapped:
            self.fail(None, "changes the camera model: put it before Unwrap")
        for k in ("min_fov", "max_fov"):
            if not -90 <= self.params[k] <= 90:
                self.fail(k, f"must be an elevation in [-90, 90] deg, got {self.params[k]}")
        if self.params["min_fov"] >= self.params["max_fov"]:
            self.fail("min_fov", f"must be below max_fov ({self.params['min_fov']} >= {self.params['max_fov']})")
        stage.vfov = (self.params["min_fov"], self.params["max_fov"])

    def apply(self, image, model):
        return image, model.with_vfov(self.params["min_fov"], self.params["max_fov"])


class Unwrap(Element):
    name = "Unwrap"
    schema = {"width": (int, False, None), "height": (int, False, None)}

    def check(self, stage):
        self.needs_camera_model(stage)
        if stage.unwrapped:
            self.fail(None, "the image is already a panorama")
        for k in ("width", "height"):
            if self.params[k] is not None and not 1 <= self.params[k] <= MAX_PANORAMA_SIDE:
                self.fail(k, f"must be in 1..{MAX_PANORAMA_SIDE}, got {self.params[k]}")
        w, h = self.params["width"], self.params["height"]
        if w and h and w * h > MAX_PANORAMA_PIXELS:
            self.fail("width", f"{w} x {h} exceeds {MAX_PANORAMA_PIXELS} pixels")
        stage.unwrapped = True
        stage.size = None

    def apply(self, image, model):
        if not isinstance(model, CameraModel):
            self.fail(None, f"needs a camera model, got {type(model).__name__}")
        return unwrap(image, model, self.params["width"], self.params["height"])


class LowResolution(Element):
    name = "LowResolution"
    schema = {"azimuth_resolution": (float, True, None), "elevation_resolution": (float, True, None)}

    def check(self, stage):
        self.needs_panorama(stage)
        for k, span in (("azimuth_resolution", 360.0), ("elevation_resolution", 180.0)):
            # At most MAX_PANORAMA_SIDE pixels over the full circle / half circle.
            finest = span / MAX_PANORAMA_SIDE
            if not finest <= self.params[k] <= 90:
                self.fail(k, f"must be in [{finest:.4g}, 90] deg per pixel, got {self.params[k]}")
        h, w = self.size(*(stage.vfov or (-90.0, 90.0)))
        if h * w > MAX_PANORAMA_PIXELS:
            self.fail("azimuth_resolution", f"gives {w} x {h} pixels, more than {MAX_PANORAMA_PIXELS}")
        if stage.vfov is not None:
            stage.size = (h, w)

    def size(self, lo, hi):
        w = max(1, int(round(360.0 / self.params["azimuth_resolution"])))
        h = max(1, int(round((hi - lo) / self.params["elevation_resolution"])))
        return h, w

    def apply(self, image, model):
        h, w = self.size(model.min_fov_deg, model.max_fov_deg)
        # INTER_AREA averages the pixels each output pixel covers (anti-aliased).
        out = cv2.resize(image, (w, h), interpolation=cv2.INTER_AREA)
        return out, model.resized(w, h)


class Sobel(Element):
    name = "Sobel"
    schema = {"dx": (int, False, 1), "dy": (int, False, 0), "ksize": (int, False, 3)}

    def check(self, stage):
        self.needs_panorama(stage)
        k = self.params["ksize"]
        if k < 1 or k % 2 == 0 or k > 31:
            self.fail("ksize", f"must be an odd integer in [1, 31], got {k}")
        for d in ("dx", "dy"):
            if not 0 <= self.params[d] < max(k, 2) + (1 if k == 1 else 0):
                self.fail(d, f"must be in [0, ksize) (ksize {k}), got {self.params[d]}")
        if self.params["dx"] + self.params["dy"] == 0:
            self.fail("dx", "dx and dy are both 0")

    def apply(self, image, model):
        pad = max(self.params["ksize"], 3) // 2
        src = _wrap_columns(np.asarray(to_gray(image), dtype=np.float32), pad)
        if self.params["ksize"] <= 7:
            out = cv2.Sobel(src, cv2.CV_32F, self.params["dx"], self.params["dy"], ksize=self.params["ksize"],
                            borderType=cv2.BORDER_REPLICATE)
        else:
            # cv2.Sobel stops at 7; the same separable derivative kernels go on (5.6 uses k = 9).
            kx, ky = cv2.getDerivKernels(self.params["dx"], self.params["dy"], self.params["ksize"], normalize=False,
                                         ktype=cv2.CV_32F)
            out = cv2.sepFilter2D(src, cv2.CV_32F, kx, ky, borderType=cv2.BORDER_REPLICATE)
        return np.ascontiguousarray(out[:, pad:pad + image.shape[1]]), model


class ZeroMean(Element):
    name = "ZeroMean"
    schema = {}

    def check(self, stage):
        self.needs_panorama(stage)

    def apply(self, image, model):
        img = np.asarray(to_gray(image), dtype=np.float32)
        return img - np.float32(img.mean(dtype=np.float64)), model


class LocalZeroMean(Element):
    name = "LocalZeroMean"
    schema = {"k": (int, True, None)}

    def check(self, stage):
        self.needs_panorama(stage)
        if self.params["k"] < 1:
            self.fail("k", f"must be an integer >= 1, got {self.params['k']}")

    def apply(self, image, model):
        # k x k mean around each pixel; an even k (5.6 uses k = 3 .. 9) has no centre pixel: its
        # window reaches k/2 pixels up / left and k/2 - 1 down / right (OpenCV's anchor).
        k = self.params["k"]
        img = np.asarray(to_gray(image), dtype=np.float32)
        src = _wrap_columns(img, k // 2)
        mean = cv2.blur(src, (k, k), borderType=cv2.BORDER_REPLICATE)[:, k // 2:k // 2 + img.shape[1]]
        return img - mean, model


class LBP(Element):
    name = "LBP"
    schema = {"points": (int, True, None), "radius": (float, True, None), "type": (str, False, "DEFAULT")}

    def derive(self, stage):
        self.kind = self.params["type"].lower()          # lbp's kind names: default, ri, u2, riu2
        self.check_fits(None)                           # a bad type fails before the labels are counted
        self.labels = lbp_mod.max_label(self.params["points"], self.kind) + 1   # labels 0 .. labels - 1

    def check(self, stage):
        self.needs_panorama(stage)
        self.check_fits(stage.size)
        stage.labels = self.labels

    def check_fits(self, shape):
        """Parameters valid, and the circle fits `shape` (H, W) when it is known."""
        try:
            lbp_mod.check_params(self.params["points"], self.params["radius"], self.kind, shape)
        except ValueError as e:
            param, _, why = str(e).partition(": ")
            self.fail(param, why)

    def apply(self, image, model):
        img = to_gray(image)
        self.check_fits(img.shape)
        return lbp_mod.lbp(img, self.params["points"], self.params["radius"], self.kind), model


class PCHL(Element):
    """Panorama of column histograms of labels (4.3.2): (n * c, W) float32 counts.

    Column j stacks, for each of n horizontal bands of rows (band r holds
    rows ``r H / n .. (r + 1) H / n - 1``), the histogram of the c labels in
    the s columns ``j - s // 2 .. j - s // 2 + s - 1`` (wrapping around).
    """

    name = "PCHL"
    schema = {"n": (int, True, None), "s": (int, True, None)}

    def derive(self, stage):
        if stage.labels is None:
            self.fail(None, "needs labels: put LBP before it")
        self.labels = stage.labels          # c: the number of labels counted (the input's)

    def check(self, stage):
        self.needs_panorama(stage)
        if self.params["n"] < 1:
            self.fail("n", f"must be >= 1, got {self.params['n']}")
        if self.params["s"] < 1:
            self.fail("s", f"must be >= 1, got {self.params['s']}")
        if stage.size is not None:
            if self.params["n"] > stage.size[0]:
                self.fail("n", f"{self.params['n']} regions do not fit {stage.size[0]} rows")
            if self.params["s"] > stage.size[1]:
                self.fail("s", f"{self.params['s']} columns exceed the width {stage.size[1]}")

    def apply(self, image, model):
        labels = np.asarray(image)
        h, w = labels.shape
        n, s, c = self.params["n"], self.params["s"], self.labels
        if n > h or s > w:
            self.fail("n" if n > h else "s", f"does not fit a {w} x {h} image")
        onehot = np.zeros((c, h, w), dtype=np.float32)
        np.put_along_axis(onehot, labels[None].astype(np.intp), 1.0, axis=0)
        bounds = [(r * h) // n for r in range(n + 1)]
        bands = np.stack([onehot[:, bounds[r]:bounds[r + 1]].sum(axis=1) for r in range(n)])  # (n, c, W)
        # Circular box sum over s columns via a cumulative sum of the wrapped bands.
        start = s // 2
        wrapped = _wrap_columns(bands.reshape(n * c, w), max(start, s - 1 - start))
        pad = max(start, s - 1 - start)
        cs = np.concatenate([np.zeros((n * c, 1), np.float64), np.cumsum(wrapped, axis=1, dtype=np.float64)], axis=1)
        j = np.arange(w) + pad
        out = cs[:, j - start + s] - cs[:, j - start]
        return out.astype(np.float32), model


ELEMENTS = {cls.name: cls for cls in (Grayscale, ReducedVerticalFOV, Unwrap, LowResolution, Sobel, ZeroMean,
                                      LocalZeroMean, LBP, PCHL)}


class Pipeline:
    """An ordered list of elements, built and validated from a definition.

    ``Pipeline(definition)`` is the one way to build one; :meth:`from_list`
    is the same call and :meth:`from_yaml` reads the definition from a file.
    """

    def __init__(self, definition, source="camera"):
        """Build and validate a pipeline from the rosparam list form.

        Parameters
        ----------
        definition : list of one-key dicts
            ``[{"Unwrap": None}, {"LBP": {"points": 8, "radius": 1.0}}, ...]``;
            the strings ``"None"`` and ``None`` both mean "no parameters".
        source : str
            What the input images are: ``"camera"``, ``"panorama"`` or
            ``"any"`` (module docstring).  ``self.source`` is the one it was
            built for (``"camera"`` or ``"panorama"``).

        Raises
        ------
        PipelineError
        """
        if source not in SOURCES:
            raise PipelineError(f"pipeline source must be one of {', '.join(SOURCES)}, got {short(source)}")
        if source == "any":
            try:
                self.elements, self.source = self._build(definition, "camera"), "camera"
            except PipelineError as camera_error:
                try:
                    self.elements, self.source = self._build(definition, "panorama"), "panorama"
                except PipelineError:
                    raise camera_error from None
        else:
            self.elements, self.source = self._build(definition, source), source

    @staticmethod
    def _build(definition, source):
        if not isinstance(definition, (list, tuple)):
            raise PipelineError(f"a pipeline is a list of one-key mappings, got {type(definition).__name__}")
        if len(definition) > MAX_ELEMENTS:
            raise PipelineError(f"a pipeline of {len(definition)} elements: more than {MAX_ELEMENTS} is a mistake")
        stage = _Stage(source)
        elements = []
        for i, item in enumerate(definition):
            if isinstance(item, str):
                item = {item: None}
            if not isinstance(item, dict) or len(item) != 1:
                raise PipelineError(f"pipeline element {i}: must be a one-key mapping "
                                    f"{{ElementName: parameters}}, got {short(item)}")
            (name, params), = item.items()
            if name not in ELEMENTS:
                raise PipelineError(f"pipeline element {i} ({one_line(name)}): unknown element "
                                    f"(known: {', '.join(ELEMENTS)})")
            if params == "None":
                params = None
            elements.append(ELEMENTS[name](i, params, stage))
        return elements

    @classmethod
    def from_list(cls, definition, source="camera"):
        """``Pipeline(definition, source)``: build and validate from the rosparam list form."""
        return cls(definition, source)

    @classmethod
    def from_yaml(cls, path, source="camera"):
        """Build from a YAML file holding the list (or a mapping with key ``pipeline``)."""
        data = load_yaml(path, MAX_PIPELINE_BYTES, PipelineError, "pipeline")
        if isinstance(data, dict):
            unknown = sorted(str(k) for k in data if k not in ("pipeline", "idf"))
            if unknown:
                raise PipelineError(f"{path}: {one_line(unknown[0])}: unknown key (known: idf, pipeline)")
            if not isinstance(data.get("idf", ""), str):
                raise PipelineError(f"{path}: idf: must be the name of an IDF, got {short(data['idf'])}")
            data = data.get("pipeline")
        try:
            return cls.from_list(data, source)
        except PipelineError as e:
            raise PipelineError(f"{path}: {e}") from None

    @property
    def unwraps(self):
        return any(isinstance(e, Unwrap) for e in self.elements)

    @property
    def label_count(self):
        """How many labels the output holds (labels 0 .. label_count - 1) when it is LBP labels, else None."""
        last = self.elements[-1] if self.elements else None
        return last.labels if isinstance(last, LBP) else None

    @property
    def default_idf(self):
        """The IDF that suits the output: ``pld`` for labels, ``sad`` for grey levels or features."""
        return "pld" if self.label_count is not None else "sad"

    def apply(self, image, model):
        """Run every element: ``(image, model) -> (image, model)``.

        For a pipeline built for panoramas ``model`` is a
        :class:`omnicam.models.PanoramaModel` or None
        (:func:`assumed_panorama_model` of the image).
        """
        image = np.asarray(image)
        # Checked at the entry: a 5-channel image reached OpenCV's resize (an assertion traceback), a
        # 2-channel one was refused only after the unwrap, naming a shape the caller never gave.
        if image.ndim not in (2, 3) or (image.ndim == 3 and image.shape[2] not in (1, 3, 4)) or 0 in image.shape:
            raise PipelineError(f"an image is (H, W) or (H, W, 1|3|4) channels, got shape {image.shape}")
        if self.source == "panorama":
            if model is None:
                model = assumed_panorama_model(image)
            elif not isinstance(model, PanoramaModel):
                raise PipelineError(f"the pipeline was built for panoramas (no calibration), but got a "
                                    f"{type(model).__name__}")
        for element in self.elements:
            image, model = element.apply(image, model)
        return image, model

    def __repr__(self):
        return f"Pipeline({self.elements})"


@dataclass(frozen=True)
class PipelineNodeParams:
    """The pipeline_node's parameters (``~<field>``): ``pipeline`` (a list of one-key mappings,
    built and checked with :meth:`Pipeline.from_list` by the node; None: the system's
    ``visual_navigation/pipeline``) and the image topic."""
    pipeline: Any = None
    image: str = "sensors/omnicamera/image_raw"

    def check(self):
        """Raise ParamError (one line naming the parameter) on a bad value; returns self."""
        check_text("image", self.image)
        if self.pipeline is not None and not isinstance(self.pipeline, list):
            raise ParamError(f"~pipeline must be a list of one-key mappings, got {short(self.pipeline)}")
        return self
