"""The numba DTW engine against tslearn, side by side in one run.

    python benchmarks/bench_dtw.py [--skip-tslearn]

Prints, for the default L-sequences of the shipped data (M = 2400, L = 50, 5 channels, k = 8,
full DTW, 10 iterations, the same initial centroids for both engines): the k-means fit time and
inertia of each with the ratio, the DTW throughput in cells per second of each, and the whole
method (warm) against tslearn's fit alone. ``bench_pipeline.py`` times the recomputations. The
goals are in issue 4; nothing here is asserted.
"""

from __future__ import annotations

import argparse
import warnings

import numpy as np
from common import DATA, timed


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--skip-tslearn", action="store_true", help="only our engine (the tslearn fit takes ~30 s)")
    args = ap.parse_args()

    from discrete_actions import alphabet, dtw
    from discrete_actions import lsequences as lseq
    from discrete_actions.experiences import load
    from discrete_actions.pipeline import Config, Pipeline

    es = load(DATA)
    X = lseq.sample(es, 50, 2400, np.random.SeedSequence([0, 0])).X
    init = X[np.random.default_rng(0).choice(len(X), 8, replace=False)].copy()
    dtw.kmeans(X[:200], 2, max_iter=1)  # compile (or load from the cache) before timing

    print("## DTW k-means fit (M = 2400, L = 50, d = 5, k = 8, full DTW, max_iter = 10, same init)")
    t_ours, ours = timed(lambda: alphabet.fit(X, 8, None, max_iter=10, engine="numba", init=init), repeat=2)
    print(f"numba engine : {t_ours:6.2f} s, inertia {ours.inertia:.6f}, {ours.n_iter} iterations")
    if not args.skip_tslearn:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            t_ref, ref = timed(lambda: alphabet.fit(X, 8, None, max_iter=10, engine="tslearn", init=init))
        print(f"tslearn      : {t_ref:6.2f} s, inertia {ref.inertia:.6f}, {ref.n_iter} iterations")
        gap = ours.inertia - ref.inertia
        print(f"speed-up     : {t_ref / t_ours:.1f}x (goal 10x); inertia ours - tslearn = {gap:+.2e}")

    print("\n## DTW throughput (2400 x 8 distances of 50 x 50 cells)")
    cells = 2400 * 8 * 50 * 50
    t_cd, _ = timed(lambda: dtw.cdist(X, ours.centroids), repeat=3)
    print(f"numba engine : {cells / t_cd / 1e6:6.0f} million cells/s (goal 500)")
    t_nn, _ = timed(lambda: dtw.nearest(X, ours.centroids), repeat=3)
    print(f"  nearest centroid with early abandoning: {t_nn:.3f} s vs full distances {t_cd:.3f} s")
    if not args.skip_tslearn:
        from tslearn.metrics import cdist_dtw

        t_ts, _ = timed(lambda: cdist_dtw(X, ours.centroids))
        print(f"tslearn      : {cells / t_ts / 1e6:6.0f} million cells/s")

    print("\n## The whole method (shipped data, defaults)")
    Pipeline(es).run(Config())
    t_warm, _ = timed(lambda: Pipeline(es).run(Config()), repeat=2)
    line = f"warm (a new Pipeline, compiled code loaded): {t_warm:.2f} s"
    if not args.skip_tslearn:
        line += f" = {t_warm / t_ref:.2f} of tslearn's fit alone (goal <= 0.25)"
    print(line)


if __name__ == "__main__":
    main()
