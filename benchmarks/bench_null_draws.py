"""Memory of the KL grid test's null draws at a large R (issue 16): the (R, N) rank matrix held
whole (``null_ranks``, what every R used before) against ``NullDraws`` (made 2000 rows at a
time). Prints peak traced memory (numpy's allocations are traced) and seconds; same p-value.

    python benchmarks/bench_null_draws.py [--randomizations 1000000] [--n 96]
"""

import argparse
import time
import tracemalloc

import numpy as np

from discrete_actions import actions as act


def measure(what: str, make) -> float:
    tracemalloc.start()
    t0 = time.perf_counter()
    test = make()
    seconds = time.perf_counter() - t0
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    print(f"{what:34s} peak {peak / 2**20:8.1f} MiB  {seconds:6.1f} s  p = {test.p_value:.6f}")
    return test.p_value


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--randomizations", type=int, default=1_000_000)
    ap.add_argument("--n", type=int, default=96, help="wheels experiences (the shipped set: 96)")
    args = ap.parse_args()
    R, N = args.randomizations, args.n
    rng = np.random.default_rng(0)
    selected, cells = rng.random(N) < 0.3, rng.integers(0, 36, N)
    seed = np.random.SeedSequence([0, 2])
    print(f"R = {R}, N = {N}, 36 cells")
    a = measure("whole (R, N) ranks (null_ranks)", lambda: act.test_action(
        selected, cells, 36, R, ranks=act.null_ranks(N, R, seed)))  # fmt: skip
    b = measure("chunked (NullDraws)", lambda: act.test_action(selected, cells, 36, R, ranks=act.NullDraws(N, R, seed)))
    assert a == b


if __name__ == "__main__":
    main()
