"""When is an action discrete? The grid, the KL randomization test, the per-cell tests (paper 2.4).

The parameter space of ``wheels`` is cut into G x G uniform cells. In cell c, n_c of the N_c
wheels experiences are distinctive for outcome C, and

    p_c = (n_c / N_c) / sum_c' (n_c' / N_c')     over the cells with N_c > 0

is the probability that this range of parameters leads to C. The paper asks whether p differs
from uniform u (over the non-empty cells) using the Kullback-Leibler divergence

    D = sum_c p_c ln(p_c / u_c),   0 ln 0 = 0.

(The paper prints the formula with a stray minus sign, under which it is never positive; D is
the KL divergence.) Under the null hypothesis the parameters do not matter, so the m
distinctive experiences are a random m-subset of the N wheels experiences; R such subsets give
the randomization distribution of D and p = (1 + #{D* >= D}) / (1 + R).

Per cell (**deviation**, documented in docs/method.md): the paper scores a cell by its KL term,
which depends on all the other cells. We score it by its count n_c, whose exact null
distribution is hypergeometric: P(X >= n_c), X ~ Hypergeometric(N, N_c, m). The same
randomizations give the permutation version of that p-value, which agrees within Monte-Carlo
error. The significant cells of a centroid with a significant D are its discrete action.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import stats

from .checks import DiscreteActionsError, check_choice, check_float, check_int

CORRECTIONS = ("none", "holm", "bh")
TIE_TOL = 1e-9


@dataclass(frozen=True)
class Grid:
    """G x G uniform cells over [lo, hi]^2 of (r, l); cell index = i_r * G + i_l."""

    G: int = 6
    lo: float = -100.0
    hi: float = 200.0

    def __post_init__(self) -> None:
        check_int("grid", self.G, 1, 50)
        if not self.lo < self.hi:
            raise DiscreteActionsError(f"grid range must have lo < hi, got [{self.lo}, {self.hi}]")

    @property
    def edges(self) -> np.ndarray:
        return np.linspace(self.lo, self.hi, self.G + 1)

    def axis_index(self, x: np.ndarray) -> np.ndarray:
        return np.clip(((np.asarray(x) - self.lo) / (self.hi - self.lo) * self.G).astype(int), 0, self.G - 1)

    def cell_of(self, params: np.ndarray) -> np.ndarray:
        """Cell index of each (r, l) row of ``params``."""
        return self.axis_index(params[:, 0]) * self.G + self.axis_index(params[:, 1])

    def bounds(self, cell: int) -> tuple[tuple[float, float], tuple[float, float]]:
        """((r_lo, r_hi), (l_lo, l_hi)) of ``cell``."""
        e = self.edges
        i, j = divmod(int(cell), self.G)
        return (float(e[i]), float(e[i + 1])), (float(e[j]), float(e[j + 1]))

    def centre(self, cell: int) -> tuple[float, float]:
        (r0, r1), (l0, l1) = self.bounds(cell)
        return (r0 + r1) / 2, (l0 + l1) / 2


def kl_statistic(n_c: np.ndarray, N_c: np.ndarray) -> np.ndarray:
    """D for counts ``n_c`` (..., cells) against cell sizes ``N_c`` (cells,); 0 where no n."""
    nonempty = N_c > 0
    rate = np.where(nonempty, n_c / np.where(nonempty, N_c, 1), 0.0)
    total = rate.sum(axis=-1, keepdims=True)
    p = np.divide(rate, total, out=np.zeros_like(rate), where=total > 0)
    u = 1.0 / nonempty.sum()
    with np.errstate(divide="ignore", invalid="ignore"):
        terms = np.where(p > 0, p * np.log(p / u), 0.0)
    return terms.sum(axis=-1)


@dataclass(frozen=True)
class ActionTest:
    """The test of one outcome centroid over the grid (all cells, raw p-values)."""

    centroid: int
    m: int  # distinctive wheels experiences
    n_c: np.ndarray  # (cells,)
    N_c: np.ndarray  # (cells,)
    D: float
    p_value: float  # randomization p of D
    null_D: np.ndarray  # (R,) the randomization distribution
    cell_p: np.ndarray  # (cells,) exact hypergeometric P(X >= n_c)
    cell_p_perm: np.ndarray  # (cells,) the same from the randomizations

    @property
    def rate(self) -> np.ndarray:
        """p(C | cell) = n_c / N_c, NaN for empty cells (Figure 2's shading)."""
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(self.N_c > 0, self.n_c / self.N_c, np.nan)


def null_ranks(N: int, randomizations: int = 5000, seed: int | np.random.SeedSequence = 0) -> np.ndarray:
    """(R, N) ranks of R random permutations of N experiences: ``ranks < m`` is a uniformly
    random m-subset in each row. One matrix can serve every centroid and every grid."""
    R = check_int("randomizations", randomizations, 1, 10_000_000)
    rng = np.random.default_rng(seed)
    perms = rng.permuted(np.broadcast_to(np.arange(N), (R, N)), axis=1)
    return np.argsort(perms, axis=1).astype(np.int32)


def test_action(
    selected: np.ndarray,
    cells: np.ndarray,
    n_cells: int,
    randomizations: int = 5000,
    seed: int | np.random.SeedSequence = 0,
    centroid: int = -1,
    ranks: np.ndarray | None = None,
) -> ActionTest:
    """Test whether the ``selected`` wheels experiences (bool, N) depend on their ``cells``.

    ``cells`` gives each wheels experience's cell index in [0, n_cells); ``centroid`` only
    labels the result. The null draws come from ``ranks`` (see ``null_ranks``) if given,
    otherwise from ``seed``; each row's first m experiences are one random m-subset.
    """
    R = check_int("randomizations", randomizations, 1, 10_000_000)
    N = len(cells)
    m = int(selected.sum())
    onehot = np.zeros((N, n_cells))
    onehot[np.arange(N), cells] = 1.0
    N_c = onehot.sum(axis=0)
    n_c = selected.astype(float) @ onehot
    if m == 0:  # nothing to test: a normal result, not an error
        ones = np.ones(n_cells)
        return ActionTest(centroid, 0, n_c, N_c, 0.0, 1.0, np.zeros(0), ones, ones)
    D = float(kl_statistic(n_c, N_c))
    if ranks is None:
        ranks = null_ranks(N, R, seed)
    elif ranks.shape != (R, N):
        raise DiscreteActionsError(f"ranks must have shape ({R}, {N}), got {ranks.shape}")
    null_D = np.empty(R)
    exceed_cells = np.zeros(n_cells)
    for start in range(0, R, 2000):  # in batches, to bound memory
        b = min(2000, R - start)
        draws = (ranks[start : start + b] < m).astype(np.float64) @ onehot  # (b, cells)
        null_D[start : start + b] = kl_statistic(draws, N_c)
        exceed_cells += np.sum(draws >= n_c - TIE_TOL, axis=0)
    p = (1 + np.sum(null_D >= D - TIE_TOL)) / (1 + R)
    cell_p = np.where(N_c > 0, stats.hypergeom(M=N, n=N_c, N=m).sf(n_c - 1), 1.0)
    cell_p_perm = np.where(N_c > 0, (1 + exceed_cells) / (1 + R), 1.0)
    return ActionTest(centroid, m, n_c, N_c, D, float(p), null_D, np.clip(cell_p, 0.0, 1.0), cell_p_perm)


def adjust(p: np.ndarray, correction: str = "none") -> np.ndarray:
    """Multiple-comparison adjusted p-values: ``none``, ``holm`` or ``bh`` (Benjamini-Hochberg)."""
    correction = check_choice("correction", correction, CORRECTIONS)
    p = np.asarray(p, dtype=float)
    if correction == "none" or p.size == 0:
        return p.copy()
    if correction == "bh":
        return stats.false_discovery_control(p, method="bh")
    order = np.argsort(p)
    scaled = np.maximum.accumulate((p.size - np.arange(p.size)) * p[order])
    out = np.empty_like(p)
    out[order] = np.minimum(scaled, 1.0)
    return out


def check_alpha(alpha: float, name: str = "alpha") -> float:
    return check_float(name, alpha, 0.0, 1.0, open_lo=True, open_hi=True)
