"""Figures of an analysis (matplotlib, Agg), each saved as PNG and SVG.

Every function draws onto a new figure and returns the paths it wrote
(``stem.png``, ``stem.svg``).
"""

import os

import numpy as np

from omnicam.evaluation import metrics

__all__ = ["heatmap", "idf_curves", "r_at_p1_vs_epsilon", "error_curves", "pr_curves", "whiskers",
           "draw_whiskers", "draw_box", "tvcc_gain", "save"]


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def save(fig, stem):
    """Write `fig` as stem.png (120 dpi) and stem.svg; close it; return both paths."""
    os.makedirs(os.path.dirname(os.path.abspath(stem)), exist_ok=True)
    paths = [stem + ".png", stem + ".svg"]
    fig.savefig(paths[0], dpi=120, bbox_inches="tight")
    fig.savefig(paths[1], bbox_inches="tight")
    _plt().close(fig)
    return paths


def heatmap(D, g, stem, title=""):
    """D as an image (snapshot i down, current view j across) with ground truth and hypotheses."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6, 5))
    im = ax.imshow(D, aspect="auto", interpolation="nearest", cmap="viridis", origin="upper")
    j = np.arange(D.shape[1])
    ax.plot(j, g, "w-", lw=1.2, label="ground truth g")
    ax.plot(j, metrics.hypotheses(D), "r.", ms=3, label="hypothesis l = argmin D")
    ax.set_xlabel("current view j")
    ax.set_ylabel("snapshot i")
    ax.set_title(title or "IDF matrix D")
    ax.legend(loc="upper right", fontsize=7, framealpha=0.7)
    fig.colorbar(im, ax=ax, label="IDF at best shift")
    return save(fig, stem)


def idf_curves(D, g, stem, views=None, title=""):
    """IDF along the memory (a column of D) for a few current views, true snapshot marked."""
    plt = _plt()
    if views is None:
        views = np.unique(np.linspace(0, D.shape[1] - 1, min(4, D.shape[1])).astype(int))
    fig, ax = plt.subplots(figsize=(6, 3.5))
    for j in views:
        line, = ax.plot(D[:, j], lw=1, label=f"view {j}")
        ax.axvline(g[j], color=line.get_color(), ls=":", lw=1)
    ax.set_xlabel("snapshot i (dotted: ground truth)")
    ax.set_ylabel("IDF")
    ax.set_title(title or "IDF curves")
    ax.legend(fontsize=7)
    return save(fig, stem)


def _lines(curves, stem, xlabel, ylabel, title, marker):
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6, 3.5))
    for label, (x, y) in curves.items():
        ax.plot(x, y, marker=marker, ms=3, lw=1, label=label)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_ylim(-0.02, 1.02)
    ax.set_title(title)
    if len(curves) <= 12:
        ax.legend(fontsize=7, ncol=2)
    return save(fig, stem)


def r_at_p1_vs_epsilon(curves, stem, title=""):
    """`curves`: {label: {epsilon: recall}}."""
    return _lines({k: (sorted(c), [c[e] for e in sorted(c)]) for k, c in curves.items()}, stem,
                  "epsilon [snapshots]", "r@p1", title or "recall at precision 1", "o")


def error_curves(curves, stem, title=""):
    """`curves`: {label: (K+1,) fraction |e| <= k}."""
    return _lines({k: (np.arange(len(c)), c) for k, c in curves.items()}, stem, "k [snapshots]",
                  "fraction of views with |e| <= k", title or "localization error", ".")


def pr_curves(items, stem, title=""):
    """`items`: {label: (d, correct)}."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(5, 4))
    for label, (d, correct) in items.items():
        _, p, r = metrics.pr_curve(d, correct)
        ax.step(r, p, where="post", lw=1, label=f"{label} (AP {metrics.average_precision(d, correct):.2f})")
    ax.set_xlabel("recall")
    ax.set_ylabel("precision")
    ax.set_xlim(0, 1.02)
    ax.set_ylim(0, 1.02)
    ax.set_title(title or "precision-recall")
    if len(items) <= 12:
        ax.legend(fontsize=7)
    return save(fig, stem)


def draw_box(ax, x, s, width=0.6, color="k"):
    """One whisker plot of :func:`omnicam.evaluation.metrics.whisker_stats` `s` centred at `x`."""
    half = width / 2
    ax.add_patch(_plt().Rectangle((x - half, s["q1"]), width, s["q3"] - s["q1"], fill=False, lw=1, ec=color))
    ax.plot([x - half, x + half], [s["median"]] * 2, "-", color=color, lw=1.5)
    ax.plot([x, x], [s["q3"], s["high"]], "-", color=color, lw=0.8)
    ax.plot([x, x], [s["low"], s["q1"]], "-", color=color, lw=0.8)
    ax.plot([x - half / 2, x + half / 2], [s["high"]] * 2, "-", color=color, lw=0.8)     # range bars (inliers)
    ax.plot([x - half / 2, x + half / 2], [s["low"]] * 2, "-", color=color, lw=0.8)
    if s["outliers"]:
        ax.plot([x] * len(s["outliers"]), s["outliers"], "o", mfc="none", mec="r", ms=4)


def draw_whiskers(ax, groups):
    """Whisker plots of 5.3.1 (Figure 5.1) on `ax`; `groups`: {label: observations}. Returns the stats."""
    stats = {}
    for x, (label, obs) in enumerate(groups.items()):
        s = metrics.whisker_stats(obs)
        stats[label] = s
        draw_box(ax, x, s)
    ax.set_xticks(range(len(groups)))
    ax.set_xticklabels(list(groups), rotation=45, ha="right", fontsize=7)
    ax.set_xlim(-0.6, len(groups) - 0.4)
    return stats


def whiskers(groups, stem, ylabel="r@p1", title=""):
    plt = _plt()
    fig, ax = plt.subplots(figsize=(max(4, 0.5 * len(groups) + 2), 3.5))
    draw_whiskers(ax, groups)
    ax.set_ylabel(ylabel)
    ax.set_title(title or "whisker plot (box: Q1..Q3, whiskers: 1.5 IQR)")
    lo = min(min(v) for v in groups.values())
    hi = max(max(v) for v in groups.values())
    pad = 0.05 * (hi - lo or 1)
    ax.set_ylim(lo - pad, hi + pad)
    return save(fig, stem)


def tvcc_gain(results, stem, title=""):
    """`results`: {pair: TVCCResult}: r@p1 of every stage and of the cascade."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6, 3.5))
    width = 0.8 / (max(len(r.stages) for r in results.values()) + 1)
    for x, (pair, r) in enumerate(results.items()):
        for k, rec in enumerate(r.stage_recalls):
            ax.bar(x + k * width, rec, width, color="0.7", edgecolor="k", lw=0.5,
                   label="single stages" if x == 0 and k == 0 else None)
        ax.bar(x + len(r.stages) * width, r.recall, width, color="tab:green", edgecolor="k", lw=0.5,
               label="cascade" if x == 0 else None)
    ax.set_xticks([x + 0.4 for x in range(len(results))])
    ax.set_xticklabels(list(results), fontsize=8)
    ax.set_ylabel("r@p1")
    ax.set_ylim(0, 1.05)
    ax.set_title(title or "TVCC: stages and cascade")
    ax.legend(fontsize=7)
    return save(fig, stem)
