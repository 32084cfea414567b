"""Distinctive outcomes: which centroids does a controller cause? (paper 2.2)

For centroid C and controller P the paper compares p(C | P) with p(C | not P). We take each as
the share of windows labelled C among the windows of the experiences run with P (resp. with
another controller), and d = p(C | P) - p(C | not P).

The windows of one experience are not independent, so the default test randomizes over whole
experiences: the controller labels are shuffled among the experiences R times and d is
recomputed; the two-sided p-value is (1 + #{|d*| >= |d|}) / (1 + R) (Cohen, *Empirical Methods
for AI*). The naive 2 x 2 G-test on window counts is offered to show why it is far too
confident: it treats a 15 s run as 30 independent observations.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import stats

from .checks import TIE_TOL, Seed, check_alpha, check_choice, check_int, check_random_state
from .config import TESTS
from .controllers import CONTROLLERS


@dataclass(frozen=True)
class CentroidTests:
    """Per controller (rows, ``controllers`` order) and centroid (columns): d and p-values."""

    controllers: tuple[str, ...]
    d: np.ndarray  # (n_controllers, k)
    p: np.ndarray  # (n_controllers, k)
    test: str

    def signs(self, alpha: float) -> np.ndarray:
        """'+', '-' or '0' per (controller, centroid): the sign of d where p < alpha."""
        alpha = check_alpha(alpha)
        out = np.full(self.d.shape, "0", dtype="<U1")
        sig = self.p < alpha
        out[sig & (self.d > 0)] = "+"
        out[sig & (self.d < 0)] = "-"
        return out

    def positive(self, controller: str, alpha: float) -> np.ndarray:
        """Indices of the positively distinctive centroids of ``controller``."""
        row = self.controllers.index(controller)
        return np.flatnonzero(self.signs(alpha)[row] == "+")


def counts(labels: np.ndarray, owner: np.ndarray, n_experiences: int, k: int) -> np.ndarray:
    """Windows per (experience, centroid): an (n, k) integer matrix."""
    out = np.zeros((n_experiences, k), dtype=np.int64)
    np.add.at(out, (owner, labels), 1)
    return out


def _d(member: np.ndarray, n: np.ndarray) -> np.ndarray:
    """d for membership matrices member (..., n_exp) against window counts n (n_exp, k)."""
    inside = member.astype(np.float64) @ n  # (..., k)
    outside = n.sum(axis=0) - inside
    tot_in = inside.sum(axis=-1, keepdims=True)
    tot_out = outside.sum(axis=-1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.nan_to_num(inside / tot_in) - np.nan_to_num(outside / tot_out)


def test_centroids(
    n: np.ndarray,
    controller: np.ndarray,
    test: str = "randomization",
    randomizations: int = 5000,
    seed: Seed = 0,
) -> CentroidTests:
    """Test every centroid against every controller present in ``controller``.

    ``n`` is the (n_experiences, k) window-count matrix from ``counts``.
    """
    test = check_choice("test", test, TESTS)
    R = check_int("randomizations", randomizations, 1, 10_000_000)
    names = tuple(c for c in CONTROLLERS if np.any(controller == c))
    d = np.stack([_d(controller == c, n) for c in names])
    if test == "gtest":
        p = np.stack([_gtest(controller == c, n) for c in names])
        return CentroidTests(names, d, p, test)
    rng = check_random_state(seed)
    exceed = np.zeros_like(d)
    done = 0
    while done < R:  # in batches, to bound memory
        batch = min(1000, R - done)
        perms = rng.permuted(np.broadcast_to(controller, (batch, len(controller))), axis=1)
        for i, c in enumerate(names):
            exceed[i] += np.sum(np.abs(_d(perms == c, n)) >= np.abs(d[i]) - TIE_TOL, axis=0)
        done += batch
    return CentroidTests(names, d, (1 + exceed) / (1 + R), test)


def _gtest(member: np.ndarray, n: np.ndarray) -> np.ndarray:
    inside = n[member].sum(axis=0)
    outside = n[~member].sum(axis=0)
    p = np.ones(n.shape[1])
    for j in range(n.shape[1]):
        table = np.array([[inside[j], inside.sum() - inside[j]], [outside[j], outside.sum() - outside[j]]])
        if np.all(table.sum(axis=0) > 0) and np.all(table.sum(axis=1) > 0):
            p[j] = stats.chi2_contingency(table, correction=False, lambda_="log-likelihood")[1]
    # A p-value that underflows to 0 is reported as the smallest positive float: p lies in (0, 1].
    return np.maximum(p, np.finfo(float).tiny)


def null_rejection_rate(
    n: np.ndarray,
    controller: np.ndarray,
    test: str = "randomization",
    alpha: float = 0.01,
    shuffles: int = 200,
    randomizations: int = 1000,
    seed: Seed = 0,
) -> float:
    """How often ``test`` calls a centroid distinctive when nothing is: the controller labels
    are shuffled among the experiences ``shuffles`` times, and the share of all (controller,
    centroid) tests with p < alpha is returned. A valid test gives about ``alpha``.
    """
    alpha = check_alpha(alpha)
    shuffles = check_int("shuffles", shuffles, 1, 100_000)
    rng = check_random_state(seed)
    rejected = total = 0
    for _ in range(shuffles):
        res = test_centroids(n, rng.permutation(controller), test, randomizations, rng)
        rejected += int(np.sum(res.p < alpha))
        total += res.p.size
    return rejected / total


def shares(n: np.ndarray, controller: np.ndarray, name: str) -> tuple[np.ndarray, np.ndarray]:
    """(p(C | name), p(C | not name)) per centroid: shares of windows labelled C (paper 2.2)."""
    mine = np.asarray(controller) == name
    inside, outside = n[mine].sum(axis=0), n[~mine].sum(axis=0)
    return inside / max(inside.sum(), 1), outside / max(outside.sum(), 1)
