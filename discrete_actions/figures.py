"""Pictures of the method: its steps and what it found, mostly from a pipeline ``Result``.

The paper's two figures: Figure 1 (paper 2.3), the wheels experiences' (left, right) wheel
speeds, each distinctive one marked by its most significant outcome centroid; Figure 2 (paper
3.2), for each discrete action, p(C | cell) on the grid (darker = more likely), its significant
cells outlined. Beside them, one picture per step for the notebooks: the method as a diagram,
a DTW alignment, the alphabet and its inertia, an experience as tokens, the outcome shares, a
randomization distribution, the null counts.

The split with ``plots``: that module draws the robot, its world and its runs (the simulator
and the recorded data); this one draws the method. Every public function returns the
matplotlib ``Figure`` and takes an ``ax`` when it draws a single panel. Each centroid keeps one
colour and one marker everywhere (Okabe-Ito colours plus distinct shapes, for colour-blind
readers).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Rectangle
from matplotlib.ticker import MaxNLocator

from .config import band_label
from .experiences import ExperienceSet
from .pipeline import Result
from .plots import MARKERS, OKABE_ITO, axes_or_new
from .robot import CHANNELS


def centroid_style(c: int) -> dict:
    """The colour and marker of centroid ``c`` in every figure."""
    return {"color": OKABE_ITO[c % len(OKABE_ITO)], "marker": MARKERS[c % len(MARKERS)]}


def figure1(result: Result, es: ExperienceSet, ax: plt.Axes | None = None) -> plt.Figure:
    """Scatter of the wheels experiences' parameters labelled by distinctive centroid."""
    fig, ax = axes_or_new(ax, (6.2, 5.6))
    w = result.wheels
    params = result.check_data(es).params[w]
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
    ax.set_title(f"Figure 1 ({result.config.method_label} method):\nwheels experiences, marked by distinctive outcome",
                 fontsize=10)  # fmt: skip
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
    fig.suptitle(f"Figure 2 ({result.config.method_label} method): discrete actions (darker = outcome more likely; "
                 "outlined = significant cell)", fontsize=10)  # fmt: skip
    return fig


# -- the notebooks' figures, one step of the paper each ------------------------------------------
PIPELINE_STEPS = (
    ("experiences", "120 runs of 3 controllers,\nsensors every 10 ms", "01-02"),
    ("L-sequences", "M windows of L samples,\nscaled channels", "04"),
    ("alphabet", "DTW k-means:\nk centroids", "03-04"),
    ("distinctive\noutcomes", "p(C | P) vs p(C | not P)", "05"),
    ("distinctive\nexperiences", "runs where C is\nover-represented", "06"),
    ("discrete\nactions", "grid of (r, l), KL test,\nsignificant cells", "07"),
)


def pipeline_diagram(ax: plt.Axes | None = None) -> plt.Figure:
    """The method as one picture: its steps left to right, with the notebook of each."""
    fig, ax = axes_or_new(ax, (12, 2.6), dpi=80)
    n = len(PIPELINE_STEPS)
    for i, (name, what, nb) in enumerate(PIPELINE_STEPS):
        x = i * 2.0
        ax.add_patch(plt.Rectangle((x, 0.9), 1.6, 1.0, facecolor=OKABE_ITO[i % 7], alpha=0.35, edgecolor="black"))
        ax.text(x + 0.8, 1.4, name, ha="center", va="center", fontsize=10, fontweight="bold")
        ax.text(x + 0.8, 0.55, what, ha="center", va="center", fontsize=8)
        ax.text(x + 0.8, 2.1, f"notebook {nb}", ha="center", va="center", fontsize=8, color="#555555")
        if i < n - 1:
            ax.annotate("", xy=(x + 2.0, 1.4), xytext=(x + 1.6, 1.4), arrowprops={"arrowstyle": "->", "lw": 1.5})
    ax.text(2 * n - 1.1, -0.15, "notebook 08: checked against the simulator's truth and shuffled data",
            ha="right", fontsize=8, color="#555555")  # fmt: skip
    ax.set_xlim(-0.2, 2 * n - 0.2)
    ax.set_ylim(-0.35, 2.4)
    ax.axis("off")
    ax.set_title("The method, step by step (the wheels parameters enter only at the last step)")
    return fig


def dtw_alignment(x: np.ndarray, y: np.ndarray, band: int | None = None, channel: int = 3,
                  names: tuple[str, str] = ("x", "y")) -> plt.Figure:  # fmt: skip
    """How DTW (paper 2.2) matches two windows (L, d): the two series of one ``channel`` with the matched
    samples joined (left) and the warping path over the cost matrix (right). The path is
    DTW path over all channels (``dtw.path``, as tslearn's), with a Sakoe-Chiba ``band`` if given."""
    from . import dtw

    path, dist = dtw.path(x, y, band)
    euclid = float(np.linalg.norm(x - y))
    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 3.8), dpi=80, gridspec_kw={"width_ratios": [2.2, 1]})
    t = np.arange(len(x))
    gap = 1.2 * (np.ptp(np.r_[x[:, channel], y[:, channel]]) or 1.0)
    for i, j in path[:: max(1, len(path) // 60)]:
        left.plot([i, j], [x[i, channel] + gap, y[j, channel]], color="#bbbbbb", lw=0.7, zorder=1)
    left.plot(t, x[:, channel] + gap, color="#0072B2", lw=2, label=f"{names[0]} (raised by {gap:.2g})")
    left.plot(t, y[:, channel], color="#D55E00", lw=2, label=names[1])
    left.set_xlabel("sample (10 ms each)")
    left.set_ylabel(f"{CHANNELS[channel].replace('_', ' ')} (scaled)")
    left.legend(fontsize=8, loc="upper left")
    left.set_title(f"DTW = {dist:.2f}, Euclidean = {euclid:.2f}  (grey: matched samples)", fontsize=10)
    cost = ((x[:, None, :] - y[None, :, :]) ** 2).sum(axis=-1)
    right.imshow(cost, origin="lower", cmap="Greys", aspect="equal")
    p = np.array(path)
    right.plot(p[:, 1], p[:, 0], color="#D55E00", lw=2)
    if band is not None:
        right.plot(t, t + band, color="#56B4E9", ls="--", lw=1)
        right.plot(t, t - band, color="#56B4E9", ls="--", lw=1)
        right.set_xlim(-0.5, len(y) - 0.5)
        right.set_ylim(-0.5, len(x) - 0.5)
    right.set_xlabel(f"sample of {names[1]}")
    right.set_ylabel(f"sample of {names[0]}")
    right.set_title(f"warping path over the cost matrix ({band_label(band)})", fontsize=10)
    fig.tight_layout()
    return fig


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


def token_strip(result: Result, es: ExperienceSet, i: int) -> plt.Figure:
    """Experience ``i`` of ``es`` (the set ``result`` was found in) written in the alphabet: its
    velocities, and below them the strip of centroid labels of its windows (paper 2.2,
    tokenizing)."""
    e = result.check_data(es).experience(i)
    L = result.config.L
    stride = result.config.stride or L
    mine = result.window_labels[result.window_owner == i]
    t = np.arange(len(e.samples)) * es.dt
    fig, (top, strip) = plt.subplots(2, 1, figsize=(9, 3.6), dpi=80, sharex=True, gridspec_kw={"height_ratios": [3, 1]})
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


def outcome_shares(result: Result, es: ExperienceSet, name: str = "wheels", ax: plt.Axes | None = None) -> plt.Figure:
    """p(C | controller ``name``) against p(C | not it) per centroid, over the windows of ``es``
    (the set ``result`` was found in), each marked +, - or 0 (paper 2.2)."""
    from .outcomes import shares

    inside, outside = shares(result.window_counts, result.check_data(es).controller, name)
    row = result.centroid_tests.controllers.index(name)
    signs = result.signs[row]
    k = len(inside)
    x = np.arange(k)
    fig, ax = axes_or_new(ax, (max(6.0, 0.8 * k + 2), 3.4), dpi=80)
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


def null_distribution(
    result: Result, centroid: int, ax: plt.Axes | None = None, title: str | None = None
) -> plt.Figure:
    """The randomization distribution of D for one centroid, with the observed D (paper 2.4).
    ``title`` goes before the panel's own title (which gives m and p)."""
    t = result.tests[centroid]
    fig, ax = axes_or_new(ax, (5.2, 3.2), dpi=80)
    if t.m == 0:
        ax.text(0.5, 0.5, f"C{centroid}: no distinctive wheels experience", ha="center", va="center")
        ax.axis("off")
        return fig
    style = centroid_style(centroid)
    ax.hist(t.null_D, bins=40, color="#bbbbbb", edgecolor="white")
    ax.axvline(t.D, color=style["color"], lw=2.5, label=f"observed D = {t.D:.2f}")
    ax.set_xlabel("D (nats)")
    ax.set_ylabel("randomizations")
    own = f"C{centroid} ({result.outcome_labels[centroid]}): m = {t.m}, p = {t.p_value:.2g}"
    if title is None:
        ax.set_title(own, fontsize=10)
    else:
        ax.set_title(f"{title}: {own}", fontsize=9)
    ax.legend(fontsize=8)
    return fig


def null_distributions(results: dict[str, Result], centroid: int) -> plt.Figure:
    """``null_distribution`` of ``centroid`` side by side for several results, each panel
    titled by its key (notebook 07: the real parameters beside shuffled ones)."""
    fig, axes = plt.subplots(1, len(results), figsize=(5.25 * len(results), 3.3), dpi=80, squeeze=False)
    for ax, (name, result) in zip(axes[0], results.items()):
        null_distribution(result, centroid, ax=ax, title=name)
    fig.tight_layout()
    return fig


def inertia(ks: Sequence[int], inertias: Sequence[float], ax: plt.Axes | None = None) -> plt.Figure:
    """The DTW k-means inertia against the number of centroids k (paper 2.2: choosing k)."""
    fig, ax = axes_or_new(ax, (5, 3), dpi=80)
    ax.plot(ks, inertias, "o-", color="#0072B2")
    ax.set_xlabel("k (centroids)")
    ax.set_ylabel("inertia")
    ax.set_title("DTW k-means inertia against k")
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


SWEEP_MEASURES = (
    ("actions", "actions found"),
    ("names", "distinct motion names"),
    ("experience_purity", "mean experience purity"),
    ("recall", "mean recall"),
)


def sweep_distributions(rows: Sequence, shuffle: int = 0) -> plt.Figure:
    """How the methods of a sweep (``sweep.run(...)`` rows) spread over its data seeds: one
    panel per measure (actions, distinct names, mean experience purity and recall against the
    world's truth, docs/method.md, "Naming"), one row of points per method, each point a (seed, setting).
    ``shuffle`` 0 is the real data; a shuffle's rows are the null data sets."""
    mine = [r for r in rows if r.shuffle == shuffle]
    methods = sorted({r.method for r in mine}, key=lambda m: (m != "paper", m))  # the paper's first
    fig, axes = plt.subplots(1, len(SWEEP_MEASURES), figsize=(3.1 * len(SWEEP_MEASURES), 0.6 * len(methods) + 2.2),
                             dpi=80, squeeze=False)  # fmt: skip
    rng = np.random.default_rng(0)  # jitter only, so that equal values stay visible
    for ax, (field, text) in zip(axes[0], SWEEP_MEASURES):
        for y, m in enumerate(methods):
            vals = np.array([np.nan if getattr(r, field) is None else getattr(r, field) for r in mine if r.method == m])
            vals = vals[np.isfinite(vals)]
            ax.scatter(vals, y + rng.uniform(-0.12, 0.12, len(vals)), s=30, color=OKABE_ITO[y % len(OKABE_ITO)],
                       edgecolor="black", linewidth=0.4, zorder=3)  # fmt: skip
            if len(vals):
                ax.plot([np.median(vals)] * 2, [y - 0.3, y + 0.3], color="black", lw=2, zorder=4)
        ax.set_yticks(range(len(methods)), methods if ax is axes[0, 0] else [""] * len(methods))
        ax.set_ylim(-0.6, len(methods) - 0.4)
        ax.set_xlabel(text)
        ax.grid(axis="x", color="#eeeeee", zorder=0)
        if field in ("experience_purity", "recall"):
            ax.set_xlim(-0.05, 1.05)
        else:  # counts: whole numbers from 0
            ax.xaxis.set_major_locator(MaxNLocator(integer=True))
            ax.set_xlim(left=-0.5)
    seeds = len({r.data_seed for r in mine})
    what = "real data" if shuffle == 0 else f"shuffle {shuffle}"
    fig.suptitle(f"The methods over {seeds} data seeds ({what}; bar: median)", fontsize=10)
    fig.tight_layout()
    return fig
