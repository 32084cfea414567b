"""The paper's procedure beside the all-centroids one, scored against the world's truth.

    python benchmarks/truth_seeds.py [--seeds 0 1 2] [--jobs 1]

For each seed of ``simulate`` (seed 0 is the shipped file) it runs two procedures on the same
clustering: ``paper`` (the window-level G-test as the screen, only wheels' + centroids, as the
paper's section 2.5) and ``all-centroids`` (the package's default, every centroid to the KL
test). Per action: its centroid, name (from its cells), outcome name, cells, raw KL p, whether
it survives Holm and BH across the tested centroids, and its experience purity and recall
against each run's true motion (``discrete_actions.truth``, METHOD section 8). Per seed also
the number of wheels ``+`` centroids under the experience-level sign test at 0.01, and the
true motions of the wheels runs. Contact is unknown in schema-1 data, so no run is blocked there.
"""

from __future__ import annotations

import argparse
import time
from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
METHODS = {"paper": {"test": "gtest", "screen": "significant"}, "all-centroids": {}}


def study(seed: int) -> str:
    from discrete_actions import truth
    from discrete_actions.experiences import collect, load
    from discrete_actions.pipeline import Config, Pipeline

    t0 = time.perf_counter()
    es = load(ROOT / "data" / "experiences.npz") if seed == 0 else collect(seed=seed)
    names = truth.true_motion_names(es)
    pipe = Pipeline(es)
    w = es.indices("wheels")
    lines = [f"### seed {seed}", ""]
    lines.append("wheels runs by true motion: " + ", ".join(f"{k} {v}" for k, v in Counter(names[w]).most_common()))
    for method, change in METHODS.items():
        res = pipe.run(Config().replace(**change))
        tested = sorted(c for c, t in res.tests.items() if t.m > 0)
        surv = truth.survivors([res.tests[c].p_value for c in tested], res.config.alpha)
        holm, bh = dict(zip(tested, surv.holm)), dict(zip(tested, surv.bh))
        if method == "all-centroids":
            plus = res.centroid_tests.positive("wheels", res.config.alpha)
            lines.append(f"sign test (experience level, 0.01): wheels + centroids {list(map(int, plus))}")
        lines += ["", f"{method}: {len(res.actions)} actions, {len(tested)} centroids tested", ""]
        lines.append(
            "| C | name | outcome name | cells | KL p | Holm | BH | distinctive in cells | exp. purity | recall |"
        )
        lines.append("|---|---|---|---|---|---|---|---|---|---|")
        for a in res.actions:
            s = truth.score_action(a, res, es, names)
            true_of = Counter(names[list(s.experiences)]).most_common(2)
            lines.append(
                f"| C{a.centroid} | {a.label} | {a.outcome_label} | {len(a.cells)} | {a.p_value:.2g} "
                f"| {'yes' if holm[a.centroid] else 'no'} | {'yes' if bh[a.centroid] else 'no'} "
                f"| {len(s.experiences)} ({', '.join(f'{k} {v}' for k, v in true_of)}) "
                f"| {s.experience_purity:.0%} | {s.recall:.0%} |"
            )
    lines.append(f"\n({time.perf_counter() - t0:.0f} s)\n")
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    ap.add_argument("--jobs", type=int, default=1)
    args = ap.parse_args()
    if args.jobs == 1:
        rows = map(study, args.seeds)
    else:
        from concurrent.futures import ProcessPoolExecutor

        rows = ProcessPoolExecutor(args.jobs).map(study, args.seeds)
    for row in rows:
        print(row, flush=True)


if __name__ == "__main__":
    main()
