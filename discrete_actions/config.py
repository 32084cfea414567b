"""Every parameter of the method, with the reproduction's defaults: ``Config`` (paper 2.2-2.4).

A module of its own, with no numerical library behind it, so that the command line, the saved
settings and a panel can read the defaults and the valid choices without loading the method.
``pipeline.Config`` is this class. The choices are named here once: the DTW engines
(``alphabet``), the centroid tests (``outcomes``), the multiple-comparison corrections
(``actions``) and the screens of the centroids that go on to the grid (``pipeline``).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

from .checks import DiscreteActionsError, check_alpha, check_choice, check_int

ENGINES = ("numba", "tslearn")  # numba: discrete_actions.dtw; tslearn: the reference
FEATURES = "features"  # not DTW: k-means on window summary features (baselines.py, issue 15)
ALPHABET_ENGINES = ENGINES + (FEATURES,)
TESTS = ("randomization", "gtest")
CORRECTIONS = ("none", "holm", "bh")
SCREENS = ("all", "positive", "significant")


@dataclass(frozen=True)
class Config:
    """Every parameter of the method, with the reproduction's defaults (docs/method.md)."""

    L: int = 50
    M: int = 2400
    k: int = 8
    band: int | None = None
    stride: int | None = None  # None: L, non-overlapping windows
    max_iter: int = 10
    engine: str = "numba"  # DTW engine: numba (fast) or tslearn (the reference); or features (baselines.py)
    test: str = "randomization"
    screen: str = "all"  # which centroids go on to the parameter analysis (docs/method.md)
    alpha: float = 0.01
    experience_alpha: float = 0.05
    grid: int = 6
    correction: str = "none"
    seed: int = 0
    randomizations: int = 5000

    def __post_init__(self) -> None:
        check_int("L", self.L, 2, 100_000)
        check_int("M", self.M, 1, 10_000_000)
        check_int("k", self.k, 1, 10_000)
        if self.band is not None:
            check_int("band", self.band, 0, self.L - 1)
        if self.stride is not None:
            check_int("stride", self.stride, 1, self.L)
        check_int("max_iter", self.max_iter, 1, 1000)
        check_choice("engine", self.engine, ALPHABET_ENGINES)
        if self.engine == FEATURES and self.band is not None:
            raise DiscreteActionsError(f"band must be None with engine {FEATURES!r} (no DTW), got {self.band}")
        check_choice("test", self.test, TESTS)
        check_choice("screen", self.screen, SCREENS)
        check_alpha(self.alpha, "alpha")
        check_alpha(self.experience_alpha, "experience_alpha")
        check_int("grid", self.grid, 1, 50)
        check_choice("correction", self.correction, CORRECTIONS)
        check_int("seed", self.seed, 0)
        check_int("randomizations", self.randomizations, 1, 10_000_000)

    def replace(self, **changes) -> Config:
        return Config(**(asdict(self) | changes))
