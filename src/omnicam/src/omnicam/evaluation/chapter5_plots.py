"""The figures of dissertation 5.7 (Figs. 5.7 - 5.19) from the rows of a 5.7 experiment's table.

A row (:func:`omnicam.evaluation.chapter5.table_rows`) is one (configuration,
pair) cell: ``family``, ``resolution``, ``variant``, ``e_le`` (fraction of
views with |e| <= k, k = 0 ..) and ``r_at_p1`` ({epsilon: r@p1}).  Every
function draws a new figure, saves it as PNG (100 dpi; no SVG and no
tight bounding box, which cost most of the time: a report has up to a dozen
figures) and returns ``[path]``.
"""

import os

import numpy as np

from omnicam.evaluation import metrics, plots
from omnicam.evaluation.families import FAMILY_LABELS, family_order

__all__ = ["family_summary", "median_curves", "eps_curves", "resolution_curves", "lbp_map", "tvcc_curves",
           "resolutions_of"]

_COLORS = {"raw": "0.35", "N": "tab:purple", "N_k": "tab:blue", "Sobel": "tab:orange", "LBP": "tab:green",
           "PCHL": "tab:red"}
_STYLES = ("-", "--", ":", "-.")


def _save(fig, stem, **margins):
    """stem.png at 100 dpi with fixed margins (fractions of the figure); close the figure."""
    os.makedirs(os.path.dirname(os.path.abspath(stem)), exist_ok=True)
    m = dict(left=0.08, right=0.98, bottom=0.12, top=0.85, wspace=0.25, hspace=0.45)
    m.update(margins)
    fig.subplots_adjust(**m)
    fig.savefig(stem + ".png", dpi=100)
    plots._plt().close(fig)
    return [stem + ".png"]


def _res_label(r):
    return "native resolution" if r is None else f"{r:g} deg/px"


def resolutions_of(rows):
    """The resolutions in the rows, coarsest first (as Figs. 5.7a / 5.7b), native last."""
    rs = {r["resolution"] for r in rows}
    return sorted((r for r in rs if r is not None), reverse=True) + ([None] if None in rs else [])


def _grouped_boxes(ax, groups, families, xlabels):
    """At each x (a k or an epsilon) one whisker plot per family, side by side."""
    width = 0.8 / max(1, len(families))
    for xi, per_family in enumerate(groups):
        for fi, fam in enumerate(families):
            obs = per_family.get(fam)
            if obs:
                x = xi - 0.4 + width * (fi + 0.5)
                plots.draw_box(ax, x, metrics.whisker_stats(obs), width * 0.8, _COLORS.get(fam, "k"))
    ax.set_xticks(range(len(groups)))
    ax.set_xticklabels(xlabels, fontsize=8)
    ax.set_xlim(-0.5, len(groups) - 0.5)
    ax.set_ylim(-0.03, 1.03)
    ax.grid(axis="y", lw=0.3)


def family_summary(rows, epsilons, stem, title, k_max=5):
    """Figs. 5.7, 5.11 - 5.19: top row global localization (fraction |e| <= k), bottom row r@p1 per epsilon.

    One column per resolution; at each k / epsilon one whisker plot per
    representation family over its configurations.
    """
    plt = plots._plt()
    res = resolutions_of(rows)
    families = family_order(r["family"] for r in rows)
    fig, axes = plt.subplots(2, len(res), figsize=(4.2 * len(res) + 0.6, 6.4), squeeze=False)
    for ci, rv in enumerate(res):
        sel = [r for r in rows if r["resolution"] == rv]
        top = [{f: [r["e_le"][k] for r in sel if r["family"] == f] for f in families} for k in range(k_max + 1)]
        _grouped_boxes(axes[0][ci], top, families, [str(k) for k in range(k_max + 1)])
        axes[0][ci].set_title(f"global localization, {_res_label(rv)}", fontsize=9)
        axes[0][ci].set_xlabel("|e| <= k [snapshots]", fontsize=8)
        bottom = [{f: [r["r_at_p1"][e] for r in sel if r["family"] == f] for f in families} for e in epsilons]
        _grouped_boxes(axes[1][ci], bottom, families, [str(e) for e in epsilons])
        axes[1][ci].set_title(f"localization classification, {_res_label(rv)}", fontsize=9)
        axes[1][ci].set_xlabel("epsilon [snapshots]", fontsize=8)
    axes[0][0].set_ylabel("fraction of views")
    axes[1][0].set_ylabel("r@p1")
    handles = [plt.Line2D([], [], color=_COLORS.get(f, "k"), lw=2) for f in families]
    fig.legend(handles, [FAMILY_LABELS.get(f, f) for f in families], loc="upper center", ncol=len(families),
               fontsize=8, bbox_to_anchor=(0.5, 0.965))
    fig.suptitle(title, fontsize=10, y=0.995)
    return _save(fig, stem, top=0.86, bottom=0.08, left=0.07)


def median_curves(panels, stem, xlabel, ylabel, title):
    """Lines of the median with a Q1 .. Q3 band.

    `panels`: {panel title: {label: (xs, [observations per x], color, linestyle)}}.
    """
    plt = plots._plt()
    fig, axes = plt.subplots(1, len(panels), figsize=(4.2 * len(panels) + 0.6, 3.4), squeeze=False)
    for ax, (ptitle, series) in zip(axes[0], panels.items()):
        for label, (xs, obs, color, ls) in series.items():
            q = np.array([np.percentile(o, [25, 50, 75]) if len(o) else [np.nan] * 3 for o in obs])
            ax.plot(xs, q[:, 1], ls, color=color, marker="o", ms=3, lw=1.2, label=label)
            if any(len(o) > 1 for o in obs):
                ax.fill_between(xs, q[:, 0], q[:, 2], color=color, alpha=0.12, lw=0)
        ax.set_title(ptitle, fontsize=9)
        ax.set_xlabel(xlabel, fontsize=8)
        ax.set_ylim(-0.03, 1.03)
        ax.grid(lw=0.3)
        if len(series) <= 14:
            ax.legend(fontsize=6.5)
    axes[0][0].set_ylabel(ylabel, fontsize=8)
    fig.suptitle(title, fontsize=10)
    return _save(fig, stem, bottom=0.15, top=0.84)


def eps_curves(rows, epsilons, stem, title, variants=None):
    """r@p1 against epsilon: per resolution, the median (band Q1..Q3) of each family, per variant."""
    variants = variants or sorted({r["variant"] for r in rows})
    panels = {}
    for rv in resolutions_of(rows):
        series = {}
        for vi, v in enumerate(variants):
            sel = [r for r in rows if r["resolution"] == rv and r["variant"] == v]
            for f in family_order(r["family"] for r in sel):
                obs = [[r["r_at_p1"][e] for r in sel if r["family"] == f] for e in epsilons]
                label = FAMILY_LABELS.get(f, f) + (f" ({v})" if len(variants) > 1 else "")
                series[label] = (list(epsilons), obs, _COLORS.get(f, "k"), _STYLES[vi % len(_STYLES)])
        panels[_res_label(rv)] = series
    return median_curves(panels, stem, "epsilon [snapshots]", "r@p1 (median, band Q1..Q3)", title)


def resolution_curves(rows, epsilon, stem, title):
    """Per family, the median |e| = 0 fraction and r@p1 at `epsilon` against the angular resolution."""
    res = [r for r in resolutions_of(rows) if r is not None]
    panels = {"global localization: |e| = 0": {}, f"localization classification: r@p1, epsilon {epsilon}": {}}
    for vi, v in enumerate(sorted({r["variant"] for r in rows})):
        for f in family_order(r["family"] for r in rows):
            sel = [r for r in rows if r["family"] == f and r["variant"] == v]
            label = FAMILY_LABELS.get(f, f) + (f" ({v})" if v else "")
            style = (_COLORS.get(f, "k"), _STYLES[vi % len(_STYLES)])
            getters = (lambda r: r["e_le"][0], lambda r: r["r_at_p1"][epsilon])
            for (ptitle, series), get in zip(panels.items(), getters):
                series[label] = (res, [[get(r) for r in sel if r["resolution"] == rv] for rv in res]) + style
    return median_curves(panels, stem, "angular resolution [deg/px]", "median over configurations", title)


def lbp_map(rows, epsilon, stem, title):
    """Figs. 5.9 / 5.10: r@p1 at `epsilon` of each LBP parameterization (P down, R across), per variant and
    resolution."""
    plt = plots._plt()
    lbp = [r for r in rows if r["family"] == "LBP" and r["lbp"]]
    kinds = sorted({r["lbp"][0] for r in lbp})
    res = resolutions_of(lbp)
    fig, axes = plt.subplots(len(res), len(kinds), figsize=(2.6 * len(kinds) + 1, 2.6 * len(res) + 0.6),
                             squeeze=False)
    for ri, rv in enumerate(res):
        for ki, kind in enumerate(kinds):
            sel = [r for r in lbp if r["resolution"] == rv and r["lbp"][0] == kind]
            ps = sorted({r["lbp"][1] for r in sel})
            rs = sorted({r["lbp"][2] for r in sel})
            grid = np.full((len(ps), len(rs)), np.nan)
            for r in sel:
                grid[ps.index(r["lbp"][1]), rs.index(r["lbp"][2])] = r["r_at_p1"][epsilon]
            ax = axes[ri][ki]
            ax.imshow(grid, vmin=0, vmax=1, cmap="viridis", aspect="auto")
            for (i, j), v in np.ndenumerate(grid):
                if np.isfinite(v):
                    ax.text(j, i, f"{v:.2f}", ha="center", va="center", fontsize=6,
                            color="w" if v < 0.6 else "k")
            ax.set_xticks(range(len(rs)))
            ax.set_xticklabels([f"{v:g}" for v in rs], fontsize=7)
            ax.set_yticks(range(len(ps)))
            ax.set_yticklabels([str(v) for v in ps], fontsize=7)
            ax.set_title(f"{kind}, {_res_label(rv)}", fontsize=8)
            ax.set_xlabel("R [px]", fontsize=7)
            ax.set_ylabel("P", fontsize=7)
    fig.suptitle(title, fontsize=10)
    return _save(fig, stem, left=0.06, bottom=0.1, top=0.86, hspace=0.6, wspace=0.35)


def tvcc_curves(tvcc_rows, stem, title):
    """Cascade r@p1 (solid) and the best single stage's (dotted) against the number of stages, per epsilon."""
    plt = plots._plt()
    pairs = list(dict.fromkeys(r["pair"] for r in tvcc_rows))
    fig, axes = plt.subplots(1, len(pairs), figsize=(3.6 * len(pairs) + 0.6, 3.3), squeeze=False)
    cmap = plt.get_cmap("viridis")
    for ax, p in zip(axes[0], pairs):
        sel = [r for r in tvcc_rows if r["pair"] == p]
        eps = sorted({r["epsilon"] for r in sel})
        for i, e in enumerate(eps):
            rr = sorted((r for r in sel if r["epsilon"] == e), key=lambda r: r["stages"])
            color = cmap(i / max(1, len(eps) - 1))
            ax.plot([r["stages"] for r in rr], [r["cascade"] for r in rr], "-o", ms=3, color=color, label=f"eps {e}")
            ax.plot([r["stages"] for r in rr], [r["best_single"] for r in rr], ":", color=color, lw=1)
        ax.set_title(p, fontsize=9)
        ax.set_xlabel("stages (best first)", fontsize=8)
        ax.set_ylim(-0.03, 1.03)
        ax.grid(lw=0.3)
        ax.legend(fontsize=6.5)
    axes[0][0].set_ylabel("r@p1 (solid: cascade, dotted: best stage)", fontsize=8)
    fig.suptitle(title, fontsize=10)
    return _save(fig, stem, bottom=0.15, top=0.84)
