"""The paper's two figures, from a pipeline ``Result`` (paper 2.3 Figure 1, 3.2 Figure 2).

Figure 1: the wheels experiences' (left, right) wheel speeds, each distinctive one marked by
its most significant outcome centroid. Figure 2: for each discrete action, p(C | cell) on the
grid (darker = more likely), its significant cells outlined. Each centroid keeps one colour and
one marker everywhere (Okabe-Ito colours plus distinct shapes, for colour-blind readers).
"""

from __future__ import annotations

import math

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Rectangle

from .experiences import ExperienceSet
from .pipeline import Result
from .plots import OKABE_ITO

MARKERS = ("o", "s", "^", "D", "v", "P", "X", "*", "<", ">", "h", "p")


def centroid_style(c: int) -> dict:
    """The colour and marker of centroid ``c`` in every figure."""
    return {"color": OKABE_ITO[c % len(OKABE_ITO)], "marker": MARKERS[c % len(MARKERS)]}


def figure1(result: Result, es: ExperienceSet, ax: plt.Axes | None = None) -> plt.Figure:
    """Scatter of the wheels experiences' parameters labelled by distinctive centroid."""
    if ax is None:
        fig, ax = plt.subplots(figsize=(6.2, 5.6))
    else:
        fig = ax.figure
    w = result.wheels
    params = es.params[w]
    tested = sorted(result.tests)
    best = result.distinctive.best(tested)[w]
    none = best < 0
    labels = result.outcome_labels
    ax.scatter(params[none, 1], params[none, 0], s=14, color="#bbbbbb", label="not distinctive", zorder=2)
    for c in tested:
        mine = best == c
        if np.any(mine):
            ax.scatter(
                params[mine, 1], params[mine, 0], s=46, edgecolor="black", linewidth=0.5,
                label=f"C{c}: {labels[c]}", zorder=3, **centroid_style(c),
            )  # fmt: skip
    lo, hi = result.grid.lo, result.grid.hi
    ax.plot([lo, hi], [lo, hi], ls=":", color="#777777", lw=1, zorder=1)
    ax.axhline(0, color="#dddddd", lw=0.8, zorder=0)
    ax.axvline(0, color="#dddddd", lw=0.8, zorder=0)
    ax.set_xlim(lo - 10, hi + 10)
    ax.set_ylim(lo - 10, hi + 10)
    ax.set_aspect("equal")
    ax.set_xlabel("left wheel speed l (mm/s)")
    ax.set_ylabel("right wheel speed r (mm/s)")
    ax.set_title("Figure 1: wheels experiences, marked by distinctive outcome")
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), title="centroid", title_fontsize=8)
    fig.tight_layout()
    return fig


def figure2(result: Result, max_cols: int = 4) -> plt.Figure:
    """One panel per discrete action: p(C | cell), significant cells outlined."""
    acts = result.actions
    if not acts:
        fig, ax = plt.subplots(figsize=(5, 2))
        ax.axis("off")
        ax.text(0.5, 0.5, "no significant discrete action\nat these settings", ha="center", va="center")
        return fig
    cols = min(max_cols, len(acts))
    rows = math.ceil(len(acts) / cols)
    # A fixed layout (not "constrained"): the widgets redraw this figure, and the layout
    # engine was most of the drawing time.
    width, height = 3.4 * cols + 1.2, 3.6 * rows + 0.5
    # 80 dpi on screen keeps a widget's redraw quick; saved files choose their own dpi.
    fig, axes = plt.subplots(rows, cols, figsize=(width, height), squeeze=False, dpi=80, sharex=True, sharey=True)
    fig.subplots_adjust(
        left=0.9 / width, right=1 - 1.3 / width, bottom=0.55 / height, top=1 - 0.95 / height, wspace=0.35, hspace=0.55
    )
    grid = result.grid
    G, lo, hi = grid.G, grid.lo, grid.hi
    cell_w = (hi - lo) / G
    for i, (ax, a) in enumerate(zip(axes.flat, acts)):
        rate = result.tests[a.centroid].rate.reshape(G, G)  # rows: r, columns: l
        im = ax.imshow(rate, origin="lower", extent=(lo, hi, lo, hi), cmap="Greys", vmin=0, vmax=1)
        for cell in a.cells:
            ax.add_patch(Rectangle((cell.l[0], cell.r[0]), cell_w, cell_w, fill=False, edgecolor="#D55E00", lw=2.5))
        ax.plot([lo, hi], [lo, hi], ls=":", color="#56B4E9", lw=1)
        # The centroid's own colour and marker, as in Figure 1 and the centroid pictures.
        ax.plot(lo + 0.06 * (hi - lo), hi - 0.06 * (hi - lo), ms=10, mec="black", mew=0.6, ls="none",
                **centroid_style(a.centroid))  # fmt: skip
        ax.set_title(f"{a.label} (C{a.centroid})\np = {a.p_value:.2g}, outcome: {a.outcome_label}", fontsize=9)
        if i % cols == 0:
            ax.set_ylabel("right wheel r (mm/s)")
        if i + cols >= len(acts):  # the lowest panel of its column
            ax.set_xlabel("left wheel l (mm/s)")
            ax.xaxis.set_tick_params(labelbottom=True)
        else:
            ax.xaxis.set_tick_params(labelbottom=False)
    for ax in list(axes.flat)[len(acts) :]:
        ax.axis("off")
    cax = fig.add_axes((1 - 1.0 / width, 0.55 / height, 0.18 / width, 1 - 1.5 / height))
    fig.colorbar(im, cax=cax, label="p(C | cell)")
    fig.suptitle("Figure 2: discrete actions (darker = outcome more likely; outlined = significant cell)", fontsize=10)
    return fig


# -- the notebooks' figures, one step of the paper each ------------------------------------------
CENTROID_ROWS = (
    ("heading\nchange (deg)", (0,)),
    ("wheels r, l\n(mm/s)", (1, 2)),
    ("translational\n(mm/s)", (3,)),
    ("rotational\n(deg/s)", (4,)),
)


def centroids(result: Result, max_cols: int = 8) -> plt.Figure:
    """The alphabet drawn as the sensor patterns it is (paper 2.2): one column per centroid,
    one row per kind of channel, in physical units, each named by its measured velocities."""
    phys = result.centroids_physical
    k, L = phys.shape[:2]
    cols = min(k, max_cols)
    blocks = math.ceil(k / cols)
    fig, axes = plt.subplots(
        4 * blocks, cols, figsize=(1.75 * cols + 1.2, 5.4 * blocks), dpi=80, squeeze=False, sharex=True, sharey="row"
    )
    t = np.arange(L) * 10  # ms
    labels = result.outcome_labels
    for c in range(blocks * cols):
        b, j = divmod(c, cols)
        for row, (name, channels) in enumerate(CENTROID_ROWS):
            ax = axes[4 * b + row, j]
            if c >= k:
                ax.axis("off")
                continue
            style = centroid_style(c)
            for ch, ls in zip(channels, ("-", "--")):
                ax.plot(t, phys[c, :, ch], color=style["color"], ls=ls, lw=1.8)
            ax.axhline(0, color="#cccccc", lw=0.6, zorder=0)
            if row == 0:
                ax.set_title(f"C{c}: {labels[c]}", fontsize=9, color="black")
            if j == 0:
                ax.set_ylabel(name, fontsize=8)
            if row == 3:
                ax.set_xlabel("time in window (ms)", fontsize=8)
            ax.tick_params(labelsize=7)
    fig.suptitle(f"The alphabet: k = {k} centroids of L = {L} samples (dashed: left wheel)", fontsize=10)
    fig.subplots_adjust(left=1.1 / (1.75 * cols + 1.2), right=0.98, top=0.9, bottom=0.08, hspace=0.25, wspace=0.3)
    return fig


def token_strip(result: Result, es: ExperienceSet, i: int, labels: np.ndarray, owner: np.ndarray) -> plt.Figure:
    """Experience ``i`` written in the alphabet: its velocities, and below them the strip of
    centroid labels of its windows (paper 2.2, tokenizing)."""
    e = es.experience(i)
    L = result.config.L
    stride = result.config.stride or L
    mine = labels[owner == i]
    t = np.arange(len(e.samples)) * es.dt
    fig, (top, strip) = plt.subplots(
        2, 1, figsize=(9, 3.6), dpi=80, sharex=True, gridspec_kw={"height_ratios": [3, 1]}
    )
    top.plot(t, e.samples[:, 3], color="#0072B2", lw=1, label="translational (mm/s)")
    top.plot(t, e.samples[:, 4], color="#D55E00", lw=1, label="rotational (deg/s)")
    top.axhline(0, color="#cccccc", lw=0.6)
    top.legend(fontsize=7, loc="upper right")
    params = "" if e.controller != "wheels" else f"(r={e.params[0]:.0f}, l={e.params[1]:.0f})"
    top.set_title(f"experience {i}: {e.controller}{params}, {len(mine)} tokens", fontsize=10)
    for w, c in enumerate(mine):
        x0 = w * stride * es.dt
        strip.add_patch(Rectangle((x0, 0), L * es.dt, 1, color=centroid_style(int(c))["color"], ec="white", lw=0.5))
        strip.text(x0 + L * es.dt / 2, 0.5, f"{c}", ha="center", va="center", fontsize=7)
    strip.set_ylim(0, 1)
    strip.set_yticks([])
    strip.set_xlabel("time (s)")
    strip.set_ylabel("token", fontsize=8)
    fig.tight_layout()
    return fig


def outcome_shares(
    result: Result, window_counts: np.ndarray, controller: np.ndarray, name: str = "wheels"
) -> plt.Figure:
    """p(C | controller) against p(C | not controller) per centroid, marked +, - or 0 (paper 2.2)."""
    from .outcomes import shares

    inside, outside = shares(window_counts, controller, name)
    row = result.centroid_tests.controllers.index(name)
    signs = result.signs[row]
    k = len(inside)
    x = np.arange(k)
    fig, ax = plt.subplots(figsize=(max(6.0, 0.8 * k + 2), 3.4), dpi=80)
    ax.bar(x - 0.2, inside, 0.4, color="#0072B2", label=f"p(C | {name})")
    ax.bar(x + 0.2, outside, 0.4, color="#bbbbbb", label=f"p(C | not {name})")
    top = max(inside.max(), outside.max())
    for c in range(k):
        ax.text(c, top * 1.08, signs[c].replace("-", "\u2212"), ha="center", fontsize=13, fontweight="bold",
                color={"+": "#009E73", "-": "#D55E00"}.get(signs[c], "#777777"))  # fmt: skip
    ax.set_ylim(0, top * 1.22)
    ax.set_xticks(x, [f"C{c}\n{lab}" for c, lab in enumerate(result.outcome_labels)], fontsize=7)
    ax.set_ylabel("share of windows")
    cfg = result.config
    ax.set_title(f"Outcomes of {name} ({cfg.test} test, alpha = {cfg.alpha}): + caused, - avoided, 0 neutral",
                 fontsize=10)  # fmt: skip
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    fig.tight_layout()
    return fig


def null_distribution(result: Result, centroid: int, ax: plt.Axes | None = None) -> plt.Figure:
    """The randomization distribution of D for one centroid, with the observed D (paper 2.4)."""
    t = result.tests[centroid]
    if ax is None:
        fig, ax = plt.subplots(figsize=(5.2, 3.2), dpi=80)
    else:
        fig = ax.figure
    if t.m == 0:
        ax.text(0.5, 0.5, f"C{centroid}: no distinctive wheels experience", ha="center", va="center")
        ax.axis("off")
        return fig
    style = centroid_style(centroid)
    ax.hist(t.null_D, bins=40, color="#bbbbbb", edgecolor="white")
    ax.axvline(t.D, color=style["color"], lw=2.5, label=f"observed D = {t.D:.2f}")
    ax.set_xlabel("D (nats)")
    ax.set_ylabel("randomizations")
    ax.set_title(f"C{centroid} ({result.outcome_labels[centroid]}): m = {t.m}, p = {t.p_value:.2g}", fontsize=10)
    ax.legend(fontsize=8)
    return fig


def null_counts(found: dict[str, np.ndarray], real: dict[str, int] | None = None) -> plt.Figure:
    """How many actions each shuffled data set gave, per correction (one histogram each), with
    the number the real data give under the same correction."""
    fig, axes = plt.subplots(1, len(found), figsize=(3.3 * len(found), 2.9), dpi=80, sharey=True, squeeze=False)
    real = real or {}
    top = max(int(max(v.max() for v in found.values())), *real.values(), 1)
    for ax, (corr, counts) in zip(axes[0], found.items()):
        bins = np.arange(top + 2) - 0.5
        ax.hist(counts, bins=bins, color="#56B4E9", edgecolor="white")
        ax.set_xticks(range(top + 1))
        ax.set_xlabel("actions found")
        ax.set_title(f"correction: {corr}\n{np.mean(counts > 0):.0%} of shuffles find any", fontsize=9)
        if corr in real:
            ax.axvline(real[corr], color="#D55E00", lw=2, ls="--", label=f"real data: {real[corr]}")
            ax.legend(fontsize=7)
    axes[0, 0].set_ylabel("shuffled data sets")
    fig.tight_layout()
    return fig


def parameters(es: ExperienceSet, ax: plt.Axes | None = None) -> plt.Axes:
    """The wheels commands the robot drew, (l, r) as in Figure 1, marked by the name a person
    would give each command (the ground truth the method never sees)."""
    from .naming import MOTIONS, name_command

    if ax is None:
        _, ax = plt.subplots(figsize=(6.2, 5.2), dpi=80)
    w = es.indices("wheels")
    names = np.array([name_command(r, l) for r, l in es.params[w]])
    for j, motion in enumerate(MOTIONS):
        mine = names == motion
        if np.any(mine):
            ax.scatter(es.params[w][mine, 1], es.params[w][mine, 0], s=30, color=OKABE_ITO[j], edgecolor="black",
                       linewidth=0.4, marker=MARKERS[j], label=f"{motion} ({mine.sum()})")  # fmt: skip
    lo, hi = es.meta.get("param_range", [-100.0, 200.0])
    ax.plot([lo, hi], [lo, hi], ls=":", color="#777777", lw=1)
    ax.axhline(0, color="#dddddd", lw=0.8, zorder=0)
    ax.axvline(0, color="#dddddd", lw=0.8, zorder=0)
    ax.set_aspect("equal")
    ax.set_xlabel("left wheel speed l (mm/s)")
    ax.set_ylabel("right wheel speed r (mm/s)")
    ax.set_title(f"The {len(w)} wheels commands, named by what they should do")
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    return ax
