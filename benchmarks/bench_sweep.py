"""How long a sweep takes on each backend, and what a task costs beyond the pipeline itself.

    python benchmarks/bench_sweep.py [--seeds 0-19] [--k 6,8,10] [--randomizations 5000]

A 20-seed x 3-setting sweep (k = 6, 8, 10 at the other defaults: 60 tasks) with 1 and 2 loky
workers and on a 2-worker Dask LocalCluster. The data sets are simulated once (timed on its
own, 2 loky workers) and copied into each run's DIR, so the three walls time the same work.
Then the overhead per task: the same first tasks run directly (``Pipeline.run`` in this
process, data already loaded) against their seconds in the 1-worker sweep's timings.csv, and
the client's share (loading, sending, writing, merging) of the 1-worker wall. Slow (about
half an hour on two cores); figures printed, never asserted.
"""

from __future__ import annotations

import argparse
import csv
import shutil
import tempfile
import time
from pathlib import Path


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="0-19")
    ap.add_argument("--k", default="6,8,10")
    ap.add_argument("--randomizations", type=int, default=5000)
    ap.add_argument("--direct", type=int, default=6, help="tasks run directly for the overhead (default 6)")
    args = ap.parse_args()

    from discrete_actions import sweep as sw
    from discrete_actions.experiences import load

    settings = dict(k=args.k, randomizations=args.randomizations)
    spec = sw.Sweep(seeds=args.seeds, **settings)
    tasks = spec.tasks()
    root = Path(tempfile.mkdtemp(prefix="bench-sweep-"))
    try:
        seed_dir = root / "data-only"
        sw.prepare(seed_dir, spec)
        t0 = time.perf_counter()
        with sw._Session(sw.Backend("loky", 2)):  # noqa: SLF001 -- times the simulation stage alone
            sw._simulate_missing(spec, sw.Layout(seed_dir), list(spec.seeds), 1, [], progress=False)  # noqa: SLF001
        t_sim = time.perf_counter() - t0
        print(f"## Sweep: {len(spec.seeds)} data seeds x {len(tasks) // len(spec.seeds)} settings = {len(tasks)} tasks "
              f"(k {args.k}, R {args.randomizations}, other settings the defaults)")  # fmt: skip
        print(f"simulating {len(spec.seeds)} data sets, 2 loky workers: {t_sim:.1f} s")
        print("| backend | wall | per task | distinct worker pids |")
        print("|---|---|---|---|")
        walls = {}
        for label, kw in [("loky, 1 worker", dict(backend="loky", workers=1)),
                          ("loky, 2 workers", dict(backend="loky", workers=2)),
                          ("dask LocalCluster, 2 workers", dict(backend="dask", workers=2))]:  # fmt: skip
            out = root / f"{kw['backend']}{kw['workers']}"
            shutil.copytree(seed_dir, out)
            t0 = time.perf_counter()
            res = sw.run(args.seeds, out=out, progress=False, **kw, **settings)
            walls[label] = wall = time.perf_counter() - t0
            pids = {t["pid"] for t in res.timings if t["kind"] == "task"}
            assert res.ran == len(tasks) and not res.failures
            print(f"| {label} | {wall:.1f} s | {wall / len(tasks):.2f} s | {len(pids)} |", flush=True)

        with open(root / "loky1" / "timings.csv", newline="") as f:
            in_sweep = {r["task"]: float(r["seconds"]) for r in csv.DictReader(f) if r["kind"] == "task"}
        direct = []
        for task in tasks[: args.direct]:
            es = load(sw.Layout(seed_dir).data_file(task.data_seed))
            t0 = time.perf_counter()
            sw.evaluate(spec, task, es)  # exactly the task's pipeline runs, no joblib, no files
            direct.append((task.id, time.perf_counter() - t0))
        d = sum(t for _, t in direct) / len(direct)
        s = sum(in_sweep[i] for i, _ in direct) / len(direct)
        client = (walls["loky, 1 worker"] - sum(in_sweep.values())) / len(tasks)
        print(f"\n## Overhead per task (the first {len(direct)} tasks)")
        print(f"pipeline run directly in one process: {d:.2f} s; the same tasks inside the 1-worker sweep: {s:.2f} s "
              f"({s - d:+.2f} s); the client's share per task (load, send, write, merge): {client:.3f} s")  # fmt: skip
        speed = walls["loky, 1 worker"] / walls["loky, 2 workers"]
        dask = walls["loky, 1 worker"] / walls["dask LocalCluster, 2 workers"]
        print(f"speed-up with 2 workers: loky {speed:.2f}x, dask {dask:.2f}x")
    finally:
        shutil.rmtree(root, ignore_errors=True)


if __name__ == "__main__":
    main()
