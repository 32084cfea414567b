"""Where does time warping matter in this world? Bumps at different offsets (issue 15, item 4).

    python benchmarks/study_warping.py [--data DIR] [--seeds 0-9] [--out docs/study/warping.json]

The study's windows of a steady command have nothing to warp: a window that starts 10 samples
later looks the same. A bump is an event: the schema-2 ``contact`` array says on which tick
the robot's body first touches a wall or an object, and the wheel and velocity channels change
there (the robot stops or is deflected). A window holding a bump at sample 10 and one holding
it at sample 40 are the same event shifted, which DTW can align and Euclidean distance cannot.

Windows, per simulated set (the study's, ``DIR/seed-S.npz``; L = 50 samples = 0.5 s, scaled
with the pipeline's ``lsequences`` scaler of that set):

- ``bump``: for every contact onset with no contact in the 50 samples before it, the window
  that holds the onset at an offset drawn uniformly from 5..44 (``offsets="varied"``), or at
  offset 25 for every onset (``offsets="aligned"``, the same windows without the shifts);
- ``free``: as many windows with no contact, at random starts in the same set's runs;
- ``pinned``: as many windows in contact throughout.

Scorers, for each metric (full DTW, DTW band 5, Euclidean = band 0, the summary features):

- ``knn``: leave-one-out 1-nearest-neighbour accuracy of the three labels, from the distance
  matrix alone (no clustering randomness);
- ``ari``: the adjusted Rand index between a k = 3 clustering (``dtw.kmeans`` for the DTW
  metrics, ``baselines.fit_features`` for the features, seed 0) and the three labels -- the
  study's scorer of agreement between partitions.

Time warping matters for bumps if DTW beats Euclidean on the varied offsets by clearly more
than on the aligned ones (where there is nothing to warp). Every number is per set; the page
reports the median and range over the sets.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np
from sklearn.metrics import adjusted_rand_score

from discrete_actions import baselines, dtw
from discrete_actions import lsequences as lseq
from discrete_actions.experiences import load
from discrete_actions.files import write_text
from discrete_actions.sweep import parse_seeds

L = 50
METRICS = {"full DTW": None, "band 5": 5, "Euclidean (band 0)": 0, "features": "features"}
OFFSETS = ("varied", "aligned")
SCORES = ("knn", "ari", "offset_ari")


def event_windows(es, offsets: str, rng: np.random.Generator, strong: float = 0.0
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
    """Scaled windows (n, L, 5), labels (0 free, 1 bump, 2 pinned) and each bump's offset (-1
    for the others) of one set. All three kinds come from the same runs and onsets: the L
    samples just before an onset (free, same command), the window holding it, and the L samples
    from it on where the robot stays in contact that long (pinned)."""
    data = lseq.unwrapped(es)
    scaler = lseq.fit_scaler(es, L, data)
    contact = np.asarray(es.contact, dtype=bool)
    starts, labels, offs = [], [], []
    for a, z in zip(es.offsets[:-1], es.offsets[1:]):
        c = contact[a:z]
        for t in np.flatnonzero(c[1:] & ~c[:-1]) + 1:
            o = int(rng.integers(5, 45)) if offsets == "varied" else 25
            if t - L < 0 or t - o + L > len(c) or t + L > len(c) or c[t - L : t].any():
                continue
            v = es.samples[a:z, 3]
            if strong and abs(v[t + L // 2 : t + L].mean() - v[t - L // 2 : t].mean()) <= strong:
                continue
            starts += [a + t - L, a + t - o]
            labels += [0, 1]
            offs += [-1, o]
            if c[t : t + L].all():
                starts.append(a + t)
                labels.append(2)
                offs.append(-1)
    starts_ = np.asarray(starts, dtype=np.int64)
    return scaler.scale(lseq.raw_windows(data, starts_, L)), np.asarray(labels), np.asarray(offs)


def distances(X: np.ndarray, metric) -> np.ndarray:
    if metric == "features":
        model = baselines.fit_features(X, 1, 0)  # one centre: only the standardisation is used
        Z = (baselines.features(X) - model.feature_mean) / model.feature_std
        return np.sqrt(((Z[:, None] - Z[None]) ** 2).sum(-1))
    return dtw.cdist(X, X, metric)


def knn(D: np.ndarray, labels: np.ndarray) -> float:
    D = D.copy()
    np.fill_diagonal(D, np.inf)
    return float(np.mean(labels[np.argmin(D, axis=1)] == labels))


def clusters(X: np.ndarray, metric) -> np.ndarray:
    """k = 3 cluster labels of ``X`` with the metric (seed 0)."""
    if metric == "features":
        return baselines.tokenize_features(X, baselines.fit_features(X, 3, 0))
    return dtw.kmeans(X, 3, metric, 10, 0).labels


def scores(X: np.ndarray, labels: np.ndarray, offs: np.ndarray, metric) -> dict[str, float]:
    found = clusters(X, metric)
    bump = labels == 1
    tercile = np.digitize(offs[bump], [18, 32])  # offsets 5-17, 18-31, 32-44
    return {"knn": knn(distances(X, metric), labels), "ari": float(adjusted_rand_score(labels, found)),
            "offset_ari": float(adjusted_rand_score(tercile, found[bump]))}  # fmt: skip


POPULATIONS = {"every onset": 0.0, "strong bumps (v changes by > 30 mm/s)": 30.0}


def pooled(sets, offsets: str, strong: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    parts = [event_windows(es, offsets, np.random.default_rng(np.random.SeedSequence([s, OFFSETS.index(offsets)])),
                           strong) for s, es in sets]  # fmt: skip
    return tuple(np.concatenate([p[i] for p in parts]) for i in range(3))  # type: ignore[return-value]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", type=Path, default=Path("study-out/default/data"))
    ap.add_argument("--seeds", default="0-9", help="sets for every onset")
    ap.add_argument("--strong-seeds", default="0-19", help="sets for the strong bumps (rarer: more sets)")
    ap.add_argument("--out", type=Path, default=Path("docs/study/warping.json"))
    args = ap.parse_args()
    t0 = time.perf_counter()
    seeds = {"every onset": parse_seeds(args.seeds), "strong bumps (v changes by > 30 mm/s)":
             parse_seeds(args.strong_seeds)}  # fmt: skip
    cache = {s: load(args.data / f"seed-{s}.npz") for s in sorted(set().union(*seeds.values()))}
    results = []
    for pop, strong in POPULATIONS.items():
        sets = [(s, cache[s]) for s in seeds[pop]]
        for offsets in OFFSETS:
            X, labels, offs = pooled(sets, offsets, strong)
            rec = {
                "population": pop,
                "offsets": offsets,
                "seeds": list(seeds[pop]),
                "windows": dict(zip(("free", "bump", "pinned"), np.bincount(labels, minlength=3).tolist())),
            }
            for name, metric in METRICS.items():
                rec[name] = scores(X, labels, offs, metric)
            results.append(rec)
            print(json.dumps(rec), flush=True)
    doc = {"command": f"python benchmarks/study_warping.py --data {args.data} --seeds {args.seeds} "
                      f"--strong-seeds {args.strong_seeds}",
           "L": L, "results": results, "seconds": round(time.perf_counter() - t0, 1)}  # fmt: skip
    args.out.parent.mkdir(parents=True, exist_ok=True)
    write_text(args.out, json.dumps(doc, indent=1) + "\n")
    print(f"({doc['seconds']} s)")


if __name__ == "__main__":
    main()
