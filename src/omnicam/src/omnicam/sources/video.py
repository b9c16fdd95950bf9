"""Playback of a video file through OpenCV."""

import os

import cv2

from omnicam.sources.base import FrameSource, SourceError, register


@register("video")
class VideoSource(FrameSource):
    def __init__(self, path, loop=False, rate=None):
        if not os.path.isfile(path):
            raise SourceError(f"{path}: no such video file")
        self.path = path
        self.loop = loop
        self.cap = cv2.VideoCapture(path)
        if not self.cap.isOpened():
            raise SourceError(f"{path}: OpenCV cannot open this video")
        fps = self.cap.get(cv2.CAP_PROP_FPS)
        self.rate = rate or (fps if fps and fps > 0 else None)

    def read(self):
        ok, frame = self.cap.read()
        if not ok and self.loop:
            self.cap.set(cv2.CAP_PROP_POS_FRAMES, 0)
            ok, frame = self.cap.read()
        return frame if ok else None

    def close(self):
        self.cap.release()
