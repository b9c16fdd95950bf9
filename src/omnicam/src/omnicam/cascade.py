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
pipeline and IDF navigation runs with; :func:`load_stages` checks and
returns its ``stages`` (``omnicam evaluate cascade`` writes them; without
them the file is a one-stage cascade) and :func:`Cascade.from_tau_file`
builds a cascade from them.  Unknown keys are refused with the file and
the key named.

No clock, no ROS: the caller passes images in and gets a result out.
"""

import dataclasses
import math
import os
from typing import Callable

import numpy as np

from omnicam import vca
from omnicam.errors import OmnicamError
from omnicam.text_files import load_yaml, short

__all__ = ["Stage", "CascadeResult", "Cascade", "load_tau_file", "load_stages", "TauFileError"]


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

    def localize(self, image, window=None, threads=1, indexes=None):
        """Localize one raw image (within snapshot ``window = (lo, hi)``, hi exclusive, if given).

        indexes : sequence of int, optional
            Compare with these snapshots only (e.g. the candidates the
            localizer allows); replaces ``window``.
        """
        if indexes is not None:
            idx = np.asarray(indexes, dtype=np.int64).reshape(-1)
            if idx.size == 0 or idx.min() < 0 or idx.max() >= self.size:
                raise ValueError(f"indexes must be a non-empty subset of 0 .. {self.size - 1}")
        else:
            lo, hi = (0, self.size) if window is None else (int(window[0]), int(window[1]))
            if not 0 <= lo < hi <= self.size:
                raise ValueError(f"window {window} is not inside 0 .. {self.size}")
            idx = np.arange(lo, hi)
        best = None
        values = []
        for k, st in enumerate(self.stages):
            view = np.asarray(st.preprocess(image))
            D, S = vca.localize(view.astype(st.memory.dtype, copy=False), st.memory[idx], st.idf, threads)
            i = int(np.argmin(D))
            values.append(float(D[i]))
            hit = (k, int(idx[i]), float(D[i]), int(S[i]))
            if best is None:
                best = hit
            if D[i] <= st.tau:
                return CascadeResult(True, *hit, stages_run=k + 1, values=tuple(values))
        return CascadeResult(False, *best, stages_run=len(self.stages), values=tuple(values))

    @classmethod
    def from_tau_file(cls, path, raw_memory, model=None):
        """A cascade from a tau file's ``stages`` (or its single pipeline / idf / tau).

        raw_memory : sequence of raw snapshot images (as the camera gave them)
        model : omnicam camera model, needed when a pipeline unwraps
        """
        from omnicam.pipeline import Pipeline, PipelineError
        stages = []
        for k, s in enumerate(load_stages(path)):
            if Pipeline.from_list(s["pipeline"], "any").unwraps and model is None:
                raise TauFileError(f"{path}: stages[{k}].pipeline: the pipeline unwraps; a camera model is needed")
            try:   # no model: the snapshots and views are panoramas
                pipeline = Pipeline.from_list(s["pipeline"], "camera" if model is not None else "panorama")
            except PipelineError as e:
                raise TauFileError(f"{path}: stages[{k}].pipeline: {e}") from None

            def run(img, p=pipeline):
                return p.apply(img, model)[0]
            stages.append(Stage(s["name"], run, s["idf"], s["tau"], np.stack([run(img) for img in raw_memory])))
        return cls(stages)


#: Keys of a tau file and of one of its stages (anything else is refused: a typo must not pass silently).
MAX_TAU_BYTES = 1 << 20     # a tau file is a few lines; more is a mistake
TAU_KEYS = frozenset({"format", "format_version", "memory", "memory_digest", "pipeline", "idf", "tau", "epsilon",
                      "exclude", "margin", "source", "recall", "cases", "created_utc", "stages"})
STAGE_KEYS = frozenset({"name", "pipeline", "idf", "tau", "epsilon", "margin", "source", "recall", "cases"})


def _read(path):
    if not os.path.exists(path):
        raise TauFileError(f"{path}: no such tau file")
    data = load_yaml(path, MAX_TAU_BYTES, TauFileError, "tau file")
    if not isinstance(data, dict) or data.get("format") != "rosstuhl-tau":
        raise TauFileError(f"{path}: not a tau file (format must be 'rosstuhl-tau'; "
                           "write one with `omnicam evaluate calibrate`)")
    if data.get("format_version") != 1:
        raise TauFileError(f"{path}: format_version: {short(data.get('format_version'))} (this omnicam reads 1)")
    _check_keys(path, "", data, TAU_KEYS)
    return data


def _check_keys(path, where, spec, known):
    """Refuse unknown keys and a missing pipeline / idf / tau, naming file, element and key."""
    unknown = sorted(str(k) for k in spec if k not in known)
    if unknown:
        raise TauFileError(f"{path}: {where}{unknown[0]}: unknown key (known: {', '.join(sorted(known))})")
    for key in ("pipeline", "idf", "tau"):
        if key not in spec:
            raise TauFileError(f"{path}: {where}{key}: missing")


def _check_stage(path, where, spec):
    """A stage mapping with a buildable pipeline, a known IDF and a finite tau > 0, or TauFileError."""
    from omnicam.pipeline import Pipeline, PipelineError
    if not isinstance(spec, dict):
        raise TauFileError(f"{path}: {where}: must be a mapping with pipeline, idf and tau")
    _check_keys(path, f"{where}.", spec, STAGE_KEYS)
    try:
        Pipeline.from_list(spec["pipeline"] or [], "any")   # made on camera images or on panoramas
    except (PipelineError, TypeError, ValueError, AttributeError) as e:
        raise TauFileError(f"{path}: {where}.pipeline: {e}") from None
    if spec["idf"] not in vca.IDFS:
        raise TauFileError(f"{path}: {where}.idf: unknown IDF {short(spec['idf'])} (one of {', '.join(vca.IDFS)})")
    tau = spec["tau"]
    if isinstance(tau, bool) or not isinstance(tau, (int, float)) or not math.isfinite(tau) or tau <= 0:
        # tau 0 accepts no view at all: every goal would abort after failure_time
        raise TauFileError(f"{path}: {where}: tau must be a finite number > 0, got {short(tau)}")


def load_stages(path, pipeline=None, idf=None):
    """The cascade stages of a tau file, best first: list of dicts ``name, pipeline, idf, tau``.

    A file without ``stages`` is a one-stage cascade (its pipeline, idf,
    tau).  With ``pipeline`` (list) / ``idf`` given, stage 0 must be that
    pipeline and IDF: at run time stage 0 is the image aligner's own
    result.

    Raises
    ------
    TauFileError
        naming the file and the key (``stages[1].tau``, ...).
    """
    data = _read(path)
    _check_stage(path, "top level", {k: data[k] for k in ("pipeline", "idf", "tau")})
    specs = data.get("stages")
    if specs is None:
        specs = [dict(name="stage0", pipeline=data["pipeline"], idf=data["idf"], tau=data["tau"])]
    if not isinstance(specs, list) or not specs:
        raise TauFileError(f"{path}: stages: must be a non-empty list of stages, best first")
    out = []
    for k, s in enumerate(specs):
        _check_stage(path, f"stages[{k}]", s)
        if not isinstance(s.get("name", ""), str) or len(s.get("name", "")) > 200:
            raise TauFileError(f"{path}: stages[{k}].name: must be a string of at most 200 characters, "
                               f"got {short(s['name'])}")
        out.append(dict(name=str(s.get("name", f"stage{k}")), pipeline=list(s["pipeline"] or []), idf=s["idf"],
                        tau=float(s["tau"])))
    if _canon(out[0]["pipeline"]) != _canon(data["pipeline"]) or out[0]["idf"] != data["idf"]:
        raise TauFileError(f"{path}: stages[0] must be the top-level pipeline and idf (the file's single-stage tau)")
    if pipeline is not None and _canon(pipeline) != _canon(out[0]["pipeline"]):
        raise TauFileError(f"{path}: stages[0].pipeline: calibrated for {out[0]['pipeline']!r}, but navigation "
                           f"runs {pipeline!r}; calibrate again with this pipeline")
    if idf is not None and idf != out[0]["idf"]:
        raise TauFileError(f"{path}: stages[0].idf: calibrated for IDF {out[0]['idf']!r}, but navigation uses {idf!r}")
    return out


def load_tau_file(path, pipeline=None, idf=None):
    """tau (float) of a tau file; with `pipeline` (list) / `idf` given, refuse a file made for others.

    Raises
    ------
    TauFileError
    """
    data = _read(path)
    _check_stage(path, "top level", {k: data[k] for k in ("pipeline", "idf", "tau")})
    tau = data["tau"]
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
