"""The alphabet of outcomes: DTW k-means centroids, and tokenizing with them (paper 2.2).

The k centroids of a DTW k-means clustering of the L-sequences discretise the sensor space:
each stands for the L-sequences most similar to it, so any experience can be written as a
string of centroid labels. Clustering uses tslearn's ``TimeSeriesKMeans`` (DBA barycenters,
multivariate DTW as tslearn defines it); full DTW by default, or a Sakoe-Chiba band.

Two engines compute it: ``numba`` (default, ``discrete_actions.dtw``: the same distances,
barycenters and k-means loop, several times faster; ``tests/test_dtw.py`` holds it to
tslearn) and ``tslearn`` (the reference). One known difference: with a band, tslearn's k-means
assigns with the banded DTW but computes its DBA barycenters with full DTW (it passes the
constraint by name where its compiled path function expects a number); ours bands both.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from . import dtw
from .checks import DiscreteActionsError, check_choice, check_int
from .config import ENGINES


@dataclass(frozen=True)
class Alphabet:
    """k centroids (k, L, 5) in scaled units, with the clustering's inertia and iterations."""

    centroids: np.ndarray
    inertia: float
    n_iter: int
    band: int | None
    engine: str = "numba"

    @property
    def k(self) -> int:
        return len(self.centroids)


def _metric_params(band: int | None) -> dict:
    if band is None:
        return {}
    return {"global_constraint": "sakoe_chiba", "sakoe_chiba_radius": int(band)}


def check_band(band: int | None, L: int) -> int | None:
    """``None`` (full DTW) or a Sakoe-Chiba radius in [0, L - 1]."""
    return None if band is None else check_int("band", band, 0, L - 1)


def fit(
    windows: np.ndarray,
    k: int = 8,
    band: int | None = None,
    seed: int = 0,
    max_iter: int = 10,
    engine: str = "numba",
    init: np.ndarray | None = None,
) -> Alphabet:
    """Cluster ``windows`` (M, L, d) into ``k`` clusters with DTW k-means.

    ``init`` (k, L, d) fixes the initial centroids (otherwise k-means++ from ``seed``, an int
    because tslearn's ``random_state`` takes one).
    """
    if windows.ndim != 3 or len(windows) == 0:
        raise DiscreteActionsError(f"windows must be a non-empty (M, L, d) array, got shape {windows.shape}")
    k = check_int("k", k, 1, len(windows))
    seed = check_int("seed", seed, 0)
    band = check_band(band, windows.shape[1])
    max_iter = check_int("max_iter", max_iter, 1, 1000)
    engine = check_choice("engine", engine, ENGINES)
    if engine == "numba":
        km = dtw.kmeans(windows, k, band, max_iter, seed, init)
        return Alphabet(km.centroids, km.inertia, km.n_iter, band, engine)

    from tslearn.clustering import TimeSeriesKMeans

    km = TimeSeriesKMeans(
        n_clusters=k,
        metric="dtw",
        max_iter=max_iter,
        random_state=seed,
        metric_params=_metric_params(band),
        init="k-means++" if init is None else np.asarray(init, dtype=np.float64),
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # tslearn warns about empty clusters and h5py
        km.fit(windows)
    return Alphabet(
        centroids=np.asarray(km.cluster_centers_, dtype=np.float64),
        inertia=float(km.inertia_),
        n_iter=int(km.n_iter_),
        band=band,
        engine=engine,
    )


def distances(windows: np.ndarray, alphabet: Alphabet) -> np.ndarray:
    """DTW distance (n, k) from every window to every centroid, with the alphabet's engine."""
    if alphabet.engine == "numba":
        return dtw.cdist(windows, alphabet.centroids, alphabet.band)
    from tslearn.metrics import cdist_dtw

    return cdist_dtw(windows, alphabet.centroids, **_metric_params(alphabet.band))


def tokenize(windows: np.ndarray, alphabet: Alphabet) -> np.ndarray:
    """Label each window with its nearest centroid under the clustering's DTW.

    The numba engine finds the nearest centroid with early abandoning (the same labels as
    the argmin of ``distances``, ties to the lowest index).
    """
    if alphabet.engine == "numba":
        return dtw.nearest(windows, alphabet.centroids, alphabet.band)[0]
    return np.argmin(distances(windows, alphabet), axis=1)
