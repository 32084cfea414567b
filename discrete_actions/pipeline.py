"""The whole method, end to end, with one cache (paper 2.5).

``Pipeline(es).run(Config(...))`` goes from an experience set to its discrete actions. Every
stage is cached on the configuration fields it depends on, so changing alpha or the correction
recomputes only the final selection, changing the grid reruns only the grid tests, and changing
k reuses the L-sequences. This is the only place in the package that caches. It computes
nothing itself: each stage calls the module of its step (docs/architecture.md), and the
records it passes on are ``Sequences``, ``Tokens`` and, in the end, ``Result``.

Stages and the fields they depend on:

| stage | paper | depends on |
|---|---|---|
| L-sequences | 2.2 | L, M, seed |
| alphabet (DTW k-means) | 2.2 | + k, band, max_iter, engine |
| tokens | 2.2 | + stride |
| distinctive centroids | 2.2 | + test, randomizations |
| distinctive experiences | 2.3 | tokens + experience_alpha |
| grid tests, per centroid | 2.4 | + grid, randomizations |
| their null draws, shared | 2.4 | seed, randomizations |
| actions (``actions.select_actions``, not cached: it is quick) | 2.4 | + alpha, correction |

``Config.method`` is no stage's key: a method acts only through the test and the screen it sets
(``config.METHOD_FIELDS``), so the two methods share every cached stage but the centroid test.
``run`` computes both centroid tests (``Result.sign_tests``: the report shows both signs). The
scores against the world's truth are not computed here (``truth.headline``, called by
``report``): they need the simulator's pose, which the method never sees.
"""

from __future__ import annotations

import time
from collections import OrderedDict
from dataclasses import dataclass, field, replace

import numpy as np

from . import actions as act
from . import alphabet as alph
from . import baselines, naming, outcomes
from . import distinctive_experiences as dexp
from . import lsequences as lseq
from .checks import DiscreteActionsError, Seed, check_choice, check_int, check_random_state
from .config import FEATURES, SCREENS, TESTS, Config
from .experiences import PARAM_RANGE, ExperienceSet
from .files import fault
from .lsequences import Sequences

__all__ = ["SCREENS", "STAGES", "Config", "Pipeline", "Result", "Sequences", "Tokens"]

_ALPHABET = ("L", "M", "seed", "k", "band", "max_iter", "engine")
RANKS_BYTES = 64 * 2**20  # the grid tests' null draws are kept whole up to this size (R = 5000: 2 MB)
STAGES = {
    "sequences": ("L", "M", "seed"),
    "alphabet": _ALPHABET,
    "tokens": _ALPHABET + ("stride",),
    "centroid_tests": _ALPHABET + ("stride", "test", "randomizations"),
    "distinctive": _ALPHABET + ("stride", "experience_alpha"),
    "grid_test": _ALPHABET + ("stride", "experience_alpha", "grid", "randomizations"),
    "null_ranks": ("seed", "randomizations"),
}


@dataclass(frozen=True)
class Tokens:
    """Every experience written in the alphabet (paper 2.2): the centroid ``labels`` of its
    windows, the experience that ``owner``s each window, and the window ``counts`` (n, k)."""

    labels: np.ndarray  # (n_windows,) int
    owner: np.ndarray  # (n_windows,) int, experience index
    counts: np.ndarray  # (n_experiences, k) int


@dataclass(frozen=True)
class Result:
    """Everything the method found for one configuration."""

    config: Config
    alphabet: alph.Alphabet | baselines.FeatureModel  # FeatureModel: engine features (issue 15)
    centroids_physical: np.ndarray  # (k, L, 5) heading change in deg, velocities in mm/s, deg/s
    centroid_tests: outcomes.CentroidTests  # the test ``config.test`` names, the one that screens
    signs: np.ndarray  # (n_controllers, k) '+', '-', '0'
    window_counts: np.ndarray  # (n_experiences, k)
    window_labels: np.ndarray  # (n_windows,) the centroid of every window (``Tokens.labels``)
    window_owner: np.ndarray  # (n_windows,) the experience of every window (``Tokens.owner``)
    distinctive: dexp.Distinctive
    grid: act.Grid
    wheels: np.ndarray  # indices of the wheels experiences
    tests: dict[int, act.ActionTest]  # per screened centroid
    kl_p_adjusted: dict[int, float]
    actions: tuple[act.Action, ...]
    notes: tuple[str, ...] = field(default=())
    # Both centroid tests, by name (``config.TESTS``): the centroid table shows both signs.
    sign_tests: dict[str, outcomes.CentroidTests] = field(default_factory=dict)

    def signs_of(self, test: str) -> np.ndarray:
        """(n_controllers, k) signs of the centroid ``test`` at ``config.alpha``."""
        test = check_choice("test", test, tuple(self.sign_tests) or (self.config.test,))
        tests = self.sign_tests.get(test, self.centroid_tests)
        return tests.signs(self.config.alpha)

    @property
    def tested(self) -> list[int]:
        """The screened centroids with a distinctive wheels experience: the ones whose KL test
        ran, across which ``truth.survivors`` corrects (paper 2.4)."""
        return [c for c in sorted(self.tests) if self.tests[c].m > 0]

    @property
    def outcome_labels(self) -> list[str]:
        """The motion each centroid's measured velocities show (``naming.name_centroid``)."""
        return [naming.name_centroid(c) for c in self.centroids_physical]

    def check_data(self, es: ExperienceSet) -> ExperienceSet:
        """``es`` if it can be the experience set this result was found in (its experiences
        and controllers match); a clear error otherwise (a figure or model would mix two sets)."""
        if not isinstance(es, ExperienceSet):
            raise DiscreteActionsError(f"es must be an ExperienceSet, got {type(es).__name__}")
        if es.n != len(self.window_counts) or not np.array_equal(es.indices("wheels"), self.wheels):
            raise DiscreteActionsError(
                f"es must be the experience set of this result ({len(self.window_counts)} experiences, "
                f"{len(self.wheels)} wheels runs), got one with {es.n} experiences"
            )
        return es


class Pipeline:
    """The method on one experience set, caching each stage (see the module docstring)."""

    def __init__(self, es: ExperienceSet, cache_size: int = 8) -> None:
        if not isinstance(es, ExperienceSet):
            raise DiscreteActionsError(f"es must be an ExperienceSet, got {type(es).__name__}")
        if not np.any(es.controller == "wheels"):
            raise DiscreteActionsError("the data set has no wheels experiences: there is no parameter space to learn")
        self.es = es
        self.cache_size = check_int("cache_size", cache_size, 1, 1000)
        self._cache: dict[str, OrderedDict] = {name: OrderedDict() for name in STAGES}
        self.computed: list[str] = []  # stage names in the order they were computed
        self.timings: dict[str, float] = {}  # seconds spent per stage, in total (nested stages excluded)

    def with_params(self, params: np.ndarray) -> Pipeline:
        """The same experiences with other wheels parameters (e.g. shuffled, a negative control).

        Every stage before the grid tests ignores the parameters, so the new pipeline shares
        those caches with this one and only the grid tests are recomputed.
        """
        params = np.asarray(params, dtype=float)
        if params.shape != self.es.params.shape:
            raise DiscreteActionsError(f"params must have shape {self.es.params.shape}, got {params.shape}")
        other = Pipeline(replace(self.es, params=params), self.cache_size)
        other._cache = {name: (store if name != "grid_test" else OrderedDict()) for name, store in self._cache.items()}
        other.timings = self.timings
        return other

    def shuffled(self, seed: Seed = 0) -> Pipeline:
        """``with_params`` with the wheels parameters permuted among the wheels experiences."""
        rng = check_random_state(seed)
        params = self.es.params.copy()
        w = self.es.indices("wheels")
        params[w] = params[rng.permutation(w)]
        return self.with_params(params)

    @staticmethod
    def _key(stage: str, cfg: Config, extra: tuple = ()) -> tuple:
        return tuple(getattr(cfg, f) for f in STAGES[stage]) + extra

    def _cached(self, stage: str, cfg: Config, compute, extra: tuple = ()):
        key = self._key(stage, cfg, extra)
        store = self._cache[stage]
        if key in store:
            store.move_to_end(key)
            return store[key]
        t0 = time.perf_counter()
        before = sum(self.timings.values())
        value = compute()
        nested = sum(self.timings.values()) - before
        self.timings[stage] = self.timings.get(stage, 0.0) + time.perf_counter() - t0 - nested
        self.computed.append(stage)
        store[key] = value
        if len(store) > self.cache_size:
            store.popitem(last=False)
        return value

    def is_cached(self, stage: str, cfg: Config, extra: tuple = ()) -> bool:
        """Whether ``stage`` for ``cfg`` is in the cache (a panel uses it to warn of a slow step)."""
        check_choice("stage", stage, tuple(STAGES))
        return self._key(stage, cfg, extra) in self._cache[stage]

    def check(self, cfg: Config, names: dict[str, str] | None = None) -> Config:
        """Checks that need the data: L fits every experience, M at most the L-sequences there
        are, k at most M. ``names`` spells the fields in errors (the CLI's ``--L``)."""

        def n(f: str) -> str:
            return (names or {}).get(f, f)

        if not isinstance(cfg, Config):
            raise DiscreteActionsError(f"cfg must be a Config, got {type(cfg).__name__}")
        shortest = int(self.es.lengths.min())
        if cfg.L > shortest:
            raise DiscreteActionsError(f"{n('L')} must be at most {shortest} (the shortest experience), got {cfg.L}")
        n_starts = lseq.n_windows(self.es, cfg.L)
        if cfg.M > n_starts:
            raise DiscreteActionsError(
                f"{n('M')} must be at most {n_starts} (the L-sequences there are at {n('L')} {cfg.L}), got {cfg.M}"
            )
        if cfg.k > cfg.M:
            raise DiscreteActionsError(
                f"{n('k')} must be at most {n('M')} = {cfg.M} (the L-sequences to cluster), got {cfg.k}"
            )
        return cfg

    # -- stages -------------------------------------------------------------------------------
    # Each stage draws from its own stream, SeedSequence([seed, stage number]), so changing one
    # stage's use of randomness never shifts another's.
    def sequences(self, cfg: Config) -> Sequences:
        """The M sampled L-sequences and their scaler (paper 2.2)."""
        seed = np.random.SeedSequence([cfg.seed, 0])
        return self._cached("sequences", cfg, lambda: lseq.sample(self.es, cfg.L, cfg.M, seed))

    def alphabet(self, cfg: Config) -> alph.Alphabet | baselines.FeatureModel:
        """The k centroids of a DTW k-means clustering of the L-sequences (paper 2.2); with
        ``engine="features"`` the summary-feature baseline's (issue 15), which reads the same."""

        def compute():
            fault("alphabet")  # test hook (files.fault): a signal during the clustering
            if cfg.engine == FEATURES:  # the summary-feature baseline (issue 15), not DTW
                return baselines.fit_features(self.sequences(cfg).X, cfg.k, cfg.seed)
            return alph.fit(self.sequences(cfg).X, cfg.k, cfg.band, cfg.seed, cfg.max_iter, cfg.engine)

        return self._cached("alphabet", cfg, compute)

    def tokens(self, cfg: Config) -> Tokens:
        """Every experience cut into windows and each window labelled by its nearest centroid."""

        def compute():
            windows, owner = lseq.tile(self.es, self.sequences(cfg).scaler, cfg.stride)
            model = self.alphabet(cfg)
            if isinstance(model, baselines.FeatureModel):
                labels = baselines.tokenize_features(windows, model)
            else:
                labels = alph.tokenize(windows, model)
            return Tokens(labels, owner, outcomes.counts(labels, owner, self.es.n, cfg.k))

        return self._cached("tokens", cfg, compute)

    def centroid_tests(self, cfg: Config) -> outcomes.CentroidTests:
        """Which centroids each controller causes or avoids (paper 2.2)."""
        seed = np.random.SeedSequence([cfg.seed, 1])
        return self._cached(
            "centroid_tests",
            cfg,
            lambda: outcomes.test_centroids(
                self.tokens(cfg).counts, self.es.controller, cfg.test, cfg.randomizations, seed
            ),
        )

    def distinctive(self, cfg: Config) -> dexp.Distinctive:
        """The experiences in which each outcome occurs more than by chance (paper 2.3)."""
        return self._cached("distinctive", cfg, lambda: dexp.select(self.tokens(cfg).counts, cfg.experience_alpha))

    def grid(self, cfg: Config) -> act.Grid:
        """The G x G grid over the range the wheels parameters were drawn from."""
        lo, hi = self.es.meta.get("param_range", PARAM_RANGE)
        return act.Grid(cfg.grid, float(lo), float(hi))

    def grid_test(self, cfg: Config, centroid: int) -> act.ActionTest:
        """The KL test of one centroid (an index in [0, k)) over the grid (paper 2.4)."""
        centroid = check_int("centroid", centroid, 0, cfg.k - 1)  # -1 would silently be the last

        def compute():
            wheels = self.es.indices("wheels")
            cells = self.grid(cfg).cell_of(self.es.params[wheels])
            selected = self.distinctive(cfg).selected[wheels, centroid]
            ranks = self.null_ranks(cfg)
            return act.test_action(selected, cells, cfg.grid**2, cfg.randomizations, centroid=centroid, ranks=ranks)

        return self._cached("grid_test", cfg, compute, extra=(centroid,))

    def screened(self, cfg: Config, ct: outcomes.CentroidTests) -> np.ndarray:
        """Centroids that go on to the parameter analysis (``cfg.screen``, set by ``cfg.method``).

        ``significant``: the paper's rule, the wheels controller's positively distinctive ones
        (``+`` at alpha under ``cfg.test``; the ``paper`` method's, with the G-test).
        ``positive``: every centroid with d > 0. ``all`` (the ``all-centroids`` method's):
        every centroid.

        Why not the paper's rule with the valid test: with 96 of 120 runs under wheels, an
        outcome seen in K runs, all of them wheels runs, can reach at best the one-sided p
        C(96, K) / C(120, K) over experiences (``outcomes.best_p_value``); the sign test
        doubles it and is below 0.01 only from ``outcomes.min_runs(96, 120, 0.01, tails=2)``
        runs on, more than most motions fill. And an outcome that another controller also
        causes (open_space drives forward, null sits still) can have d <= 0 although some
        wheels parameters cause it reliably. The KL test is the test of whether the
        parameters cause C; the screen never looks at them, so that test stays valid
        whichever screen is used (docs/method.md, "Distinctive outcomes").
        """
        if cfg.screen == "all":
            return np.arange(ct.d.shape[1])
        if cfg.screen == "significant":
            return ct.positive("wheels", cfg.alpha)
        return np.flatnonzero(ct.d[ct.controllers.index("wheels")] > 0)

    def null_ranks(self, cfg: Config) -> np.ndarray | act.NullDraws:
        """The randomizations of the grid tests, shared by every centroid and every grid: the
        (R, N) matrix while it is small (``RANKS_BYTES``), otherwise the same draws made again
        in chunks for every test (memory bounded whatever R; the p-values are the same)."""
        n_wheels = len(self.es.indices("wheels"))
        seed = np.random.SeedSequence([cfg.seed, 2])
        if cfg.randomizations * n_wheels * 4 > RANKS_BYTES:
            return act.NullDraws(n_wheels, cfg.randomizations, seed)
        return self._cached("null_ranks", cfg, lambda: act.null_ranks(n_wheels, cfg.randomizations, seed))

    # -- the whole method ---------------------------------------------------------------------
    def run(self, cfg: Config | None = None) -> Result:
        """Run (or fetch from the cache) every stage for ``cfg`` and select the actions."""
        cfg = self.check(cfg or Config())
        alphabet = self.alphabet(cfg)
        physical = self.sequences(cfg).scaler.unscale(alphabet.centroids)
        ct = self.centroid_tests(cfg)
        grid = self.grid(cfg)
        tokens = self.tokens(cfg)
        tests = {int(c): self.grid_test(cfg, int(c)) for c in self.screened(cfg, ct)}
        outcome_labels = [naming.name_centroid(c) for c in physical]
        chosen = act.select_actions(tests, grid, outcome_labels, cfg.alpha, cfg.correction)
        return Result(
            config=cfg,
            alphabet=alphabet,
            centroids_physical=physical,
            centroid_tests=ct,
            signs=ct.signs(cfg.alpha),
            window_counts=tokens.counts,
            window_labels=tokens.labels,
            window_owner=tokens.owner,
            distinctive=self.distinctive(cfg),
            grid=grid,
            wheels=self.es.indices("wheels"),
            tests=tests,
            kl_p_adjusted=chosen.kl_p_adjusted,
            actions=chosen.actions,
            notes=chosen.notes,
            # The other test is cached like this one and never changes what is screened.
            sign_tests={t: self.centroid_tests(cfg.replace(test=t)) for t in TESTS},
        )
