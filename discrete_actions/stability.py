"""Stability of the actions: do clustering seeds and k move the map of parameter space? (issue 15, 5a)

Paper 2.4 turns each significant outcome into an action: the cells of the G x G grid over
(r, l) whose parameters reliably lead to it. Read together, the actions of one run label the
grid: each cell is claimed by an action, or by none. If the actions are discrete -- qualitative
regimes of the robot's world -- another clustering seed or another k should redraw that map
little. If they are cuts through a continuum placed by k-means, the map moves with them.

The agreement of two maps is the adjusted Rand index (``sklearn.metrics.adjusted_rand_score``)
between their cell labels: 1 for the same partition of the grid, whatever the labels are
called (centroid 3 in one run may be centroid 5 in another), about 0 for chance agreement.

Only a result's ``actions`` (each with ``centroid``, ``label`` and ``cells``, each cell with its
``r`` and ``l`` bounds) and its ``grid`` (``G``, ``cell_of``, ``centre``) are read, so any
object of that shape works.

Choices:

- A cell claimed by several actions goes to the first of them in ``result.actions`` order (the
  pipeline lists the most significant first); ``claims`` counts the claims, to show how often
  that happens.
- ``by="centroid"`` labels a cell by the outcome that claims it (the partition the method
  found); ``by="label"`` by the action's motion name, which is coarser (several outcomes can
  share a name) and restates the parameters, since the name comes from the cells' commands.
- ``cells="all"`` compares every cell, unclaimed ones as one more label; ``cells="claimed"``
  only the cells some action claims in either map, so a large unclaimed region that both
  leave empty cannot make two different maps look alike.
- Two maps with nothing to compare (no cell claimed in either, under ``cells="claimed"``) agree
  perfectly: 1.0, as scikit-learn scores two identical one-label partitions.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from sklearn.metrics import adjusted_rand_score

from .checks import DiscreteActionsError, check_choice

NONE = "none"
BY = ("centroid", "label")
CELLS = ("all", "claimed")


def _n_cells(grid) -> int:
    return int(grid.G) ** 2


def _cell_index(grid, cell) -> int:
    """The grid cell whose bounds are ``cell.r`` x ``cell.l``, found from its centre."""
    (r0, r1), (l0, l1) = cell.r, cell.l
    return int(grid.cell_of(np.array([[(r0 + r1) / 2, (l0 + l1) / 2]]))[0])


def _claimants(result) -> list[list]:
    grid = result.grid
    out: list[list] = [[] for _ in range(_n_cells(grid))]
    for action in result.actions:
        for cell in action.cells:
            out[_cell_index(grid, cell)].append(action)
    return out


def claims(result) -> np.ndarray:
    """(G*G,) int: how many of ``result``'s actions claim each cell (paper 2.4's grid)."""
    return np.array([len(c) for c in _claimants(result)], dtype=np.int64)


def cell_map(result, by: str = "centroid") -> np.ndarray:
    """(G*G,) str: for each cell (index ``i_r * G + i_l``) the action that claims it, or "none".

    ``by="centroid"``: the claiming action's outcome centroid (as a string); ``by="label"``:
    its motion name. A cell claimed twice goes to the first claimant in ``result.actions``.
    """
    by = check_choice("by", by, BY)
    labels = np.full(_n_cells(result.grid), NONE, dtype=object)
    for i, claimants in enumerate(_claimants(result)):
        if claimants:
            first = claimants[0]
            labels[i] = str(int(first.centroid)) if by == "centroid" else str(first.label)
    return labels.astype(str)


def map_ari(a: np.ndarray, b: np.ndarray, cells: str = "all") -> float:
    """Adjusted Rand index between two cell maps of the same grid (see ``cell_map``)."""
    cells = check_choice("cells", cells, CELLS)
    a, b = np.asarray(a), np.asarray(b)
    if a.shape != b.shape or a.ndim != 1:
        raise DiscreteActionsError(f"cell maps must be 1-d and of one grid, got shapes {a.shape} and {b.shape}")
    if cells == "claimed":
        keep = (a != NONE) | (b != NONE)
        if not keep.any():
            return 1.0  # neither map claims anything: they agree
        a, b = a[keep], b[keep]
    return float(adjusted_rand_score(a, b))


def _same_grid(results: Sequence) -> None:
    grids = [r.grid for r in results]
    n = {_n_cells(g) for g in grids}
    if len(n) > 1:
        raise DiscreteActionsError(f"results must share one grid to be compared, got {sorted(n)} cells")
    centres = [tuple(g.centre(c) for c in range(_n_cells(g))) for g in grids]
    if any(not np.allclose(c, centres[0]) for c in centres[1:]):
        raise DiscreteActionsError("results must share one grid to be compared: their cells differ")


def ari(a, b, by: str = "centroid", cells: str = "all") -> float:
    """Adjusted Rand index between the cell -> action maps of two results on one grid."""
    _same_grid([a, b])
    return map_ari(cell_map(a, by), cell_map(b, by), cells)


def pairwise_ari(results: Sequence, by: str = "centroid", cells: str = "all") -> np.ndarray:
    """(n, n) adjusted Rand index between every two of ``results`` (1 on the diagonal)."""
    results = list(results)
    if len(results) < 2:
        raise DiscreteActionsError(f"results must hold at least 2 results to compare, got {len(results)}")
    _same_grid(results)
    maps = [cell_map(r, by) for r in results]
    out = np.ones((len(maps), len(maps)))
    for i in range(len(maps)):
        for j in range(i + 1, len(maps)):
            out[i, j] = out[j, i] = map_ari(maps[i], maps[j], cells)
    return out


@dataclass(frozen=True)
class Stability:
    """Agreement among results that should agree if the actions are discrete (issue 15, 5a)."""

    n_actions: tuple[int, ...]  # per result
    mean_ari: float  # over the n (n - 1) / 2 pairs
    min_ari: float
    max_ari: float


def stability(results: Sequence, by: str = "centroid", cells: str = "all") -> Stability:
    """Actions per result and the adjusted Rand index over all pairs of ``results``."""
    results = list(results)
    m = pairwise_ari(results, by, cells)
    pairs = m[np.triu_indices(len(results), 1)]
    return Stability(
        n_actions=tuple(len(r.actions) for r in results),
        mean_ari=float(pairs.mean()),
        min_ari=float(pairs.min()),
        max_ari=float(pairs.max()),
    )
