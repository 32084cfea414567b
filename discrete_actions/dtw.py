"""A fast DTW engine in numba: distances, DBA barycenters and DTW k-means (paper 2.2).

It computes what tslearn computes: multivariate DTW with a squared-Euclidean local cost,
the square root of the accumulated cost, an optional Sakoe-Chiba band |i - j| <= radius; DBA
barycenters by Petitjean's method (tslearn's ``dtw_barycenter_averaging_petitjean``, the one
``TimeSeriesKMeans(metric="dtw")`` uses: at most 30 iterations, tolerance 1e-5, the same path
tie-breaking); and k-means with tslearn's loop (assign, update, stop when the inertia changes
by less than 1e-6). ``tests/test_dtw.py`` holds it to tslearn.

Why write our own: tslearn's DBA is mostly Python overhead (a list of aligned points per
barycenter index, per iteration), and its DTW runs one pair at a time. Here the pairs run in
parallel over the cores; each row's local costs are computed first, channel-major, in a loop
the compiler vectorises; full DTW runs two series at once against the same centroid, so the
processor overlaps two dependency chains; a DBA step accumulates the aligned points in place;
nearest-centroid search abandons a candidate once a whole row exceeds the best so far. Every
one of these keeps tslearn's numbers. Compiled functions are cached on disk (``cache=True``)
so a new kernel does not compile them again.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit, prange

from .checks import DiscreteActionsError, Seed, check_int, check_random_state

FULL = -1  # radius meaning "no band"


@njit(cache=True, nogil=True, inline="always")
def _band_row(i, n, m, radius):
    """Columns [lo, hi) of row i inside tslearn's Sakoe-Chiba mask (all of them if radius < 0)."""
    if radius < 0:
        return 0, m
    if n > m:
        return max(0, i - (n - m + radius)), min(m, i + radius + 1)
    return max(0, i - radius), min(m, i + (m - n + radius) + 1)


@njit(cache=True, nogil=True, inline="always")
def _cost_row(a, i, bT, lo, hi, row):
    """Local costs of row i against columns [lo, hi): channel-major, so the loop over j is
    contiguous and vectorises; summed over channels in order, exactly as one cell at a time."""
    for j in range(lo, hi):
        row[j] = 0.0
    for k in range(bT.shape[0]):
        x = a[i, k]
        for j in range(lo, hi):
            diff = x - bT[k, j]
            row[j] += diff * diff


@njit(cache=True, nogil=True)
def _dtw_sq_full(a, bT, prev, cur, row, abandon):
    """``_dtw_sq`` without a band: constant loop bounds, which the compiler vectorises (about
    twice as fast as the banded kernel on full DTW)."""
    n, d, m = a.shape[0], bT.shape[0], bT.shape[1]
    for j in range(m + 1):
        prev[j] = np.inf
    prev[0] = 0.0
    for i in range(n):
        cur[0] = np.inf  # the column before the first: no path starts there after row 0
        for j in range(m):
            row[j] = 0.0
        for k in range(d):
            x = a[i, k]
            for j in range(m):
                diff = x - bT[k, j]
                row[j] += diff * diff
        left = np.inf
        diag = prev[0]
        for j in range(m):
            up = prev[j + 1]
            left = row[j] + min(left, min(up, diag))
            cur[j + 1] = left
            diag = up
        if abandon < np.inf:
            row_min = np.inf
            for j in range(1, m + 1):
                row_min = min(row_min, cur[j])
            if row_min > abandon:
                return np.inf
        prev, cur = cur, prev
    return prev[m]


@njit(cache=True, nogil=True, inline="always")
def _cost_rows_pair(a1, a2, i, bT, r1, r2):
    """Row i's local costs of two series against all of ``bT`` (full DTW, constant bounds)."""
    d, m = bT.shape
    for j in range(m):
        r1[j] = 0.0
        r2[j] = 0.0
    for k in range(d):
        x1 = a1[i, k]
        x2 = a2[i, k]
        for j in range(m):
            y = bT[k, j]
            e1 = x1 - y
            e2 = x2 - y
            r1[j] += e1 * e1
            r2[j] += e2 * e2


@njit(cache=True, nogil=True)
def _dtw_sq_full_pair(a1, a2, bT, buf):
    """Two full DTWs against the same ``bT`` at once: two independent loop-carried chains,
    which the processor overlaps. ``buf`` is (6, m + 1) scratch. Same numbers as one at a time."""
    n, m = a1.shape[0], bT.shape[1]
    p1, c1, r1, p2, c2, r2 = buf[0], buf[1], buf[2], buf[3], buf[4], buf[5]
    for j in range(m + 1):
        p1[j] = np.inf
        p2[j] = np.inf
    p1[0] = 0.0
    p2[0] = 0.0
    for i in range(n):
        c1[0] = np.inf
        c2[0] = np.inf
        _cost_rows_pair(a1, a2, i, bT, r1, r2)
        left1 = np.inf
        left2 = np.inf
        diag1 = p1[0]
        diag2 = p2[0]
        for j in range(m):
            up1 = p1[j + 1]
            up2 = p2[j + 1]
            left1 = r1[j] + min(left1, min(up1, diag1))
            left2 = r2[j] + min(left2, min(up2, diag2))
            c1[j + 1] = left1
            c2[j + 1] = left2
            diag1 = up1
            diag2 = up2
        p1, c1 = c1, p1
        p2, c2 = c2, p2
    return p1[m], p2[m]


@njit(cache=True, nogil=True)
def _dtw_sq(a, bT, radius, prev, cur, row, abandon):
    """Accumulated squared cost of the best path between ``a`` (n, d) and ``bT`` (d, m),
    keeping two rows (buffers of length m + 1) and a row of local costs (length m).

    Early abandoning: every path crosses every row, so once a whole row exceeds ``abandon``
    the result would too, and inf is returned at once (pass inf to never abandon).
    """
    if radius < 0:
        return _dtw_sq_full(a, bT, prev, cur, row, abandon)
    n, m = a.shape[0], bT.shape[1]
    for j in range(m + 1):
        prev[j] = np.inf
    prev[0] = 0.0
    for i in range(n):
        lo, hi = _band_row(i, n, m, radius)
        _cost_row(a, i, bT, lo, hi, row)
        for j in range(lo + 1):
            cur[j] = np.inf
        for j in range(hi + 1, m + 1):
            cur[j] = np.inf
        left = np.inf  # cur[j], kept in a register
        diag = prev[lo]
        row_min = np.inf
        for j in range(lo, hi):
            up = prev[j + 1]
            # min(up, diag) does not depend on the previous cell, so one min and one add stand
            # on the loop-carried chain; the minimum's value is the same in any order.
            left = row[j] + min(left, min(up, diag))
            cur[j + 1] = left
            diag = up
            row_min = min(row_min, left)
        if row_min > abandon:
            return np.inf
        prev, cur = cur, prev
    return prev[m]


@njit(cache=True, nogil=True)
def _acc_matrix(a, bT, radius, acc, row):
    """Fill ``acc`` (n + 1, m + 1) with the accumulated cost, inf outside the band (as tslearn).

    Full DTW in DBA goes through ``_acc_matrix_full_pair``; this is the general (banded) case."""
    n, m = a.shape[0], bT.shape[1]
    for i in range(n + 1):
        for j in range(m + 1):
            acc[i, j] = np.inf
    acc[0, 0] = 0.0
    for i in range(n):
        lo, hi = _band_row(i, n, m, radius)
        _cost_row(a, i, bT, lo, hi, row)
        left = acc[i + 1, lo]
        diag = acc[i, lo]
        for j in range(lo, hi):
            up = acc[i, j + 1]
            left = row[j] + min(left, min(up, diag))
            acc[i + 1, j + 1] = left
            diag = up


@njit(cache=True, nogil=True)
def _acc_matrix_full_pair(a1, a2, bT, acc1, acc2, r1, r2):
    """``_acc_matrix`` for two series against the same ``bT``, full DTW, chains interleaved."""
    n, m = a1.shape[0], bT.shape[1]
    for j in range(m + 1):
        acc1[0, j] = np.inf
        acc2[0, j] = np.inf
    for i in range(n + 1):
        acc1[i, 0] = np.inf
        acc2[i, 0] = np.inf
    acc1[0, 0] = 0.0
    acc2[0, 0] = 0.0
    for i in range(n):
        _cost_rows_pair(a1, a2, i, bT, r1, r2)
        left1 = np.inf
        left2 = np.inf
        diag1 = acc1[i, 0]
        diag2 = acc2[i, 0]
        for j in range(m):
            up1 = acc1[i, j + 1]
            up2 = acc2[i, j + 1]
            left1 = r1[j] + min(left1, min(up1, diag1))
            left2 = r2[j] + min(left2, min(up2, diag2))
            acc1[i + 1, j + 1] = left1
            acc2[i + 1, j + 1] = left2
            diag1 = up1
            diag2 = up2


@njit(cache=True, nogil=True)
def _channel_major(Y):
    """(n, m, d) -> (n, d, m), contiguous."""
    n, m, d = Y.shape
    out = np.empty((n, d, m))
    for s in range(n):
        for k in range(d):
            for t in range(m):
                out[s, k, t] = Y[s, t, k]
    return out


@njit(cache=True, nogil=True)
def _path(acc, out):
    """Backtrack the optimal path through ``acc`` (n + 1, m + 1, as ``_acc_matrix`` fills it)
    into ``out`` (rows of (i, j)), with tslearn's tie-breaking.

    Returns the path length; the path is written from the end, so it occupies the last rows.
    """
    acc = acc[1:, 1:]
    i, j = acc.shape[0] - 1, acc.shape[1] - 1
    k = out.shape[0] - 1
    out[k, 0], out[k, 1] = i, j
    while i > 0 or j > 0:
        if i == 0:
            j -= 1
        elif j == 0:
            i -= 1
        else:
            diag, up, left = acc[i - 1, j - 1], acc[i - 1, j], acc[i, j - 1]
            if diag <= up and diag <= left:  # argmin: the first of equal minima
                i, j = i - 1, j - 1
            elif up <= left:
                i -= 1
            else:
                j -= 1
        k -= 1
        out[k, 0], out[k, 1] = i, j
    return out.shape[0] - k


@njit(cache=True, parallel=True)
def _cdist(X, Y, radius):
    nx, ny, m = X.shape[0], Y.shape[0], Y.shape[1]
    YT = _channel_major(Y)
    out = np.empty((nx, ny))
    if radius < 0:  # full DTW: rows of X in pairs against each column of Y
        n_pairs = (nx + 1) // 2
        n_chunks = min(n_pairs * ny, 256)
        for c in prange(n_chunks):
            buf = np.empty((6, m + 1))
            for p in range(c, n_pairs * ny, n_chunks):
                q, j = p // ny, p % ny
                i1 = 2 * q
                i2 = min(i1 + 1, nx - 1)  # an odd last row is paired with itself
                d1, d2 = _dtw_sq_full_pair(X[i1], X[i2], YT[j], buf)
                out[i1, j] = math.sqrt(d1)
                out[i2, j] = math.sqrt(d2)
        return out
    n_chunks = min(nx * ny, 256)
    for c in prange(n_chunks):  # buffers per chunk, reused for its pairs
        prev = np.empty(m + 1)
        cur = np.empty(m + 1)
        row = np.empty(m)
        for p in range(c, nx * ny, n_chunks):
            i, j = p // ny, p % ny
            out[i, j] = math.sqrt(_dtw_sq(X[i], YT[j], radius, prev, cur, row, np.inf))
    return out


@njit(cache=True, parallel=True)
def _dba_step(X, bary, radius):
    """One DBA iteration: (new barycenter, mean squared DTW cost of X to ``bary``)."""
    n, L, d = X.shape
    m = bary.shape[0]
    bT = _channel_major(bary.reshape((1, m, d)))[0]
    maxlen = L + m - 1
    paths = np.empty((n, maxlen, 2), dtype=np.int64)
    lengths = np.empty(n, dtype=np.int64)
    costs = np.empty(n)
    if radius < 0:  # full DTW: series in pairs, two interleaved chains
        n_pairs = (n + 1) // 2
        n_chunks = min(n_pairs, 64)
        for c in prange(n_chunks):  # cost matrices per chunk, reused for its series
            acc1 = np.empty((L + 1, m + 1))
            acc2 = np.empty((L + 1, m + 1))
            r1 = np.empty(m)
            r2 = np.empty(m)
            for q in range(c, n_pairs, n_chunks):
                s1 = 2 * q
                s2 = min(s1 + 1, n - 1)
                _acc_matrix_full_pair(X[s1], X[s2], bT, acc1, acc2, r1, r2)
                costs[s1] = acc1[L, m]
                lengths[s1] = _path(acc1, paths[s1])
                if s2 != s1:
                    costs[s2] = acc2[L, m]
                    lengths[s2] = _path(acc2, paths[s2])
    else:
        n_chunks = min(n, 64)
        for c in prange(n_chunks):  # one cost matrix per chunk, reused for its series
            acc = np.empty((L + 1, m + 1))
            row = np.empty(m)
            for s in range(c, n, n_chunks):
                _acc_matrix(X[s], bT, radius, acc, row)
                costs[s] = acc[L, m]
                lengths[s] = _path(acc, paths[s])
    sums = np.zeros((m, d))
    counts = np.zeros(m)
    for s in range(n):  # sequential: a fixed summation order, as tslearn's lists
        for p in range(maxlen - lengths[s], maxlen):
            i, j = paths[s, p, 0], paths[s, p, 1]
            for k in range(d):
                sums[j, k] += X[s, i, k]
            counts[j] += 1.0
    for j in range(m):
        for k in range(d):
            sums[j, k] /= counts[j]
    return sums, costs.sum() / n


@njit(cache=True, parallel=True)
def _nearest(X, Y, radius, guess):
    """Nearest of ``Y`` for every series of ``X`` (labels, squared distances), trying
    ``guess`` first and abandoning the rest early. Ties go to the lowest index, as argmin."""
    nx, ny, m = X.shape[0], Y.shape[0], Y.shape[1]
    YT = _channel_major(Y)
    labels = np.empty(nx, dtype=np.int64)
    best = np.empty(nx)
    n_chunks = min(nx, 256)
    for c in prange(n_chunks):
        prev = np.empty(m + 1)
        cur = np.empty(m + 1)
        row = np.empty(m)
        for i in range(c, nx, n_chunks):
            lab = guess[i]
            b = _dtw_sq(X[i], YT[lab], radius, prev, cur, row, np.inf)
            for j in range(ny):
                if j == lab:
                    continue
                d = _dtw_sq(X[i], YT[j], radius, prev, cur, row, b)
                if d < b or (d == b and j < lab):
                    b, lab = d, j
            labels[i] = lab
            best[i] = b
    return labels, best


def nearest(X: np.ndarray, Y: np.ndarray, band: int | None = None, guess: np.ndarray | None = None):
    """(index of the nearest of ``Y``, its DTW distance) for every series of ``X``.

    The same answer as ``cdist(X, Y).argmin(axis=1)``, faster: with a good ``guess`` (say
    the previous labels) most other candidates are abandoned after a few rows.
    """
    X, Y = _series_pair(X, Y)
    guess = np.zeros(len(X), np.int64) if guess is None else np.asarray(guess, dtype=np.int64)
    labels, sq = _nearest(X, Y, _radius(band), guess)
    return labels, np.sqrt(sq)


def _series_pair(X: np.ndarray, Y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    X = np.ascontiguousarray(X, dtype=np.float64)
    Y = np.ascontiguousarray(Y, dtype=np.float64)
    if X.ndim != 3 or Y.ndim != 3 or X.shape[2] != Y.shape[2]:
        raise DiscreteActionsError(f"X and Y must be (n, L, d) arrays with the same d, got {X.shape} and {Y.shape}")
    return X, Y


def _radius(band: int | None) -> int:
    return FULL if band is None else int(band)


def cdist(X: np.ndarray, Y: np.ndarray, band: int | None = None) -> np.ndarray:
    """DTW distances (len(X), len(Y)) between two sets of (L, d) series, as tslearn's cdist_dtw."""
    X, Y = _series_pair(X, Y)
    return _cdist(X, Y, _radius(band))


def path(x: np.ndarray, y: np.ndarray, band: int | None = None) -> tuple[list[tuple[int, int]], float]:
    """The optimal warping path between two (L, d) series and their DTW distance, as
    tslearn's ``dtw_path`` (same tie-breaking), without its compile time in every new kernel."""
    X, Y = _series_pair(np.asarray(x)[None], np.asarray(y)[None])
    n, m = X.shape[1], Y.shape[1]
    acc = np.empty((n + 1, m + 1))
    _acc_matrix(X[0], _channel_major(Y)[0], _radius(band), acc, np.empty(m))
    out = np.empty((n + m, 2), dtype=np.int64)
    length = _path(acc, out)
    return [(int(i), int(j)) for i, j in out[-length:]], float(np.sqrt(acc[n, m]))


def dba(X: np.ndarray, init: np.ndarray, band: int | None = None, max_iter: int = 30, tol: float = 1e-5) -> np.ndarray:
    """Petitjean's DBA barycenter of ``X`` (n, L, d) from ``init`` (L', d), as tslearn's."""
    X = np.ascontiguousarray(X, dtype=np.float64)
    bary = np.array(init, dtype=np.float64)
    cost_prev = np.inf
    for _ in range(max_iter):
        new, cost = _dba_step(X, bary, _radius(band))
        bary = new
        if abs(cost_prev - cost) < tol or cost_prev < cost:  # converged, or (rarely) got worse
            break
        cost_prev = cost
    return bary


def kmeans_plusplus(X: np.ndarray, k: int, band: int | None, rng: np.random.Generator) -> np.ndarray:
    """Greedy k-means++ seeding under DTW (as scikit-learn's, 2 + log k local trials)."""
    n = len(X)
    trials = 2 + int(np.log(k))
    centres = [int(rng.integers(n))]
    closest = cdist(X, X[centres], band)[:, 0] ** 2
    for _ in range(1, k):
        total = closest.sum()
        if total <= 0:  # every series already sits on a centre
            candidates = rng.choice(n, trials, replace=False)
        else:
            candidates = np.searchsorted(np.cumsum(closest), rng.random(trials) * total)
            candidates = np.minimum(candidates, n - 1)
        d2 = cdist(X, X[candidates], band) ** 2
        pots = np.minimum(closest[:, None], d2).sum(axis=0)
        best = int(np.argmin(pots))
        centres.append(int(candidates[best]))
        closest = np.minimum(closest, d2[:, best])
    return X[centres].copy()


@dataclass(frozen=True)
class KMeans:
    """A DTW k-means clustering: ``centroids`` (k, L, d), each series' ``labels``, the
    ``inertia`` (mean squared DTW distance to the assigned centroid at the last assignment, as
    tslearn reports it) and the iterations run, ``n_iter``."""

    centroids: np.ndarray
    labels: np.ndarray
    inertia: float
    n_iter: int


def kmeans(
    X: np.ndarray,
    k: int,
    band: int | None = None,
    max_iter: int = 10,
    seed: Seed = 0,
    init: np.ndarray | None = None,
    tol: float = 1e-6,
) -> KMeans:
    """DTW k-means with DBA, tslearn's loop (paper 2.2).

    With an empty cluster the run restarts from a new k-means++ seeding (tslearn does the
    same, up to 10 attempts).
    """
    X = np.ascontiguousarray(X, dtype=np.float64)
    k = check_int("k", k, 1, len(X))
    rng = check_random_state(seed)
    for _attempt in range(10):
        centres = np.array(init, dtype=np.float64) if init is not None else kmeans_plusplus(X, k, band, rng)
        old = np.inf
        empty = False
        labels = np.zeros(len(X), np.int64)
        n_iter = 0
        for _ in range(max_iter):
            n_iter += 1
            labels, dist = nearest(X, centres, band, guess=labels)
            if len(np.unique(labels)) < k:
                empty = True
                break
            inertia = float(np.mean(dist**2))
            for c in range(k):
                centres[c] = dba(X[labels == c], centres[c], band)
            if abs(old - inertia) < tol:
                break
            old = inertia
        if not empty:
            return KMeans(centres, labels, inertia, n_iter)
        if init is not None:
            raise DiscreteActionsError("k-means left a cluster empty from the given initial centroids")
    raise DiscreteActionsError(f"k-means left a cluster empty in 10 attempts: k = {k} is too many for these data")


def warm_up() -> float:
    """Compile (or load from numba's cache) every kernel of the engine, full DTW and banded, on
    tiny inputs; returns the seconds it took. Run once after an install (``doctor`` does), so
    that no notebook kernel has to compile."""
    import time

    t0 = time.perf_counter()
    rng = check_random_state(0)
    X = rng.normal(size=(6, 8, 2))
    for band in (None, 2):
        cdist(X, X[:2], band)
        nearest(X, X[:2], band)
        dba(X, X[0], band, max_iter=2)
        kmeans(X, 2, band, max_iter=2)
        path(X[0], X[1], band)
    return time.perf_counter() - t0
