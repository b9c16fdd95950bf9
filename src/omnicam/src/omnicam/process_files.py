"""A representation pipeline run on image files: the per-image step of ``omnicam localize`` and the toolbox.

``load_pipeline`` reads a pipeline YAML and, where given, a calibration;
``process_file`` reads one image and runs the pipeline on it.  Without a
calibration an image is taken as a panorama (square pixels, the horizon
at the bottom row: :func:`omnicam.pipeline.assumed_panorama_model`) and the
pipeline is built for panoramas (``source="panorama"``): every element
that needs a panorama takes it as it is, ``Unwrap`` is an error.  With a
calibration the images are camera images.  Every failure is a
:class:`omnicam.errors.UserError` naming the file.
"""
from omnicam import models
from omnicam.errors import UserError
from omnicam.image_files import read_image
from omnicam.models import CalibrationError
from omnicam.pipeline import Pipeline

__all__ = ["load_pipeline", "process_file", "source_of"]


def source_of(calibration):
    """The pipeline source for images with this calibration (a path or model; None: panoramas)."""
    return "camera" if calibration else "panorama"


def load_pipeline(pipeline_path, calib_path=None):
    """(Pipeline, model or None); UserError when the pipeline unwraps and no calibration is given."""
    if Pipeline.from_yaml(pipeline_path, "any").unwraps and not calib_path:
        raise UserError(f"{pipeline_path}: the pipeline unwraps, so --calib is needed "
                        "(without it the images are taken as panoramas)")
    pipeline = Pipeline.from_yaml(pipeline_path, source_of(calib_path))
    model = models.load_calibration(calib_path) if calib_path else None
    return pipeline, model


def process_file(pipeline, model, path):
    """The pipeline's 2-D output (H', W') for the image file ``path`` (``model`` None: a panorama)."""
    img = read_image(path)
    try:
        out, _ = pipeline.apply(img, model)   # model None: the pipeline assumes a panorama model
    except (ValueError, CalibrationError) as e:
        raise UserError(f"{path}: {e}") from None
    if out.ndim != 2:
        raise UserError(f"{path}: the pipeline gives a {out.ndim}-D image; add Grayscale")
    return out
