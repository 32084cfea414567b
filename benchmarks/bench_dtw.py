"""The numba DTW engine against tslearn, side by side in one run, and the pipeline's timings.

    python benchmarks/bench_dtw.py [--skip-tslearn]

Prints, for the default L-sequences of the shipped data (M = 2400, L = 50, 5 channels, k = 8,
full DTW, 10 iterations, the same initial centroids for both engines): the k-means fit time and
inertia of each, the DTW throughput in cells per second, the whole reproduction (warm) against
tslearn's fit alone, the recomputation times after a parameter change, a fresh process's first
full run with the compile cache warm, and the peak memory of a reproduction. The goals are in
issue 4; nothing here is asserted.
"""

from __future__ import annotations

import argparse
import resource
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "data" / "experiences.npz"


def timed(fn, repeat: int = 1):
    best, out = float("inf"), None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--skip-tslearn", action="store_true", help="only our engine (the tslearn fit takes ~30 s)")
    args = ap.parse_args()

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from discrete_actions import alphabet, dtw, figures
    from discrete_actions import lsequences as lseq
    from discrete_actions.experiences import load
    from discrete_actions.pipeline import Config, Pipeline

    es = load(DATA)
    X, _, _ = lseq.sample(es, 50, 2400, np.random.default_rng(np.random.SeedSequence([0, 0])))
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

    print("\n## The pipeline (shipped data, defaults)")
    pipe = Pipeline(es)
    t_cold, res = timed(lambda: pipe.run(Config()))
    print(f"whole method, first run in this process: {t_cold:.2f} s ({len(res.actions)} actions)")
    t_warm, _ = timed(lambda: Pipeline(es).run(Config()), repeat=2)
    line = f"whole method, warm (new Pipeline, compiled code loaded): {t_warm:.2f} s"
    if not args.skip_tslearn:
        line += f" = {t_warm / t_ref:.2f} of tslearn's fit alone (goal <= 0.25)"
    print(line)
    for label, change in [
        ("alpha 0.01 -> 0.05", {"alpha": 0.05}),
        ("correction -> holm", {"correction": "holm"}),
        ("grid 6 -> 5", {"grid": 5}),
    ]:
        t, r = timed(lambda change=change: pipe.run(Config(**change)))

        def redraw(r=r):
            fig = figures.figure2(r)
            fig.canvas.draw()
            plt.close(fig)

        t_first, _ = timed(redraw)
        t_fig, _ = timed(redraw, repeat=3)
        print(
            f"recompute after {label:20s}: {t * 1000:7.1f} ms; with Figure 2 redrawn {(t + t_fig) * 1000:7.1f} ms "
            f"(best of 3; the first redraw {(t + t_first) * 1000:.0f} ms)"
        )
    for label, change in [("k 8 -> 6", {"k": 6}), ("L 50 -> 40", {"L": 40})]:
        t, _ = timed(lambda change=change: pipe.run(Config(**change)))
        print(f"recompute after {label:20s}: {t:7.2f} s (goal < 3 s)")

    print("\n## A fresh process (compile cache warm)")
    code = (
        "import time; t = time.perf_counter()\n"
        "from discrete_actions.experiences import load\n"
        "from discrete_actions.pipeline import Pipeline\n"
        f"Pipeline(load({str(DATA)!r})).run()\n"
        "print(time.perf_counter() - t)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    print(f"import + load + whole method: {float(out.stdout.strip().splitlines()[-1]):.2f} s (goal < 5 s)")

    with tempfile.TemporaryDirectory() as tmp:
        before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
        cmd = [sys.executable, "-m", "discrete_actions", "reproduce", "--data", str(DATA), "--out", tmp]
        subprocess.run(cmd, capture_output=True, check=True)
        peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    print(f"peak memory of `reproduce` (max RSS of the child): {max(peak, before) / 1024:.0f} MB (goal < 1 GB)")


if __name__ == "__main__":
    main()
