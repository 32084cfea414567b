"""Text reports: what ``reproduce`` writes (actions.json, the two figures, summary.md; for
``--method both`` one folder per method and one summary.md with the paper's method first), the
lines the panels print under a figure, and ``describe``, an experience set in a table (what the
``summary`` and ``simulate`` commands print, notebook 02 shows).
"""

from __future__ import annotations

import io
import json
from dataclasses import asdict
from pathlib import Path

import numpy as np

from .checks import DiscreteActionsError
from .config import METHOD_TEXT, METHODS, TESTS, Config, alphabet_label
from .experiences import ExperienceSet
from .files import atomic_write, write_set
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


SCHEMA = "discrete-actions/actions/2"  # 2: method, truth scores, survivors, cell_purity (purity an alias)
# Why the all-centroids method stands beside the paper's in a --method both summary.
EXTENSION_REASON = (
    "The paper screens the centroids by their window-level G-test, which treats the windows of one run as "
    "independent and is far too confident. The valid test randomizes over whole runs, and with {n_w} wheels runs "
    "of {n} it cannot reach p < {alpha} {limit} (outcomes.min_runs), "
    "so as a screen it lets almost nothing through. This extension sends every centroid to the KL test "
    "instead; the screen never looks at the parameters, so that test stays valid either way."
)


def _finite(x: float) -> float | None:
    """JSON has no NaN: a share with nothing to count is null."""
    return None if x != x else float(x)


def to_dict(result: Result, es: ExperienceSet, data: str | None = None) -> dict:
    """The result as plain JSON-ready data (schema ``SCHEMA``, described in the README).

    Per action, beside its tests: ``experiences`` (data-set indices), ``experience_purity`` and
    ``recall`` against the world's true motion (``truth.headline``; null where nothing to
    count), ``cell_purity`` (``purity`` is its old name, kept as an alias for one release),
    and ``survives_holm`` / ``survives_bh`` across the tested centroids.
    """
    from . import truth

    ct = result.centroid_tests
    labels = result.outcome_labels
    both = {t: result.signs_of(t) for t in result.sign_tests}
    centroids = []
    for c in range(result.alphabet.k):
        entry: dict = {"id": c, "outcome_label": labels[c]}
        for i, name in enumerate(ct.controllers):
            entry[name] = {
                "sign": str(result.signs[i, c]),
                "p_value": float(ct.p[i, c]),
                "d": float(ct.d[i, c]),
                "signs": {t: str(s[i, c]) for t, s in both.items()},
            }
        centroids.append(entry)
    head = truth.headline(result, es)
    actions = []
    for a, score, holm, bh in zip(result.actions, head.scores, head.survives_holm, head.survives_bh):
        actions.append({
            "controller": a.controller,
            "centroid": a.centroid,
            "p_value": a.p_value,
            "D": a.D,
            "n_experiences": a.n_experiences,
            "label": a.label,
            "outcome_label": a.outcome_label,
            "labels_agree": a.agree,
            "survives_holm": holm,
            "survives_bh": bh,
            "experiences": list(score.experiences),
            "experience_purity": _finite(score.experience_purity),
            "recall": _finite(score.recall),
            "cell_purity": a.purity,
            "purity": a.purity,  # deprecated alias of cell_purity, for one release
            "cells": [{"r": list(c.r), "l": list(c.l), "p_value": c.p_value, "name": c.name} for c in a.cells],
        })  # fmt: skip
    config = asdict(result.config) | ({"data": data} if data else {})
    return {"schema": SCHEMA, "config": config, "centroids": centroids, "actions": actions, "notes": list(result.notes)}


def settings_line(cfg: Config) -> str:
    """Every setting of ``cfg`` in one sentence, saying what ran (the method, the DTW band)."""
    return (
        f"Method: {cfg.method_label} (test = {cfg.test}, screen = {cfg.screen}). "
        f"Settings: L = {cfg.L}, M = {cfg.M}, k = {cfg.k}, alphabet = {alphabet_label(cfg.engine, cfg.band)}, "
        f"grid = {cfg.grid} x {cfg.grid}, alpha = {cfg.alpha}, experience alpha = {cfg.experience_alpha}, "
        f"correction = {cfg.correction}, R = {cfg.randomizations}, seed = {cfg.seed}."
    )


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


_TEST_SHORT = {"gtest": "G", "randomization": "rand"}


def _sign_cell(result: Result, i: int, c: int) -> str:
    """'G + / rand 0 (p = ...)': both tests' signs, the p of the test that screened."""
    signs = " / ".join(f"{_TEST_SHORT[t]} {result.signs_of(t)[i, c]}" for t in TESTS if t in result.sign_tests)
    return f"{signs or result.signs[i, c]} (p = {result.centroid_tests.p[i, c]:.2g})"


def outcome_table(result: Result) -> str:
    """Per controller (rows) and centroid (columns): the signs of both centroid tests, the
    randomization test's / the G-test's, and the p-value of the configured one, as plain text."""
    ct = result.centroid_tests
    k = ct.p.shape[1]
    both = [t for t in TESTS if t in result.sign_tests]
    lines = [
        f"signs: {' / '.join(both)} test; p of the configured test ({result.config.test})",
        f"{'':11s}" + "".join(f"{'C' + str(c):>14s}" for c in range(k)),
    ]
    for i, name in enumerate(ct.controllers):
        signs = ["/".join(str(result.signs_of(t)[i, c]) for t in both) or str(result.signs[i, c]) for c in range(k)]
        lines.append(f"{name:11s}" + "".join(f"{signs[c]} ({ct.p[i, c]:.2g})".rjust(14) for c in range(k)))
    lines.append(f"{'outcome':11s}" + "".join(f"{lab:>14s}" for lab in result.outcome_labels))
    return "\n".join(lines)


def _mean(xs) -> str:
    xs = [x for x in xs if x == x]
    return f"{sum(xs) / len(xs):.0%}" if xs else "n/a"


def _body(result: Result, es: ExperienceSet, level: str = "##", figures: str = "") -> list[str]:
    """The report of one method: settings, actions (with truth scores and survivors),
    centroids (both tests' signs), notes, figures under the folder ``figures``."""
    from . import truth

    cfg = result.config
    acts = result.actions
    lines = [
        f"Data: {es.n} experiences ({', '.join(f'{v} {k}' for k, v in es.counts().items())}), seed {es.seed}. "
        + settings_line(cfg),
        "",
    ]
    head = truth.headline(result, es)
    if es.contact is None:  # a schema-1 file: the truth cannot tell a blocked run (data/README.md)
        lines += [
            "Contact is unknown in this data file (schema 1): each run's true motion is computed as if the "
            "robot never touched anything, so a blocked run is not recognised as blocked.",
            "",
        ]
    if acts:
        names = sorted({a.label for a in acts})
        agree = sum(a.agree for a in acts)
        lines += [
            f"**{len(acts)} significant wheels actions** (p < {cfg.alpha}, correction {cfg.correction}), "
            f"{len(names)} different motions ({', '.join(names)}); "
            f"{sum(head.survives_holm)} survive Holm and {sum(head.survives_bh)} BH across the "
            f"{len(result.tested)} tested centroids. Against the world's true motion: mean experience purity "
            f"{_mean(s.experience_purity for s in head.scores)}, mean recall {_mean(s.recall for s in head.scores)} "
            f"(mean cell purity {sum(a.purity for a in acts) / len(acts):.0%}; command and outcome names agree "
            f"for {agree} of {len(acts)}, by construction where the robot is not blocked).",
            "",
            "| action (from commands) | outcome (from centroid) | centroid | p | D | distinctive (all cells) "
            "| experiences (in its cells) | experience purity | recall | cell purity | Holm | BH | cells |",
            "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
        ]
        for a, sc, holm, bh in zip(acts, head.scores, head.survives_holm, head.survives_bh):
            cells = "; ".join(f"r {c.r[0]:g}..{c.r[1]:g}, l {c.l[0]:g}..{c.l[1]:g}" for c in a.cells)
            lines.append(
                f"| {a.label} | {a.outcome_label} | C{a.centroid} | {a.p_value:.2g} | {a.D:.2f} "
                f"| {a.n_experiences} | {len(sc.experiences)} | {_mean([sc.experience_purity])} | {_mean([sc.recall])} "
                f"| {a.purity:.0%} "
                f"| {'yes' if holm else 'no'} | {'yes' if bh else 'no'} | {cells} |"
            )
    else:
        lines.append("**No significant discrete action** at these settings.")
    ct = result.centroid_tests
    lines += [
        "",
        f"{level} Centroids (distinctive outcomes per controller)",
        "",
        "Signs of both centroid tests: G = the window-level G-test, rand = the experience-level randomization "
        f"test; p of the configured test ({cfg.test}; screen: {cfg.screen}).",
        "",
        "| centroid | outcome | " + " | ".join(ct.controllers) + " |",
        "|---|---|" + "---|" * len(ct.controllers),
    ]
    for c, label in enumerate(result.outcome_labels):
        signs = [_sign_cell(result, i, c) for i in range(len(ct.controllers))]
        lines.append(f"| C{c} | {label} | " + " | ".join(signs) + " |")
    if result.notes:
        lines += ["", "Notes:", *[f"- {n}" for n in result.notes]]
    lines += ["", f"![Figure 1]({figures}figure1.png)", "", f"![Figure 2]({figures}figure2.png)", ""]
    return lines


def summary_markdown(result: Result, es: ExperienceSet) -> str:
    """A short readable report of ``result`` (one method)."""
    return "\n".join([f"# Discrete actions found: {result.config.method_label} method", "", *_body(result, es)])


def _sentence(text: str) -> str:
    return text[:1].upper() + text[1:]  # not str.capitalize, which would write g-test and kl


def both_markdown(results: dict[str, Result], es: ExperienceSet) -> str:
    """The report of ``--method both``: the paper's method first, as the reproduction, and the
    all-centroids method beside it as a labelled extension, with the reason (``EXTENSION_REASON``).
    ``results`` maps each name of ``METHODS`` to its result; each one's files are in DIR/NAME/."""
    from .outcomes import min_runs

    missing = [m for m in METHODS if m not in results]
    if missing:
        raise DiscreteActionsError(f"results must have a result for every method {METHODS}, missing {missing}")
    paper, ext = results["paper"], results["all-centroids"]
    n_w = len(paper.wheels)
    k_min = min_runs(n_w, es.n, paper.config.alpha, tails=2)
    lines = [
        "# Discrete actions found: the paper's method, and all centroids beside it",
        "",
        "## The reproduction: the paper's method",
        "",
        f"{_sentence(METHOD_TEXT['paper'])}; then the distinctive experiences and the KL test over the grid "
        "(paper 2.2-2.4). Files in [paper/](paper/).",
        "",
        *_body(paper, es, "###", "paper/"),
        "## Extension: all centroids (not in the paper)",
        "",
        f"{_sentence(METHOD_TEXT['all-centroids'])}. Why: "
        + EXTENSION_REASON.format(
            alpha=ext.config.alpha,
            n_w=n_w,
            n=es.n,
            limit=f"for an outcome seen in fewer than {k_min} runs" if k_min else "for any outcome",
        )  # fmt: skip
        + " Files in [all-centroids/](all-centroids/).",
        "",
        *_body(ext, es, "###", "all-centroids/"),
    ]
    return "\n".join(lines)


def png_bytes(fig) -> bytes:
    """``fig`` as the PNG the package writes (110 dpi, tight box)."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110, bbox_inches="tight")
    return buf.getvalue()


def save_figure(fig, path: Path) -> None:
    with atomic_write(path) as f:
        f.write(png_bytes(fig))


def _set_files(result: Result, es: ExperienceSet, data: str | None) -> dict[str, bytes]:
    """The four files of one method's set: actions.json, figure1.png, figure2.png, summary.md."""
    import matplotlib.pyplot as plt

    from . import figures

    files: dict[str, bytes] = {
        "actions.json": (json.dumps(to_dict(result, es, data), indent=2, allow_nan=False) + "\n").encode()
    }
    for name, fig in (("figure1.png", figures.figure1(result, es)), ("figure2.png", figures.figure2(result))):
        files[name] = png_bytes(fig)
        plt.close(fig)
    files["summary.md"] = summary_markdown(result, es).encode()
    return files


SET_FILES = ("actions.json", "figure1.png", "figure2.png", "summary.md")  # one method's set


def write(result: Result, es: ExperienceSet, out: Path, data: str | None = None) -> list[Path]:
    """Write actions.json, figure1.png, figure2.png and summary.md into ``out`` as one set
    (``files.write_set``): they appear together, with MANIFEST.json last, or not at all, and an
    older complete set survives a failed run (data/README.md, "The file contract")."""
    files = _set_files(result, es, data)
    return write_set(out, files, info={"command": "reproduce", "method": result.config.method, "data": data})


def write_both(results: dict[str, Result], es: ExperienceSet, out: Path, data: str | None = None) -> list[Path]:
    """``--method both``: each method's four files in ``out``/NAME/ and one ``out``/summary.md
    with the paper's method first (``both_markdown``), as one set of sets (``files.write_set``
    with ``parts``): every file is staged before any is renamed, so a failure or a signal
    leaves the older complete set whole, and the top manifest names each method's set."""
    text = both_markdown(results, es)  # checks results before anything is written
    parts = {
        name: (_set_files(results[name], es, data), {"command": "reproduce", "method": name, "data": data})
        for name in METHODS
    }
    info = {"command": "reproduce", "method": "both", "data": data}
    return write_set(out, {"summary.md": text.encode()}, info=info, parts=parts)
