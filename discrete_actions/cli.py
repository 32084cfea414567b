"""The command line: ``python -m discrete_actions COMMAND ...``.

Commands: ``simulate`` records an experience set, ``summary`` describes one, ``reproduce``
runs the method, ``sweep`` runs it over many seeds and settings (its options and main are in
sweep.py), ``plan`` plans with the actions it finds, ``course`` copies the notebooks for a
class, ``doctor`` checks the installation. Each command parses its options here and leaves the
work, and the files it writes, to the library (``report.write``, ``planning.write``).
Every error in the input is one line on stderr and a non-zero exit, never a traceback.

Options are read as text and checked by ``checks.parse_int``/``parse_float`` and the library's
own checks with the flag's name (``--alpha``), all before any computation, so that every bad
value is one line naming the flag, the value and the allowed range. ``run_command`` maps what
a command raises to the exit codes (``EXIT_CODES``): 2 bad input (``DiscreteActionsError``,
argparse's usage errors), 1 a failure of the machine (an ``OSError`` while writing: a full disk,
a folder removed under us; a backend that broke down), 130 and 143 Ctrl-C and SIGTERM, 70 an
internal error (a bug: one line asking for a report, no traceback unless
``DISCRETE_ACTIONS_TRACEBACK=1``).
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING

from .checks import DiscreteActionsError, parse_float, parse_int

if TYPE_CHECKING:
    from .config import Config


def _data_argument(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--data", default=None, help="an experience set .npz (default: the shipped one)")


EXIT_CODES = {"ok": 0, "failure": 1, "bad input": 2, "internal error": 70, "Ctrl-C": 130, "SIGTERM": 143}
REPORT = (
    "please report it, with the command line and the output of `python -m discrete_actions doctor`, "
    "to the package's maintainers (the issue tracker of the repository it came from)"
)
TRACEBACK_ENV = "DISCRETE_ACTIONS_TRACEBACK"  # set to 1: an internal error shows its traceback


class Parser(argparse.ArgumentParser):
    """argparse with one-line usage errors: ``PROG: error: MESSAGE (see PROG --help)``, exit 2."""

    def error(self, message: str):  # type: ignore[override]  # argparse's NoReturn
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


# The reproduce options: one per Config field, with its kind, and its help without the default,
# which comes from Config itself (its one home). Values are read as text and checked in _config.
_CONFIG_HELP: dict[str, tuple[str, str]] = {
    "L": ("int", "L-sequence length in samples (100 samples = 1 s)"),
    "M": ("int", "L-sequences sampled for clustering"),
    "k": ("int", "number of centroids"),
    "band": ("band", "Sakoe-Chiba radius (0: Euclidean), or 'none' for full DTW"),
    "engine": ("str", "alphabet engine: numba (fast DTW), tslearn (the reference DTW) or features (baseline)"),
    "grid": ("int", "grid cells per axis"),
    "alpha": ("float", "significance level"),
    "experience_alpha": ("float", "distinctive-experience level"),
    "correction": ("str", "multiple-comparison correction"),
    "test": ("str", "centroid test, one step of a method: not with --method"),
    "screen": ("str", "centroids to analyse, one step of a method: not with --method"),
    "seed": ("int", "random seed"),
    "randomizations": ("int", "randomizations R"),
}
FLAGS = {name: f"--{name.replace('_', '-')}" for name in _CONFIG_HELP}  # field -> the flag as typed


def _config_arguments(parser: argparse.ArgumentParser) -> None:
    # config, not pipeline: building the parser must not load the method (a second, for every command).
    from .config import ALPHABET_ENGINES, CORRECTIONS, SCREENS, TESTS, Config

    choices = {"engine": ALPHABET_ENGINES, "correction": CORRECTIONS, "test": TESTS, "screen": SCREENS}
    defaults = Config()
    for name, (_kind, text) in _CONFIG_HELP.items():
        default = getattr(defaults, name)
        among = f": {', '.join(choices[name])}" if name in choices else ""
        shown = "none" if default is None else default
        if name in METHOD_STEPS:  # None: the method's; given, the one configuration it names
            default, shown = None, "the method's"
        parser.add_argument(FLAGS[name], dest=name, default=default,
                            help=f"{text}{among} (default {shown})")  # fmt: skip


METHOD_STEPS = ("test", "screen")  # the fields a named method fixes (config.METHOD_FIELDS)


def _config(args: argparse.Namespace) -> Config:
    """The Config the options ask for; every error names the flag (``--alpha``)."""
    from .config import INT_LIMITS, Config, check_fields

    values: dict[str, object] = {}
    for name, (kind, _text) in _CONFIG_HELP.items():
        text, flag = getattr(args, name), FLAGS[name]
        if kind == "int":
            values[name] = parse_int(flag, text, *INT_LIMITS[name])
        elif kind == "band":
            none = text is None or (isinstance(text, str) and text.strip().lower() == "none")
            values[name] = None if none else parse_int(flag, text, 0, INT_LIMITS["L"][1] - 1)
        elif kind == "float":
            values[name] = parse_float(flag, text, 0.0, 1.0, open_lo=True, open_hi=True)  # both are levels
        else:
            values[name] = text
    check_fields(values, FLAGS)  # the ranges and the pairs (--band below --L), with the flags' names
    return Config(**values)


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

    from . import sweep  # its options and main live there

    sweep.add_parser(sub)
    return parser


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
