"""Issue 17's goals: learned preconditions, planning with them, and the PDDL route.

    python benchmarks/bench_preconditions.py [--runs 300] [--layouts 12] [--tasks 20] [--seed 0]

Prints, from the shipped data and its learned actions:

1. per action, the decision tree's balanced accuracy on held-out pen layouts against its
   shuffled-outcome null (999 shuffles) and the p-value; the goal is read on the action whose
   outcome depends most on context (``preconditions.most_context_dependent``): accuracy >= 0.9,
   null <= 0.6, p < 0.01;
2. A* on ``planning.box_tasks`` (a box between start and goal) without and with the learned
   preconditions (trained on every practice layout; the tasks' pens are new layouts; and with
   trees of the "touched" outcome, any contact, beside them): success,
   bumps per trial (the simulator's contacts), time to goal; the goal: bumps at least halved at
   no lower success;
3. the PDDL route on the same tasks (pyperplan on the lattice, executed with replanning):
   plans found, success, grounding and search time per plan; the goal: plans for >= 90% of the
   tasks within 60 s each, >= 80% reaching the goal, beside A*'s rates.
Nothing here is asserted; the closing note of issue 17 quotes the figures.
"""

from __future__ import annotations

import argparse
import time


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--runs", type=int, default=300, help="practice runs per action")
    parser.add_argument("--layouts", type=int, default=12, help="practice pen layouts")
    parser.add_argument("--tasks", type=int, default=20, help="box tasks")
    parser.add_argument("--seed", type=int, default=0, help="practice seed (the tasks use seed + 1)")
    args = parser.parse_args()

    from discrete_actions import planning, practice, symbols
    from discrete_actions import preconditions as pc
    from discrete_actions.config import Config
    from discrete_actions.experiences import load_shipped
    from discrete_actions.pipeline import Pipeline

    t0 = time.perf_counter()
    pipe, cfg = Pipeline(load_shipped()), Config()
    result = pipe.run(cfg)
    models = planning.models_from_result(result, pipe.es)
    p = practice.practise(models, args.runs, seed=args.seed, layouts=args.layouts,
                          alphabet=result.alphabet, scaler=pipe.sequences(cfg).scaler)  # fmt: skip
    print(practice.summary_text(p))
    print(f"(practice: {time.perf_counter() - t0:.1f} s with the pipeline)\n")

    print("1. preconditions on held-out layouts")
    evals = {m.name: pc.evaluate(p, m.name, seed=args.seed) for m in models}
    for ev in evals.values():
        print("  " + ev.line())
    key = pc.most_context_dependent(p)
    ev = evals[key]
    ok = ev.balanced_accuracy >= 0.9 and ev.null_mean <= 0.6 and ev.p_value < 0.01
    print(f"  goal on {key!r} (the most context-dependent): accuracy {ev.balanced_accuracy:.3f} (>= 0.9), "
          f"null {ev.null_mean:.3f} (<= 0.6), p {ev.p_value:.4f} (< 0.01): {'met' if ok else 'NOT met'}")  # fmt: skip
    pres = pc.fit_all(p)
    for pre in pres:
        print(pc.rules_text(pre))
    print("  the same trees predicting 'touched' (any contact in the run) instead of 'blocked':")
    for m in models:
        print("  " + pc.evaluate(p, m.name, seed=args.seed, target="touched").line())
    touched = pc.fit_all(p, target="touched")

    print(f"\n2. A* on {args.tasks} box tasks, without and with preconditions")
    tasks = planning.box_tasks(args.tasks, seed=args.seed + 1)
    t1 = time.perf_counter()
    astar = planning.evaluate_preconditions(models, pres, tasks)
    astar["with (touched)"] = planning.evaluate_preconditions(models, touched, tasks)["with"]
    table = planning.summary(astar)
    print(planning.comparison_text(table))
    w, wo = table["with"], table["without"]
    ok = w["mean_bumps"] <= 0.5 * wo["mean_bumps"] and w["success_rate"] >= wo["success_rate"]
    print(
        f"  goal (bumps at least halved, success no lower): {'met' if ok else 'NOT met'}"
        f"  ({time.perf_counter() - t1:.0f} s)"
    )

    print(f"\n3. the PDDL route on the same {args.tasks} tasks")
    t2 = time.perf_counter()
    route = symbols.evaluate(models, pres, tasks)
    stable = symbols.summary(route)
    print(symbols.summary_text(stable))
    slow = max(t.ground_time + t.search_time for trials in route.values() for t in trials)
    for name in ("without", "with"):
        row = stable[name]
        ok = row["planned_rate"] >= 0.9 and row["success_rate"] >= 0.8
        print(f"  goal {name} preconditions (plans >= 90%, reached >= 80%): {'met' if ok else 'NOT met'}; "
              f"A* reached {table[name]['success_rate']:.0%} on the same tasks")  # fmt: skip
    print(f"  the slowest trial's planning (all its plans): {slow:.1f} s  ({time.perf_counter() - t2:.0f} s)")


if __name__ == "__main__":
    main()
