"""How fast the pipeline answers a change of parameter, as the notebook widgets ask it to.

    python benchmarks/bench_pipeline.py

Prints the recomputation time after an alpha, correction or grid change (statistics only),
with Figure 2 redrawn, after a k or L change (reclustering), a fresh process's first full run
with the compile cache warm, and the peak memory of ``reproduce``. Goals in issue 4; nothing
here is asserted.
"""

from __future__ import annotations

import resource
import subprocess
import sys
import tempfile

from common import DATA, timed


def main() -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from discrete_actions import figures
    from discrete_actions.experiences import load
    from discrete_actions.pipeline import Config, Pipeline

    es = load(DATA)
    print("## The pipeline (shipped data, defaults)")
    pipe = Pipeline(es)
    t_cold, res = timed(lambda: pipe.run(Config()))
    print(f"whole method, first run in this process: {t_cold:.2f} s ({len(res.actions)} actions)")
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
