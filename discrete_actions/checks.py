"""Input checks at the public boundary.

Every public function of the package validates its arguments with these helpers, so that a bad
value gives one clear line that names the parameter and the valid range, and the command line
can print that line instead of a traceback.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np

# What a seed may be, everywhere in the package (see ``check_random_state``).
Seed = int | np.random.SeedSequence | np.random.Generator

# A randomization test counts a draw "at least as extreme" as the observed statistic within this
# tolerance, so that a draw equal to it up to rounding (a different summation order) is a tie.
# The one tolerance of every randomization test in the package (``outcomes``, ``actions``).
TIE_TOL = 1e-9


class DiscreteActionsError(ValueError):
    """A user-facing error: bad input or an unreadable data file (one clear line)."""


def check_int(name: str, value: object, lo: int | None = None, hi: int | None = None) -> int:
    """Return ``value`` as an int, or raise naming ``name`` and the valid range."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise DiscreteActionsError(f"{name} must be an integer, got {value!r}")
    v = int(value)
    if (lo is not None and v < lo) or (hi is not None and v > hi):
        raise DiscreteActionsError(f"{name} must be in {_range(lo, hi)}, got {v}")
    return v


def check_float(
    name: str,
    value: object,
    lo: float | None = None,
    hi: float | None = None,
    *,
    open_lo: bool = False,
    open_hi: bool = False,
) -> float:
    """Return ``value`` as a finite float in the range, or raise naming ``name``."""
    try:
        v = float(value)  # type: ignore[arg-type]  # any object: float() takes it or raises, caught below
    except (TypeError, ValueError):
        raise DiscreteActionsError(f"{name} must be a number, got {value!r}") from None
    bad = not math.isfinite(v)
    if lo is not None:
        bad |= v <= lo if open_lo else v < lo
    if hi is not None:
        bad |= v >= hi if open_hi else v > hi
    if bad:
        lb = "(" if open_lo else "["
        rb = ")" if open_hi else "]"
        rng = f"{lb}{'-inf' if lo is None else _fmt(lo)}, {'inf' if hi is None else _fmt(hi)}{rb}"
        raise DiscreteActionsError(f"{name} must be in {rng}, got {value!r}")
    return v


def check_alpha(alpha: object, name: str = "alpha") -> float:
    """A significance level: a number in (0, 1)."""
    return check_float(name, alpha, 0.0, 1.0, open_lo=True, open_hi=True)


def check_choice(name: str, value: object, choices: Iterable[str]) -> str:
    """Return ``value`` if it is one of ``choices``, else raise listing them."""
    choices = tuple(choices)
    if value not in choices:
        raise DiscreteActionsError(f"{name} must be one of {', '.join(map(repr, choices))}, got {value!r}")
    return value


def check_random_state(seed: object, name: str = "seed") -> np.random.Generator:
    """The package's one seed convention, as scikit-learn's ``check_random_state``.

    An int >= 0 or a ``numpy.random.SeedSequence`` gives ``numpy.random.default_rng(seed)``; a
    ``Generator`` is returned as it is (so a caller can thread one stream through several
    draws). The streams are numpy's own, so every seed gives the numbers it always gave.
    """
    if isinstance(seed, np.random.Generator):
        return seed
    if isinstance(seed, np.random.SeedSequence):
        return np.random.default_rng(seed)
    if isinstance(seed, (int, np.integer)) and not isinstance(seed, bool):
        return np.random.default_rng(check_int(name, seed, 0))
    raise DiscreteActionsError(
        f"{name} must be an integer >= 0, a numpy SeedSequence or a numpy Generator, got {seed!r}"
    )


def _fmt(x: float) -> str:
    return f"{x:g}"


def _range(lo: int | None, hi: int | None) -> str:
    if lo is not None and hi is not None:
        return f"[{lo}, {hi}]"
    if lo is not None:
        return f"[{lo}, inf)"
    return f"(-inf, {hi}]"
