"""The numba DTW engine computes what tslearn computes (tslearn is the reference)."""

import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from tslearn.barycenters import dtw_barycenter_averaging_petitjean
from tslearn.clustering import TimeSeriesKMeans
from tslearn.metrics import cdist_dtw

from discrete_actions import alphabet, dtw
from discrete_actions.checks import DiscreteActionsError


def tslearn_params(band):
    return {} if band is None else {"global_constraint": "sakoe_chiba", "sakoe_chiba_radius": band}


def pairs_of_series(longest: int, channels: int, widest_band: int) -> dict:
    """Hypothesis strategies for two series' lengths n and m, their channels d, a band (or
    none) and a seed for their values."""
    return {
        "n": st.integers(2, longest), "m": st.integers(2, longest), "d": st.integers(1, channels),
        "band": st.one_of(st.none(), st.integers(0, widest_band)), "seed": st.integers(0, 2**16),
    }  # fmt: skip


@pytest.mark.parametrize("band", [None, 0, 2, 7])
def test_distances_equal_tslearn(band):
    rng = np.random.default_rng(0)
    X, Y = rng.normal(size=(25, 18, 3)), rng.normal(size=(6, 18, 3))
    np.testing.assert_allclose(dtw.cdist(X, Y, band), cdist_dtw(X, Y, **tslearn_params(band)), rtol=1e-12, atol=1e-12)


@settings(max_examples=40, deadline=None)
@given(**pairs_of_series(longest=12, channels=4, widest_band=5))
def test_distances_equal_tslearn_for_any_shapes(n, m, d, band, seed):
    rng = np.random.default_rng(seed)
    X, Y = rng.normal(size=(3, n, d)), rng.normal(size=(2, m, d))
    np.testing.assert_allclose(dtw.cdist(X, Y, band), cdist_dtw(X, Y, **tslearn_params(band)), rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("band", [None, 3])
def test_nearest_is_the_argmin_of_the_distances(band):
    rng = np.random.default_rng(1)
    X, Y = rng.normal(size=(300, 20, 2)), rng.normal(size=(5, 20, 2))
    labels, dist = dtw.nearest(X, Y, band, guess=rng.integers(0, 5, 300))
    full = dtw.cdist(X, Y, band)
    assert np.array_equal(labels, full.argmin(axis=1))
    np.testing.assert_allclose(dist, full.min(axis=1), rtol=1e-12)
    same = np.repeat(Y[:1], 2, axis=0)  # a tie: the lowest index wins, as argmin
    assert np.all(dtw.nearest(X[:20], same, band, guess=np.ones(20, int))[0] == 0)


def test_dba_equals_tslearns_petitjean():
    rng = np.random.default_rng(2)
    X = rng.normal(size=(30, 20, 3))
    init = rng.normal(size=(20, 3))
    ref = dtw_barycenter_averaging_petitjean(X, init_barycenter=init)
    np.testing.assert_allclose(dtw.dba(X, init), ref, atol=1e-12)
    # With a band: tslearn's DBA honours it when given the constraint's numeric code (before
    # 0.11) or its name (0.11 maps the name to the code itself, and refuses the code).
    ours = dtw.dba(X, init, band=3)
    import tslearn.barycenters.dba as tslearn_dba

    code = "sakoe_chiba" if hasattr(tslearn_dba, "GLOBAL_CONSTRAINT_CODE") else 2
    ref = dtw_barycenter_averaging_petitjean(
        X, init_barycenter=init, metric_params={"global_constraint": code, "sakoe_chiba_radius": 3}
    )
    np.testing.assert_allclose(ours, ref, atol=1e-12)


def test_kmeans_equals_tslearn_from_the_same_initial_centroids():
    rng = np.random.default_rng(3)
    X = np.concatenate([rng.normal(m, 0.6, size=(25, 16, 2)) for m in (-1.5, 0.0, 1.5)])
    init = X[[0, 30, 60]].copy()
    ours = alphabet.fit(X, 3, None, max_iter=10, engine="numba", init=init)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ref = TimeSeriesKMeans(3, metric="dtw", max_iter=10, init=init).fit(X)
    np.testing.assert_allclose(ours.centroids, ref.cluster_centers_, atol=1e-10)
    assert ours.inertia == pytest.approx(ref.inertia_, rel=1e-10)
    # tslearn 0.11 (its fit loop rewritten) reports one iteration fewer than earlier versions and
    # we do, for the same centroids, inertia and labels.
    import tslearn

    newer = tuple(int(v) for v in tslearn.__version__.split(".")[:2]) >= (0, 11)
    assert ours.n_iter == ref.n_iter_ + (1 if newer else 0)
    assert np.array_equal(alphabet.tokenize(X, ours), ref.predict(X))


def test_engines_give_the_same_labels_on_a_tokenizing_job():
    rng = np.random.default_rng(4)
    X = rng.normal(size=(200, 25, 5))
    a = alphabet.Alphabet(rng.normal(size=(4, 25, 5)), 0.0, 0, band=None, engine="numba")
    b = alphabet.Alphabet(a.centroids, 0.0, 0, band=None, engine="tslearn")
    assert np.array_equal(alphabet.tokenize(X, a), alphabet.tokenize(X, b))
    np.testing.assert_allclose(alphabet.distances(X, a), alphabet.distances(X, b), rtol=1e-12)


def test_kmeans_bad_input():
    X = np.zeros((5, 4, 1))
    with pytest.raises(DiscreteActionsError, match="k must be in"):
        dtw.kmeans(X, 6)
    with pytest.raises(DiscreteActionsError, match="engine must be one of"):
        alphabet.fit(X, 2, engine="gpu")
    with pytest.raises(DiscreteActionsError, match="same d"):
        dtw.cdist(np.zeros((2, 4, 1)), np.zeros((2, 4, 2)))


@settings(max_examples=30, deadline=None)
@given(**pairs_of_series(longest=15, channels=3, widest_band=6))
def test_warping_path_equals_tslearns(n, m, d, band, seed):
    from tslearn.metrics import dtw_path

    rng = np.random.default_rng(seed)
    x, y = rng.normal(size=(n, d)), rng.normal(size=(m, d))
    path, dist = dtw.path(x, y, band)
    ref_path, ref_dist = dtw_path(x, y, **tslearn_params(band))
    assert path == [tuple(p) for p in ref_path]
    assert np.isclose(dist, ref_dist, rtol=1e-12)
