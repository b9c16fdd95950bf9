"""Playback of a folder of images, sorted by file name."""

import glob
import os

import cv2

from omnicam.sources.base import FrameSource, SourceError, register

EXTENSIONS = (".png", ".jpg", ".jpeg", ".bmp", ".pgm", ".ppm", ".tif", ".tiff")


@register("folder")
class FolderSource(FrameSource):
    def __init__(self, path, loop=False, rate=None):
        if not os.path.isdir(path):
            raise SourceError(f"{path}: no such folder")
        self.files = sorted(f for f in glob.glob(os.path.join(path, "*")) if f.lower().endswith(EXTENSIONS))
        if not self.files:
            raise SourceError(f"{path}: no images ({', '.join(EXTENSIONS)})")
        self.loop = loop
        self.rate = rate
        self.index = 0

    def read(self):
        while True:
            if self.index >= len(self.files):
                if not self.loop:
                    return None
                self.index = 0
            path = self.files[self.index]
            self.index += 1
            img = cv2.imread(path, cv2.IMREAD_UNCHANGED)
            if img is not None:
                return img
            # A corrupt file is skipped, not fatal: playback goes on.
            if len(self.files) == 1:
                raise SourceError(f"{path}: not an image OpenCV can read")
