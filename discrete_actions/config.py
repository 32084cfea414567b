"""Every parameter of the method, with the reproduction's defaults: ``Config`` (paper 2.2-2.4).

A module of its own, with no numerical library behind it, so that the command line, the saved
settings and a panel can read the defaults and the valid choices without loading the method.
``pipeline.Config`` is this class. The choices are named here once: the DTW engines
(``alphabet``), the centroid tests (``outcomes``), the multiple-comparison corrections
(``actions``) and the screens of the centroids that go on to the grid (``pipeline``).

The two named methods (``METHODS``, docs/method.md "Two methods") fix the centroid test and
the screen, the two steps in which they differ:

- ``paper``: the paper's procedure (paper 2.2-2.4): a window-level G-test, and only the
  centroids it calls ``+`` for the wheels controller go on to the grid. The G-test is far too
  confident, but as a screen it never looks at the parameters, so the KL test stays valid.
- ``all-centroids`` (the default): the experience-level randomization test, and every
  centroid goes on to the grid (the valid test has too little power to screen: docs/method.md, "Distinctive outcomes").

``Config(method=m)`` takes the method's test and screen; ``test`` or ``screen`` given beside
it change that one step (a variant, e.g. the paper's screen with the valid test; notebook 05)
and ``Config.variant`` says which. ``replace(method=m)`` resets both to the new method's.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import asdict, dataclass

from .checks import MAX_SEED, DiscreteActionsError, check_alpha, check_choice, check_int

ENGINES = ("numba", "tslearn")  # numba: discrete_actions.dtw; tslearn: the reference
FEATURES = "features"  # not DTW: k-means on window summary features (baselines.py, issue 15)
ALPHABET_ENGINES = ENGINES + (FEATURES,)
TESTS = ("randomization", "gtest")
CORRECTIONS = ("none", "holm", "bh")
SCREENS = ("all", "positive", "significant")
METHODS = ("paper", "all-centroids")
# The test and screen each named method fixes (the only fields in which they differ).
METHOD_FIELDS = {
    "paper": {"test": "gtest", "screen": "significant"},
    "all-centroids": {"test": "randomization", "screen": "all"},
}
METHOD_TEXT = {
    "paper": "the paper's procedure: window-level G-test screen, only the wheels controller's + centroids",
    "all-centroids": "experience-level randomization test, every centroid to the KL test",
}


# The documented maxima of every size parameter (README "Limits", data/README.md), checked
# before any work. Each keeps memory bounded: the L-sequences take M x L x 40 bytes (at most
# MAX_SEQUENCE_CELLS x 40 = 2 GB), full DTW keeps (L + 1)^2 floats per thread (L = 2000: 32 MB;
# no experience is longer than 20 s = 2000 samples), and each tested centroid keeps its R null
# statistics (R = 10^6: 8 MB; the randomization draws themselves are made in chunks).
MAX_L = 2000
MAX_M = 1_000_000
MAX_SEQUENCE_CELLS = 50_000_000  # M x L
MAX_K = 100
MAX_GRID = 50
MAX_ITER = 1000
MAX_RANDOMIZATIONS = 1_000_000
# (low, high) of every integer field, the one home of these ranges (the CLI's messages use them).
INT_LIMITS: dict[str, tuple[int, int]] = {
    "L": (2, MAX_L),
    "M": (1, MAX_M),
    "k": (1, MAX_K),
    "max_iter": (1, MAX_ITER),
    "grid": (1, MAX_GRID),
    "seed": (0, MAX_SEED),
    "randomizations": (1, MAX_RANDOMIZATIONS),
}


def check_fields(values: Mapping[str, object], names: Mapping[str, str] | None = None) -> None:
    """Check the ``Config`` fields in ``values`` (field -> value; missing ones are skipped),
    each error naming the field as ``names`` spells it (the CLI's ``--alpha``; default the
    field's own name): one line with the value and what is allowed. ``Config`` runs it on itself."""

    def n(field: str) -> str:
        return (names or {}).get(field, field)

    for field, (lo, hi) in INT_LIMITS.items():
        if field in values:
            check_int(n(field), values[field], lo, hi)
    if "k" in values and "M" in values and values["k"] > values["M"]:  # type: ignore[operator]  # ints: checked
        # now, as the command line says it, not when k-means fails at Pipeline.run
        raise DiscreteActionsError(
            f"{n('k')} must be at most {n('M')} = {values['M']} (the L-sequences to cluster), got {values['k']}"
        )
    L = values.get("L")
    top = MAX_L if L is None else int(L)  # type: ignore[call-overload]  # an int: checked above
    band = values.get("band")
    if band is not None:
        try:
            check_int(n("band"), band, 0, top - 1)
        except DiscreteActionsError as e:  # say where the top comes from
            where = "" if L is None else f" (below {n('L')} {L})"
            raise DiscreteActionsError(str(e).replace(f"[0, {top - 1}]", f"[0, {top - 1}]{where}", 1)) from None
    if values.get("stride") is not None:
        check_int(n("stride"), values["stride"], 1, top)
    if "engine" in values:
        check_choice(n("engine"), values["engine"], ALPHABET_ENGINES)
        if values["engine"] == FEATURES and values.get("band") is not None:
            raise DiscreteActionsError(
                f"{n('band')} must be none with {n('engine')} {FEATURES!r} (no DTW), got {values['band']}"
            )
    if "method" in values:
        check_choice(n("method"), values["method"], METHODS)
    for field, choices in (("test", TESTS), ("screen", SCREENS), ("correction", CORRECTIONS)):
        if values.get(field) is not None:
            check_choice(n(field), values[field], choices)
    for field in ("alpha", "experience_alpha"):
        if field in values:
            check_alpha(values[field], n(field))
    M = values.get("M")
    if L is not None and M is not None and int(M) * top > MAX_SEQUENCE_CELLS:  # type: ignore[call-overload]
        raise DiscreteActionsError(
            f"{n('M')} x {n('L')} must be at most {MAX_SEQUENCE_CELLS:,} (the L-sequences take M x L x 40 bytes), "
            f"got {M} x {L} = {int(M) * top:,}"  # type: ignore[call-overload]
        )


def band_label(band: int | None) -> str:
    """What a DTW ``band`` means, for every place that prints a configuration (docs/method.md,
    "L-sequences and the alphabet"): ``full DTW`` (None), ``Euclidean (band 0)``, else ``Sakoe-Chiba band r``."""
    if band is None:
        return "full DTW"
    return "Euclidean (band 0)" if band == 0 else f"Sakoe-Chiba band {band}"


def alphabet_label(engine: str, band: int | None) -> str:
    """What made the alphabet: DTW with ``band_label`` (and its engine), or the summary-feature
    baseline, which has no DTW at all (issue 15)."""
    if engine == FEATURES:
        return "summary features (k-means on window means and standard deviations, no DTW)"
    return f"{band_label(band)} ({engine} engine)"


@dataclass(frozen=True)
class Config:
    """Every parameter of the method, with the reproduction's defaults (docs/method.md)."""

    L: int = 50
    M: int = 2400
    k: int = 8
    band: int | None = None
    stride: int | None = None  # None: L, non-overlapping windows
    max_iter: int = 10
    engine: str = "numba"  # DTW engine: numba (fast) or tslearn (the reference); or features (baselines.py)
    method: str = "all-centroids"  # a named method: it fixes test and screen (module docstring)
    # None: the method's. After construction both are always a str (what runs).
    # The ignores: the field is declared str (what every reader gets), its default None is replaced
    # by the method's value in __post_init__, so no Config ever holds None.
    test: str = None  # type: ignore[assignment]
    screen: str = None  # type: ignore[assignment]  # which centroids go on to the parameter analysis
    alpha: float = 0.01
    experience_alpha: float = 0.05
    grid: int = 6
    correction: str = "none"
    seed: int = 0
    randomizations: int = 5000

    def __post_init__(self) -> None:
        check_fields(asdict(self))  # every range, with the field's own name
        if self.k > self.M:  # as the command line says it (--k at most --M), not at Pipeline.run
            raise DiscreteActionsError(
                f"k must be at most M = {self.M} (k-means needs a sequence per cluster), got {self.k}"
            )
        # numpy's numbers pass the checks; store Python's, which every writer (JSON) takes.
        for name in (*INT_LIMITS, "band", "stride"):
            if getattr(self, name) is not None:
                object.__setattr__(self, name, int(getattr(self, name)))
        for name in ("alpha", "experience_alpha"):
            object.__setattr__(self, name, float(getattr(self, name)))
        for name, value in METHOD_FIELDS[self.method].items():
            if getattr(self, name) is None:
                object.__setattr__(self, name, value)  # frozen: the method's value, once

    def replace(self, **changes) -> Config:
        """A copy with ``changes``; a new ``method`` brings its own test and screen unless
        ``changes`` name them too."""
        base = asdict(self)
        if "method" in changes:
            base |= dict.fromkeys(METHOD_FIELDS[check_choice("method", changes["method"], METHODS)], None)
        return Config(**(base | changes))

    @property
    def variant(self) -> str:
        """The steps changed from the named method (e.g. ``test = randomization``), or ''."""
        own = METHOD_FIELDS[self.method]
        return ", ".join(f"{k} = {getattr(self, k)}" for k, v in own.items() if getattr(self, k) != v)

    @property
    def method_label(self) -> str:
        """The method as a reader should see it: its name, and any step changed from it."""
        return self.method + (f" (variant: {self.variant})" if self.variant else "")
