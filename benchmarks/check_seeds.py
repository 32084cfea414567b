"""The science check: does the method find actions a person would name apart on every seed,
and nothing when the wheels parameters are shuffled?

    python benchmarks/check_seeds.py [--seeds 0-5] [--shuffles 5] [--workers 2] [--out DIR]

A thin call of the sweep (``python -m discrete_actions sweep --seeds 0-5 --shuffles 5`` at the
defaults, ``discrete_actions/sweep.py``), printed per data seed: the number of significant
actions, their motion names, their mean experience purity and recall against the world truth
(empty where ``discrete_actions.truth`` is not installed), and how many actions each shuffled
copy gives. With ``--out`` the sweep's DIR is kept (and a rerun resumes it). The planning
column of earlier versions (the action models' effect error) is notebook 09's and
``validation.effect_errors``'.
"""

from __future__ import annotations

import argparse
import os


def main() -> None:
    from discrete_actions import sweep

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="0-5", help="data seeds, e.g. 0-5 or 0,3,7 (default 0-5)")
    ap.add_argument("--shuffles", type=int, default=5, help="shuffled copies per seed (default 5)")
    ap.add_argument("--workers", type=int, default=min(2, os.cpu_count() or 1))
    ap.add_argument("--out", default=None, help="keep the sweep's DIR here (default: a temporary one)")
    args = ap.parse_args()
    rows = sweep.run(args.seeds, shuffles=args.shuffles, workers=args.workers, out=args.out)
    if rows.failures:
        raise SystemExit(f"{len(rows.failures)} task(s) failed: {rows.failures[0]['error']}")

    def show(x):
        return "-" if x is None else f"{x:.0%}"

    print("| seed | actions | motion names | experience purity | recall | criteria met | actions on shuffled |")
    print("|---|---|---|---|---|---|---|")
    for seed in sweep.parse_seeds(args.seeds):
        real = next(r for r in rows if r.data_seed == seed and r.shuffle == 0)
        null = [r.actions for r in rows if r.data_seed == seed and r.shuffle > 0]
        # issue 3's criteria: at least four motions told apart, and (where the truth is known)
        # actions whose experiences mostly do what the action's name says
        ok = real.names >= 4 and (real.experience_purity is None or real.experience_purity >= 0.7)
        names = ", ".join(sorted(set(real.labels)))
        print(f"| {seed} | {real.actions} | {real.names} ({names}) | {show(real.experience_purity)} "
              f"| {show(real.recall)} | {'yes' if ok else 'NO'} | {null} |")  # fmt: skip


if __name__ == "__main__":
    main()
