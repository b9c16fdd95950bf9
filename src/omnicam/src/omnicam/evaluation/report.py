"""``omnicam evaluate report``: a chapter-5-style Markdown and HTML report of one result file, with its figures."""

import html
import os

import numpy as np

from omnicam.evaluation import analysis as an
from omnicam.evaluation import metrics, plots
from omnicam.evaluation.results import Result

__all__ = ["write_report", "write_report_of"]


def _fmt(v):
    if isinstance(v, float):
        return "-inf" if v == -np.inf else f"{v:.3g}" if abs(v) < 1e4 else f"{v:.4g}"
    return str(v)


class _Doc:
    """Markdown and HTML side by side: headings, paragraphs, tables, figures."""

    def __init__(self, title):
        self.md = [f"# {title}", ""]
        self.html = [f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{html.escape(title)}</title>"
                     "<style>body{font-family:sans-serif;max-width:60em;margin:auto}table{border-collapse:collapse}"
                     "td,th{border:1px solid #999;padding:2px 6px;font-size:90%}img{max-width:100%}</style>"
                     f"</head><body><h1>{html.escape(title)}</h1>"]

    def heading(self, text):
        self.md += [f"## {text}", ""]
        self.html.append(f"<h2>{html.escape(text)}</h2>")

    def para(self, text):
        self.md += [text, ""]
        self.html.append(f"<p>{html.escape(text)}</p>")

    def table(self, header, rows):
        self.md.append("| " + " | ".join(header) + " |")
        self.md.append("|" + "---|" * len(header))
        for r in rows:
            self.md.append("| " + " | ".join(_fmt(v) for v in r) + " |")
        self.md.append("")
        self.html.append("<table><tr>" + "".join(f"<th>{html.escape(h)}</th>" for h in header) + "</tr>" +
                         "".join("<tr>" + "".join(f"<td>{html.escape(_fmt(v))}</td>" for v in r) + "</tr>"
                                 for r in rows) + "</table>")

    def figure(self, path, caption, root):
        rel = os.path.relpath(path, root)
        self.md += [f"![{caption}]({rel})", ""]
        self.html.append(f"<figure><img src='{html.escape(rel)}' alt='{html.escape(caption)}'>"
                         f"<figcaption>{html.escape(caption)}</figcaption></figure>")


def write_report(result_path, out_dir, max_heatmaps=1):
    """Analyse the result file `result_path` and write out_dir/report.md, report.html and figures/*.png|svg.

    Returns the paths of the two reports.
    """
    with Result(result_path) as res:
        return write_report_of(res, out_dir, max_heatmaps)


def write_report_of(res, out_dir, max_heatmaps=1):
    """The report of an open result: a :class:`Result` or a
    :class:`omnicam.evaluation.matrix_input.MatrixResult` (matrices computed elsewhere).

    Returns the paths of report.md and report.html in `out_dir`.
    """
    os.makedirs(out_dir, exist_ok=True)
    figdir = os.path.join(out_dir, "figures")
    a = an.analyze(res)
    doc = _Doc(f"Evaluation: {a.name}")
    doc.para(f"{res.description}; "
             f"{len(a.configurations)} configuration(s) x {len(a.pairs)} pair(s).  r@p1: recall at precision 1 "
             "with tau from exhaustive search (5.2); AP: area under the PR curve as average precision; "
             "R@K at epsilon 0; '-' where precision 1 is impossible.")
    doc.heading("Memory pairs")
    doc.table(["pair", "memory", "current", "|M|", "|C|"],
              [[p, res.pair_attrs(p)["memory"], res.pair_attrs(p)["current"],
                a.cells[(a.configurations[0], p)].n_memory, a.cells[(a.configurations[0], p)].n_current]
               for p in a.pairs])
    for p in a.pairs:
        doc.heading(f"Pair {p}: r@p1 per epsilon")
        rows = []
        for c in a.configurations:
            s = a.cells[(c, p)]
            rows.append([c, s.idf, "x".join(map(str, s.image_shape)) or "-"]
                        + [_fmt(s.r_at_p1[e].recall) if s.r_at_p1[e].possible else "-" for e in a.epsilons]
                        + [s.error_curve[0], s.auc[a.epsilons[0]]]
                        + [s.recall_at_k[k] for k in an.RECALL_K] + [s.seconds_vca if np.isfinite(s.seconds_vca)
                                                                     else "-"])
        doc.table(["configuration", "IDF", "H x W"] + [f"r@p1 e={e}" for e in a.epsilons]
                  + ["|e|=0", f"AP e={a.epsilons[0]}"] + [f"R@{k}" for k in an.RECALL_K] + ["VCA s"], rows)
        e0 = a.epsilons[0]
        doc.para(f"Localization cases at epsilon {e0} with the r@p1 threshold tau:")
        doc.table(["configuration", "tau", "tp", "fp", "tn", "fn"],
                  [[c, a.cells[(c, p)].r_at_p1[e0].tau] + [getattr(a.cells[(c, p)].r_at_p1[e0], k)
                                                           for k in metrics.CASES] for c in a.configurations])
        stem = os.path.join(figdir, f"{p}-r_at_p1")
        plots.r_at_p1_vs_epsilon({c: {e: a.cells[(c, p)].r_at_p1[e].recall for e in a.epsilons}
                                  for c in a.configurations}, stem, f"{p}: r@p1 vs epsilon")
        doc.figure(stem + ".png", f"{p}: r@p1 against epsilon per configuration", out_dir)
        stem = os.path.join(figdir, f"{p}-errors")
        plots.error_curves({c: a.cells[(c, p)].error_curve for c in a.configurations}, stem,
                           f"{p}: |e| <= k")
        doc.figure(stem + ".png", f"{p}: fraction of views localized within k snapshots", out_dir)
        g = res.g(p)
        items = {}
        for c in a.configurations[:12]:
            D = res.D(c, p)
            items[c] = (metrics.best_values(D), np.abs(metrics.errors(D, g)) <= e0)
        stem = os.path.join(figdir, f"{p}-pr")
        plots.pr_curves(items, stem, f"{p}: precision-recall at epsilon {e0}")
        doc.figure(stem + ".png", f"{p}: PR curves", out_dir)
        best = sorted(a.configurations, key=lambda c: -a.cells[(c, p)].r_at_p1[e0].recall)[:max_heatmaps]
        for c in best:
            D = res.D(c, p)
            stem = os.path.join(figdir, f"{p}-{c}-D")
            plots.heatmap(D, g, stem, f"{p} / {c}: D")
            doc.figure(stem + ".png", f"{p} / {c}: IDF matrix with ground truth (white) and hypotheses (red)",
                       out_dir)
            stem = os.path.join(figdir, f"{p}-{c}-idf")
            plots.idf_curves(D, g, stem, title=f"{p} / {c}: IDF curves")
            doc.figure(stem + ".png", f"{p} / {c}: IDF along the memory for four views", out_dir)
    if len(a.pairs) > 1 or len(a.configurations) > 1:
        e = res.tvcc_epsilon
        if len(a.pairs) > 1:
            groups = {c: [a.cells[(c, p)].r_at_p1[e].recall for p in a.pairs] for c in a.configurations}
        else:
            groups = {"all configurations": [a.cells[(c, a.pairs[0])].r_at_p1[e].recall
                                             for c in a.configurations]}
        doc.heading(f"Distribution of r@p1 at epsilon {e}")
        stem = os.path.join(figdir, "whiskers")
        plots.whiskers(groups, stem, title=f"r@p1 at epsilon {e} (over pairs)" if len(a.pairs) > 1
                       else f"r@p1 at epsilon {e} over configurations")
        doc.figure(stem + ".png", "whisker plot (5.3.1): box Q1..Q3 (linear quartiles), whiskers to the "
                   "furthest observation within 1.5 IQR, outliers as circles", out_dir)
    casc = {p: r for p, r in a.tvcc.items() if r is not None}
    if casc:
        doc.heading(f"TVCC (5.3), epsilon {res.tvcc_epsilon}")
        doc.table(["pair", "stages (best first)", "stage taus", "best single r@p1", "cascade r@p1", "gain",
                   "cascade precision"],
                  [[p, ", ".join(r.stages), ", ".join(_fmt(t) for t in r.taus), max(r.stage_recalls), r.recall,
                    r.gain, r.precision] for p, r in casc.items()])
        stem = os.path.join(figdir, "tvcc")
        plots.tvcc_gain(casc, stem)
        doc.figure(stem + ".png", "TVCC: r@p1 of each stage alone (grey) and of the cascade (green)", out_dir)
    md = os.path.join(out_dir, "report.md")
    ht = os.path.join(out_dir, "report.html")
    with open(md, "w") as f:
        f.write("\n".join(doc.md) + "\n")
    with open(ht, "w") as f:
        f.write("\n".join(doc.html) + "</body></html>\n")
    return md, ht
