"""Text reports: what ``reproduce`` writes (actions.json, the two figures, summary.md), the
lines the panels print under a figure, and ``describe``, an experience set in a table (what the
``summary`` and ``simulate`` commands print, notebook 02 shows).
"""

from __future__ import annotations

import io
import json
from dataclasses import asdict
from pathlib import Path

import numpy as np

from .experiences import ExperienceSet
from .files import atomic_write, write_text
from .pipeline import Result


def describe(es: ExperienceSet) -> str:
    """Counts, durations and per-controller mean velocities of ``es``, as Markdown."""
    lines = [
        f"Experience set (seed {es.seed}): {es.n} experiences, "
        f"{es.durations.sum() / 60:.1f} min of robot time, {len(es.samples)} samples every "
        f"{es.dt * 1000:.0f} ms.",
        "",
        "| controller | runs | mean duration (s) | mean abs. translational v (mm/s) "
        "| mean abs. rotational v (deg/s) | still (%) |",
        "|---|---|---|---|---|---|",
    ]
    for name, count in es.counts().items():
        if count == 0:
            continue
        idx = es.indices(name)
        rows = np.concatenate([np.arange(es.offsets[i], es.offsets[i + 1]) for i in idx])
        v = np.abs(es.samples[rows, 3])
        w = np.abs(es.samples[rows, 4])
        still = np.mean((v < 20) & (w < 5)) * 100
        cells = [
            name,
            count,
            f"{es.durations[idx].mean():.1f}",
            f"{v.mean():.0f}",
            f"{w.mean():.1f}",
            f"{still:.0f}",
        ]
        lines.append("| " + " | ".join(map(str, cells)) + " |")
    return "\n".join(lines)


def to_dict(result: Result, data: str | None = None) -> dict:
    """The result as plain JSON-ready data (the actions.json schema)."""
    ct = result.centroid_tests
    labels = result.outcome_labels
    centroids = []
    for c in range(result.alphabet.k):
        entry: dict = {"id": c, "outcome_label": labels[c]}
        for i, name in enumerate(ct.controllers):
            entry[name] = {"sign": str(result.signs[i, c]), "p_value": float(ct.p[i, c]), "d": float(ct.d[i, c])}
        centroids.append(entry)
    actions = [
        {
            "controller": a.controller,
            "centroid": a.centroid,
            "p_value": a.p_value,
            "D": a.D,
            "n_experiences": a.n_experiences,
            "label": a.label,
            "outcome_label": a.outcome_label,
            "labels_agree": a.agree,
            "purity": a.purity,
            "cells": [{"r": list(c.r), "l": list(c.l), "p_value": c.p_value, "name": c.name} for c in a.cells],
        }
        for a in result.actions
    ]
    config = asdict(result.config) | ({"data": data} if data else {})
    return {"config": config, "centroids": centroids, "actions": actions, "notes": list(result.notes)}


def actions_line(result: Result) -> str:
    """One line: how many actions, and their names (what the panels print under a figure)."""
    acts = result.actions
    cfg = result.config
    if not acts:
        return f"No significant discrete action at alpha = {cfg.alpha} (correction: {cfg.correction})."
    names = ", ".join(f"{a.label} (C{a.centroid}, p = {a.p_value:.2g})" for a in acts)
    motions = len({a.label for a in acts})
    return (
        f"{len(acts)} action{'s' if len(acts) != 1 else ''}, {motions} different motion{'s' if motions != 1 else ''}"
        f" at alpha = {cfg.alpha} (correction: {cfg.correction}): {names}."
    )


def outcome_table(result: Result) -> str:
    """Sign and p-value per controller (rows) and centroid (columns), as plain text."""
    ct = result.centroid_tests
    k = ct.p.shape[1]
    lines = [f"{'':11s}" + "".join(f"{'C' + str(c):>14s}" for c in range(k))]
    for i, name in enumerate(ct.controllers):
        lines.append(f"{name:11s}" + "".join(f"{result.signs[i, c]} ({ct.p[i, c]:.2g})".rjust(14) for c in range(k)))
    lines.append(f"{'outcome':11s}" + "".join(f"{lab:>14s}" for lab in result.outcome_labels))
    return "\n".join(lines)


def summary_markdown(result: Result, es: ExperienceSet) -> str:
    """A short readable report of ``result``."""
    cfg = result.config
    acts = result.actions
    lines = [
        "# Discrete actions found",
        "",
        f"Data: {es.n} experiences ({', '.join(f'{v} {k}' for k, v in es.counts().items())}), seed {es.seed}. "
        f"Settings: L = {cfg.L}, M = {cfg.M}, k = {cfg.k}, band = {cfg.band or 'none (full DTW)'}, "
        f"grid = {cfg.grid} x {cfg.grid}, alpha = {cfg.alpha}, experience alpha = {cfg.experience_alpha}, "
        f"correction = {cfg.correction}, screen = {cfg.screen}, R = {cfg.randomizations}.",
        "",
    ]
    if acts:
        names = sorted({a.label for a in acts})
        agree = sum(a.agree for a in acts)
        lines += [
            f"**{len(acts)} significant wheels actions** (p < {cfg.alpha}), {len(names)} different motions "
            f"({', '.join(names)}); command and outcome names agree for {agree} of {len(acts)}; "
            f"mean cell purity {sum(a.purity for a in acts) / len(acts):.0%}.",
            "",
            "| action (from commands) | outcome (from centroid) | centroid | p | D | experiences | cells |",
            "|---|---|---|---|---|---|---|",
        ]
        for a in acts:
            cells = "; ".join(f"r {c.r[0]:g}..{c.r[1]:g}, l {c.l[0]:g}..{c.l[1]:g}" for c in a.cells)
            lines.append(
                f"| {a.label} | {a.outcome_label} | C{a.centroid} | {a.p_value:.2g} | {a.D:.2f} "
                f"| {a.n_experiences} | {cells} |"
            )
    else:
        lines.append("**No significant discrete action** at these settings.")
    lines += ["", "## Centroids (distinctive outcomes per controller)", ""]
    ct = result.centroid_tests
    lines.append("| centroid | outcome | " + " | ".join(ct.controllers) + " |")
    lines.append("|---|---|" + "---|" * len(ct.controllers))
    for c, label in enumerate(result.outcome_labels):
        signs = [f"{result.signs[i, c]} (p = {ct.p[i, c]:.2g})" for i in range(len(ct.controllers))]
        lines.append(f"| C{c} | {label} | " + " | ".join(signs) + " |")
    if result.notes:
        lines += ["", "Notes:", *[f"- {n}" for n in result.notes]]
    lines += ["", "![Figure 1](figure1.png)", "", "![Figure 2](figure2.png)", ""]
    return "\n".join(lines)


def save_figure(fig, path: Path) -> None:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110, bbox_inches="tight")
    with atomic_write(path) as f:
        f.write(buf.getvalue())


def write(result: Result, es: ExperienceSet, out: Path, data: str | None = None) -> list[Path]:
    """Write actions.json, figure1.png, figure2.png and summary.md into ``out``."""
    import matplotlib.pyplot as plt

    from . import figures

    out.mkdir(parents=True, exist_ok=True)
    paths = [write_text(out / "actions.json", json.dumps(to_dict(result, data), indent=2) + "\n")]
    for name, fig in (("figure1.png", figures.figure1(result, es)), ("figure2.png", figures.figure2(result))):
        save_figure(fig, out / name)
        plt.close(fig)
        paths.append(out / name)
    paths.append(write_text(out / "summary.md", summary_markdown(result, es)))
    return paths
