"""Distinctive outcomes: which centroids does a controller cause? (paper 2.2)

For centroid C and controller P the paper compares p(C | P) with p(C | not P). We take each as
the share of windows labelled C among the windows of the experiences run with P (resp. with
another controller), and d = p(C | P) - p(C | not P).

The windows of one experience are not independent, so the default test randomizes over whole
experiences: the controller labels are shuffled among the experiences R times and d is
recomputed (Cohen, *Empirical Methods for AI*). The sign test is two one-sided randomization
tests (docs/method.md, "Distinctive outcomes"),

    p+ = (1 + #{d* >= d}) / (1 + R),   p- = (1 + #{d* <= d}) / (1 + R),   p = min(1, 2 min(p+, p-)),

and the sign is the tail that rejects: ``+`` where p < alpha and p+ < p-, ``-`` where p < alpha
and p- < p+. Why not |d|: with groups of 96 and 24 runs the null distribution of d is lopsided
(one heavy run landing in the small group makes d* large), so |d*| >= |d| counts the wrong
tail's outliers against a positive d.

``best_p_value`` and ``min_runs`` compute the power limit of any experience-level test: an outcome
seen in K runs, all of one controller, can do no better than C(n_P, K) / C(n, K).

The naive 2 x 2 G-test on window counts is offered to show why it is far too confident: it
treats a 15 s run as 30 independent observations. Its sign is the sign of d.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

# scipy.stats is imported inside the functions that use it: at module level it was two thirds
# of `import discrete_actions.pipeline` (0.95 s -> 0.37 s).
from .checks import TIE_TOL, Seed, check_alpha, check_choice, check_int, check_random_state
from .config import MAX_RANDOMIZATIONS, TESTS
from .controllers import CONTROLLERS


@dataclass(frozen=True)
class CentroidTests:
    """Per controller (rows, ``controllers`` order) and centroid (columns): d and p-values.

    ``p`` is the two-sided p-value. For the randomization test, ``p_plus`` and ``p_minus`` are
    its two one-sided p-values (p = min(1, 2 min(p+, p-)), docs/method.md, "Distinctive outcomes"); for the G-test
    they are None and the sign is the sign of d.
    """

    controllers: tuple[str, ...]
    d: np.ndarray  # (n_controllers, k)
    p: np.ndarray  # (n_controllers, k)
    test: str
    p_plus: np.ndarray | None = None  # (n_controllers, k): d* >= d
    p_minus: np.ndarray | None = None  # (n_controllers, k): d* <= d

    def signs(self, alpha: float) -> np.ndarray:
        """'+', '-' or '0' per (controller, centroid) at ``alpha`` (paper 2.2).

        Randomization: the tail that rejects (p+ < p- gives '+'). The two one-sided p-values
        cannot both be small (every d* lies in one tail or the other), so where p < alpha < 1/2
        exactly one tail is the smaller. G-test: the sign of d.
        """
        alpha = check_alpha(alpha)
        out = np.full(self.d.shape, "0", dtype="<U1")
        sig = self.p < alpha
        if self.p_plus is None or self.p_minus is None:
            up, down = self.d > 0, self.d < 0
        else:
            up, down = self.p_plus < self.p_minus, self.p_minus < self.p_plus
        out[sig & up] = "+"
        out[sig & down] = "-"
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
    """Test every centroid against every controller present in ``controller`` (paper 2.2).

    ``n`` is the (n_experiences, k) window-count matrix from ``counts``. ``randomization``
    (default): two one-sided randomization tests over whole experiences, R = ``randomizations``
    label shuffles, ties within ``TIE_TOL``; ``gtest``: the 2 x 2 G-test on window counts.
    """
    test = check_choice("test", test, TESTS)
    R = check_int("randomizations", randomizations, 1, MAX_RANDOMIZATIONS)
    names = tuple(c for c in CONTROLLERS if np.any(controller == c))
    d = np.stack([_d(controller == c, n) for c in names])
    if test == "gtest":
        p = np.stack([_gtest(controller == c, n) for c in names])
        return CentroidTests(names, d, p, test)
    rng = check_random_state(seed)
    above = np.zeros_like(d)  # d* >= d, within TIE_TOL
    below = np.zeros_like(d)  # d* <= d, within TIE_TOL
    done = 0
    while done < R:  # in batches, to bound memory
        batch = min(1000, R - done)
        perms = rng.permuted(np.broadcast_to(controller, (batch, len(controller))), axis=1)
        for i, c in enumerate(names):
            d_star = _d(perms == c, n)
            above[i] += np.sum(d_star >= d[i] - TIE_TOL, axis=0)
            below[i] += np.sum(d_star <= d[i] + TIE_TOL, axis=0)
        done += batch
    p_plus, p_minus = (1 + above) / (1 + R), (1 + below) / (1 + R)
    # Two one-sided tests at alpha / 2 each (Bonferroni): valid whatever the null's shape.
    p = np.minimum(1.0, 2 * np.minimum(p_plus, p_minus))
    return CentroidTests(names, d, p, test, p_plus, p_minus)


def _gtest(member: np.ndarray, n: np.ndarray) -> np.ndarray:
    inside = n[member].sum(axis=0)
    outside = n[~member].sum(axis=0)
    p = np.ones(n.shape[1])
    from scipy import stats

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


def best_p_value(K: int, n_P: int, n: int) -> float:
    """The smallest one-sided p any experience-level test can give an outcome seen in ``K``
    runs, all of them run with one controller that has ``n_P`` of the ``n`` runs
    (docs/method.md, "Distinctive outcomes").

    Shuffling the controller labels puts all K runs under that controller with probability
    C(n_P, K) / C(n, K), the hypergeometric probability of K successes in K draws; no
    arrangement of the labels is more extreme than that one. (For d pooled over windows the
    limit is approximate, as runs differ in length; a randomization p is also never below
    1 / (1 + R).)
    """
    n = check_int("n", n, 1)
    n_P = check_int("n_P", n_P, 1, n)
    K = check_int("K", K, 1, n_P)
    from scipy import stats

    return float(stats.hypergeom(M=n, n=n_P, N=K).pmf(K))


def min_runs(n_P: int, n: int, alpha: float = 0.01, tails: int = 1) -> int | None:
    """The smallest K whose best p (``best_p_value``), times ``tails``, is below ``alpha``.

    ``tails=1`` is a one-sided test; ``tails=2`` is the package's sign test, whose
    p = min(1, 2 min(p+, p-)) doubles the better tail. None if no K <= n_P gets there (e.g.
    n_P = n). With 96 wheels runs of 120 at alpha = 0.01: 19 one-sided, 22 for the sign test.
    """
    n = check_int("n", n, 1)
    n_P = check_int("n_P", n_P, 1, n)
    alpha = check_alpha(alpha)
    tails = check_int("tails", tails, 1, 2)
    K = np.arange(1, n_P + 1)
    from scipy import stats

    best = tails * stats.hypergeom(M=n, n=n_P, N=K).pmf(K)
    hits = np.flatnonzero(best < alpha)
    return int(K[hits[0]]) if hits.size else None
