"""The experiments of dissertation 5.7 as commands (``omnicam evaluate experiment KIND``; docs/evaluation.md).

Each experiment builds an ordinary experiment file (``OUT/<stem>.yaml``) out
of the configurations of the 5.6 grid (:mod:`omnicam.evaluation.grid`, or a
configuration file, optionally narrowed by name patterns) and the memory
pairs (:mod:`omnicam.evaluation.chapter5_inputs`), runs it with
:func:`omnicam.evaluation.experiment.run` (the one sweep: resumable, stage
cache, progress bar, HDF5 ``OUT/<stem>.h5``) and writes

* ``OUT/table.csv``: one row per (configuration, pair): family, resolution,
  variant, |e| <= k for k = 0 .. 5, r@p1 per epsilon, AP, R@K
  (``OUT/tvcc.csv`` for the cascades);
* ``OUT/report.html`` (and ``report.md``): the family summary table and the
  dissertation-style figures in ``OUT/figures/`` (PNG + SVG).

The experiments:

``representations`` (5.7.1)
    every configuration on every pair; whiskers grouped by family per
    resolution (Figs. 5.7, 5.11 - 5.15), r@p1 against epsilon, the
    resolution curves and the LBP parameterizations (Figs. 5.8 - 5.10).
``vfov`` (5.7.2)
    the same with and without ``ReducedVerticalFOV`` (default -17 .. 28 deg
    elevation, the 45 deg of the real memories) before ``Unwrap``
    (Figs. 5.16 - 5.19); needs camera images with a calibration.
``pchl`` (5.7.3)
    the best ``top`` LBP configurations per resolution (by r@p1 at
    ``select_epsilon``, mean over the pairs) and PCHL(n, s) over each.
``tvcc`` (5.7.4)
    the cascade of the best 1 .. ``stages`` configurations per pair and
    epsilon (taus from the same pair, as 5.3 simulates it).
``cameras`` (5.7.5)
    every configuration unwrapped with the calibrated model and with its
    naive (equidistant) approximation (:func:`omnicam.evaluation.transfer.naive_approximation`).

``pchl`` and ``tvcc`` take ``from_result``: a complete result of
``representations`` on the same memories, whose cells are used instead of
computing them again.
"""

import csv
import dataclasses
import fnmatch
import os

import numpy as np
import yaml

from omnicam import models
from omnicam.errors import UserError
from omnicam.evaluation import analysis, experiment, grid, tvcc
from omnicam.evaluation.families import describe
from omnicam.evaluation.memories import Memory
from omnicam.evaluation.results import Result

__all__ = ["KINDS", "Options", "run", "select_configurations", "for_input", "top_configurations", "table_rows",
           "tvcc_rows", "TABLE_COLUMNS"]

KINDS = ("representations", "vfov", "pchl", "tvcc", "cameras")
K_TABLE = 5


@dataclasses.dataclass
class Options:
    """What an experiment runs over (defaults: the dissertation's)."""

    resolutions: tuple = (5.0, 2.5)       # deg/px of the grid
    match: tuple = ()                     # fnmatch patterns of configuration names to keep (none: all)
    configurations: object = None         # a YAML list of configurations instead of the grid
    epsilons: tuple = (0, 1, 2, 3, 4, 5)
    threads: object = None
    progress: bool = True
    vfov: tuple = (-17.0, 28.0)           # vfov: the reduced elevations [deg]
    top: int = 3                          # pchl: LBP configurations per resolution
    pchl_n: tuple = (1,)
    pchl_s: tuple = (1, 3, 5)
    select_epsilon: int = 1               # pchl: the epsilon of the selection
    stages: int = 5                       # tvcc: the most stages
    from_result: object = None            # pchl / tvcc: a representations result to reuse

    def check(self):
        if not self.resolutions or any(not 0 < r <= 90 for r in self.resolutions):
            raise UserError(f"--resolution must be in (0, 90] deg/px, got {list(self.resolutions)}")
        if not self.epsilons or any(e < 0 for e in self.epsilons):
            raise UserError(f"--epsilon must be integers >= 0, got {list(self.epsilons)}")
        if not self.vfov[0] < self.vfov[1]:
            raise UserError(f"--vfov: the lower elevation must be below the upper, got {list(self.vfov)}")
        if self.select_epsilon not in self.epsilons:
            raise UserError(f"--select-epsilon {self.select_epsilon} is not one of the epsilons {list(self.epsilons)}")
        if self.top < 1 or self.stages < 1 or not self.pchl_n or not self.pchl_s:
            raise UserError("--top, --stages, --pchl-n and --pchl-s must be at least 1")


# --- configurations and experiment files ------------------------------------------------------------------------

def select_configurations(opts, families=None):
    """The grid (or `opts.configurations`' list) narrowed to the name patterns and `families`."""
    if opts.configurations:
        data = experiment._load_yaml(opts.configurations, "configurations")
        if isinstance(data, dict) and set(data) == {"configurations"}:
            data = data["configurations"]
        if not isinstance(data, list) or not all(isinstance(c, dict) and "pipeline" in c for c in data):
            raise UserError(f"{opts.configurations}: expected a list of configurations with name and pipeline "
                            "(as `omnicam evaluate grid` writes)")
        configs = [dict(c, name=str(c.get("name", f"c{i}"))) for i, c in enumerate(data)]
    else:
        configs = grid.grid(tuple(opts.resolutions))
    if opts.match:
        configs = [c for c in configs if any(fnmatch.fnmatchcase(c["name"], m) for m in opts.match)]
    if families is not None:
        configs = [c for c in configs if describe(c["pipeline"]).family in families]
    if not configs:
        where = opts.configurations or "the 5.6 grid"
        raise UserError(f"{where}: no configuration matches {' '.join(opts.match) or 'the experiment'}"
                        + (f" (families {', '.join(families)})" if families else ""))
    return configs


def _element_name(entry):
    return entry if isinstance(entry, str) else next(iter(entry))


def for_input(configs, pairs):
    """`configs` as they apply to the pairs' images: camera images keep them, panoramas lose ``Unwrap``.

    A memory without camera.yaml holds panoramas (an imported panorama
    dataset); the grid's pipelines then start after the unwrapping.
    """
    calibrated = {bool(Memory(p.memory).calibration) for p in pairs}
    if len(calibrated) > 1:
        raise UserError(f"{pairs[0].memory}: some memories have a camera.yaml and some do not; run camera images "
                        "and panoramas as separate experiments")
    if calibrated == {True}:
        return configs
    return [dict(c, pipeline=[e for e in c["pipeline"] if _element_name(e) != "Unwrap"]) for c in configs]


def _write_yaml(path, data):
    text = yaml.safe_dump(data, sort_keys=False, default_flow_style=None, width=200)
    if os.path.isfile(path):
        with open(path) as f:
            if f.read() == text:      # unchanged: keep the file (and the result's provenance) as it is
                return path
    with open(path + ".tmp", "w") as f:
        f.write(text)
    os.replace(path + ".tmp", path)
    return path


def _run(out, stem, name, configs, pairs, opts):
    """Write OUT/stem.yaml and compute OUT/stem.h5 (resumable); returns the result's path."""
    spec = dict(name=name, configurations=configs, pairs=pairs, epsilons=list(opts.epsilons),
                tvcc={"epsilon": int(opts.epsilons[0]), "stages": int(opts.stages)})
    path = _write_yaml(os.path.join(out, stem + ".yaml"), spec)
    experiment.run(path, os.path.join(out, stem + ".h5"), threads=opts.threads, progress=opts.progress)
    return os.path.join(out, stem + ".h5")


def _check_from(result_path, pairs):
    """A complete result holding every input pair (same folders' content); returns the open Result."""
    res = Result(result_path)
    for p in pairs:
        if p.name not in res.pairs:
            res.close()
            raise UserError(f"{result_path}: has no pair {p.name!r} (it holds {', '.join(res.pairs)}); "
                            "give the representations result of the same memories")
        a = res.pair_attrs(p.name)
        for which, folder in (("memory", p.memory), ("current", p.current)):
            if a[f"{which}_digest"] != Memory(folder).digest():
                res.close()
                raise UserError(f"{result_path}: pair {p.name!r} was computed on other {which} views than "
                                f"{folder}")
    return res


# --- tables ------------------------------------------------------------------------------------------------------

TABLE_COLUMNS = (["experiment", "pair", "variant", "configuration", "family", "parameters", "resolution", "idf",
                  "height", "width"] + [f"e_le_{k}" for k in range(K_TABLE + 1)])


def table_rows(res, pair_names=None, variant_of=None, configurations=None):
    """One dict per (configuration, pair) of an open Result (see omnicam.evaluation.chapter5_plots).

    `variant_of(config, pair)` -> (pair shown, variant); default (pair, "").
    """
    rows = []
    for p in pair_names or res.pairs:
        g = res.g(p)
        for c in configurations or res.configurations:
            d = describe(res.pipeline_list(c))
            a = res.cell_attrs(c, p)
            s = analysis.summarize_cell(res.D(c, p), g, res.epsilons, res.idf(c), c, p,
                                        image_shape=a.get("image_shape", ()))
            shown, variant = variant_of(c, p) if variant_of else (p, "")
            rows.append(dict(pair=shown, configuration=c, family=d.family, parameters=d.parameters,
                             resolution=d.resolution, variant=variant, idf=s.idf, lbp=d.lbp, pchl=d.pchl,
                             shape=s.image_shape, e_le=[float(v) for v in s.error_curve],
                             r_at_p1={e: float(s.r_at_p1[e].recall) for e in res.epsilons},
                             possible={e: bool(s.r_at_p1[e].possible) for e in res.epsilons},
                             ap=float(s.auc[res.epsilons[0]]), recall_at_k=dict(s.recall_at_k)))
    return rows


def write_table(rows, path, kind, epsilons):
    header = TABLE_COLUMNS + [f"r_at_p1_e{e}" for e in epsilons] + [f"ap_e{epsilons[0]}"] + [
        f"recall_at_{k}" for k in analysis.RECALL_K]
    with open(path + ".tmp", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        for r in rows:
            shape = list(r["shape"]) + ["", ""]
            w.writerow([kind, r["pair"], r["variant"], r["configuration"], r["family"], r["parameters"],
                        "" if r["resolution"] is None else f"{r['resolution']:g}", r["idf"], shape[0], shape[1]]
                       + [f"{v:.6g}" for v in r["e_le"][:K_TABLE + 1]]
                       + [f"{r['r_at_p1'][e]:.6g}" for e in epsilons] + [f"{r['ap']:.6g}"]
                       + [f"{r['recall_at_k'][k]:.6g}" for k in analysis.RECALL_K])
    os.replace(path + ".tmp", path)
    return path


def tvcc_rows(res, pair_names, epsilons, max_stages, configurations=None):
    """The cascade of the best 1 .. max_stages configurations per pair and epsilon (omnicam.evaluation.tvcc)."""
    rows = []
    configs = configurations or res.configurations
    for p in pair_names:
        g = res.g(p)
        mats = {c: res.D(c, p) for c in configs}
        for e in epsilons:
            # the best max_stages once; the shorter cascades are their prefixes (what select_stages would pick)
            order = tvcc.simulate(mats, g, e, min(max_stages, len(mats))).stages
            for n in range(1, len(order) + 1):
                t = tvcc.simulate({c: mats[c] for c in order[:n]}, g, e, n, stages=order[:n])
                rows.append(dict(pair=p, epsilon=int(e), stages=n, names=list(t.stages),
                                 taus=[float(v) for v in t.taus], best_single=float(max(t.stage_recalls)),
                                 cascade=float(t.recall), gain=float(t.gain), precision=float(t.precision)))
    return rows


# --- the experiments ---------------------------------------------------------------------------------------------

def _pair_yaml(pairs, **extra):
    return [p.as_yaml(**extra) for p in pairs]


def _needs_calibration(pairs, kind):
    for p in pairs:
        if not Memory(p.memory).calibration:
            raise UserError(f"{p.memory}: no camera.yaml: the {kind} experiment needs camera images with a "
                            "calibration (panoramas cannot be unwrapped again)")


def _representations(pairs, out, opts):
    path = _run(out, "representations", "5.7.1-representations", for_input(select_configurations(opts), pairs),
                _pair_yaml(pairs), opts)
    with Result(path) as res:
        return dict(result=path, rows=table_rows(res))


def _vfov(pairs, out, opts):
    _needs_calibration(pairs, "vfov")
    lo, hi = opts.vfov
    configs = []
    for c in select_configurations(opts):
        pl = list(c["pipeline"])
        at = next((i for i, e in enumerate(pl) if _element_name(e) == "Unwrap"), None)
        if at is None:
            raise UserError(f"configuration {c['name']}: does not unwrap; the vfov experiment reduces the VFOV "
                            "before Unwrap")
        configs.append(c)
        configs.append(dict(c, name=f"{c['name']}-vfov", pipeline=pl[:at] + [
            {"ReducedVerticalFOV": {"min_fov": float(lo), "max_fov": float(hi)}}] + pl[at:]))
    path = _run(out, "vfov", "5.7.2-reduced-vfov", configs, _pair_yaml(pairs), opts)
    label = f"VFOV {lo:g}..{hi:g} deg"

    def variant_of(c, p):
        return p, label if c.endswith("-vfov") else "full VFOV"
    with Result(path) as res:
        return dict(result=path, rows=table_rows(res, variant_of=variant_of))


def _lbp_rows(pairs, out, opts):
    """The LBP configurations' rows: from `opts.from_result` or computed into OUT/lbp.h5."""
    if opts.from_result:
        with _check_from(opts.from_result, pairs) as res:
            lbp = [c for c in res.configurations if describe(res.pipeline_list(c)).family == "LBP"
                   and (not opts.match or any(fnmatch.fnmatchcase(c, m) for m in opts.match))]
            if not lbp:
                raise UserError(f"{opts.from_result}: holds no LBP configuration to build PCHL from")
            return table_rows(res, [p.name for p in pairs], configurations=lbp), {c: res.pipeline_list(c) for c in lbp}
    configs = for_input(select_configurations(opts, families=("LBP",)), pairs)
    path = _run(out, "lbp", "5.7.3-lbp", configs, _pair_yaml(pairs), opts)
    with Result(path) as res:
        return table_rows(res), {c["name"]: c["pipeline"] for c in configs}


def top_configurations(rows, epsilon, n):
    """The `n` best configurations per resolution by mean r@p1 at `epsilon` over the pairs (then |e| = 0, name)."""
    score = {}
    for r in rows:
        s = score.setdefault(r["configuration"], [r["resolution"], [], []])
        s[1].append(r["r_at_p1"][epsilon])
        s[2].append(r["e_le"][0])
    chosen = []
    for res in sorted({v[0] for v in score.values()}, key=lambda v: (v is None, -(v or 0))):
        names = [c for c, v in score.items() if v[0] == res]
        names.sort(key=lambda c: (-np.mean(score[c][1]), -np.mean(score[c][2]), c))
        chosen += names[:n]
    return chosen


def _pchl(pairs, out, opts):
    lbp_rows, pipelines = _lbp_rows(pairs, out, opts)
    chosen = top_configurations(lbp_rows, opts.select_epsilon, opts.top)
    configs = [dict(name=c, pipeline=pipelines[c], idf="pld") for c in chosen]
    for c in chosen:
        for n in opts.pchl_n:
            for s in opts.pchl_s:
                configs.append(dict(name=f"PCHL-n{n}-s{s}-{c}", idf="sad",
                                    pipeline=list(pipelines[c]) + [{"PCHL": {"n": n, "s": s}}]))
    path = _run(out, "pchl", "5.7.3-pchl", configs, _pair_yaml(pairs), opts)
    with Result(path) as res:
        return dict(result=path, rows=table_rows(res), selected=chosen, lbp_rows=lbp_rows)


def _tvcc(pairs, out, opts):
    if opts.from_result:
        path = os.path.abspath(opts.from_result)
        res = _check_from(path, pairs)
    else:
        path = _run(out, "representations", "5.7.1-representations", for_input(select_configurations(opts), pairs),
                    _pair_yaml(pairs), opts)
        res = Result(path)
    with res:
        names = [p.name for p in pairs]
        return dict(result=path, rows=table_rows(res, names),
                    tvcc=tvcc_rows(res, names, opts.epsilons, opts.stages))


def _naive_calibration(out, calibration):
    """OUT/naive/<digest>.yaml: the naive approximation of `calibration` (error if it is naive already)."""
    from omnicam.evaluation.transfer import naive_approximation
    model = models.load_calibration(calibration)
    if isinstance(model, models.NaiveModel):
        raise UserError(f"{calibration}: already the naive model; 5.7.5 compares a calibrated (Scaramuzza) model "
                        "with its naive approximation (render with rosstuhl_sim's config/sim_scaramuzza.yaml)")
    os.makedirs(os.path.join(out, "naive"), exist_ok=True)
    path = os.path.join(out, "naive", experiment._file_digest(calibration)[:16] + ".yaml")
    _write_yaml(path, naive_approximation(model).to_dict())
    return path


def _cameras(pairs, out, opts):
    _needs_calibration(pairs, "cameras")
    specs = []
    for p in pairs:
        mc = Memory(p.memory).calibration
        cc = Memory(p.current).calibration or mc
        specs.append(p.as_yaml())
        specs.append(p.as_yaml(name=f"{p.name}-naive", calibration=_naive_calibration(out, mc),
                               current_calibration=_naive_calibration(out, cc)))
    path = _run(out, "cameras", "5.7.5-cameras", select_configurations(opts), specs, opts)

    def variant_of(c, p):
        return (p[:-len("-naive")], "naive model") if p.endswith("-naive") else (p, "calibrated model")
    with Result(path) as res:
        return dict(result=path, rows=table_rows(res, variant_of=variant_of))


_RUNNERS = {"representations": _representations, "vfov": _vfov, "pchl": _pchl, "tvcc": _tvcc, "cameras": _cameras}


def run(kind, pairs, out, opts=None):
    """Run experiment `kind` on `pairs` (chapter5_inputs.PairInput) into folder `out`; write table and report.

    Returns dict(result=HDF5 path, table=CSV path, report=HTML path, markdown=MD path).
    """
    from omnicam.evaluation import chapter5_report
    opts = opts or Options()
    opts.check()
    if kind not in KINDS:
        raise UserError(f"unknown experiment {kind!r} (one of {', '.join(KINDS)})")
    out = os.path.abspath(out)
    if os.path.exists(out) and not os.path.isdir(out):
        raise UserError(f"{out}: exists and is not a folder")
    os.makedirs(out, exist_ok=True)
    r = _RUNNERS[kind](pairs, out, opts)
    r["table"] = write_table(r["rows"], os.path.join(out, "table.csv"), kind, list(opts.epsilons))
    if "tvcc" in r:
        r["tvcc_table"] = write_tvcc_table(r["tvcc"], os.path.join(out, "tvcc.csv"))
    r["markdown"], r["report"] = chapter5_report.write(kind, r, pairs, out, opts)
    return {k: r[k] for k in ("result", "table", "report", "markdown") + (("tvcc_table",) if "tvcc" in r else ())}


def write_tvcc_table(rows, path):
    with open(path + ".tmp", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["pair", "epsilon", "stages", "best_single", "cascade", "gain", "precision", "stage_names",
                    "taus"])
        for r in rows:
            w.writerow([r["pair"], r["epsilon"], r["stages"], f"{r['best_single']:.6g}", f"{r['cascade']:.6g}",
                        f"{r['gain']:.6g}", f"{r['precision']:.6g}", " ".join(r["names"]),
                        " ".join(f"{t:.6g}" for t in r["taus"])])
    os.replace(path + ".tmp", path)
    return path
