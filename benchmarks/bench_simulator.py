"""How fast the simulator records the default experience set, and how big the shipped file is.

    python benchmarks/bench_simulator.py [--repeat 3]

Prints robot seconds per wall-clock second (the goal for issue 2 is at least 500x on one core;
the simulator is single-threaded), the cost of one tick split into physics and the rest, and
the size of data/experiences.npz.
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")

from discrete_actions.experiences import collect  # noqa: E402
from discrete_actions.robot import Simulator  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()

    best = best_cpu = float("inf")
    for _ in range(args.repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        es = collect(seed=0)
        best, best_cpu = min(best, time.perf_counter() - t0), min(best_cpu, time.process_time() - c0)
    robot_s = float(es.durations.sum())
    print(f"default set: {es.n} experiences, {robot_s:.0f} s of robot time, sonar recorded")
    print(f"collect(seed=0): {best:.2f} s (best of {args.repeat}) = {robot_s / best:.0f}x real time")
    # On a shared machine the wall time counts the other jobs too; the CPU time is this process's.
    print(f"  CPU time: {best_cpu:.2f} s = {robot_s / best_cpu:.0f}x real time per CPU second")

    sim = Simulator(seed=0)
    n = 5000
    t0 = time.perf_counter()
    for _ in range(n):
        sim.space.step(0.01)
    physics = (time.perf_counter() - t0) / n
    sim = Simulator(seed=0)
    t0 = time.perf_counter()
    for _ in range(n):
        sim.step(120.0, 80.0)
    tick = (time.perf_counter() - t0) / n
    print(f"one tick: {tick * 1e6:.1f} us, of which pymunk's space.step {physics * 1e6:.1f} us")
    print(f"per-tick bound at this physics cost: {0.01 / physics:.0f}x real time")

    path = ROOT / "data" / "experiences.npz"
    if path.exists():
        print(f"{path.relative_to(ROOT)}: {path.stat().st_size / 1e6:.1f} MB")


if __name__ == "__main__":
    main()
