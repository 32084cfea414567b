"""The summary-feature baseline (discrete_actions/baselines.py): tests that can fail."""

import numpy as np
import pytest
from planted import planted_set, region
from sklearn.cluster import KMeans
from sklearn.metrics import adjusted_rand_score

from discrete_actions import actions as act
from discrete_actions import baselines, naming, outcomes
from discrete_actions import distinctive_experiences as dexp
from discrete_actions import lsequences as lseq
from discrete_actions.checks import DiscreteActionsError


def blobs(seed=0, n=40, L=20):
    """Three groups of windows: level 0 / level 3 / level 0 with a large wobble (same mean)."""
    rng = np.random.default_rng(seed)
    t = np.arange(L)
    quiet = rng.normal(0.0, 0.05, (n, L, 2))
    high = 3.0 + rng.normal(0.0, 0.05, (n, L, 2))
    # whole periods of a sine: the same mean (0) as quiet, a far larger spread
    wobble = np.sin(2 * np.pi * t / L)[None, :, None] * 1.5 + rng.normal(0.0, 0.05, (n, L, 2))
    X = np.concatenate([quiet, high, wobble])
    truth = np.repeat([0, 1, 2], n)
    return X, truth


def test_features_are_channel_means_then_standard_deviations():
    w = np.array([[[1.0, 10.0], [3.0, 10.0], [5.0, 16.0]]])  # one window, L = 3, d = 2
    f = baselines.features(w)
    assert f.shape == (1, 4)
    np.testing.assert_allclose(f[0], [3.0, 12.0, np.std([1, 3, 5]), np.std([10, 10, 16])])


def test_three_groups_are_recovered_and_centroids_are_their_mean_windows():
    X, truth = blobs()
    model = baselines.fit_features(X, k=3, seed=0)
    labels = baselines.tokenize_features(X, model)
    assert adjusted_rand_score(truth, labels) == 1.0
    for c in range(3):
        np.testing.assert_allclose(model.centroids[c], X[labels == c].mean(axis=0))
    assert model.k == 3 and model.engine == "features" and model.band is None
    assert model.centroids.shape == (3, 20, 2)


def test_the_standard_deviation_feature_separates_windows_with_equal_means():
    # quiet and wobble share their mean (about 0); only the within-window spread tells them
    # apart. Standardised, the spread counts; raw, the two groups' means are what k-means sees.
    X, truth = blobs(seed=1)
    two = np.isin(truth, [0, 2])
    labels = baselines.tokenize_features(X[two], baselines.fit_features(X[two], k=2, seed=0))
    assert adjusted_rand_score(truth[two], labels) == 1.0


def test_labels_are_scikit_learns_kmeans_on_the_standardised_features():
    X, _ = blobs(seed=2)
    X = X + np.random.default_rng(5).normal(0, 0.7, X.shape)  # overlapping groups: labels depend on the fit
    model = baselines.fit_features(X, k=4, seed=3)
    F = baselines.features(X)
    Z = (F - F.mean(axis=0)) / F.std(axis=0)
    ref = KMeans(n_clusters=4, n_init=baselines.N_INIT, random_state=3).fit(Z)
    np.testing.assert_array_equal(baselines.tokenize_features(X, model), ref.labels_)
    np.testing.assert_allclose(model.centers, ref.cluster_centers_)
    assert model.inertia == pytest.approx(ref.inertia_)


def test_same_seed_same_model_and_the_seed_is_used():
    X, _ = blobs(seed=3)
    X = X + np.random.default_rng(6).normal(0, 1.0, X.shape)  # no clear structure: seeds differ
    a = baselines.fit_features(X, k=6, seed=0, n_init=1)
    b = baselines.fit_features(X, k=6, seed=0, n_init=1)
    np.testing.assert_array_equal(a.centers, b.centers)
    others = [baselines.fit_features(X, k=6, seed=s, n_init=1).centers for s in range(1, 6)]
    assert any(c.shape != a.centers.shape or not np.allclose(c, a.centers) for c in others)


def test_centroids_unscale_to_the_mean_physical_window_and_are_named():
    es = planted_set(seed=0, n_wheels=40, n_other=6, T=300)
    seqs = lseq.sample(es, L=20, M=400, seed=0)
    X, starts, scaler = seqs.X, seqs.starts, seqs.scaler
    model = baselines.fit_features(X, k=3, seed=0)
    labels = baselines.tokenize_features(X, model)
    raw = lseq.raw_windows(lseq.unwrapped(es), starts, 20)  # physical units, heading relative
    physical = scaler.unscale(model.centroids)
    for c in range(3):
        np.testing.assert_allclose(physical[c], raw[labels == c].mean(axis=0), atol=1e-9)
    names = {naming.name_centroid(p) for p in physical}
    assert names <= set(naming.MOTIONS)
    assert len(names) >= 2  # spin-left, spin-right, straight/still: not all one motion


def test_the_planted_regions_come_through_the_downstream_stages():
    # The baseline in place of the DTW alphabet, then the unchanged tests of paper 2.3-2.4.
    es = planted_set(seed=0)
    seqs = lseq.sample(es, L=20, M=300, seed=0)
    X, scaler = seqs.X, seqs.scaler
    model = baselines.fit_features(X, k=4, seed=0)
    windows, owner = lseq.tile(es, scaler)
    labels = baselines.tokenize_features(windows, model)
    n = outcomes.counts(labels, owner, es.n, model.k)
    selected = dexp.select(n, 0.05).selected
    wheels = es.indices("wheels")
    grid = act.Grid(6, -100.0, 200.0)
    cells = grid.cell_of(es.params[wheels])
    regions = np.array([region(*p) for p in es.params[wheels]])
    best = {}
    for c in range(model.k):
        t = act.test_action(selected[wheels, c], cells, 36, randomizations=1000, seed=c)
        if t.m:
            chosen = regions[selected[wheels, c]]
            best[c] = (t.p_value, max(np.mean(chosen == r) for r in ("left", "right")))
    # some centroid is one planted turning region, purely, and its D is significant
    assert any(p < 0.01 and purity == 1.0 for p, purity in best.values())


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"k": 0}, "k must be in"),
        ({"k": 121}, "k must be in"),
        ({"seed": -1}, "seed must be in"),
        ({"n_init": 0}, "n_init must be in"),
        ({"max_iter": 0}, "max_iter must be in"),
    ],
)
def test_bad_arguments_name_the_parameter(kwargs, message):
    X, _ = blobs()
    with pytest.raises(DiscreteActionsError, match=message):
        baselines.fit_features(X, **({"k": 3} | kwargs))


def test_bad_windows_are_refused():
    with pytest.raises(DiscreteActionsError, match="windows must be"):
        baselines.fit_features(np.zeros((10, 5)), k=2)
    X, _ = blobs()
    X[0, 0, 0] = np.nan
    with pytest.raises(DiscreteActionsError, match="NaN"):
        baselines.fit_features(X, k=2)
    model = baselines.fit_features(blobs()[0], k=2)
    with pytest.raises(DiscreteActionsError, match="channels"):
        baselines.tokenize_features(np.zeros((3, 20, 5)), model)
    with pytest.raises(DiscreteActionsError, match="FeatureModel"):
        baselines.tokenize_features(blobs()[0], object())


def test_identical_windows_cannot_fill_more_clusters_than_they_have_values():
    X = np.zeros((12, 10, 2))
    X[6:] = 1.0  # two distinct windows, asked for three clusters
    with pytest.raises(DiscreteActionsError, match="empty"):
        baselines.fit_features(X, k=3)
