"""The command line: ``python -m discrete_actions COMMAND ...``.

Commands: ``simulate`` records an experience set, ``summary`` describes one, ``reproduce``
runs the method, ``sweep`` runs it over many seeds and settings (its options and main are in
sweep.py), ``plan`` plans with the actions it finds, ``course`` copies the notebooks for a
class, ``doctor`` checks the installation. Each command parses its options here and leaves the
work, and the files it writes, to the library (``report.write``, ``planning.write``).
Every error in the input is one line on stderr and a non-zero exit, never a traceback.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING

from .checks import DiscreteActionsError

if TYPE_CHECKING:
    from .config import Config


def _nonneg_int(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer, got {text!r}") from None
    if v < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {v}")
    return v


def _band(text: str) -> int | None:
    if text.lower() == "none":
        return None
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer radius or 'none', got {text!r}") from None


def _data_argument(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--data", default=None, help="an experience set .npz (default: the shipped one)")


# The reproduce options: one per Config field, with its type, and its help without the default,
# which comes from Config itself (its one home).
_CONFIG_HELP: dict[str, tuple[Callable[[str], object], str]] = {
    "L": (int, "L-sequence length in samples (100 samples = 1 s)"),
    "M": (int, "L-sequences sampled for clustering"),
    "k": (int, "number of centroids"),
    "band": (_band, "Sakoe-Chiba radius (0: Euclidean), or 'none' for full DTW"),
    "engine": (str, "alphabet engine: numba (fast DTW), tslearn (the reference DTW) or features (baseline)"),
    "grid": (int, "grid cells per axis"),
    "alpha": (float, "significance level"),
    "experience_alpha": (float, "distinctive-experience level"),
    "correction": (str, "multiple-comparison correction"),
    "test": (str, "centroid test, one step of a method: not with --method"),
    "screen": (str, "centroids to analyse, one step of a method: not with --method"),
    "seed": (int, "random seed"),
    "randomizations": (int, "randomizations R"),
}


def _config_arguments(parser: argparse.ArgumentParser) -> None:
    # config, not pipeline: building the parser must not load the method (a second, for every command).
    from .config import ALPHABET_ENGINES, CORRECTIONS, SCREENS, TESTS, Config

    choices = {"engine": ALPHABET_ENGINES, "correction": CORRECTIONS, "test": TESTS, "screen": SCREENS}
    defaults = Config()
    for name, (kind, text) in _CONFIG_HELP.items():
        default = getattr(defaults, name)
        among = f": {', '.join(choices[name])}" if name in choices else ""
        shown = "none" if default is None else default
        if name in METHOD_STEPS:  # None: the method's; given, the one configuration it names
            default, shown = None, "the method's"
        parser.add_argument(f"--{name.replace('_', '-')}", dest=name, type=kind, default=default,
                            help=f"{text}{among} (default {shown})")  # fmt: skip


METHOD_STEPS = ("test", "screen")  # the fields a named method fixes (config.METHOD_FIELDS)


def _config(args: argparse.Namespace) -> Config:
    from .config import Config

    return Config(**{name: getattr(args, name) for name in _CONFIG_HELP})


def _methods(args: argparse.Namespace) -> tuple[str, ...]:
    """The methods ``reproduce`` runs: ``--method`` (default both), or, with ``--test`` or
    ``--screen`` instead, the one all-centroids configuration with that step changed."""
    from .config import METHODS

    steps = [f"--{f}" for f in METHOD_STEPS if getattr(args, f) is not None]
    if args.method is not None and steps:
        raise DiscreteActionsError(
            f"--method and {' and '.join(steps)} cannot be combined: --method fixes the test and the screen "
            f"(paper: gtest, significant; all-centroids: randomization, all); give one or the other"
        )
    if steps:
        return ("all-centroids",)
    return METHODS if args.method in (None, "both") else (args.method,)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="python -m discrete_actions",
        description="Learn a robot's discrete actions from its experience (King & Oates 2001).",
    )
    sub = parser.add_subparsers(dest="command", required=True)

    sim = sub.add_parser("simulate", help="record an experience set with the simulated Pioneer-1")
    sim.add_argument("--seed", type=_nonneg_int, default=0, help="random seed (default 0)")
    sim.add_argument("--wheels", type=_nonneg_int, default=96, help="wheels(r, l) runs (default 96)")
    sim.add_argument("--null", type=_nonneg_int, default=12, help="null runs (default 12)")
    sim.add_argument("--open-space", type=_nonneg_int, default=12, help="open-space runs (default 12)")
    sim.add_argument("--out", required=True, help="output .npz file (written atomically)")

    rep = sub.add_parser("reproduce", help="learn the discrete actions and write the paper's figures")
    _data_argument(rep)
    _config_arguments(rep)
    rep.add_argument("--method", choices=("paper", "all-centroids", "both"), default=None,
                     help="paper (G-test screen, + centroids), all-centroids (randomization test, every centroid) "
                          "or both: DIR/paper/, DIR/all-centroids/ and one DIR/summary.md (default both; "
                          "not with --test or --screen, which run one configuration)")  # fmt: skip
    rep.add_argument("--out", required=True, help="output directory")

    summ = sub.add_parser("summary", help="describe a recorded experience set")
    _data_argument(summ)

    pl = sub.add_parser("plan", help="plan with the learned actions in the simulator, against baselines")
    _data_argument(pl)
    pl.add_argument("--trials", type=int, default=50, help="start and goal pairs (default 50)")
    pl.add_argument("--seed", type=_nonneg_int, default=0, help="seed of the starts and goals (default 0)")
    pl.add_argument("--time-limit", type=float, default=None,
                    help="robot seconds per trial (default: planning.TIME_LIMIT)")  # fmt: skip
    pl.add_argument("--out", required=True, help="output directory: plan.json, models.json, plan.png")

    course = sub.add_parser("course", help="copy the notebooks to a folder, for a class")
    course.add_argument("dir", metavar="DIR", help="folder to write the notebooks to (created if needed)")
    course.add_argument("--student", action="store_true", help="leave out the solution cells")
    course.add_argument("--force", action="store_true", help="overwrite notebooks already in DIR")

    doc = sub.add_parser("doctor", help="check the installation: versions, widgets, numba cache, data")
    doc.add_argument("--lab-settings", action="store_true",
                     help="first set JupyterLab's windowing mode to 'defer' in this environment")  # fmt: skip

    _practice_parser(sub)
    _pddl_parser(sub)

    from . import sweep  # its options and main live there

    sweep.add_parser(sub)
    return parser


# -- practice and pddl (issue 17: preconditions and symbols; notebook 11) ------------------------
def _practice_parser(sub) -> None:
    pr = sub.add_parser(
        "practice", help="practise the learned actions from varied start poses, for their preconditions"
    )
    _data_argument(pr)
    pr.add_argument("--method", choices=("paper", "all-centroids"), default=None,
                    help="the method whose actions are practised (default: Config's)")  # fmt: skip
    pr.add_argument("--runs", type=int, required=True, help="practice runs per action, 1-100000")
    pr.add_argument("--duration", type=float, default=None, help="seconds each run holds its command (default 2)")
    pr.add_argument("--layouts", type=int, default=None, help="pen layouts practised in, 2-1000 (default 8)")
    pr.add_argument("--seed", type=int, default=0, help="seed of the layouts and start poses (default 0)")
    pr.add_argument("--out", required=True, help="output .npz (a schema-2 experience set, written atomically)")


def _pddl_parser(sub) -> None:
    pd = sub.add_parser("pddl", help="write the learned actions and a task as PDDL; solve it with pyperplan and run it")
    _data_argument(pd)
    pd.add_argument("--method", choices=("paper", "all-centroids"), default=None,
                    help="the method whose actions the practice file holds (default: Config's)")  # fmt: skip
    pd.add_argument("--preconditions", required=True, help="a practice .npz (from the practice command)")
    pd.add_argument(
        "--task-seed", type=int, default=0, help="seed of the task: a box between start and goal (default 0)"
    )
    pd.add_argument("--cell", type=float, default=None,
                    help="lattice cell size in m (default: the fastest action's step, at least 0.4)")  # fmt: skip
    pd.add_argument("--no-preconditions", action="store_true", help="leave the learned preconditions out of the domain")
    pd.add_argument("--out", required=True, help="output directory: domain.pddl, problem.pddl, plan.txt, pddl.json")


def main(argv: Sequence[str] | None = None) -> int:
    from .files import exit_on_sigterm

    exit_on_sigterm()  # SIGTERM cleans up like Ctrl-C: exit 143, no partial file (data/README.md)
    args = build_parser().parse_args(argv)
    try:
        if args.command == "simulate":
            return _simulate(args)
        if args.command == "reproduce":
            return _reproduce(args)
        if args.command == "summary":
            return _summary(args)
        if args.command == "plan":
            return _plan(args)
        if args.command == "course":
            return _course(args)
        if args.command == "practice":
            return _practice(args)
        if args.command == "pddl":
            return _pddl(args)
        if args.command == "doctor":
            return _doctor(args.lab_settings)
        if args.command == "sweep":
            from . import sweep

            return sweep.main(args)
    except DiscreteActionsError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except SystemExit as e:
        if e.code == 143:
            print("terminated", file=sys.stderr)
        raise
    raise AssertionError(args.command)  # pragma: no cover -- argparse rejects the rest


def _simulate(args: argparse.Namespace) -> int:
    from .checks import check_int
    from .experiences import MAX_SEED, check_out_path, collect, save
    from .report import describe

    out = check_out_path(args.out, "--out")  # before the simulation, not after it
    check_int("--seed", args.seed, 0, MAX_SEED)  # the file stores it as int64
    t0 = time.perf_counter()
    es = collect(seed=args.seed, n_wheels=args.wheels, n_null=args.null, n_open_space=args.open_space)
    save(es, out)
    print(describe(es))
    print(f"wrote {out} in {time.perf_counter() - t0:.1f} s")
    return 0


def _data(path: str | None):
    from .experiences import load, shipped_path

    return load(shipped_path() if path is None else path)


def _summary(args: argparse.Namespace) -> int:
    from .report import describe

    print(describe(_data(args.data)))
    return 0


def _plan(args: argparse.Namespace) -> int:

    import matplotlib

    matplotlib.use("Agg")

    from . import planning
    from .checks import check_float, check_int
    from .files import check_out_dir
    from .pipeline import Pipeline

    trials = check_int("--trials", args.trials, 1, 10_000)
    limit = planning.TIME_LIMIT
    if args.time_limit is not None:
        limit = check_float("--time-limit", args.time_limit, 1.0, 3600.0)
    out = check_out_dir(args.out, "--out")  # before the trials, not after them
    t0 = time.perf_counter()
    pipe = Pipeline(_data(args.data))
    learned = planning.learned_models(pipe)
    tasks = planning.tasks(trials, args.seed)
    results = planning.evaluate(planning.action_sets(learned), tasks, time_limit=limit)
    planning.write(out, learned, tasks, results, seed=args.seed, time_limit=limit, data=args.data or "shipped")
    print("learned action models:")
    for m in learned:
        print(f"  {m}")
    print()
    print(planning.summary_text(planning.summary(results)))
    print(f"\n{trials} trials in {time.perf_counter() - t0:.1f} s; wrote {out}/plan.json, models.json, plan.png")
    return 0


def _learned(args: argparse.Namespace):
    """The pipeline of ``--data`` and the action models of ``--method`` (the config's default)."""
    from . import planning
    from .config import Config
    from .pipeline import Pipeline

    cfg = Config() if args.method is None else Config().replace(method=args.method)
    pipe = Pipeline(_data(args.data))
    return pipe, cfg, planning.learned_models(pipe, cfg)


def _practice(args: argparse.Namespace) -> int:
    from . import practice
    from .checks import check_float, check_int
    from .experiences import MAX_SEED, check_out_path

    runs = check_int("--runs", args.runs, 1, 100_000)
    duration = (
        practice.DURATION
        if args.duration is None
        else check_float("--duration", args.duration, *practice.DURATION_RANGE)
    )
    layouts = practice.LAYOUTS if args.layouts is None else check_int("--layouts", args.layouts, 2, 1000)
    seed = check_int("--seed", args.seed, 0, MAX_SEED)
    out = check_out_path(args.out, "--out")  # before the work, not after it
    t0 = time.perf_counter()
    pipe, cfg, models = _learned(args)
    result = pipe.run(cfg)
    p = practice.practise(models, runs, duration, seed, layouts, result.alphabet, pipe.sequences(cfg).scaler)
    practice.save_practice(p, out)
    print(practice.summary_text(p))
    print(f"wrote {out} in {time.perf_counter() - t0:.1f} s")
    return 0


def _pddl(args: argparse.Namespace) -> int:
    import json

    from . import planning, practice, symbols
    from . import preconditions as pc
    from .checks import check_float, check_int
    from .files import check_out_dir, write_set
    from .robot import Simulator

    seed = check_int("--task-seed", args.task_seed, 0, 2**63 - 1)
    cell = None if args.cell is None else check_float("--cell", args.cell, 0.01, 2.5)
    out = check_out_dir(args.out, "--out")
    p = practice.load_practice(args.preconditions, "--preconditions")
    t0 = time.perf_counter()
    _, _, models = _learned(args)
    if [(m.name, m.command) for m in models] != [(m.name, m.command) for m in p.models]:
        raise DiscreteActionsError(
            f"--preconditions {args.preconditions!r} practised other actions than --data's "
            f"({', '.join(m.name for m in p.models)} against {', '.join(m.name for m in models)})"
        )
    pres = None if args.no_preconditions else pc.fit_all(p)
    task = planning.box_tasks(1, seed)[0]
    sim = Simulator(seed=task.seed)
    lattice = symbols.lattice_for(models, sim.pen.size, cell, name="--cell")
    smap = planning.SonarMap(task.seed)
    problem = symbols.make_problem(models, lattice, task.start, task.goal, preconditions=pres, sonar_map=smap)
    sol = symbols.solve(problem)
    doc: dict = {
        "task": {"pen_seed": task.seed, "start": list(task.start), "goal": list(task.goal)},
        "lattice": {
            "cell": lattice.cell,
            "n": lattice.n,
            "headings": lattice.headings,
            "states": lattice.states,
            "tau": lattice.tau,
        },  # fmt: skip
        "preconditions": not args.no_preconditions,
        "operators": sol.operators,
        "ground_time": sol.ground_time,
        "search_time": sol.search_time,
        "plan": None if sol.steps is None else [[problem.names[a], list(f), list(t)] for a, f, t in sol.steps],
    }
    if sol.steps is not None:
        sim.place(*task.start)
        trial = symbols.run_trial(sim, models, lattice, task.goal, preconditions=pres, sonar_map=smap)
        doc["executed"] = {"success": trial.success, "time": trial.time, "replans": trial.replans, "bumps": trial.bumps}
    plan_txt = (
        ""
        if sol.steps is None
        else "".join(f"({problem.names[a]} {lattice.name(f)} {lattice.name(t)})\n" for a, f, t in sol.steps)
    )
    files = {
        "domain.pddl": symbols.domain_text(problem).encode(),
        "problem.pddl": symbols.problem_text(problem).encode(),
        "plan.txt": plan_txt.encode(),
        "pddl.json": (json.dumps(doc, indent=2) + "\n").encode(),
    }
    write_set(out, files, info={"command": "pddl", "data": args.data or "shipped"})
    if pres is not None:
        for pre in pres:
            print(pc.rules_text(pre))
    print(f"lattice {lattice.n} x {lattice.n} cells of {lattice.cell:g} m x {lattice.headings} headings "
          f"({lattice.states} states), each step {lattice.tau:.2f} s; {sol.operators} ground operators; "
          f"grounding {sol.ground_time * 1000:.0f} ms, search {sol.search_time * 1000:.0f} ms")  # fmt: skip
    if sol.steps is None:
        print(f"error: pyperplan found no plan: the goal {task.goal[0]:.2f}, {task.goal[1]:.2f} is unreachable "
              f"on this lattice with these actions; wrote {out}", file=sys.stderr)  # fmt: skip
        return 1
    ex = doc["executed"]
    reached = "reached the goal" if ex["success"] else "did not reach the goal"
    print(f"plan of {len(sol.steps)} steps; executed: {reached} "
          f"in {ex['time']:.1f} s, {ex['replans']} plans, {ex['bumps']} bumps")  # fmt: skip
    print(f"wrote {out}/domain.pddl, problem.pddl, plan.txt, pddl.json in {time.perf_counter() - t0:.1f} s")
    return 0


def _course(args: argparse.Namespace) -> int:
    from .course import copy_course

    written = copy_course(args.dir, student=args.student, force=args.force)
    edition = "student edition, no solutions" if args.student else "teacher's edition, with solutions"
    print(f"wrote {len(written)} files to {args.dir} ({edition}); open them with: jupyter lab {args.dir}")
    return 0


def _doctor(lab_settings: bool) -> int:
    from .doctor import run, write_lab_settings

    if lab_settings:
        print(f"wrote {write_lab_settings()}")
    checks = run()
    for c in checks:
        print(c.line())
    bad = [c.name for c in checks if not c.ok]
    print("all good" if not bad else f"{len(bad)} problem(s): {', '.join(bad)}")
    return 1 if bad else 0


def _reproduce(args: argparse.Namespace) -> int:
    import matplotlib

    matplotlib.use("Agg")

    from . import report
    from .files import check_out_dir
    from .pipeline import Pipeline

    methods = _methods(args)  # a flag conflict is an error before any work
    cfg = _config(args)
    out = check_out_dir(args.out, "--out")  # before the work, not after it
    if (out / "sweep.json").exists():  # a sweep's folder: its files are never mixed with a result set
        raise DiscreteActionsError(f"--out {args.out!r} holds a sweep (sweep.json); choose another folder")
    t0 = time.perf_counter()
    es = _data(args.data)
    pipe = Pipeline(es)
    data = args.data or "shipped"
    if len(methods) == 1:
        # --test/--screen alone keep their values; a named method brings its own.
        result = pipe.run(cfg if args.method is None else cfg.replace(method=methods[0]))
        report.write(result, es, out, data=data)
        print(report.summary_markdown(result, es))
        wrote = f"{out}/actions.json, figure1.png, figure2.png, summary.md"
    else:
        results = {m: pipe.run(cfg.replace(method=m)) for m in methods}
        report.write_both(results, es, out, data=data)
        print(report.both_markdown(results, es))
        wrote = (
            f"{out}/summary.md and, for each of {', '.join(methods)}, {out}/METHOD/actions.json, "
            "figure1.png, figure2.png, summary.md"
        )
    total = time.perf_counter() - t0
    split = ", ".join(f"{k} {v:.1f} s" for k, v in pipe.timings.items())
    print(f"reproduce took {total:.1f} s ({split}); wrote {wrote}")
    return 0
