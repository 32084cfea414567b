"""Short runs of the simulated robot for the notebooks and panels (paper 3.1).

Recording a whole experience set is ``experiences.collect``; here is one command driven from
the start of a pen, as notebook 01 and its panel show it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .checks import MAX_SEED, check_int
from .controllers import Wheels
from .experiences import run_experience
from .robot import Simulator


@dataclass(frozen=True, eq=False)
class Run:
    """One run: the simulator where it ended, and per 10 ms tick the five recorded channels
    (``samples``), the sonar ranges (m) and the true pose (x, y in m, theta in rad)."""

    sim: Simulator
    samples: np.ndarray
    sonar: np.ndarray
    pose: np.ndarray


def wheels_run(r: float, l: float, seconds: float = 10.0, seed: int = 0) -> Run:  # noqa: E741
    """wheels(r, l) (mm/s) for ``seconds`` (10-20) from the start of pen ``seed``."""
    check_int("seed", seed, 0, MAX_SEED)  # as simulate --seed: never a seed numpy would wrap or refuse later
    sim = Simulator(seed=seed)
    samples, sonar, pose = run_experience(sim, Wheels(r, l), seconds)
    return Run(sim, samples, sonar, pose)
