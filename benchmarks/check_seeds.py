"""The science check: does the method find actions a person would name apart on every seed,
and nothing when the wheels parameters are shuffled?

    python benchmarks/check_seeds.py [--seeds 0 1 2 3 4 5] [--shuffles 5] [--jobs 2]

For each seed of ``simulate`` (seed 0 is the shipped file) it runs the method at the defaults
and prints the number of significant actions, how many different motion names they carry, the
mean cell purity and how many command and outcome names agree; then it reruns the grid tests
with the parameters shuffled among the wheels runs (the clustering is reused) and prints how
many actions those null data sets give. The last column is for planning (notebook 09): the
mean absolute error of the action models' effects against what their commands really do.
"""

from __future__ import annotations

import argparse
import os
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def study(seed: int, shuffles: int) -> str:
    from discrete_actions.experiences import collect, load
    from discrete_actions.pipeline import Config, Pipeline
    from discrete_actions.planning import models_from_result
    from discrete_actions.validation import effect_errors

    t0 = time.perf_counter()
    es = load(ROOT / "data" / "experiences.npz") if seed == 0 else collect(seed=seed)
    pipe = Pipeline(es)
    res = pipe.run(Config())
    acts = res.actions
    names = sorted({a.label for a in acts})
    purity = sum(a.purity for a in acts) / len(acts) if acts else 0.0
    agree = sum(a.agree for a in acts)
    null = [len(pipe.shuffled(seed=1000 + s).run(Config()).actions) for s in range(shuffles)]
    ok = len(names) >= 4 and purity >= 0.7 and agree * 2 > len(acts)
    err = abs(effect_errors(models_from_result(res, pipe.es))).mean(axis=0) if acts else (float("nan"),) * 2
    return (
        f"| {seed} | {len(acts)} | {len(names)} ({', '.join(names)}) | {purity:.0%} | {agree}/{len(acts)} "
        f"| {'yes' if ok else 'NO'} | {null} | {err[0]:.1f} mm/s, {err[1]:.1f} deg/s "
        f"| {time.perf_counter() - t0:.0f} s |"
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2, 3, 4, 5])
    ap.add_argument("--shuffles", type=int, default=5)
    ap.add_argument("--jobs", type=int, default=min(2, os.cpu_count() or 1))
    args = ap.parse_args()
    print("| seed | actions | motion names | mean purity | names agree | criteria met | actions on shuffled "
          "| model effect error | time |")  # fmt: skip
    print("|---|---|---|---|---|---|---|---|---|")
    with ProcessPoolExecutor(args.jobs) as pool:
        for row in pool.map(study, args.seeds, [args.shuffles] * len(args.seeds)):
            print(row, flush=True)


if __name__ == "__main__":
    main()
