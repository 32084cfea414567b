"""A preview of the study of issue 15 on the current code: baselines, k, stability, the control.

    python benchmarks/study_preview.py [--seeds 0 1 2 3] [--control-seeds 0 1] [--cache DIR]

Simulated sets (``python -m discrete_actions simulate --seed S``) and smooth controls
(``control.smooth_set(S)``) at the pipeline's defaults (L = 50, M = 2400, G = 6, alpha = 0.01,
no correction, R = 5000), except where a row says otherwise. "Seed" in "ARI across seeds" is
``Config.seed``, which draws the M windows, the k-means++ start and the randomizations: the
clustering is redone on a new sample as well as from a new start. Every run is cached in
``DIR/runs.json`` (actions, distinct names, the cell -> action map), so the script resumes.

The summary-feature baseline goes through ``Pipeline.run`` itself with only its alphabet and
tokens stages replaced (``FeaturePipeline`` below), so everything downstream is the same code.

Written before measuring: what would support calling the actions discrete
--------------------------------------------------------------------------
For full DTW at the defaults, with ARI the adjusted Rand index of the parameter-cell -> action
maps (``stability``, ``by="centroid"``, ``cells="all"``), "real" the median over the simulated
seeds and "control" the median over the control seeds:

(a) seed stability: real ARI across 3 clustering seeds (k = 8) >= 0.5 and >= control + 0.2;
(b) k stability: real ARI across k in {6, 8, 12} >= control + 0.2;
(c) the count does not follow k: the least-squares slope of the median number of actions
    against k in {4, 6, 8, 10, 12} on real data <= half the control's slope, and <= 0.35
    actions per unit of k.

All three must hold to call the actions discrete. If the control's slope is itself below 0.35
(the method does not follow k even without regimes), (c) cannot discriminate: it is reported
as uninformative and the verdict rests on (a) and (b).

The summary-feature baseline and the Euclidean (band 0) rows are reported beside DTW, with no
criterion attached: whether DTW matters is the issue's item 4.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from discrete_actions import baselines, control, outcomes, stability
from discrete_actions import lsequences as lseq
from discrete_actions.experiences import load
from discrete_actions.pipeline import Config, Pipeline, Tokens

KS = (4, 6, 8, 10, 12)
K_ARI = (6, 8, 12)
CLUSTER_SEEDS = (0, 1, 2)
CONTROL_KS = (6, 8, 12)
ENGINES = {"full DTW": {"band": None}, "band 5": {"band": 5}, "Euclidean (band 0)": {"band": 0}, "features": {}}
ENGINES["features, unstandardised"] = {}  # k = 8 only, beside the others
MARGIN = 0.2  # ARI, (a) and (b)
ARI_FLOOR = 0.5  # (a)
SLOPE_RATIO = 0.5  # (c)
SLOPE_MAX = 0.35  # (c)


class FeaturePipeline(Pipeline):
    """``Pipeline`` with the alphabet and tokens stages of the summary-feature baseline.

    The cache keys still name the DTW fields (band, max_iter, engine): they are the same for
    every run here, and this pipeline is never mixed with a DTW one. ``standardize=False`` is
    the unstandardised variant, where the within-window spreads weigh almost nothing.
    """

    standardize = True

    def alphabet(self, cfg: Config):
        def compute():
            X = self.sequences(cfg).X
            return baselines.fit_features(X, cfg.k, cfg.seed, standardize=self.standardize)

        return self._cached("alphabet", cfg, compute)

    def tokens(self, cfg: Config):
        def compute():
            scaler = self.sequences(cfg).scaler
            windows, owner = lseq.tile(self.es, scaler, cfg.stride)
            labels = baselines.tokenize_features(windows, self.alphabet(cfg))
            return Tokens(labels, owner, outcomes.counts(labels, owner, self.es.n, cfg.k))

        return self._cached("tokens", cfg, compute)


class RawFeaturePipeline(FeaturePipeline):
    standardize = False


def simulated(seed: int, cache: Path) -> Path:
    path = cache / f"st_s{seed}.npz"
    if not path.exists():
        cmd = [sys.executable, "-m", "discrete_actions", "simulate", "--seed", str(seed), "--out", str(path)]
        subprocess.run(cmd, check=True)
    return path


class Runs:
    """Pipeline runs, cached on disk by (data set, engine, k, seed)."""

    def __init__(self, cache: Path, real_seeds, control_seeds) -> None:
        self.file = cache / "runs.json"
        self.store = json.loads(self.file.read_text()) if self.file.exists() else {}
        self.cache = cache
        self.pipes: dict = {}
        self.real_seeds, self.control_seeds = real_seeds, control_seeds

    def pipe(self, data: str, engine: str) -> Pipeline:
        key = (data, engine)
        if key not in self.pipes:
            kind, s = data.split(":")
            es = load(simulated(int(s), self.cache)) if kind == "real" else control.smooth_set(int(s))
            self.pipes = {k: v for k, v in self.pipes.items() if k[0] == data}  # one data set in memory
            classes = {"features": FeaturePipeline, "features, unstandardised": RawFeaturePipeline}
            self.pipes[key] = classes.get(engine, Pipeline)(es)
        return self.pipes[key]

    def get(self, data: str, engine: str, k: int = 8, seed: int = 0) -> dict:
        key = f"{data}|{engine}|k={k}|seed={seed}"
        if key not in self.store:
            cfg = Config(k=k, seed=seed, **ENGINES[engine])
            t0 = time.perf_counter()
            res = self.pipe(data, engine).run(cfg)
            self.store[key] = {
                "actions": len(res.actions),
                "names": len({a.label for a in res.actions}),
                "map": stability.cell_map(res).tolist(),
                "seconds": round(time.perf_counter() - t0, 1),
            }
            self.file.write_text(json.dumps(self.store, indent=1))
            print(f"  {key}: {self.store[key]['actions']} actions ({self.store[key]['seconds']} s)", flush=True)
        return self.store[key]


def mean_ari(maps: list[list[str]], cells: str = "all") -> float:
    n = len(maps)
    return float(np.mean([stability.map_ari(np.array(maps[i]), np.array(maps[j]), cells)
                          for i in range(n) for j in range(i + 1, n)]))  # fmt: skip


def fmt(values) -> str:
    return " / ".join(str(v) for v in values)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2, 3])
    ap.add_argument("--control-seeds", type=int, nargs="+", default=[0, 1])
    ap.add_argument("--cache", type=Path, default=Path("/tmp/study_cache"))
    args = ap.parse_args()
    args.cache.mkdir(parents=True, exist_ok=True)
    runs = Runs(args.cache, args.seeds, args.control_seeds)
    real = [f"real:{s}" for s in args.seeds]
    ctrl = [f"control:{s}" for s in args.control_seeds]
    t_start = time.perf_counter()

    # Compute data set by data set (one set in memory, its caches reused across k and engines).
    for data in real + ctrl:
        engines = ENGINES if data.startswith("real") else ("full DTW", "features")
        for engine in engines:
            runs.get(data, engine)
        for engine in ("full DTW", "features"):
            for k in KS:
                runs.get(data, engine, k=k)
            for s in CLUSTER_SEEDS:
                runs.get(data, engine, seed=s)

    print(f"\n## Actions and distinct names at the defaults (k = 8), simulated seeds {fmt(args.seeds)}\n")
    print("| engine | actions per seed | names per seed | median actions | median names |")
    print("|---|---|---|---|---|")
    for engine in ENGINES:
        a = [runs.get(d, engine)["actions"] for d in real]
        n = [runs.get(d, engine)["names"] for d in real]
        print(f"| {engine} | {fmt(a)} | {fmt(n)} | {np.median(a):g} | {np.median(n):g} |")

    print("\n## Actions against k (names in brackets)\n")
    print("| data | engine | " + " | ".join(f"k = {k}" for k in KS) + " | slope of the median |")
    print("|---|---|" + "---|" * len(KS) + "---|")
    slopes = {}
    for group, sets in (("simulated", real), ("control", ctrl)):
        for engine in ("full DTW", "features"):
            cells = []
            med = []
            for k in KS:
                a = [runs.get(d, engine, k=k)["actions"] for d in sets]
                n = [runs.get(d, engine, k=k)["names"] for d in sets]
                med.append(float(np.median(a)))
                cells.append(f"{fmt(a)} ({fmt(n)})")
            slopes[group, engine] = float(np.polyfit(KS, med, 1)[0])
            print(f"| {group} | {engine} | " + " | ".join(cells) + f" | {slopes[group, engine]:.2f} |")

    print("\n## Stability: adjusted Rand index of the cell -> action maps (all cells; claimed cells in brackets)\n")
    print(f"| data | engine | across seeds {fmt(CLUSTER_SEEDS)} (k = 8), per data set | median "
          f"| across k = {fmt(K_ARI)}, per data set | median |")  # fmt: skip
    print("|---|---|---|---|---|---|")
    aris = {}
    for group, sets in (("simulated", real), ("control", ctrl)):
        for engine in ("full DTW", "features"):
            by_seed = [[runs.get(d, engine, seed=s)["map"] for s in CLUSTER_SEEDS] for d in sets]
            by_k = [[runs.get(d, engine, k=k)["map"] for k in K_ARI] for d in sets]
            s_all = [mean_ari(m) for m in by_seed]
            s_cl = [mean_ari(m, "claimed") for m in by_seed]
            k_all = [mean_ari(m) for m in by_k]
            k_cl = [mean_ari(m, "claimed") for m in by_k]
            aris[group, engine] = (float(np.median(s_all)), float(np.median(k_all)))
            print(
                f"| {group} | {engine} | {fmt(f'{a:.2f} ({c:.2f})' for a, c in zip(s_all, s_cl))} "
                f"| {np.median(s_all):.2f} ({np.median(s_cl):.2f}) "
                f"| {fmt(f'{a:.2f} ({c:.2f})' for a, c in zip(k_all, k_cl))} "
                f"| {np.median(k_all):.2f} ({np.median(k_cl):.2f}) |"
            )

    print(f"\n## What the method returns on the smooth control (control seeds {fmt(args.control_seeds)})\n")
    print("| engine | " + " | ".join(f"k = {k}: actions (names)" for k in CONTROL_KS) + " |")
    print("|---|" + "---|" * len(CONTROL_KS))
    for engine in ("full DTW", "features"):
        cells = []
        for k in CONTROL_KS:
            a = [runs.get(d, engine, k=k)["actions"] for d in ctrl]
            n = [runs.get(d, engine, k=k)["names"] for d in ctrl]
            cells.append(f"{fmt(a)} ({fmt(n)})")
        print(f"| {engine} | " + " | ".join(cells) + " |")

    print("\n## The criteria (full DTW), written before measuring\n")
    (rs, rk), (cs, ck) = aris["simulated", "full DTW"], aris["control", "full DTW"]
    r_slope, c_slope = slopes["simulated", "full DTW"], slopes["control", "full DTW"]
    a_ok = rs >= ARI_FLOOR and rs >= cs + MARGIN
    b_ok = rk >= ck + MARGIN
    informative = c_slope >= SLOPE_MAX
    c_ok = r_slope <= SLOPE_RATIO * c_slope and r_slope <= SLOPE_MAX
    print(f"(a) ARI across seeds: simulated {rs:.2f}, control {cs:.2f}; needs >= {ARI_FLOOR} and >= control + "
          f"{MARGIN}: {'met' if a_ok else 'not met'}")  # fmt: skip
    print(f"(b) ARI across k: simulated {rk:.2f}, control {ck:.2f}; needs >= control + {MARGIN}: "
          f"{'met' if b_ok else 'not met'}")  # fmt: skip
    print(f"(c) slope of actions on k: simulated {r_slope:.2f}, control {c_slope:.2f}; needs <= {SLOPE_RATIO} x "
          f"control and <= {SLOPE_MAX}: {'met' if c_ok else 'not met'}"
          f"{'' if informative else ' (uninformative: the control does not follow k either)'}")  # fmt: skip
    verdict = a_ok and b_ok and (c_ok or not informative)
    print(f"\nVerdict: the margin for calling the actions discrete is {'met' if verdict else 'NOT met'}.")
    print(f"\n({time.perf_counter() - t_start:.0f} s in this process; cached runs are not recomputed.)")


if __name__ == "__main__":
    main()
