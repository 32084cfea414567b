"""Stability of the cell -> action maps (discrete_actions/stability.py): tests that can fail."""

from types import SimpleNamespace

import numpy as np
import pytest
from planted import planted_set

from discrete_actions import stability
from discrete_actions.actions import Grid
from discrete_actions.checks import DiscreteActionsError
from discrete_actions.pipeline import Config, Pipeline

GRID = Grid(3, 0.0, 3.0)  # cells of width 1: cell i_r * 3 + i_l


def action(centroid, label, cells, grid=GRID):
    """A hand-made action: only the fields stability reads."""
    made = []
    for c in cells:
        r, l = grid.bounds(c)
        made.append(SimpleNamespace(r=r, l=l))
    return SimpleNamespace(centroid=centroid, label=label, cells=tuple(made))


def result(*actions, grid=GRID):
    return SimpleNamespace(actions=tuple(actions), grid=grid)


def test_the_map_labels_each_cell_by_its_action():
    res = result(action(5, "forward", [0, 1]), action(2, "hard-left", [4]))
    np.testing.assert_array_equal(
        stability.cell_map(res), ["5", "5", "none", "none", "2", "none", "none", "none", "none"]
    )
    np.testing.assert_array_equal(stability.cell_map(res, by="label")[[0, 4, 8]], ["forward", "hard-left", "none"])


def test_a_cell_claimed_twice_goes_to_the_first_action():
    res = result(action(1, "a", [0, 3]), action(7, "b", [3, 6]))
    assert stability.cell_map(res)[3] == "1"
    np.testing.assert_array_equal(stability.claims(res), [1, 0, 0, 2, 0, 0, 1, 0, 0])


def test_ari_ignores_what_the_centroids_are_called():
    a = result(action(0, "x", [0, 1, 2]), action(1, "y", [6, 7]))
    b = result(action(4, "x", [6, 7]), action(3, "y", [0, 1, 2]))  # the same partition, renamed
    assert stability.ari(a, b) == 1.0
    assert stability.ari(a, b, by="label") == 1.0  # names are relabelled just the same


def test_by_label_merges_outcomes_that_share_a_name():
    two = result(action(0, "forward", [0, 1, 2]), action(1, "forward", [6, 7]))
    one = result(action(3, "forward", [0, 1, 2, 6, 7]))
    assert stability.ari(two, one) < 0.7  # two outcomes against one
    assert stability.ari(two, one, by="label") == 1.0  # one name either way


def test_ari_drops_when_the_map_is_redrawn():
    a = result(action(0, "x", [0, 1, 2]), action(1, "y", [6, 7, 8]))
    moved = result(action(0, "x", [0, 3, 6]), action(1, "y", [2, 5, 8]))  # rows become columns
    assert stability.ari(a, moved) < 0.3
    half = result(action(0, "x", [0, 1, 2]), action(1, "y", [6, 7]))  # one cell lost
    assert stability.ari(a, moved) < stability.ari(a, half) < 1.0


def test_claimed_cells_only_stop_a_shared_empty_region_from_inflating_agreement():
    big = Grid(6, 0.0, 6.0)
    a = result(action(0, "x", [0], big), action(1, "y", [1], big), grid=big)
    b = result(action(0, "x", [0, 1], big), grid=big)  # merges the two claimed cells
    assert stability.ari(a, b, cells="claimed") == pytest.approx(0.0)
    assert stability.ari(a, b, cells="all") > 0.5  # 34 shared unclaimed cells look like agreement


def test_no_actions_anywhere_agree():
    assert stability.ari(result(), result(), cells="claimed") == 1.0
    assert stability.ari(result(), result()) == 1.0


def test_pairwise_and_summary():
    a = result(action(0, "x", [0, 1, 2]), action(1, "y", [6, 7, 8]))
    b = result(action(2, "x", [0, 1, 2]), action(9, "y", [6, 7, 8]))
    c = result(action(0, "x", [0, 3, 6]))
    m = stability.pairwise_ari([a, b, c])
    assert m.shape == (3, 3) and np.allclose(np.diag(m), 1.0) and np.allclose(m, m.T)
    assert m[0, 1] == 1.0 and m[0, 2] < 1.0
    s = stability.stability([a, b, c])
    assert s.n_actions == (2, 2, 1)
    assert s.max_ari == 1.0 and s.min_ari == pytest.approx(m[0, 2])
    assert s.mean_ari == pytest.approx((m[0, 1] + m[0, 2] + m[1, 2]) / 3)


def test_results_on_different_grids_are_refused():
    with pytest.raises(DiscreteActionsError, match="share one grid"):
        stability.ari(result(), result(grid=Grid(4, 0.0, 3.0)))
    with pytest.raises(DiscreteActionsError, match="share one grid"):
        stability.ari(result(), result(grid=Grid(3, 0.0, 6.0)))
    with pytest.raises(DiscreteActionsError, match="at least 2"):
        stability.pairwise_ari([result()])
    with pytest.raises(DiscreteActionsError, match="by must be one of"):
        stability.cell_map(result(), by="name")
    with pytest.raises(DiscreteActionsError, match="cells must be one of"):
        stability.map_ari(np.array(["none"]), np.array(["none"]), cells="some")
    with pytest.raises(DiscreteActionsError, match="one grid"):
        stability.map_ari(np.array(["none"]), np.array(["none", "1"]))


def test_real_runs_on_planted_regions_are_stable_across_seeds():
    # The planted set has three real regimes: the map they induce should survive a new seed.
    pipe = Pipeline(planted_set(seed=0))
    cheap = Config(L=20, M=300, k=4, band=3, max_iter=5, randomizations=1000)
    runs = [pipe.run(cheap.replace(seed=s)) for s in (0, 1)]
    assert all(len(r.actions) >= 2 for r in runs)
    assert stability.ari(runs[0], runs[0]) == 1.0
    assert stability.ari(runs[0], runs[1]) > 0.9  # 1.0 when measured
    # every cell an action claims is one of the real result's grid cells, named by its centre
    m = stability.cell_map(runs[0])
    for a in runs[0].actions:
        for c in a.cells:
            i = runs[0].grid.cell_of(np.array([[sum(c.r) / 2, sum(c.l) / 2]]))[0]
            assert m[i] != "none"
