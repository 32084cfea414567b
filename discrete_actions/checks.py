"""Input checks at the public boundary.

Every public function of the package validates its arguments with these helpers, so that a bad
value gives one clear line that names the parameter and the valid range, and the command line
can print that line instead of a traceback.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np


class DiscreteActionsError(ValueError):
    """A user-facing error: bad input or an unreadable data file (one clear line)."""


def check_int(name: str, value: object, lo: int | None = None, hi: int | None = None) -> int:
    """Return ``value`` as an int, or raise naming ``name`` and the valid range."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise DiscreteActionsError(f"{name} must be an integer, got {value!r}")
    v = int(value)  # type: ignore[arg-type]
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
        v = float(value)  # type: ignore[arg-type]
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


def check_choice(name: str, value: object, choices: Iterable[str]) -> str:
    """Return ``value`` if it is one of ``choices``, else raise listing them."""
    choices = tuple(choices)
    if value not in choices:
        raise DiscreteActionsError(f"{name} must be one of {', '.join(map(repr, choices))}, got {value!r}")
    return value  # type: ignore[return-value]


def _fmt(x: float) -> str:
    return f"{x:g}"


def _range(lo: int | None, hi: int | None) -> str:
    if lo is not None and hi is not None:
        return f"[{lo}, {hi}]"
    if lo is not None:
        return f"[{lo}, inf)"
    return f"(-inf, {hi}]"
