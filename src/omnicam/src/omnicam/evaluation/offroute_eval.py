"""Algorithm 1 evaluated offline on memories recorded beside a route (dissertation 4.4, 5.5.2).

Input: a memory on the route and memories taken at the same stations
``offset`` metres beside it (REP 103: offset > 0 is LEFT of the route, so
the correct Tx is negative; offset < 0 right, Tx > 0), as the Urban Canyon
memories (+-0.2, +-0.4, +-0.8 m).  Each beside view is aligned by the VCA
with its route snapshot (the same station, or with ``search`` > 0 the best
of the stations within +-search, as a localizer would pick it) and
:func:`omnicam.off_route.off_route_direction` (the same function the
controller runs) gives Tx.  The figure is the fraction of correct signs
per offset; Tx = 0 (no evidence) counts as wrong.
"""

import json
import os

import numpy as np

from omnicam import vca
from omnicam.errors import UserError
from omnicam.evaluation.experiment import panoramas
from omnicam.evaluation.memories import Memory
from omnicam.off_route import off_route_direction
from omnicam.pipeline import Pipeline, PipelineError

__all__ = ["evaluate_offsets", "run_cli", "plot"]


def evaluate_offsets(route, beside, idf="sad", search=0, **kwargs):
    """Fraction of correct Tx signs per lateral offset.

    Parameters
    ----------
    route : (N, H, W) array
        Processed route snapshots.
    beside : {offset [m]: (N, H, W) array}
        Processed views at the same stations, ``offset`` m to the left (> 0) or right (< 0).
    search : int
        0: align each view with the route snapshot of its station; > 0: with
        the lowest-IDF snapshot within +-search stations.
    kwargs
        Passed to :func:`omnicam.off_route.off_route_direction`.

    Returns
    -------
    {offset: dict(correct=fraction, n=views, tx=list of Tx, mean_abs_tx=...)}
    """
    route = np.asarray(route)
    out = {}
    for offset, views in sorted(beside.items()):
        views = np.asarray(views)
        if views.shape[1:] != route.shape[1:]:
            raise ValueError(f"offset {offset}: views are {views.shape[1:]}, the route's snapshots {route.shape[1:]}")
        if offset == 0:
            raise ValueError("offset 0 has no side to find")
        n = min(len(views), len(route))
        expected = -np.sign(offset)
        txs = []
        for j in range(n):
            lo, hi = max(0, j - search), min(len(route), j + search + 1)
            D, S = vca.localize(views[j], route[lo:hi], idf)
            i = int(np.argmin(D))
            txs.append(off_route_direction(views[j], route[lo + i], int(S[i]), idf=idf, **kwargs).tx)
        txs = np.array(txs)
        out[float(offset)] = dict(correct=float(np.mean(np.sign(txs) == expected)), n=int(n), tx=txs.tolist(),
                                  mean_abs_tx=float(np.mean(np.abs(txs))))
    return out


def plot(results, stem, title=""):
    """Tx per station for each offset (left) and the fraction of correct signs (right), PNG + SVG."""
    from omnicam.evaluation.plots import _plt, save
    plt = _plt()
    fig, (a, b) = plt.subplots(1, 2, figsize=(9, 3.5), gridspec_kw=dict(width_ratios=[2, 1]))
    for off, r in sorted(results.items()):
        a.plot(r["tx"], marker=".", lw=0.8, label=f"{off:+.1f} m")
    a.axhline(0, color="k", lw=0.5)
    a.set_xlabel("station")
    a.set_ylabel("Tx (> 0: right of route)")
    a.legend(fontsize=7, ncol=2)
    offs = sorted(results)
    b.bar([f"{o:+.1f}" for o in offs], [results[o]["correct"] for o in offs], color="tab:blue")
    b.set_ylim(0, 1.05)
    b.set_xlabel("offset [m] (> 0 left)")
    b.set_ylabel("fraction of correct signs")
    fig.suptitle(title or "Algorithm 1: direction of off-route translation")
    return save(fig, stem)


def run_cli(args):
    """``omnicam evaluate offroute``."""
    route = Memory(args.route)
    try:
        pipeline = Pipeline.from_yaml(args.pipeline, "any")   # panoramas() builds it for the calibration
    except PipelineError as e:
        raise UserError(str(e)) from None
    spec = _pipeline_list(args.pipeline)
    calib = args.calib or route.calibration
    idf = args.idf or pipeline.default_idf
    beside = {}
    for item in args.beside:
        off, sep, folder = item.partition("=")
        try:
            offset = float(off)
        except ValueError:
            offset = None
        if not sep or offset is None or offset == 0:
            raise UserError(f"--beside {item!r}: expected OFFSET=FOLDER with a nonzero offset in metres")
        mem = Memory(folder)
        beside[offset] = panoramas(mem.files, spec, args.calib or mem.calibration or calib)
    kw = {}
    if args.half_width is not None:
        kw["half_width_deg"] = args.half_width
    if args.ratio is not None:
        kw["ratio_threshold"] = args.ratio
    try:
        res = evaluate_offsets(panoramas(route.files, spec, calib), beside, idf, args.search, **kw)
    except ValueError as e:
        raise UserError(str(e)) from None
    summary = {f"{o:+.2f}": dict(correct=r["correct"], n=r["n"], mean_abs_tx=r["mean_abs_tx"]) for o, r in res.items()}
    if args.output:
        os.makedirs(os.path.dirname(os.path.abspath(args.output)) or ".", exist_ok=True)
        with open(args.output + ".json", "w") as f:
            json.dump(dict(route=route.source, idf=idf, pipeline=spec,
                           results={f"{o:+.2f}": r for o, r in res.items()}), f, indent=1)
        plot(res, args.output)
    return dict(idf=idf, results=summary)


def _pipeline_list(path):
    import yaml
    with open(path) as f:
        data = yaml.safe_load(f)
    return data["pipeline"] if isinstance(data, dict) and "pipeline" in data else data
