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
error. The significant cells of a centroid with a significant D are its discrete action:
``select_actions`` makes that choice from the tests and names each action twice (``naming``).
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

# scipy.stats is imported inside the functions that use it: at module level it was two thirds
# of `import discrete_actions.pipeline` (0.95 s -> 0.37 s).
from . import naming
from .checks import TIE_TOL, DiscreteActionsError, Seed, check_alpha, check_choice, check_int, check_random_state
from .config import CORRECTIONS, MAX_RANDOMIZATIONS
from .experiences import PARAM_RANGE


@dataclass(frozen=True)
class Grid:
    """G x G uniform cells over [lo, hi]^2 of (r, l); cell index = i_r * G + i_l."""

    G: int = 6
    lo: float = PARAM_RANGE[0]
    hi: float = PARAM_RANGE[1]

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


CHUNK = 2000  # null draws made and tested at once: the memory of a test does not grow with R


def _rank_chunks(N: int, R: int, rng: np.random.Generator) -> Iterator[np.ndarray]:
    """The rows of ``null_ranks(N, R, rng)``, ``CHUNK`` at a time (the same numbers: numpy's
    ``permuted`` draws row after row, so chunks of rows continue one stream)."""
    for start in range(0, R, CHUNK):
        b = min(CHUNK, R - start)
        perms = rng.permuted(np.broadcast_to(np.arange(N), (b, N)), axis=1)
        yield np.argsort(perms, axis=1).astype(np.int32)


def null_ranks(N: int, randomizations: int = 5000, seed: Seed = 0) -> np.ndarray:
    """(R, N) ranks of R random permutations of N experiences: ``ranks < m`` is a uniformly
    random m-subset in each row. One matrix can serve every centroid and every grid."""
    R = check_int("randomizations", randomizations, 1, MAX_RANDOMIZATIONS)
    return np.concatenate(list(_rank_chunks(N, R, check_random_state(seed))))


@dataclass(frozen=True)
class NullDraws:
    """``null_ranks(N, R, seed)`` without holding it: ``chunks()`` makes its rows again, in
    chunks, every time it is read, from ``seed`` (an int or a SeedSequence, never a Generator,
    whose state would move on). For a large R, where the matrix (R x N x 4 bytes) would not fit
    (``Pipeline.null_ranks`` chooses)."""

    N: int
    R: int
    seed: int | np.random.SeedSequence

    def __post_init__(self) -> None:
        check_int("N", self.N, 1)
        check_int("randomizations", self.R, 1, MAX_RANDOMIZATIONS)
        if isinstance(self.seed, np.random.Generator):
            raise DiscreteActionsError("NullDraws needs a seed it can restart from (an int or a SeedSequence)")

    @property
    def shape(self) -> tuple[int, int]:
        return (self.R, self.N)

    def chunks(self) -> Iterator[np.ndarray]:
        return _rank_chunks(self.N, self.R, check_random_state(self.seed))


def test_action(
    selected: np.ndarray,
    cells: np.ndarray,
    n_cells: int,
    randomizations: int = 5000,
    seed: Seed = 0,
    centroid: int = -1,
    ranks: np.ndarray | NullDraws | None = None,
) -> ActionTest:
    """Test whether the ``selected`` wheels experiences (bool, N) depend on their ``cells``.

    ``cells`` gives each wheels experience's cell index in [0, n_cells); ``centroid`` only
    labels the result. The null draws come from ``ranks`` (see ``null_ranks``, ``NullDraws``)
    if given, otherwise from ``seed``; each row's first m experiences are one random m-subset.
    They are made and used ``CHUNK`` rows at a time.
    """
    R = check_int("randomizations", randomizations, 1, MAX_RANDOMIZATIONS)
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
    if ranks is not None and ranks.shape != (R, N):
        raise DiscreteActionsError(f"ranks must have shape ({R}, {N}), got {ranks.shape}")
    if ranks is None:
        chunks = _rank_chunks(N, R, check_random_state(seed))
    elif isinstance(ranks, NullDraws):
        chunks = ranks.chunks()
    else:
        chunks = (ranks[start : start + CHUNK] for start in range(0, R, CHUNK))
    null_D = np.empty(R)
    exceed_cells = np.zeros(n_cells)
    start = 0
    for block in chunks:
        b = len(block)
        draws = (block < m).astype(np.float64) @ onehot  # (b, cells)
        null_D[start : start + b] = kl_statistic(draws, N_c)
        exceed_cells += np.sum(draws >= n_c - TIE_TOL, axis=0)
        start += b
    p = (1 + np.sum(null_D >= D - TIE_TOL)) / (1 + R)
    from scipy import stats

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
        from scipy import stats

        return stats.false_discovery_control(p, method="bh")
    order = np.argsort(p)
    scaled = np.maximum.accumulate((p.size - np.arange(p.size)) * p[order])
    out = np.empty_like(p)
    out[order] = np.minimum(scaled, 1.0)
    return out


# -- the discrete actions -------------------------------------------------------------------------
@dataclass(frozen=True)
class Cell:
    """One significant cell of an action: its (r, l) ranges, adjusted p-value and the name of
    the motion its centre command would be given."""

    r: tuple[float, float]
    l: tuple[float, float]  # noqa: E741 -- the paper's name
    p_value: float
    name: str


@dataclass(frozen=True)
class Action:
    """A discrete action: the cells of one controller's parameter space that lead to an outcome."""

    controller: str
    centroid: int
    p_value: float  # of D, after the correction
    D: float
    n_experiences: int
    cells: tuple[Cell, ...]
    label: str  # majority motion name of its cells' centres
    purity: float  # share of its cells with that name
    outcome_label: str  # named from the centroid's measured velocities

    @property
    def agree(self) -> bool:
        return self.label == self.outcome_label


@dataclass(frozen=True)
class Selection:
    """What ``select_actions`` decided: the actions (most significant first), the corrected
    p-value of D per testable centroid, and a note for every centroid that fell short."""

    actions: tuple[Action, ...]
    kl_p_adjusted: dict[int, float]
    notes: tuple[str, ...]


def select_actions(
    tests: Mapping[int, ActionTest],
    grid: Grid,
    outcome_labels: Sequence[str],
    alpha: float = 0.01,
    correction: str = "none",
    controller: str = "wheels",
) -> Selection:
    """The discrete actions among the grid ``tests`` of the screened centroids (paper 2.4).

    A centroid's action is the set of its cells whose count p-value, corrected over the
    non-empty cells, is below ``alpha``, provided its D is significant after ``correction``
    over the testable centroids (those with a distinctive experience). Each action is named
    from its cells' centre commands and, independently, by ``outcome_labels[centroid]``
    (``naming.name_centroid`` of the centroid's measured velocities).
    """
    alpha = check_alpha(alpha)
    correction = check_choice("correction", correction, CORRECTIONS)
    empty = [c for c, t in tests.items() if t.m == 0]
    notes = [f"centroid {c}: no distinctive {controller} experience, so nothing to test" for c in empty]
    testable = [c for c, t in tests.items() if t.m > 0]
    adjusted = dict(zip(testable, adjust(np.array([tests[c].p_value for c in testable]), correction)))
    found = []
    for c in testable:
        t = tests[c]
        if adjusted[c] >= alpha:
            continue
        nonempty = np.flatnonzero(t.N_c > 0)
        cell_adj = adjust(t.cell_p[nonempty], correction)
        keep = cell_adj < alpha
        sig = nonempty[keep][np.argsort(cell_adj[keep], kind="stable")]  # most significant first
        if len(sig) == 0:
            notes.append(f"centroid {c}: D is significant (p = {adjusted[c]:.3g}) but no single cell is")
            continue
        adj_of = dict(zip(nonempty.tolist(), cell_adj.tolist()))
        cells = []
        for cell in sig:
            rb, lb = grid.bounds(cell)
            cells.append(Cell(rb, lb, float(adj_of[int(cell)]), naming.name_command(*grid.centre(cell))))
        label, purity = naming.name_cells([grid.centre(cell) for cell in sig])
        found.append(
            Action(
                controller=controller,
                centroid=c,
                p_value=float(adjusted[c]),
                D=t.D,
                n_experiences=t.m,
                cells=tuple(cells),
                label=label,
                purity=purity,
                outcome_label=outcome_labels[c],
            )
        )
    if not found:
        notes.append("no significant discrete action at these settings")
    found.sort(key=lambda a: (a.p_value, a.centroid))
    return Selection(tuple(found), {int(c): float(p) for c, p in adjusted.items()}, tuple(notes))
