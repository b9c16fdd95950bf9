"""The representation pipeline applied to every image before the VCA (3.2.4).

The pipeline is the rosparam list of one-key mappings of Figure 3.11
(``visual_navigation/pipeline``), run by :mod:`omnicam.pipeline`.  An
empty list compares the grey images as they come (useful when the camera
already delivers panoramas, e.g. in simulation).
"""
import numpy as np
from omnicam.pipeline import Pipeline, PipelineError, to_gray


def make_preprocessor(spec):
    """Callable (image array, OmniCameraInfo msg or None) -> (H, W) array for a pipeline spec.

    Parameters
    ----------
    spec : list of one-key dicts (or strings for elements without parameters)

    Raises :class:`omnicam.pipeline.PipelineError` for a spec that cannot be built.
    """
    if spec is None:
        spec = []
    if not isinstance(spec, list):
        raise PipelineError(f"the pipeline must be a list of one-key mappings, got {type(spec).__name__}")
    if not spec:
        return lambda image, info: to_gray(np.asarray(image))
    try:
        pipeline = Pipeline.from_list(spec)
    except Exception as exc:
        raise PipelineError(f"bad pipeline: {exc}") from None

    def run(image, info):
        model = model_from_info(info)
        out, _ = pipeline.apply(to_gray(np.asarray(image)), model)
        return np.asarray(out)
    return run


def model_from_info(info):
    """omnicam camera model of an OmniCameraInfo message (None stays None)."""
    if info is None:
        return None
    from omnicam import models
    return models.from_msg(info)
