"""Reading a finished experiment (``omnicam evaluate run``'s HDF5 file) back, pipelines and panoramas included."""

import os

import numpy as np
import yaml

from omnicam.errors import UserError
from omnicam.evaluation.experiment import FORMAT, FORMAT_VERSION, panoramas, pipeline_for
from omnicam.evaluation.memories import Memory
from omnicam.pipeline import Pipeline

__all__ = ["Result", "open_result"]


class Result:
    """A complete result file, read into memory (D and S of every cell are loaded lazily).

    Raises :class:`omnicam.errors.UserError` for a missing, truncated, foreign
    or unfinished file.
    """

    def __init__(self, path):
        import h5py
        self.path = os.path.abspath(path)
        if not os.path.isfile(path):
            raise UserError(f"{path}: no such result file")
        try:
            self._f = h5py.File(path, "r")
        except OSError as e:
            raise UserError(f"{path}: not a readable HDF5 file, truncated or corrupt? ({e})") from None
        a = self._f.attrs
        if a.get("format") != FORMAT:
            raise UserError(f"{path}: not an omnicam evaluation result (format {a.get('format')!r})")
        if int(a.get("format_version", -1)) != FORMAT_VERSION:
            raise UserError(f"{path}: result format version {a.get('format_version')} "
                            f"(this omnicam reads {FORMAT_VERSION})")
        if not a.get("complete", False):
            raise UserError(f"{path}: the result is not complete (the run was interrupted?); run it again")
        self.name = str(a["name"])
        self.attrs = {k: a[k] for k in a}
        self.configurations = [str(c) for c in a["configuration_order"]]
        self.pairs = [str(p) for p in a["pair_order"]]
        self.epsilons = [int(e) for e in a["epsilons"]]
        self.tvcc_epsilon = int(a["tvcc_epsilon"])
        self.tvcc_stages = int(a["tvcc_stages"])
        try:
            for c in self.configurations:
                for p in self.pairs:
                    self._f[f"cells/{c}/{p}/D"]
        except KeyError as e:
            raise UserError(f"{path}: missing cell ({e}); the file is damaged") from None

    @property
    def description(self):
        """Where the numbers come from, for the report's first line."""
        return (f"Result {self.path}, omnicam {self.attrs.get('omnicam_version')}, "
                f"created {self.attrs.get('created_utc')}")

    def close(self):
        self._f.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def D(self, config, pair):
        return self._f[f"cells/{config}/{pair}/D"][()]

    def S(self, config, pair):
        return self._f[f"cells/{config}/{pair}/S"][()].astype(np.int64)

    def g(self, pair):
        return self._f[f"pairs/{pair}/g"][()]

    def cell_attrs(self, config, pair):
        return dict(self._f[f"cells/{config}/{pair}"].attrs)

    def pair_attrs(self, pair):
        return dict(self._f[f"pairs/{pair}"].attrs)

    def idf(self, config):
        return str(self._f[f"configurations/{config}"].attrs["idf"])

    def pipeline_list(self, config, current=False):
        a = self._f[f"configurations/{config}"].attrs
        text = a["current_pipeline"] if current and a["current_pipeline"] else a["pipeline"]
        return yaml.safe_load(text)

    def pipeline(self, config, current=False, pair=None):
        """The configuration's :class:`omnicam.pipeline.Pipeline`, rebuilt from the file.

        With `pair` it is built for that pair's images (camera images with a
        calibration, else panoramas); without, for whichever input it suits
        (``source="any"``).
        """
        if pair is None:
            return Pipeline.from_list(self.pipeline_list(config, current), "any")
        calib = self.pair_attrs(pair)["current_calibration" if current else "calibration"] or None
        return pipeline_for(self.pipeline_list(config, current), calib, f"{self.path}: {config}/{pair}")

    def panoramas(self, config, pair, which="memory", indices=None):
        """Regenerate the images the VCA compared: (N, H, W) of the memory (or ``which="current"``).

        The folder must still hold the same content (its sha256 is checked).
        """
        if which not in ("memory", "current"):
            raise ValueError(f"which must be 'memory' or 'current', got {which!r}")
        a = self.pair_attrs(pair)
        mem = Memory(a[which])
        if mem.digest() != a[f"{which}_digest"]:
            raise UserError(f"{a[which]}: the folder changed since the experiment ran (content digest differs)")
        files = mem.files if indices is None else [mem.files[i] for i in indices]
        calib = a["calibration" if which == "memory" else "current_calibration"] or None
        return panoramas(files, self.pipeline_list(config, current=which == "current"), calib)


def open_result(path):
    return Result(path)
