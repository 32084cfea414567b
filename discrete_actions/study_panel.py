"""Notebook 10's panel over the committed study: pick a factor and a measure, see the distributions.

``StudyPanel(rows)`` (rows from ``study.read``) draws, for every level of the chosen factor
(engine/metric, k, L or G, the others at the defaults), the chosen measure over the data seeds
for both methods: a box per method and level with every seed as a dot. It only reads the
committed results: nothing is computed but medians, so it redraws at once.

``figure(rows, factor, measure)`` is the drawing itself, usable without widgets.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from . import study
from .checks import DiscreteActionsError, check_choice
from .files import package_dir

MEASURES = {"actions": "actions", "distinct names": "names", "experience purity": "experience_purity",
            "recall": "recall", "Holm survivors": "holm"}  # fmt: skip
FACTORS = ("engine/metric", "k", "L", "G")
COLOURS = ("#8fb8de", "#f4b183")


def committed_results() -> Path:
    """The study's committed results.csv: shipped with the package, or docs/study/ of the checkout."""
    path = package_dir("study") / "results.csv"
    if path.exists():
        return path
    raise DiscreteActionsError("the study's results.csv is not found: run `make study` in the repository")


def values(rows: Sequence[study.Row], factor: str, measure: str) -> list[tuple[str, dict[str, list[float]]]]:
    """[(level, {method: the measure per data seed})] for every level of ``factor``."""
    factor = check_choice("factor", factor, FACTORS)
    measure = check_choice("measure", measure, tuple(MEASURES))
    out = []
    for f, level, fixed in study.factor_levels(rows):
        if f != factor:
            continue
        per = {}
        for method in study.METHODS:
            v = [getattr(r, MEASURES[measure]) for r in study.at(rows, method=method, **fixed)]
            per[method] = [float(x) for x in v if x is not None and not np.isnan(x)]
        out.append((level, per))
    if not out:
        raise DiscreteActionsError(f"the results hold no level of factor {factor!r}")
    return out


def figure(rows: Sequence[study.Row], factor: str = "k", measure: str = "actions", ax=None):
    """Boxes of ``measure`` per level of ``factor``, both methods, every data seed a dot."""
    import matplotlib.pyplot as plt

    data = values(rows, factor, measure)
    from . import style

    alone = ax is None
    if ax is None:
        _, ax = plt.subplots(figsize=(8.4, 4.0), dpi=style.DPI)
    rng = np.random.default_rng(0)  # the dots' jitter only
    for j, method in enumerate(study.METHODS):
        pos = np.arange(len(data)) + (j - 0.5) * 0.36
        vals = [per[method] for _, per in data]
        ax.boxplot([v if v else [np.nan] for v in vals], positions=pos, widths=0.3, patch_artist=True,
                   manage_ticks=False, boxprops={"facecolor": COLOURS[j]}, showfliers=False)  # fmt: skip
        for p, v in zip(pos, vals):
            ax.plot(p + rng.uniform(-0.08, 0.08, len(v)), v, ".", color="0.25", ms=3)
    ax.set_xticks(np.arange(len(data)), [lv for lv, _ in data])
    ax.set_xlabel(factor)
    ax.set_ylabel(f"{measure} (one dot per data seed)")
    ax.legend([plt.Rectangle((0, 0), 1, 1, fc=c) for c in COLOURS], study.METHODS, fontsize=style.SMALL,
              loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0, title="method",
              title_fontsize=style.SMALL)  # fmt: skip
    if alone:
        ax.figure.tight_layout()
    return ax


def summary(rows: Sequence[study.Row], factor: str, measure: str) -> str:
    """One line per level: the median [min, max] per method (what the panel's message shows)."""
    parts = []
    for level, per in values(rows, factor, measure):
        cells = ", ".join(f"{m} {study.dist(v, 2 if measure in ('experience purity', 'recall') else 0)}"
                          for m, v in per.items())  # fmt: skip
        parts.append(f"{factor} {level}: {cells}")
    return "; ".join(parts)


def StudyPanel(rows: Sequence[study.Row] | None = None):  # noqa: N802 -- builds a widgets.Panel
    """The panel: a factor and a measure; the figure and the medians redraw on every change."""
    import ipywidgets as w

    from . import widgets
    from .widgets import Panel

    rows = study.read(committed_results()) if rows is None else rows
    controls = {
        "factor": w.Dropdown(options=FACTORS, value="k", description="factor"),
        "measure": w.Dropdown(options=tuple(MEASURES), value="actions", description="measure"),
    }

    def draw(v: dict) -> str:
        ax = figure(rows, v["factor"], v["measure"])
        widgets._show(ax.figure)  # noqa: SLF001 -- the panels' one way to show a figure, at its own dpi
        return summary(rows, v["factor"], v["measure"])

    return Panel(controls, draw)
