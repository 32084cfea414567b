"""A summary-feature baseline for the alphabet: k-means on per-window channel statistics.

The paper (2.2) clusters whole L-sequences with DTW so that each centroid is a prototypical
time series. The baseline asks whether the time series matter at all in this world: it keeps
only each window's per-channel mean and standard deviation (10 numbers for the 5 channels) and
clusters those with scikit-learn's ``KMeans`` (Euclidean, Lloyd's algorithm, ``n_init`` fixed,
``random_state`` from the seed). Everything downstream of the alphabet (distinctive outcomes,
distinctive experiences, the grid tests of paper 2.3-2.4) is unchanged, so any difference in
the actions found is the alphabet's (issue 15, item 2).

Choices:

- The features are computed from the *scaled* windows (``lsequences``: heading relative to the
  window's start and divided by its global scale, velocities standardised globally), so the
  heading-change feature means what the DTW alphabet sees.
- The 10 features are then z-scored by their mean and standard deviation over the clustered
  windows (``standardize=True``, scikit-learn's usual ``StandardScaler`` step). Without it the
  within-window standard deviations (encoder noise, about 0.05 in scaled units) would weigh
  almost nothing against the means (about 1), and the baseline would be k-means on channel
  means alone.
- ``FeatureModel.centroids`` are the *mean scaled window* of each cluster, (k, L, 5), in the
  same units as ``alphabet.Alphabet.centroids``: the pipeline's ``scaler.unscale`` turns them
  into physical units (heading change in degrees, mm/s, deg/s), and ``naming.name_centroid``
  names them from their mean velocities, exactly as it names DTW centroids.
- The model carries the attribute names of ``alphabet.Alphabet`` (``centroids``, ``inertia``,
  ``n_iter``, ``band``, ``engine``, ``k``) so code that reads a ``Result.alphabet`` works on
  it. Its ``inertia`` is scikit-learn's: the sum of squared distances in standardised feature
  space, not comparable with a DTW inertia.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from .checks import DiscreteActionsError, check_int

ENGINE = "features"
N_INIT = 10  # fixed, so that a result depends on the seed only (scikit-learn's "auto" may change)


@dataclass(frozen=True)
class FeatureModel:
    """A k-means clustering of window summary features, usable where an ``Alphabet`` is.

    ``centers`` (k, 2d) are the k-means centres in the clustered (standardised) feature space;
    ``feature_mean`` and ``feature_std`` (2d,) map raw features to it; ``centroids`` (k, L, d)
    are the mean scaled window of each cluster (see the module docstring).
    """

    centers: np.ndarray
    feature_mean: np.ndarray
    feature_std: np.ndarray
    centroids: np.ndarray
    inertia: float
    n_iter: int
    seed: int
    n_init: int = N_INIT
    band: int | None = None  # no DTW: kept so the model reads like an Alphabet
    engine: str = ENGINE

    @property
    def k(self) -> int:
        return len(self.centers)


def _check_windows(windows: np.ndarray, name: str = "windows") -> np.ndarray:
    windows = np.asarray(windows, dtype=np.float64)
    if windows.ndim != 3 or len(windows) == 0 or windows.shape[1] < 2:
        raise DiscreteActionsError(f"{name} must be a non-empty (M, L, d) array with L >= 2, got shape {windows.shape}")
    if not np.all(np.isfinite(windows)):
        raise DiscreteActionsError(f"{name} contain NaN or infinity")
    return windows


def features(windows: np.ndarray) -> np.ndarray:
    """Per-window channel means, then channel standard deviations: (M, 2d) from (M, L, d).

    Paper 2.2 compares whole L-sequences; these 2d numbers are all the baseline keeps of one.
    """
    windows = _check_windows(windows)
    return np.concatenate([windows.mean(axis=1), windows.std(axis=1)], axis=1)


def fit_features(
    windows: np.ndarray,
    k: int = 8,
    seed: int = 0,
    n_init: int = N_INIT,
    max_iter: int = 300,
    standardize: bool = True,
) -> FeatureModel:
    """Cluster ``windows`` (M, L, d) by their summary features with ``KMeans``.

    ``seed`` is the pipeline's ``Config.seed``, passed as ``random_state`` just as the DTW
    alphabet passes it to its k-means++ seeding (``alphabet.fit(..., seed=cfg.seed)``), so one
    configuration gives one clustering. ``n_init`` k-means++ starts are run and the best kept.
    """
    from sklearn.cluster import KMeans

    windows = _check_windows(windows)
    k = check_int("k", k, 1, len(windows))
    seed = check_int("seed", seed, 0, 2**32 - 1)  # scikit-learn's random_state range
    n_init = check_int("n_init", n_init, 1, 1000)
    max_iter = check_int("max_iter", max_iter, 1, 100_000)
    F = features(windows)
    mean = F.mean(axis=0) if standardize else np.zeros(F.shape[1])
    std = F.std(axis=0) if standardize else np.ones(F.shape[1])
    std = np.where(std > 0, std, 1.0)  # a constant feature carries no information: leave it at 0
    Z = (F - mean) / std
    km = KMeans(n_clusters=k, n_init=n_init, max_iter=max_iter, random_state=seed)
    with warnings.catch_warnings():
        # Duplicate points (e.g. null runs' identical windows) make scikit-learn warn that it
        # found fewer distinct clusters; the empty-cluster check below is the one that matters.
        warnings.simplefilter("ignore")
        labels = km.fit_predict(Z)
    counts = np.bincount(labels, minlength=k)
    if np.any(counts == 0):
        raise DiscreteActionsError(f"k-means left a cluster empty: k = {k} is too many for these windows")
    centroids = np.stack([windows[labels == c].mean(axis=0) for c in range(k)])
    return FeatureModel(
        centers=np.asarray(km.cluster_centers_, dtype=np.float64),
        feature_mean=mean,
        feature_std=std,
        centroids=centroids,
        inertia=float(km.inertia_),
        n_iter=int(km.n_iter_),
        seed=seed,
        n_init=n_init,
    )


def feature_distances(windows: np.ndarray, model: FeatureModel) -> np.ndarray:
    """Euclidean distance (n, k) from every window's standardised features to every centre."""
    if not isinstance(model, FeatureModel):
        raise DiscreteActionsError(f"model must be a FeatureModel, got {type(model).__name__}")
    F = features(windows)
    if F.shape[1] != model.centers.shape[1]:
        raise DiscreteActionsError(
            f"windows have {F.shape[1] // 2} channels, the model was fitted on {model.centers.shape[1] // 2}"
        )
    Z = (F - model.feature_mean) / model.feature_std
    return np.sqrt(np.maximum(((Z[:, None, :] - model.centers[None, :, :]) ** 2).sum(axis=-1), 0.0))


def tokenize_features(windows: np.ndarray, model: FeatureModel) -> np.ndarray:
    """Label each window (n, L, d) with its nearest centre (ties to the lowest index), as
    ``alphabet.tokenize`` labels windows with their nearest DTW centroid (paper 2.2)."""
    return np.argmin(feature_distances(windows, model), axis=1)
