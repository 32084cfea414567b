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
    width = (hi - lo) / G
    for i, (ax, a) in enumerate(zip(axes.flat, acts)):
        rate = result.tests[a.centroid].rate.reshape(G, G)  # rows: r, columns: l
        im = ax.imshow(rate, origin="lower", extent=(lo, hi, lo, hi), cmap="Greys", vmin=0, vmax=1)
        for cell in a.cells:
            ax.add_patch(Rectangle((cell.l[0], cell.r[0]), width, width, fill=False, edgecolor="#D55E00", lw=2.5))
        ax.plot([lo, hi], [lo, hi], ls=":", color="#56B4E9", lw=1)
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
