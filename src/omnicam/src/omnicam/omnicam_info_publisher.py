"""omnicam_info_publisher core: the OmniCameraInfo to send with every image, without ROS.

One message per image, with exactly that image's header (3.1.3), so that
consumers pair them by identical stamps.  ``omnicam_info_publisher_node``
builds an :class:`InfoPublisher` from its params and calls :meth:`on_image`
from its image subscription.
"""
import math
from dataclasses import dataclass
from typing import Optional

from omnicam.models import CalibrationError, load_calibration
from rosstuhl_base.node_params import ParamError, check_text, short


def load_model(path, min_fov_deg=None, max_fov_deg=None):
    """The camera model of calibration file ``path``, cut to the VFOV [deg] if one bound is given.

    Raises CalibrationError naming the file (or the missing bound).
    """
    model = load_calibration(path)
    if min_fov_deg is None and max_fov_deg is None:
        return model
    if min_fov_deg is None or max_fov_deg is None:
        raise CalibrationError(f"{path}: ~min_fov_deg and ~max_fov_deg must be given together")
    return model.with_vfov(min_fov_deg, max_fov_deg)


class InfoPublisher:
    """Publishes ``model``'s OmniCameraInfo through ``publish(msg)`` with each image's header."""

    def __init__(self, model, publish):
        self.model = model
        self.publish = publish
        self.info = model.to_msg()

    def on_image(self, image):
        # One callback thread and publish() serialises at once, so one message object is reused.
        self.info.header = image.header
        self.publish(self.info)


@dataclass(frozen=True)
class OmnicamInfoPublisherNodeParams:
    """The omnicam_info_publisher node's parameters (``~<field>``); ``calibration`` is required (the node
    refuses "")."""
    calibration: str = ""                  # OCamCalib calib_results.txt or a YAML calibration
    image: str = "image_raw"               # the image topic (omni_info is published beside it)
    min_fov_deg: Optional[float] = None    # [deg] both or neither: the VFOV cut
    max_fov_deg: Optional[float] = None

    def check(self):
        """Raise ParamError (one line naming the parameter) on a bad value; returns self."""
        check_text("calibration", self.calibration, empty=True)
        check_text("image", self.image)
        for name in ("min_fov_deg", "max_fov_deg"):
            value = getattr(self, name)
            if value is not None and (isinstance(value, bool) or not isinstance(value, (int, float))
                                      or not math.isfinite(value) or not -90.0 <= value <= 90.0):
                raise ParamError(f"~{name} must be a number in -90..90 [deg] (or unset), got {short(value)}")
        return self
