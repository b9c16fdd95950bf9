"""The one HTML (and Markdown) report of a 5.7 experiment: what ran, the tables, the dissertation-style figures."""

import os

import numpy as np

from omnicam.evaluation import chapter5_plots as c5p
from omnicam.evaluation import plots
from omnicam.evaluation.families import FAMILY_LABELS
from omnicam.evaluation.memories import Memory
from omnicam.evaluation.report import _Doc, _fmt

__all__ = ["write", "summary_rows"]

SECTIONS = {"representations": "5.7.1", "vfov": "5.7.2", "pchl": "5.7.3", "tvcc": "5.7.4", "cameras": "5.7.5"}

_TITLES = {"representations": "panoramas of textons compared to intensity representations",
           "vfov": "robustness to off-route translation with a reduced vertical field of view",
           "pchl": "performance of the PCHL", "tvcc": "performance of the TVCC",
           "cameras": "the need for a precise intrinsic model"}
_WHAT = {
    "representations": "Every configuration on every pair.  Whiskers: per representation family, the "
                       "distribution over its configurations (box Q1..Q3, whiskers 1.5 IQR, circles outliers).",
    "vfov": "Every configuration twice: with the camera's whole VFOV and with ReducedVerticalFOV before Unwrap.",
    "pchl": "The best LBP configurations per resolution (mean r@p1 over the pairs at the selection epsilon) and "
            "PCHL(n, s) histograms over each, compared with SAD.",
    "tvcc": "Cascades of the best 1 .. N configurations of each pair (best first, each with its own r@p1 tau on "
            "that pair, as 5.3 simulates it: an in-sample upper bound).",
    "cameras": "Every configuration with the calibrated model and with its naive (equidistant) approximation "
               "(same centre, valid radius and angle at the valid radius) for unwrapping, all else equal.",
}


def _res(v):
    return "native" if v is None else f"{v:g}"


def summary_rows(rows, epsilons):
    """Per (pair, variant, resolution, family): number of configurations, medians, Q3 and the best one."""
    keys = list(dict.fromkeys((r["pair"], r["variant"], r["resolution"], r["family"]) for r in rows))
    out = []
    for key in keys:
        sel = [r for r in rows if (r["pair"], r["variant"], r["resolution"], r["family"]) == key]
        last = epsilons[-1]
        best = max(sel, key=lambda r: (tuple(r["r_at_p1"][e] for e in epsilons), r["e_le"][0]))
        out.append(dict(pair=key[0], variant=key[1], resolution=key[2], family=key[3], n=len(sel),
                        e0=float(np.median([r["e_le"][0] for r in sel])),
                        e1=float(np.median([r["e_le"][1] for r in sel])),
                        r_at_p1={e: float(np.median([r["r_at_p1"][e] for r in sel])) for e in epsilons},
                        q3_last=float(np.percentile([r["r_at_p1"][last] for r in sel], 75)),
                        best=best["configuration"]))
    return out


def _pairs_table(doc, pairs):
    rows = []
    for p in pairs:
        m, c = Memory(p.memory), Memory(p.current)
        rows.append([p.name, p.memory, p.current, len(m), len(c), "-" if p.offset is None else f"{p.offset:+g}",
                     os.path.basename(m.calibration) if m.calibration else "none (panoramas)"])
    doc.table(["pair", "memory", "current", "|M|", "|C|", "offset [m]", "calibration"], rows)


def _summary_table(doc, rows, epsilons):
    s = summary_rows(rows, epsilons)
    variants = any(r["variant"] for r in s)
    doc.table(["pair"] + (["variant"] if variants else []) + ["deg/px", "family", "n", "|e|=0 med", "|e|<=1 med"]
              + [f"r@p1 e={e} med" for e in epsilons] + [f"r@p1 e={epsilons[-1]} Q3", "best configuration"],
              [[r["pair"]] + ([r["variant"]] if variants else []) + [_res(r["resolution"]),
               FAMILY_LABELS.get(r["family"], r["family"]), r["n"], r["e0"], r["e1"]]
               + [r["r_at_p1"][e] for e in epsilons] + [r["q3_last"], r["best"]] for r in s])


def _cells_table(doc, rows, epsilons, limit=120):
    """Every cell when there are few, else the 10 best per pair and variant."""
    shown = rows
    if len(rows) > limit:
        shown = []
        for key in dict.fromkeys((r["pair"], r["variant"]) for r in rows):
            sel = [r for r in rows if (r["pair"], r["variant"]) == key]
            shown += sorted(sel, key=lambda r: tuple(-r["r_at_p1"][e] for e in epsilons) + (-r["e_le"][0],))[:10]
        doc.para(f"The 10 best configurations per pair (by r@p1 at epsilon {', '.join(map(str, epsilons))}); every "
                 f"one of the {len(rows)} cells is in table.csv.")
    variants = any(r["variant"] for r in rows)
    doc.table(["pair"] + (["variant"] if variants else []) + ["configuration", "family", "deg/px", "|e|=0", "|e|<=1"]
              + [f"r@p1 e={e}" for e in epsilons] + ["AP e=0"],
              [[r["pair"]] + ([r["variant"]] if variants else []) + [r["configuration"], r["family"],
               _res(r["resolution"]), r["e_le"][0], r["e_le"][1]]
               + [_fmt(r["r_at_p1"][e]) if r["possible"][e] else "-" for e in epsilons] + [r["ap"]] for r in shown])


def _figure(doc, out, paths, caption):
    doc.figure(paths[0], caption, out)


def _per_pair_figures(doc, kind, rows, out, opts):
    figdir = os.path.join(out, "figures")
    eps = list(opts.epsilons)
    for p in dict.fromkeys(r["pair"] for r in rows):
        sel = [r for r in rows if r["pair"] == p]
        doc.heading(f"Pair {p}")
        for v in dict.fromkeys(r["variant"] for r in sel):
            vs = [r for r in sel if r["variant"] == v]
            tag = f"-{v.split()[0]}" if v else ""
            stem = os.path.join(figdir, f"{p}{tag}-summary")
            _figure(doc, out, c5p.family_summary(vs, eps, stem, f"{p}{', ' + v if v else ''}"),
                    f"{p}{', ' + v if v else ''}: global localization (top) and localization classification "
                    "(bottom) per family and resolution (as Figs. 5.7, 5.11 - 5.19)")
        stem = os.path.join(figdir, f"{p}-eps")
        _figure(doc, out, c5p.eps_curves(sel, eps, stem, f"{p}: r@p1 against epsilon"),
                f"{p}: median r@p1 of each family against epsilon (band: Q1..Q3)")
        if len([r for r in c5p.resolutions_of(sel) if r is not None]) > 1:
            stem = os.path.join(figdir, f"{p}-resolution")
            _figure(doc, out, c5p.resolution_curves(sel, opts.select_epsilon, stem, f"{p}: effect of resolution"),
                    f"{p}: median |e| = 0 and r@p1 (epsilon {opts.select_epsilon}) of each family against the "
                    "angular resolution")
        if kind == "representations" and any(r["family"] == "LBP" for r in sel):
            stem = os.path.join(figdir, f"{p}-lbp")
            _figure(doc, out, c5p.lbp_map(sel, opts.select_epsilon, stem,
                                          f"{p}: r@p1 at epsilon {opts.select_epsilon} per LBP parameterization"),
                    f"{p}: r@p1 at epsilon {opts.select_epsilon} of each LBP parameterization (as Figs. 5.9, 5.10)")


def _pchl_figures(doc, r, out, opts):
    figdir = os.path.join(out, "figures")
    eps = list(opts.epsilons)
    doc.para(f"Selected LBP configurations (best {opts.top} per resolution by mean r@p1 at epsilon "
             f"{opts.select_epsilon}): {', '.join(r['selected'])}.")
    for p in dict.fromkeys(x["pair"] for x in r["rows"]):
        sel = [x for x in r["rows"] if x["pair"] == p]
        doc.heading(f"Pair {p}")
        panels = {}
        for rv in c5p.resolutions_of(sel):
            series = {}
            for i, lbp in enumerate(c for c in r["selected"] if any(x["configuration"] == c and x["resolution"] == rv
                                                                    for x in sel)):
                color = plots._plt().get_cmap("tab10")(i % 10)
                for x in sel:
                    if x["configuration"] == lbp or x["configuration"].endswith("-" + lbp):
                        ls = "-" if x["family"] == "LBP" else c5p._STYLES[1 + opts.pchl_s.index(x["pchl"][1]) % 3]
                        series[x["configuration"]] = (eps, [[x["r_at_p1"][e]] for e in eps], color, ls)
            panels[f"{_res(rv)} deg/px"] = series
        stem = os.path.join(figdir, f"{p}-pchl-eps")
        _figure(doc, out, c5p.median_curves(panels, stem, "epsilon [snapshots]", "r@p1", f"{p}: LBP and PCHL"),
                f"{p}: r@p1 against epsilon of each selected LBP (solid) and the PCHL over it (dashed, dotted)")
        stem = os.path.join(figdir, f"{p}-summary")
        _figure(doc, out, c5p.family_summary(sel, eps, stem, f"{p}: LBP and PCHL"),
                f"{p}: global localization and localization classification, LBP against PCHL")


def _tvcc_section(doc, r, out, opts):
    doc.heading("Cascades")
    doc.table(["pair", "epsilon", "stages", "best single r@p1", "cascade r@p1", "gain", "precision", "stages used"],
              [[x["pair"], x["epsilon"], x["stages"], x["best_single"], x["cascade"], x["gain"], x["precision"],
                ", ".join(x["names"])] for x in r["tvcc"]])
    stem = os.path.join(out, "figures", "tvcc")
    _figure(doc, out, c5p.tvcc_curves(r["tvcc"], stem, "TVCC: r@p1 against the number of stages"),
            "r@p1 of the cascade (solid) and of its best stage alone (dotted) against the number of stages")


def write(kind, r, pairs, out, opts):
    """OUT/report.md and OUT/report.html of experiment `kind` with result dict `r`; returns both paths."""
    doc = _Doc(f"{SECTIONS[kind]} {_TITLES[kind]}")
    rows = r["rows"]
    n_conf = len(dict.fromkeys(x["configuration"] for x in rows))
    doc.para(f"omnicam evaluate experiment {kind}: {_WHAT[kind]}  {n_conf} configuration(s) x {len(pairs)} memory "
             f"pair(s); result {os.path.relpath(r['result'], out)}, every cell in table.csv.  |e| = l - g in "
             "snapshots; r@p1: recall at precision 1 (5.2), 0 where precision 1 is impossible ('-' in the cell "
             "table).")
    doc.heading("Memory pairs")
    _pairs_table(doc, pairs)
    if kind == "tvcc":
        _tvcc_section(doc, r, out, opts)
    doc.heading("Summary per family")
    _summary_table(doc, rows, list(opts.epsilons))
    doc.heading("Configurations")
    _cells_table(doc, rows, list(opts.epsilons))
    if kind == "pchl":
        _pchl_figures(doc, r, out, opts)
    elif kind != "tvcc":        # the cascades' configurations have their figures in the representations report
        _per_pair_figures(doc, kind, rows, out, opts)
    md, ht = os.path.join(out, "report.md"), os.path.join(out, "report.html")
    with open(md, "w") as f:
        f.write("\n".join(doc.md) + "\n")
    with open(ht, "w") as f:
        f.write("\n".join(doc.html) + "</body></html>\n")
    return md, ht
