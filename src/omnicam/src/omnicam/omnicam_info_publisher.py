"""omnicam_info_publisher core: the OmniCameraInfo to send with every image, without ROS.

One message per image, with exactly that image's header (3.1.3), so that
consumers pair them by identical stamps.  ``omnicam_info_publisher_node``
builds an :class:`InfoPublisher` from its params and calls :meth:`on_image`
from its image subscription.
"""
from omnicam.models import CalibrationError, load_calibration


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
