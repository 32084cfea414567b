"""The command line: ``python -m discrete_actions COMMAND ...``.

Commands: ``simulate`` records an experience set, ``summary`` describes one. Every error in the
input is one line on stderr and a non-zero exit, never a traceback.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Sequence

from .checks import DiscreteActionsError


def _nonneg_int(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer, got {text!r}") from None
    if v < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {v}")
    return v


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

    summ = sub.add_parser("summary", help="describe a recorded experience set")
    summ.add_argument("--data", default="data/experiences.npz", help="an experience set .npz")
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        if args.command == "simulate":
            return _simulate(args)
        if args.command == "summary":
            return _summary(args)
    except DiscreteActionsError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    raise AssertionError(args.command)  # pragma: no cover -- argparse rejects the rest


def _simulate(args: argparse.Namespace) -> int:
    from pathlib import Path

    from .experiences import collect, save
    from .summary import describe

    out = Path(args.out)
    if out.suffix != ".npz":
        raise DiscreteActionsError(f"--out must end in .npz, got {args.out!r}")
    if not out.parent.is_dir():
        raise DiscreteActionsError(f"--out: directory {str(out.parent)!r} does not exist")
    t0 = time.perf_counter()
    es = collect(seed=args.seed, n_wheels=args.wheels, n_null=args.null, n_open_space=args.open_space)
    save(es, out)
    print(describe(es))
    print(f"wrote {out} in {time.perf_counter() - t0:.1f} s")
    return 0


def _summary(args: argparse.Namespace) -> int:
    from .experiences import load
    from .summary import describe

    print(describe(load(args.data)))
    return 0
