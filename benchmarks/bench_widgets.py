"""How fast each notebook's panel answers, measured through the library from a script.

    python benchmarks/bench_widgets.py

Builds every panel of notebooks 01-09 in one process on the shipped data, as a kernel that ran
the whole course would, then changes each control and prints how long the panel took to
compute and draw, including the PNG rendering the panel does itself (the same work as in a
notebook). Ends with the process's peak memory. Goals in issue 5
(alpha, correction, grid well under a second; a progress bar for L and k); nothing is asserted.
"""

from __future__ import annotations

import contextlib
import io
import resource
import tempfile
import time
from pathlib import Path


def main() -> None:
    import matplotlib

    matplotlib.use("Agg")

    from discrete_actions import planning, widgets
    from discrete_actions.experiences import load_shipped
    from discrete_actions.naming import name_command
    from discrete_actions.pipeline import Config, Pipeline

    es = load_shipped()
    pipe = Pipeline(es)
    settings = Path(tempfile.mkdtemp()) / "settings.json"  # never the notebooks' own file
    rows: list[tuple[str, str, float]] = []

    def build(name, make):
        t0 = time.perf_counter()
        with contextlib.redirect_stdout(io.StringIO()):  # outside a kernel, display() prints
            panel = make()
        rows.append((name, "first draw", time.perf_counter() - t0))
        return panel

    def change(name, panel, what, **values):
        with contextlib.redirect_stdout(io.StringIO()):
            panel.set_values(**values)
        rows.append((name, what, panel.seconds))

    p = build("01 robot", widgets.robot_panel)
    change("01 robot", p, "r 150 -> 200", r=200.0)
    p = build("02 experiences", lambda: widgets.experience_panel(es))
    change("02 experiences", p, "experience 0 -> 10", experience=10)
    forward, backward = (  # as notebook 03 chooses them
        next(int(i) for i in es.indices("wheels") if name_command(*es.params[i]) == name)
        for name in ("forward", "backward")
    )
    p = build("03 DTW", lambda: widgets.dtw_panel(es, forward, backward))
    change("03 DTW", p, "band full -> 5", band=5)
    change("03 DTW", p, "delay 10 -> 20", delay=20)
    p = build("04 alphabet", lambda: widgets.alphabet_panel(pipe, experience=10, settings_path=settings))
    change("04 alphabet", p, "experience 10 -> 11", experience=11)
    change("04 alphabet", p, "k 8 -> 6 (recluster)", k=6)
    change("04 alphabet", p, "L 50 -> 40 (recluster)", L=40)
    change("04 alphabet", p, "back to L 50, k 8 (cached)", L=50, k=8)
    p = build("05 outcomes", lambda: widgets.outcomes_panel(pipe, settings_path=settings))
    change("05 outcomes", p, "alpha 0.01 -> 0.05", alpha=0.05)
    change("05 outcomes", p, "test -> gtest", test="gtest")
    p = build("06 Figure 1", lambda: widgets.figure1_panel(pipe, settings_path=settings))
    change("06 Figure 1", p, "experience alpha 0.05 -> 0.01", experience_alpha=0.01)
    p = build("07 Figure 2", lambda: widgets.actions_panel(pipe, settings_path=settings))
    change("07 Figure 2", p, "alpha 0.01 -> 0.05", alpha=0.05)
    change("07 Figure 2", p, "correction -> holm", correction="holm")
    change("07 Figure 2", p, "grid 6 -> 8", grid=8)
    change("07 Figure 2", p, "grid 8 -> 6 (cached)", grid=6)
    p = build("08 null data", lambda: widgets.null_panel(pipe, shuffles=20, settings_path=settings))
    change("08 null data", p, "alpha 0.01 -> 0.05", alpha=0.05)
    task = planning.tasks(20, seed=0)[0]  # notebook 09's panel: its first task
    action_sets = planning.action_sets(planning.learned_models(pipe, Config()))
    p = build("09 planning", lambda: widgets.plan_panel(action_sets, task))
    change("09 planning", p, "actions -> handcoded", action_set="handcoded")
    change("09 planning", p, "actions -> random (drives the whole time limit)", action_set="random")
    change("09 planning", p, "actions -> learned, goal x moved 1 m", action_set="learned",
           x=round(task.goal[0] + (1.0 if task.goal[0] < 2.5 else -1.0), 1))  # fmt: skip

    print("| panel | change | seconds |")
    print("|---|---|---|")
    for name, what, s in rows:
        print(f"| {name} | {what} | {s:.2f} |")
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"\npeak memory of this process (every panel built): {rss:.0f} MB")


if __name__ == "__main__":
    main()
