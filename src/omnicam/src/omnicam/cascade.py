"""A runtime Threshold-based VCA Configuration Cascade (TVCC, dissertation 4.2, eq. 4.6 / 4.7) and tau files.

Stages are VCA configurations (representation + IDF + snapshots in that
representation) with a threshold each, best first.  :meth:`Cascade.localize`
asks stage 0; when its best IDF is above its tau it asks stage 1, and so
on (deeper stages only run when needed, 4.2).  The first stage that
accepts gives the hypothesis; when none accepts the localization is a
failure and stage 0's hypothesis is returned with ``accepted=False``.

``omnicam evaluate calibrate`` writes the thresholds into a tau file
(format in :mod:`omnicam.evaluation.calibrate`, docs/evaluation.md);
:func:`load_tau_file` reads one and checks that it was made for the
pipeline and IDF navigation runs with; :func:`Cascade.from_tau_file`
builds a cascade from its ``stages`` (or its single pipeline / tau).

No clock, no ROS: the caller passes images in and gets a result out.
"""

import dataclasses
import math
import os
from typing import Callable

import numpy as np
import yaml

from omnicam import vca
from omnicam.errors import OmnicamError

__all__ = ["Stage", "CascadeResult", "Cascade", "load_tau_file", "TauFileError"]


class TauFileError(OmnicamError, ValueError):
    """A tau file that is missing, malformed or made for another pipeline; names file and field."""


@dataclasses.dataclass
class Stage:
    """One cascade stage.

    preprocess : callable (raw image) -> (H, W) array
        The stage's representation r (e.g. an omnicam pipeline with its model).
    memory : (N, H, W) array
        The snapshots in that representation.
    """

    name: str
    preprocess: Callable
    idf: str
    tau: float
    memory: np.ndarray

    def __post_init__(self):
        if self.idf not in vca.IDFS:
            raise ValueError(f"stage {self.name!r}: unknown IDF {self.idf!r}")
        if not (isinstance(self.tau, (int, float)) and not math.isnan(self.tau)):
            raise ValueError(f"stage {self.name!r}: tau must be a number, got {self.tau!r}")
        self.memory = np.asarray(self.memory)
        if self.memory.ndim != 3 or self.memory.shape[0] == 0:
            raise ValueError(f"stage {self.name!r}: memory must be a non-empty (N, H, W) array")


@dataclasses.dataclass(frozen=True)
class CascadeResult:
    accepted: bool        # some stage's best IDF was <= its tau
    stage: int            # the stage whose hypothesis this is (0 when none accepted)
    index: int            # snapshot index in the memory
    idf: float            # that stage's best IDF
    shift: int            # that stage's best shift (omnicam.vca convention)
    stages_run: int       # how many stages were evaluated
    values: tuple         # best IDF of each evaluated stage


class Cascade:
    """Stages best first (see the module docstring); all stages' memories must have the same length."""

    def __init__(self, stages):
        self.stages = list(stages)
        if not self.stages:
            raise ValueError("a cascade needs at least one stage")
        n = {len(s.memory) for s in self.stages}
        if len(n) != 1:
            raise ValueError(f"the stages' memories differ in length: {sorted(n)}")
        self.size = n.pop()

    def localize(self, image, window=None, threads=1):
        """Localize one raw image (within snapshot ``window = (lo, hi)``, hi exclusive, if given)."""
        lo, hi = (0, self.size) if window is None else (int(window[0]), int(window[1]))
        if not 0 <= lo < hi <= self.size:
            raise ValueError(f"window {window} is not inside 0 .. {self.size}")
        first = None
        values = []
        for k, st in enumerate(self.stages):
            view = np.asarray(st.preprocess(image))
            D, S = vca.localize(view.astype(st.memory.dtype, copy=False), st.memory[lo:hi], st.idf, threads)
            i = int(np.argmin(D))
            values.append(float(D[i]))
            hit = (k, lo + i, float(D[i]), int(S[i]))
            if first is None:
                first = hit
            if D[i] <= st.tau:
                return CascadeResult(True, *hit, stages_run=k + 1, values=tuple(values))
        return CascadeResult(False, *first, stages_run=len(self.stages), values=tuple(values))

    @classmethod
    def from_tau_file(cls, path, raw_memory, model=None):
        """A cascade from a tau file's ``stages`` (or its single pipeline / idf / tau).

        raw_memory : sequence of raw snapshot images (as the camera gave them)
        model : omnicam camera model, needed when a pipeline unwraps
        """
        from omnicam.pipeline import Pipeline, PipelineError
        data = _read(path)
        specs = data.get("stages") or [dict(name="stage0", pipeline=data["pipeline"], idf=data["idf"], tau=data["tau"])]
        stages = []
        for k, s in enumerate(specs):
            where = f"{path}: stages[{k}]"
            for key in ("pipeline", "idf", "tau"):
                if key not in s:
                    raise TauFileError(f"{where}: missing {key!r}")
            try:
                pipeline = Pipeline.from_list(s["pipeline"])
            except PipelineError as e:
                raise TauFileError(f"{where}: {e}") from None
            if pipeline.unwraps and model is None:
                raise TauFileError(f"{where}: the pipeline unwraps; a camera model is needed")

            def run(img, p=pipeline):
                return p.apply(img, model)[0]
            stages.append(Stage(str(s.get("name", f"stage{k}")), run, s["idf"], float(s["tau"]),
                                np.stack([run(img) for img in raw_memory])))
        return cls(stages)


def _read(path):
    if not os.path.isfile(path):
        raise TauFileError(f"{path}: no such tau file")
    try:
        with open(path) as f:
            data = yaml.safe_load(f)
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as e:
        raise TauFileError(f"{path}: not valid YAML ({str(e).splitlines()[0]})") from None
    if not isinstance(data, dict) or data.get("format") != "rosstuhl-tau":
        raise TauFileError(f"{path}: not a tau file (format must be 'rosstuhl-tau'; "
                           "write one with `omnicam evaluate calibrate`)")
    if data.get("format_version") != 1:
        raise TauFileError(f"{path}: tau file version {data.get('format_version')!r} (this omnicam reads 1)")
    for key in ("pipeline", "idf", "tau"):
        if key not in data:
            raise TauFileError(f"{path}: missing field {key!r}")
    return data


def load_tau_file(path, pipeline=None, idf=None):
    """tau (float) of a tau file; with `pipeline` (list) / `idf` given, refuse a file made for others.

    Raises
    ------
    TauFileError
    """
    data = _read(path)
    tau = data["tau"]
    if isinstance(tau, bool) or not isinstance(tau, (int, float)) or not math.isfinite(tau) or tau < 0:
        raise TauFileError(f"{path}: tau must be a finite number >= 0, got {tau!r}")
    if pipeline is not None and _canon(pipeline) != _canon(data["pipeline"]):
        raise TauFileError(f"{path}: calibrated for pipeline {data['pipeline']!r}, but navigation runs {pipeline!r}; "
                           "calibrate again with this pipeline")
    if idf is not None and idf != data["idf"]:
        raise TauFileError(f"{path}: calibrated for IDF {data['idf']!r}, but navigation uses {idf!r}")
    return float(tau)


def _canon(pipeline):
    """Pipelines compare equal when their elements and parameters do ("None" = None = {})."""
    out = []
    for item in pipeline or []:
        if isinstance(item, str):
            item = {item: None}
        (name, params), = item.items()
        params = {} if params in (None, "None") else {k: float(v) if isinstance(v, (int, float)) and not
                                                      isinstance(v, bool) else v for k, v in params.items()}
        out.append((name, sorted(params.items())))
    return out
