"""A planted experience set: the outcome of a wheels run is set by its parameter region.

Runs with r - l > 60 spin left, runs with l - r > 60 spin right, the rest drive straight; null
runs stand still and open-space runs drive fast. Every channel gets correlated and white noise,
so the real pipeline (scaling, DTW, tests) has something to do.
"""

import numpy as np

from discrete_actions.experiences import ExperienceSet

B = 330.0  # wheelbase, mm


def region(r: float, l: float) -> str:
    if r - l > 60:
        return "left"
    if l - r > 60:
        return "right"
    return "straight"


OUTCOME = {"left": (120.0, -120.0), "right": (-120.0, 120.0), "straight": (150.0, 150.0)}


def planted_set(seed: int = 0, n_wheels: int = 96, n_other: int = 12, T: int = 600) -> ExperienceSet:
    rng = np.random.default_rng(seed)
    controller = np.array(["wheels"] * n_wheels + ["null"] * n_other + ["open_space"] * n_other)
    controller = controller[rng.permutation(len(controller))]
    params = np.full((len(controller), 2), np.nan)
    chunks = []
    for i, c in enumerate(controller):
        if c == "wheels":
            params[i] = rng.uniform(-100, 200, 2)
            rw, lw = OUTCOME[region(*params[i])]
        else:
            rw, lw = (0.0, 0.0) if c == "null" else (250.0, 250.0)
        drift = np.cumsum(rng.normal(0, 2.0, (T, 2)), axis=0) * 0.3
        r = rw + drift[:, 0] + rng.normal(0, 8, T)
        l = lw + drift[:, 1] + rng.normal(0, 8, T)
        rot = np.degrees((r - l) / B)
        heading = (np.cumsum(rot) * 0.01 + 180) % 360 - 180
        chunks.append(np.column_stack([heading, r, l, (r + l) / 2, rot]))
    lengths = [T] * len(controller)
    total = sum(lengths)
    return ExperienceSet(
        controller=controller.astype("<U10"),
        params=params,
        offsets=np.concatenate([[0], np.cumsum(lengths)]),
        samples=np.concatenate(chunks),
        sonar=np.full((total, 7), 2.0),
        pose=np.zeros((total, 3)),
        seed=seed,
        meta={"param_range": [-100.0, 200.0]},
    )
