"""``omnicam evaluate calibrate``: the failure threshold tau of a taught memory (dissertation 4.1, 5.2).

Two sources of calibration views:

* **the taught views themselves** (default): every snapshot is localized in
  its own memory with itself (and ``exclude`` snapshots either side) left
  out, so its hypothesis is a neighbour 0.5 m away (correct when within
  ``epsilon`` snapshots) or an aliased place far away (incorrect);
* **a repeat** (``--current``): views of a later drive along the route, with
  ground truth by nearest odometry position (``--ground-truth odometry``),
  GPS, or interpolated between first and last view (``index``).

tau is the r@p1 threshold of these views (precision 1, recall maximal)
times ``margin``.  A repeat under other light gives larger IDF values than
the memory's own neighbours: calibrate on a repeat when there is one, or
raise ``margin`` (and check with ``evaluate run`` / ``report``).

Tau file (YAML, format ``rosstuhl-tau`` 1)::

    format: rosstuhl-tau
    format_version: 1
    memory: /abs/path/of/the/memory/folder
    memory_digest: <sha256 of its content>
    pipeline: [...]          # the pipeline the IDF values come from
    idf: pld
    tau: 31.25               # accept a localization when D <= tau
    epsilon: 2
    margin: 1.0
    source: taught-views     # or repeat:/abs/path
    recall: 0.97             # r@p1 on the calibration views
    cases: {tp: 97, fp: 0, tn: 2, fn: 1}
    created_utc: 2026-12-16T06:30:00Z
    stages:                  # optional: a runtime cascade (omnicam.cascade), best first
      - {name: lbp, pipeline: [...], idf: pld, tau: 31.25}

:func:`omnicam.cascade.load_tau_file` reads it (and checks pipeline and IDF
against what navigation runs).
"""

import os

import numpy as np
import yaml

from omnicam import vca
from omnicam.errors import UserError
from omnicam.evaluation import metrics
from omnicam.evaluation.experiment import _now, panoramas
from omnicam.evaluation.memories import Memory, ground_truth
from omnicam.pipeline import Pipeline, PipelineError

__all__ = ["calibrate_taught", "calibrate_repeat", "calibrate_memory", "write_tau_file", "run_cli",
           "run_cascade_cli", "TAU_FORMAT"]

TAU_FORMAT = "rosstuhl-tau"


def calibrate_taught(D, epsilon=2, exclude=0, same_place=None):
    """r@p1 of a memory against itself, each view's own snapshot (and `exclude` either side) left out.

    Parameters
    ----------
    D : (N, N) IDF matrix of the memory against itself
    epsilon : int
        A hypothesis within `epsilon` snapshots of the view is correct; must exceed `exclude`.
    same_place : (N, N) bool array or None
        Pairs of snapshots of the same place (e.g. close in odometry: a route
        that passes a spot twice); a hypothesis there is correct too, not an
        aliased place.

    Identical snapshots (IDF exactly 0 between two different indexes, e.g. a
    snapshot kept twice while the chair stood) are one snapshot: neither is
    the other's hypothesis.

    Returns
    -------
    metrics.RAtP1
    """
    D = np.array(D, dtype=np.float64)
    n = D.shape[0]
    if D.shape != (n, n) or n < 2:
        raise ValueError(f"D must be square with at least 2 snapshots, got {D.shape}")
    if not epsilon > exclude >= 0:
        raise ValueError(f"need epsilon > exclude >= 0, got epsilon {epsilon}, exclude {exclude}")
    i = np.arange(n)
    D[np.abs(i[:, None] - i[None, :]) <= exclude] = np.inf
    D[D == 0] = np.inf
    if not np.all(np.isfinite(D).any(axis=0)):
        raise ValueError(f"exclude {exclude} (and identical snapshots) leave no snapshot to compare with")
    hyp = np.argmin(D, axis=0)   # view i's hypothesis: the closest other snapshot
    d = D[hyp, i]
    correct = np.abs(hyp - i) <= epsilon
    if same_place is not None:
        same_place = np.asarray(same_place, dtype=bool)
        if same_place.shape != (n, n):
            raise ValueError(f"same_place must be {(n, n)}, got {same_place.shape}")
        correct |= same_place[hyp, i]
    return metrics.r_at_p1(d, correct)


def calibrate_repeat(D, g, epsilon=2):
    """r@p1 of a repeat's views with ground truth g."""
    e = np.abs(metrics.errors(D, g))
    return metrics.r_at_p1(metrics.best_values(D), e <= epsilon)


def _pipeline_list(path):
    try:
        Pipeline.from_yaml(path, "any")     # the calibration, given later, says camera images or panoramas
        with open(path) as f:
            data = yaml.safe_load(f)
    except PipelineError as e:
        raise UserError(str(e)) from None
    return data["pipeline"] if isinstance(data, dict) and "pipeline" in data else data


def _pipeline_file(path, idf=None):
    """(pipeline list, idf) of a pipeline YAML; the IDF from the file, else `idf`, else PLD after LBP / SAD."""
    spec = _pipeline_list(path)
    if idf is None:
        with open(path) as f:
            data = yaml.safe_load(f)
        idf = data.get("idf") if isinstance(data, dict) else None
    if idf is None:
        idf = Pipeline.from_list(spec or [], "any").default_idf
    if idf not in vca.IDFS:
        raise UserError(f"{path}: idf: unknown IDF {idf!r} (one of {', '.join(vca.IDFS)})")
    return spec, idf


def calibrate_memory(memory, spec, idf, calib=None, current=None, ground_truth_kind="odometry", epsilon=2,
                     exclude=0, margin=1.0, threads=0):
    """The content of a tau file (a dict, format ``rosstuhl-tau`` 1) for one memory and pipeline.

    memory, current : Memory (current None: calibrate on the taught views themselves)
    spec : pipeline list; idf : str; calib : calibration path (default: the memory's camera.yaml)

    Raises UserError when no tau reaches precision 1 or the inputs do not fit.
    """
    if not margin > 0:
        raise UserError(f"--margin must be > 0, got {margin}")
    calib = calib or memory.calibration
    m = panoramas(memory.files, spec, calib)
    if current is not None:
        c = panoramas(current.files, spec, current.calibration or calib)
        if c.shape[1:] != m.shape[1:]:
            raise UserError(f"{current.source}: its images are {c.shape[1:]} after the pipeline, "
                            f"the memory's {m.shape[1:]}")
        gt = {"index": {"keys": [[0, 0], [len(current) - 1, len(memory) - 1]]}, "odometry": {"positions": "odometry"},
              "gps": {"positions": "gps"}}[ground_truth_kind or "odometry"]
        g = ground_truth(gt, memory, current, where="--ground-truth")
        D, _ = vca.localize_matrix(m, c, idf, threads=threads)
        r = calibrate_repeat(D, g, epsilon)
        source = "repeat:" + current.source
    else:
        D, _ = vca.localize_matrix(m, m, idf, threads=threads)
        try:
            r = calibrate_taught(D, epsilon, exclude)
        except ValueError as e:
            raise UserError(f"{memory.source}: {e}") from None
        source = "taught-views"
    if not r.possible:
        raise UserError(f"{memory.source}: no tau gives precision 1 on these views (the best incorrect match is below "
                        "every correct one); try another pipeline or a larger --epsilon")
    return dict(format=TAU_FORMAT, format_version=1, memory=memory.source, memory_digest=memory.digest(),
                pipeline=spec, idf=idf, tau=float(r.tau * margin), epsilon=int(epsilon), margin=float(margin),
                source=source, recall=float(r.recall), cases={k: getattr(r, k) for k in metrics.CASES},
                created_utc=_now())


class _PlainDumper(yaml.SafeDumper):
    """No anchors and aliases (stage 0 repeats the top level's pipeline): the file stays readable by hand."""

    def ignore_aliases(self, data):
        return True


def write_tau_file(path, content):
    """Write a tau file atomically (a reader never sees half of one)."""
    tmp = path + ".tmp"
    try:
        with open(tmp, "w") as f:
            yaml.dump(content, f, Dumper=_PlainDumper, sort_keys=False)
        os.replace(tmp, path)
    except OSError as e:
        raise UserError(f"{path}: cannot write the tau file ({e.strerror})") from None
    return path


def run_cli(args):
    """``omnicam evaluate calibrate``; returns what it wrote (path, tau, recall, source)."""
    mem = Memory(args.memory)
    spec, idf = _pipeline_file(args.pipeline, args.idf)
    out = calibrate_memory(mem, spec, idf, args.calib, Memory(args.current) if args.current else None,
                           getattr(args, "ground_truth", None), args.epsilon, args.exclude, args.margin, args.threads)
    path = write_tau_file(args.output or mem.side_file("tau.yaml"), out)
    return dict(output=path, tau=out["tau"], recall=out["recall"], source=out["source"])


def run_cascade_cli(args):
    """``omnicam evaluate cascade``: one tau per stage (best first) into one file with ``stages``."""
    mem = Memory(args.memory)
    current = Memory(args.current) if args.current else None
    stages, files = [], []
    for path in args.stage:
        spec, idf = _pipeline_file(path)
        t = calibrate_memory(mem, spec, idf, args.calib, current, getattr(args, "ground_truth", None),
                             args.epsilon, args.exclude, args.margin, args.threads)
        name = os.path.splitext(os.path.basename(path))[0]
        stages.append(dict(name=name, pipeline=spec, idf=idf, tau=t["tau"], recall=t["recall"], cases=t["cases"]))
        files.append(t)
    out = dict(files[0], stages=stages)   # the top level is stage 0's own tau file
    path = write_tau_file(args.output or mem.side_file("cascade.yaml"), out)
    return dict(output=path, stages=[dict(name=s["name"], tau=s["tau"], recall=s["recall"]) for s in stages])
