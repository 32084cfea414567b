"""A short text description of an experience set (what ``make reproduce`` printed first)."""

from __future__ import annotations

import numpy as np

from .experiences import ExperienceSet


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
