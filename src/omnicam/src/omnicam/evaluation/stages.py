"""Image stacks through pipelines, each shared prefix computed once (the 5.6 sweep's pipelines).

The 370 configurations of the grid (omnicam.evaluation.grid) share long
prefixes: every one starts with ``Grayscale, Unwrap, LowResolution`` at one
of two resolutions, and the PCHL ones continue an LBP configuration.
:class:`StageCache` keeps the output of every prefix of a pipeline for a
stack of image files (while it fits a byte budget, least recently used
first out), and :meth:`StageCache.panoramas` runs only the elements past
the longest prefix it holds.  Each image goes through the same elements in
the same order as :func:`omnicam.process_files.process_file`, so the
stack equals ``omnicam.evaluation.experiment.panoramas`` bit for bit (a test
checks it).

Images go through the elements one at a time: the large intermediate
stacks (camera images, full-resolution panoramas) are never held whole;
they are simply not kept once their total passes ``entry_bytes``.
"""

import threading
from collections import Counter, OrderedDict

import numpy as np
import yaml

from omnicam import models
from omnicam.errors import UserError
from omnicam.image_files import read_image
from omnicam.models import CalibrationError
from omnicam.pipeline import assumed_panorama_model

__all__ = ["StageCache"]


def _dump(item):
    return yaml.safe_dump(item, default_flow_style=True, sort_keys=True, width=1 << 16).strip()


class StageCache:
    """Outputs of pipeline prefixes per (files, calibration), within a byte budget.

    Parameters
    ----------
    budget_bytes : int
        All entries together; the least recently used go first.
    entry_bytes : int
        A prefix whose stack would exceed this is not kept.
    """

    def __init__(self, budget_bytes=1 << 30, entry_bytes=384 << 20):
        self.budget_bytes = int(budget_bytes)
        self.entry_bytes = int(min(entry_bytes, budget_bytes))
        self._entries = OrderedDict()     # key -> (images list, models list, bytes)
        self.hits = self.misses = 0
        self.applied = Counter()          # element name -> images it ran on (tests, logs)
        self._lock = threading.Lock()     # a Dask worker runs several cells in threads of one process

    def _key(self, files, calibration, pipeline_list, k):
        return (tuple(files), calibration or "", tuple(_dump(e) for e in pipeline_list[:k]))

    def _longest(self, files, calibration, pipeline_list):
        with self._lock:
            return self._longest_locked(files, calibration, pipeline_list)

    def _longest_locked(self, files, calibration, pipeline_list):
        for k in range(len(pipeline_list), 0, -1):
            key = self._key(files, calibration, pipeline_list, k)
            if key in self._entries:
                self._entries.move_to_end(key)
                self.hits += 1
                images, mods, _ = self._entries[key]
                return k, images, mods
        self.misses += 1
        return 0, None, None

    def _store(self, key, images, mods):
        size = sum(a.nbytes for a in images)
        if size > self.entry_bytes:
            return
        with self._lock:
            self._entries[key] = (images, mods, size)
            self._entries.move_to_end(key)
            while sum(e[2] for e in self._entries.values()) > self.budget_bytes:
                self._entries.popitem(last=False)

    def panoramas(self, pipeline, pipeline_list, files, calibration):
        """(N, H, W) outputs of `pipeline` (built from `pipeline_list` for `calibration`) for `files`.

        The same as experiment.panoramas(files, pipeline_list, calibration);
        UserError naming the file for an image the pipeline cannot take.
        """
        elements = pipeline.elements
        k, images, mods = self._longest(files, calibration, pipeline_list)
        if images is None:
            model = models.load_calibration(calibration) if calibration else None
            images, mods = [None] * len(files), [model] * len(files)
        # kept[j]: the outputs after element j (j > k) while they stay within entry_bytes
        kept = {j: ([], [], 0) for j in range(k + 1, len(elements) + 1)}
        out = []
        for i, path in enumerate(files):
            img, model = (read_image(path), mods[i]) if images[i] is None else (images[i], mods[i])
            img = np.asarray(img)
            if pipeline.source == "panorama" and model is None:
                model = assumed_panorama_model(img)
            for j in range(k, len(elements)):
                try:
                    img, model = elements[j].apply(img, model)
                except (ValueError, CalibrationError) as e:
                    raise UserError(f"{path}: {e}") from None
                self.applied[elements[j].name] += 1
                if j + 1 in kept:
                    imgs, ms, size = kept[j + 1]
                    if size + img.nbytes > self.entry_bytes:
                        del kept[j + 1]
                    else:
                        imgs.append(img)
                        ms.append(model)
                        kept[j + 1] = (imgs, ms, size + img.nbytes)
            if img.ndim != 2:
                raise UserError(f"{path}: the pipeline gives a {img.ndim}-D image; add Grayscale")
            if out and img.shape != out[0].shape:
                raise UserError(f"{path}: gives a {img.shape} image, {files[0]} a {out[0].shape} one")
            out.append(img)
        for j, (imgs, ms, _) in kept.items():
            self._store(self._key(files, calibration, pipeline_list, j), imgs, ms)
        return np.stack(out)
