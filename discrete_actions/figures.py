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
colour (its motion name's) and one marker (its own) everywhere, from ``style``: Okabe-Ito
colours plus distinct shapes, for colour-blind readers.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Rectangle
from matplotlib.ticker import MaxNLocator

from . import style
from .checks import DiscreteActionsError
from .config import band_label
from .experiences import ExperienceSet
from .pipeline import Result
from .plots import axes_or_new
from .robot import CHANNELS


def centroid_style(c: int, name: str = "") -> dict:
    """The colour (of its motion ``name``) and marker (its own) of centroid ``c`` in every
    figure: ``style.centroid_style``, kept here for older callers."""
    return style.centroid_style(c, name)


def _style(result: Result, c: int) -> dict:
    return style.centroid_style(c, result.outcome_labels[c])


def figure1(result: Result, es: ExperienceSet, ax: plt.Axes | None = None, centroid: int | None = None) -> plt.Figure:
    """Scatter of the wheels experiences' parameters labelled by distinctive centroid (paper 2.3).

    By default each run is marked by its most significant distinctive centroid. With
    ``centroid`` the picture is about that one centroid: the runs selected for it (at the
    result's ``experience_alpha``) in its colour and marker, every other run grey."""
    fig, ax = axes_or_new(ax, (7.6, 5.4))
    w = result.wheels
    params = result.check_data(es).params[w]
    tested = sorted(result.tests)
    labels = result.outcome_labels
    if centroid is None:
        best = result.distinctive.best(tested)[w]
        groups = [(c, best == c) for c in tested]
        rest, rest_label = best < 0, "not distinctive"
    else:
        if centroid not in range(len(labels)):
            raise DiscreteActionsError(f"centroid must be in [0, {len(labels) - 1}], got {centroid!r}")
        mine = result.distinctive.selected[w, centroid]
        groups = [(centroid, mine)]
        rest, rest_label = ~mine, f"not selected for C{centroid}"
    ax.scatter(params[rest, 1], params[rest, 0], s=16, color=style.NOT_SELECTED, label=f"{rest_label} ({rest.sum()})",
               zorder=2)  # fmt: skip
    for c, mine in groups:
        if np.any(mine):
            ax.scatter(
                params[mine, 1], params[mine, 0], s=50, edgecolor="black", linewidth=0.5,
                label=f"C{c}: {labels[c]} ({mine.sum()})", zorder=3, **_style(result, c),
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
    what = "marked by distinctive outcome" if centroid is None else f"selected for C{centroid}"
    ax.set_title(f"Figure 1 ({result.config.method_label} method):\nwheels experiences, {what}\n"
                 f"(experience alpha = {result.config.experience_alpha})", fontsize=style.TEXT)  # fmt: skip
    ax.legend(fontsize=style.SMALL, loc="upper left", bbox_to_anchor=(1.02, 1.0), title="centroid (runs)",
              title_fontsize=style.SMALL, borderaxespad=0)  # fmt: skip
    fig.tight_layout()
    return fig


def figure1_side_by_side(results: Sequence[Result], es: ExperienceSet) -> plt.Figure:
    """``figure1`` of several results (notebook 06: the paper's method and the default), one
    above the other (side by side they would be too wide for a notebook) on shared wheel-speed
    axes, so the panels compare point for point."""
    fig, axes = plt.subplots(len(results), 1, figsize=(7.6, 5.4 * len(results)), dpi=style.DPI, squeeze=False,
                             sharex=True, sharey=True)  # fmt: skip
    for ax, result in zip(axes[:, 0], results):
        figure1(result, es, ax=ax)
    fig.tight_layout()
    return fig


def selection_counts(result: Result, ax: plt.Axes | None = None) -> plt.Figure:
    """How many wheels experiences are distinctive for each centroid at the result's
    ``experience_alpha`` (paper 2.3): the m of each centroid's action test (notebook 06)."""
    fig, ax = axes_or_new(ax, (6.0, 3.6))
    sel = result.distinctive.selected[result.wheels]
    counts = sel.sum(axis=0)
    k = len(counts)
    labels = result.outcome_labels
    for c in range(k):
        s = _style(result, c)
        ax.bar(c, counts[c], 0.7, color=s["color"], edgecolor="black", linewidth=0.5)
        ax.plot(c, counts[c] + 0.04 * max(1, counts.max()) + 0.5, ls="none", ms=8, mec="black", mew=0.5,
                **s)  # fmt: skip
        ax.text(c, counts[c] / 2, f"{counts[c]}", ha="center", va="center", fontsize=style.SMALL,
                color="white" if counts[c] > 0.15 * max(1, counts.max()) else "black")  # fmt: skip
    ax.set_xticks(range(k), [f"C{c}\n{lab}" for c, lab in enumerate(labels)], fontsize=style.SMALL)
    ax.set_ylim(0, 1.2 * max(1, counts.max()) + 1)
    ax.yaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_ylabel("wheels runs selected (m)")
    ax.set_title(f"experience alpha = {result.config.experience_alpha}: {int(sel.any(axis=1).sum())} of "
                 f"{len(result.wheels)} runs selected, {int(sel.sum())} (run, centroid) pairs",
                 fontsize=style.TEXT)  # fmt: skip
    fig.tight_layout()
    return fig


def _p_text(result: Result, a) -> str:
    """An action's p, and whether it is the floor 1/(R + 1) (no randomization reached D)."""
    floor = 1 / (result.config.randomizations + 1)
    raw = result.tests[a.centroid].p_value
    text = f"p = {a.p_value:.2g}"
    if np.isclose(raw, floor):
        text += " (floor)" if np.isclose(a.p_value, floor) else " (raw p at floor)"
    return text


def figure2(result: Result, max_cols: int = 3) -> plt.Figure:
    """One panel per discrete action: p(C | cell), significant cells outlined (paper 3.2)."""
    acts = result.actions
    if not acts:
        fig, ax = plt.subplots(figsize=(5, 2), dpi=style.DPI)
        ax.axis("off")
        ax.text(0.5, 0.5, "no significant discrete action\nat these settings", ha="center", va="center",
                fontsize=style.TITLE)  # fmt: skip
        return fig
    cols = min(max_cols, len(acts))
    rows = math.ceil(len(acts) / cols)
    # A fixed layout (not "constrained"): the widgets redraw this figure, and the layout
    # engine was most of the drawing time.
    width, height = 2.6 * cols + 1.8, 3.1 * rows + 1.9
    fig, axes = plt.subplots(rows, cols, figsize=(width, height), squeeze=False, dpi=style.DPI, sharex=True,
                             sharey=True)  # fmt: skip
    fig.subplots_adjust(
        left=0.95 / width,
        right=1 - 1.25 / width,
        bottom=0.6 / height,
        top=1 - 1.95 / height,
        wspace=0.25,
        hspace=0.75,
    )
    grid = result.grid
    G, lo, hi = grid.G, grid.lo, grid.hi
    cell_w = (hi - lo) / G
    floor = False
    for i, (ax, a) in enumerate(zip(axes.flat, acts)):
        rate = result.tests[a.centroid].rate.reshape(G, G)  # rows: r, columns: l
        im = ax.imshow(rate, origin="lower", extent=(lo, hi, lo, hi), cmap="Greys", vmin=0, vmax=1)
        ax.xaxis.set_major_locator(MaxNLocator(4, steps=[1, 2, 5, 10]))  # few ticks: the panels are narrow
        ax.yaxis.set_major_locator(MaxNLocator(4, steps=[1, 2, 5, 10]))
        for cell in a.cells:
            ax.add_patch(Rectangle((cell.l[0], cell.r[0]), cell_w, cell_w, fill=False, edgecolor="#D55E00", lw=2.5))
        ax.plot([lo, hi], [lo, hi], ls=":", color="#0072B2", lw=1)
        # The centroid's own marker in its motion's colour, as in Figure 1 and the alphabet.
        ax.plot(lo + 0.07 * (hi - lo), hi - 0.07 * (hi - lo), ms=11, mec="black", mew=0.8, ls="none",
                **_style(result, a.centroid))  # fmt: skip
        p_text = _p_text(result, a)
        floor = floor or "floor" in p_text
        ax.set_title(f"{a.label} (C{a.centroid})\n{p_text}\noutcome: {a.outcome_label}", fontsize=style.TEXT)
        if i % cols == 0:
            ax.set_ylabel("right wheel r (mm/s)")
        if i + cols >= len(acts):  # the lowest panel of its column
            ax.set_xlabel("left wheel l (mm/s)")
            ax.xaxis.set_tick_params(labelbottom=True)
        else:
            ax.xaxis.set_tick_params(labelbottom=False)
    for ax in list(axes.flat)[len(acts) :]:
        ax.axis("off")
    cax = fig.add_axes((1 - 0.95 / width, 0.6 / height, 0.18 / width, 1 - 2.55 / height))
    fig.colorbar(im, cax=cax, label="p(C | cell)")
    cfg = result.config
    lines = [f"Figure 2 ({cfg.method_label} method): discrete actions",
             f"alpha = {cfg.alpha}, correction: {cfg.correction}, G = {grid.G}",
             "darker = outcome more likely; outlined = significant cell"]  # fmt: skip
    if floor:
        lines.append(f"floor: no randomization of R = {cfg.randomizations} reached D, so p is")
        lines.append(f"the smallest the test gives, 1/(R + 1) = {1 / (cfg.randomizations + 1):.2g}")
    fig.suptitle("\n".join(lines), fontsize=style.TEXT, y=1 - 0.1 / height, va="top")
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
    fig, ax = axes_or_new(ax, (9.4, 5.0))
    n = len(PIPELINE_STEPS)
    per_row = 3  # two rows of three: one row of six is too wide to read in a notebook
    for i, (name, what, nb) in enumerate(PIPELINE_STEPS):
        x, y = (i % per_row) * 2.2, 2.6 * (1 - i // per_row)
        colour = style.OKABE_ITO[i % len(style.OKABE_ITO)]
        ax.add_patch(plt.Rectangle((x, y + 0.9), 1.7, 1.0, facecolor=colour, alpha=0.3, edgecolor="black"))
        ax.text(x + 0.85, y + 1.4, name, ha="center", va="center", fontsize=style.TEXT, fontweight="bold")
        ax.text(x + 0.85, y + 0.5, what, ha="center", va="center", fontsize=style.SMALL)
        ax.text(x + 0.85, y + 2.1, f"notebook {nb}", ha="center", va="center", fontsize=style.SMALL, color="#555555")
        if i < n - 1 and i % per_row < per_row - 1:
            ax.annotate(
                "", xy=(x + 2.2, y + 1.4), xytext=(x + 1.7, y + 1.4), arrowprops={"arrowstyle": "->", "lw": 1.5}
            )
        elif i < n - 1:  # from the end of the first row to the start of the second
            ax.annotate("", xy=(0.85, y - 0.7), xytext=(x + 0.85, y + 0.9),
                        arrowprops={"arrowstyle": "->", "lw": 1.5, "connectionstyle": "arc3,rad=-0.1"})  # fmt: skip
    ax.text(3 * 2.2 - 0.5, -0.35, "notebook 08: checked against the simulator's truth\nand shuffled data",
            ha="right", va="center", fontsize=style.SMALL, color="#555555")  # fmt: skip
    ax.set_xlim(-0.2, 3 * 2.2 - 0.3)
    ax.set_ylim(-0.8, 5.1)
    ax.axis("off")
    ax.set_title("The method, step by step\n(the wheels parameters enter only at the last step)", fontsize=style.TITLE)
    fig.tight_layout()
    return fig


def dtw_alignment(x: np.ndarray, y: np.ndarray, band: int | None = None, channel: int = 3,
                  names: tuple[str, str] = ("x", "y")) -> plt.Figure:  # fmt: skip
    """How DTW (paper 2.2) matches two windows (L, d): the two series of one ``channel`` with the matched
    samples joined (left) and the warping path over the cost matrix (right). The path is
    DTW path over all channels (``dtw.path``, as tslearn's), with a Sakoe-Chiba ``band`` if given."""
    from . import dtw

    path, dist = dtw.path(x, y, band)
    euclid = float(np.linalg.norm(x - y))
    fig, (left, right) = plt.subplots(1, 2, figsize=(9.6, 4.4), dpi=style.DPI, gridspec_kw={"width_ratios": [1.6, 1]})
    t = np.arange(len(x))
    gap = 1.2 * (np.ptp(np.r_[x[:, channel], y[:, channel]]) or 1.0)
    for i, j in path[:: max(1, len(path) // 60)]:
        left.plot([i, j], [x[i, channel] + gap, y[j, channel]], color="#bbbbbb", lw=0.7, zorder=1)
    left.plot(t, x[:, channel] + gap, color=style.SERIES[0], lw=2, label=f"{names[0]} (raised by {gap:.2g})")
    left.plot(t, y[:, channel], color=style.SERIES[1], lw=2, label=names[1])
    left.set_xlabel("sample (10 ms each)")
    left.set_ylabel(f"{CHANNELS[channel].replace('_', ' ')} (scaled)")
    left.legend(fontsize=style.SMALL, loc="upper center", bbox_to_anchor=(0.5, -0.18), ncol=2)
    left.set_title(f"DTW = {dist:.2f}, Euclidean = {euclid:.2f}\n(grey: matched samples)", fontsize=style.TEXT)
    cost = ((x[:, None, :] - y[None, :, :]) ** 2).sum(axis=-1)
    im = right.imshow(cost, origin="lower", cmap="Greys", aspect="equal")
    fig.colorbar(im, ax=right, label="squared distance", shrink=0.85)
    p = np.array(path)
    right.plot(p[:, 1], p[:, 0], color=style.SERIES[1], lw=2)
    if band is not None:
        right.plot(t, t + band, color=style.SERIES[0], ls="--", lw=1)
        right.plot(t, t - band, color=style.SERIES[0], ls="--", lw=1)
        right.set_xlim(-0.5, len(y) - 0.5)
        right.set_ylim(-0.5, len(x) - 0.5)
    right.set_xlabel(f"sample of {names[1]}")
    right.set_ylabel(f"sample of {names[0]}")
    right.set_title(f"warping path over the cost matrix\n({band_label(band)})", fontsize=style.TEXT)
    fig.tight_layout()
    return fig


CENTROID_ROWS = (
    ("heading\nchange (deg)", (0,)),
    ("wheels r, l\n(mm/s)", (1, 2)),
    ("translational\n(mm/s)", (3,)),
    ("rotational\n(deg/s)", (4,)),
)


def centroids(result: Result, max_cols: int = 4) -> plt.Figure:
    """The alphabet drawn as the sensor patterns it is (paper 2.2): one column per centroid,
    one row per kind of channel, in physical units, each named by its measured velocities and
    drawn in its name's colour (``style``), its marker beside its name."""
    phys = result.centroids_physical
    k, L = phys.shape[:2]
    cols = min(k, max_cols)
    blocks = math.ceil(k / cols)
    width, height = 1.9 * cols + 1.5, 6.0 * blocks + 0.6
    fig, axes = plt.subplots(4 * blocks, cols, figsize=(width, height), dpi=style.DPI, squeeze=False, sharex=True,
                             sharey="row")  # fmt: skip
    t = np.arange(L) * 10  # ms
    labels = result.outcome_labels
    for c in range(blocks * cols):
        b, j = divmod(c, cols)
        for row, (name, channels) in enumerate(CENTROID_ROWS):
            ax = axes[4 * b + row, j]
            if c >= k:
                ax.axis("off")
                continue
            s = _style(result, c)
            for ch, ls in zip(channels, ("-", "--")):
                ax.plot(t, phys[c, :, ch], color=s["color"], ls=ls, lw=1.8)
            ax.axhline(0, color="#cccccc", lw=0.6, zorder=0)
            if row == 0:
                ax.set_title(f"C{c}\n{labels[c]}", fontsize=style.SMALL)
                # The centroid's marker (as in Figures 1 and 2), in the heading panel's corner.
                ax.plot(0.88, 0.85, transform=ax.transAxes, ls="none", ms=8, mec="black", mew=0.5, **s)
            if j == 0:
                ax.set_ylabel(name, fontsize=style.SMALL)
            if row == 3:
                ax.set_xlabel("time (ms)", fontsize=style.SMALL)
            ax.tick_params(labelsize=style.SMALL)
    fig.suptitle(f"The alphabet: k = {k} centroids of L = {L} samples (dashed: left wheel)", fontsize=style.TITLE)
    fig.subplots_adjust(left=1.25 / width, right=1 - 0.15 / width, top=1 - 0.75 / height, bottom=0.55 / height,
                        hspace=0.3, wspace=0.35)  # fmt: skip
    return fig


def token_strip(result: Result, es: ExperienceSet, i: int) -> plt.Figure:
    """Experience ``i`` of ``es`` (the set ``result`` was found in) written in the alphabet: its
    velocities, and below them the strip of centroid labels of its windows (paper 2.2,
    tokenizing), each token in its centroid's motion colour."""
    e = result.check_data(es).experience(i)
    L = result.config.L
    stride = result.config.stride or L
    mine = result.window_labels[result.window_owner == i]
    t = np.arange(len(e.samples)) * es.dt
    fig, (top, strip) = plt.subplots(2, 1, figsize=(9.6, 4.6), dpi=style.DPI, sharex=True,
                                     gridspec_kw={"height_ratios": [3, 1]})  # fmt: skip
    # Two units, two axes: translational in mm/s on the left, rotational in deg/s on the right.
    top.plot(t, e.samples[:, 3], color=style.SERIES[0], lw=1.2)
    top.set_ylabel("translational (mm/s)", color=style.SERIES[0])
    top.tick_params(axis="y", colors=style.SERIES[0])
    rot = top.twinx()
    rot.plot(t, e.samples[:, 4], color=style.SERIES[1], lw=1.2)
    rot.set_ylabel("rotational (deg/s)", color=style.SERIES[1])
    rot.tick_params(axis="y", colors=style.SERIES[1])
    top.axhline(0, color="#cccccc", lw=0.6)
    params = "" if e.controller != "wheels" else f"(r={e.params[0]:.0f}, l={e.params[1]:.0f})"
    top.set_title(f"experience {i}: {e.controller}{params}, {len(mine)} tokens", fontsize=style.TEXT)
    labels = result.outcome_labels
    for w, c in enumerate(mine):
        x0 = w * stride * es.dt
        colour = _style(result, int(c))["color"]
        strip.add_patch(Rectangle((x0, 0), L * es.dt, 1, color=colour, ec="white", lw=0.5))
        strip.text(x0 + L * es.dt / 2, 0.5, f"{c}", ha="center", va="center", fontsize=style.SMALL,
                   color="white" if colour in ("#000000", "#0072B2", "#D55E00", "#009E73") else "black")  # fmt: skip
    shown = sorted({int(c) for c in mine})
    strip.legend(
        [Rectangle((0, 0), 1, 1, color=_style(result, c)["color"]) for c in shown],
        [f"C{c} {labels[c]}" for c in shown], fontsize=style.SMALL, loc="upper left", bbox_to_anchor=(1.01, 1.6),
        title="token", title_fontsize=style.SMALL, borderaxespad=0,
    )  # fmt: skip
    strip.set_ylim(0, 1)
    strip.set_yticks([])
    strip.set_xlabel("time (s)")
    strip.set_ylabel("token", fontsize=style.SMALL)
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
    fig, ax = axes_or_new(ax, (min(style.MAX_WIDTH, max(7.5, 0.95 * k + 3)), 4.0))
    ax.bar(x - 0.2, inside, 0.4, color="#0072B2", label=f"p(C | {name})")
    ax.bar(x + 0.2, outside, 0.4, color="#bbbbbb", label=f"p(C | not {name})")
    top = max(inside.max(), outside.max())
    for c in range(k):
        ax.text(c, top * 1.08, signs[c].replace("-", "\u2212"), ha="center", fontsize=13, fontweight="bold",
                color={"+": "#009E73", "-": "#D55E00"}.get(signs[c], "#777777"))  # fmt: skip
    ax.set_ylim(0, top * 1.22)
    ax.set_xticks(x, [f"C{c}\n{lab}" for c, lab in enumerate(result.outcome_labels)], fontsize=style.SMALL,
                  rotation=0 if k <= 7 else 35, ha="center" if k <= 7 else "right")  # fmt: skip
    ax.set_ylabel("share of windows")
    cfg = result.config
    ax.set_title(f"Outcomes of {name} ({cfg.test} test, alpha = {cfg.alpha}):\n+ caused, \u2212 avoided, 0 neutral",
                 fontsize=style.TEXT)  # fmt: skip
    ax.legend(fontsize=style.SMALL, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0)
    fig.tight_layout()
    return fig


def null_distribution(
    result: Result, centroid: int, ax: plt.Axes | None = None, title: str | None = None
) -> plt.Figure:
    """The randomization distribution of D for one centroid, with the observed D (paper 2.4).
    ``title`` goes before the panel's own title (which gives m and p)."""
    t = result.tests[centroid]
    alone = ax is None
    fig, ax = axes_or_new(ax, (6.0, 3.8))
    if t.m == 0:
        ax.text(0.5, 0.5, f"C{centroid}: no distinctive wheels experience", ha="center", va="center",
                fontsize=style.TEXT)  # fmt: skip
        ax.axis("off")
        return fig
    s = _style(result, centroid)
    ax.hist(t.null_D, bins=40, color="#bbbbbb", edgecolor="white", label=f"{len(t.null_D)} randomizations")
    ax.axvline(t.D, color=s["color"], lw=2.5, label=f"observed D = {t.D:.2f}")
    ax.set_xlabel("D (nats)")
    ax.set_ylabel("randomizations")
    floor = 1 / (len(t.null_D) + 1)
    p = f"p = {t.p_value:.2g}" + (" (floor 1/(R + 1))" if np.isclose(t.p_value, floor) else "")
    own = f"C{centroid} ({result.outcome_labels[centroid]}): m = {t.m},\n{p}"
    ax.set_title(own if title is None else f"{title}: {own}", fontsize=style.TEXT)
    ax.legend(fontsize=style.SMALL, loc="upper center", bbox_to_anchor=(0.5, -0.22), ncol=2)
    if alone:
        fig.tight_layout()
    return fig


def null_distributions(results: dict[str, Result], centroid: int) -> plt.Figure:
    """``null_distribution`` of ``centroid`` side by side for several results, each panel
    titled by its key (notebook 07: the real parameters beside shuffled ones), on one D axis."""
    fig, axes = plt.subplots(1, len(results), figsize=(min(style.MAX_WIDTH, 4.8 * len(results)), 4.4), dpi=style.DPI,
                             squeeze=False,
                             sharex=True)  # fmt: skip
    for ax, (name, result) in zip(axes[0], results.items()):
        null_distribution(result, centroid, ax=ax, title=name)
    fig.tight_layout()
    return fig


def inertia(ks: Sequence[int], inertias: Sequence[float], ax: plt.Axes | None = None) -> plt.Figure:
    """The DTW k-means inertia against the number of centroids k (paper 2.2: choosing k)."""
    fig, ax = axes_or_new(ax, (5.5, 3.5))
    ax.plot(ks, inertias, "o-", color="#0072B2")
    ax.set_xlabel("k (centroids)")
    ax.set_ylabel("inertia")
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))
    ax.set_title("DTW k-means inertia against k", fontsize=style.TEXT)
    fig.tight_layout()
    return fig


def null_counts(found: dict[str, np.ndarray], real: dict[str, int] | None = None) -> plt.Figure:
    """How many actions each shuffled data set gave, per correction (one histogram each), with
    the number the real data give under the same correction."""
    fig, axes = plt.subplots(1, len(found), figsize=(min(style.MAX_WIDTH, 3.2 * len(found)), 3.9), dpi=style.DPI,
                             sharey=True,
                             sharex=True, squeeze=False)  # fmt: skip
    real = real or {}
    top = max(int(max(v.max() for v in found.values())), *real.values(), 1)
    for ax, (corr, counts) in zip(axes[0], found.items()):
        bins = np.arange(top + 2) - 0.5
        ax.hist(counts, bins=bins, color="#56B4E9", edgecolor="white", label="shuffled data")
        ax.set_xticks(range(top + 1))
        ax.set_xlabel("actions found")
        ax.set_title(f"correction: {corr}\n{np.mean(counts > 0):.0%} of shuffles find any", fontsize=style.TEXT)
        if corr in real:
            ax.axvline(real[corr], color="#D55E00", lw=2, ls="--", label=f"real data: {real[corr]}")
        ax.legend(fontsize=style.SMALL, loc="upper center", bbox_to_anchor=(0.5, -0.25), ncol=1)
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
    fig, grid = plt.subplots(2, 2, figsize=(9.4, 2 * (0.5 * len(methods) + 1.6) + 0.5), dpi=style.DPI)
    axes = grid.reshape(1, -1)  # the four measures in reading order
    rng = np.random.default_rng(0)  # jitter only, so that equal values stay visible
    for ax, (field, text) in zip(axes[0], SWEEP_MEASURES):
        for y, m in enumerate(methods):
            vals = np.array([np.nan if getattr(r, field) is None else getattr(r, field) for r in mine if r.method == m])
            vals = vals[np.isfinite(vals)]
            colour = style.OKABE_ITO[y % len(style.OKABE_ITO)]
            ax.scatter(vals, y + rng.uniform(-0.12, 0.12, len(vals)), s=30, color=colour, edgecolor="black",
                       linewidth=0.4, zorder=3)  # fmt: skip
            if len(vals):
                ax.plot([np.median(vals)] * 2, [y - 0.3, y + 0.3], color="black", lw=2, zorder=4)
        ax.set_yticks(range(len(methods)), methods if ax in (axes[0, 0], axes[0, 2]) else [""] * len(methods))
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
    fig.suptitle(f"The methods over {seeds} data seeds ({what}; bar: median)", fontsize=style.TITLE)
    fig.tight_layout()
    return fig
