"""The method's statistics and the pipeline: tests that can fail."""

import json

import numpy as np
import pytest
from planted import planted_set, region
from scipy import stats

from discrete_actions import actions as act
from discrete_actions import distinctive_experiences as dexp
from discrete_actions import lsequences as lseq
from discrete_actions import naming, outcomes
from discrete_actions.checks import DiscreteActionsError
from discrete_actions.pipeline import Config, Pipeline

CHEAP = Config(L=20, M=300, k=4, band=3, max_iter=5, randomizations=1000)


@pytest.fixture(scope="module")
def planted():
    return Pipeline(planted_set(seed=0))


# -- the KL statistic and the per-cell tests -----------------------------------------------------
def test_kl_is_zero_for_uniform_and_positive_otherwise():
    N_c = np.array([3.0, 2.0, 4.0, 0.0, 1.0])
    uniform = N_c * 0.5  # the same rate in every non-empty cell
    assert act.kl_statistic(uniform, N_c) == pytest.approx(0.0, abs=1e-12)
    skewed = np.array([3.0, 0.0, 1.0, 0.0, 0.0])
    assert act.kl_statistic(skewed, N_c) > 0.1
    # Against scipy's entropy (KL) on the normalised rates.
    rate = skewed[N_c > 0] / N_c[N_c > 0]
    assert act.kl_statistic(skewed, N_c) == pytest.approx(stats.entropy(rate / rate.sum(), np.full(4, 0.25)))


def test_exact_cell_p_values_match_an_independent_permutation():
    rng = np.random.default_rng(7)
    N, G = 60, 3
    cells = rng.integers(0, G * G, N)
    selected = np.zeros(N, bool)
    selected[np.flatnonzero(cells == 4)[:4]] = True  # concentrated in cell 4
    selected[rng.choice(np.flatnonzero(cells != 4), 4, replace=False)] = True
    t = act.test_action(selected, cells, G * G, randomizations=200, seed=1)
    m = int(selected.sum())
    R = 20000
    hits = np.zeros(G * G)
    for _ in range(R):  # plain loop, independent of the library's vectorised draws
        chosen = rng.choice(N, m, replace=False)
        hits += np.bincount(cells[chosen], minlength=G * G) >= t.n_c
    perm = (hits + 1) / (R + 1)
    nonempty = t.N_c > 0
    se = np.sqrt(t.cell_p * (1 - t.cell_p) / R) + 1e-12
    assert np.all(np.abs(perm - t.cell_p)[nonempty] <= 4 * se[nonempty] + 1.0 / R)
    assert t.cell_p[4] < 0.05  # the planted cell stands out


def test_permutation_cell_p_tracks_the_exact_one():
    rng = np.random.default_rng(3)
    cells = rng.integers(0, 16, 96)
    selected = rng.random(96) < 0.2
    t = act.test_action(selected, cells, 16, randomizations=20000, seed=2)
    se = np.sqrt(t.cell_p * (1 - t.cell_p) / 20000)
    ok = t.N_c > 0
    assert np.all(np.abs(t.cell_p_perm - t.cell_p)[ok] <= 4 * se[ok] + 2 / 20000)


def test_kl_randomization_p_value_is_in_range_and_small_when_planted():
    cells = np.repeat(np.arange(9), 10)
    planted = cells == 0
    t = act.test_action(planted, cells, 9, randomizations=2000, seed=0)
    assert t.p_value == pytest.approx(1 / 2001)
    spread = np.isin(np.arange(90), np.arange(0, 90, 10))  # one per cell
    t2 = act.test_action(spread, cells, 9, randomizations=2000, seed=0)
    assert t2.D == pytest.approx(0.0, abs=1e-12) and t2.p_value == pytest.approx(1.0)


def test_corrections():
    p = np.array([0.01, 0.04, 0.03, 0.5])
    assert np.allclose(act.adjust(p, "none"), p)
    assert np.allclose(act.adjust(p, "holm"), [0.04, 0.09, 0.09, 0.5])
    assert np.allclose(act.adjust(p, "bh"), stats.false_discovery_control(p))
    with pytest.raises(DiscreteActionsError, match="correction must be one of"):
        act.adjust(p, "bonferonni")


# -- centroid tests and distinctive experiences ----------------------------------------------------
def test_randomization_is_calibrated_and_the_gtest_is_not():
    """Windows of one run share an outcome: the G-test on windows is far too confident."""
    rng = np.random.default_rng(0)
    controller = np.array(["wheels"] * 40 + ["null"] * 20)
    rand_rej = g_rej = total = 0
    for rep in range(100):
        n = np.zeros((60, 3), int)
        n[np.arange(60), rng.integers(3, size=60)] = 30  # no controller effect; one outcome per run
        rand = outcomes.test_centroids(n, controller, "randomization", 200, seed=rep)
        g = outcomes.test_centroids(n, controller, "gtest")
        assert np.all((rand.p > 0) & (rand.p <= 1)) and np.all((g.p > 0) & (g.p <= 1))
        rand_rej += np.sum(rand.p[0] < 0.05)
        g_rej += np.sum(g.p[0] < 0.05)
        total += 3
    assert rand_rej / total <= 0.05 + 3 * np.sqrt(0.05 * 0.95 / total)
    assert g_rej / total > 0.4


def test_signs_follow_d_and_alpha():
    controller = np.array(["wheels"] * 30 + ["null"] * 30)
    n = np.zeros((60, 2), int)
    n[:30, 0] = 20
    n[30:, 1] = 20
    ct = outcomes.test_centroids(n, controller, randomizations=500, seed=0)
    signs = ct.signs(0.01)
    assert list(signs[0]) == ["+", "-"] and list(signs[1]) == ["-", "+"]
    assert list(ct.positive("wheels", 0.01)) == [0]
    with pytest.raises(DiscreteActionsError, match="alpha"):
        ct.signs(1.5)


def test_distinctive_experiences_binomial():
    n = np.array([[10, 0], [0, 10], [5, 5], [1, 9]])
    d = dexp.select(n, 0.05)
    density = n.sum(0) / n.sum()
    assert d.p[0, 0] == pytest.approx(stats.binom.sf(9, 10, density[0]))
    assert d.selected[0, 0] and not d.selected[0, 1] and not d.selected[2].any()
    assert list(d.best()) == [0, 1, -1, 1]
    assert list(d.best([1])) == [-1, 1, -1, 1]
    assert list(d.best([])) == [-1, -1, -1, -1]


def test_naming_rules():
    assert naming.name_command(10, -30) == "still"
    assert naming.name_command(-50, -80) == "backward"
    assert naming.name_command(100, -50) == "hard-left"
    assert naming.name_command(-50, 100) == "hard-right"
    assert naming.name_command(150, 140) == "forward"
    assert naming.name_command(180, 60) == "forward-left"
    assert naming.name_command(60, 180) == "forward-right"
    assert naming.name_outcome(0.0, 40.0) == "hard-left"  # spinning left: r > 0 > l
    assert naming.name_cells([(180, 60), (150, 140), (170, 70)]) == ("forward-left", pytest.approx(2 / 3))


def test_lsequence_scaling_keeps_speed_and_drops_absolute_heading():
    es = planted_set(seed=1, n_wheels=20, n_other=4, T=300)
    seqs = lseq.sample(es, 30, 200, seed=0)
    X, starts, scaler = seqs.X, seqs.starts, seqs.scaler
    assert X.shape == (200, 30, 5)
    assert np.allclose(X[:, 0, 0], 0.0)  # heading relative to each window's start
    raw = lseq.unwrapped(es)
    assert np.allclose(scaler.unscale(X)[:, :, 1:], raw[starts[:, None] + np.arange(30)][:, :, 1:])
    # Velocities scaled globally, not per window: a fast window stays far from a slow one.
    v = scaler.unscale(X)[:, :, 3].mean(axis=1)
    assert np.corrcoef(v, X[:, :, 3].mean(axis=1))[0, 1] > 0.999


# -- the planted data set, end to end -------------------------------------------------------------
def test_planted_regions_are_recovered(planted):
    res = planted.run(CHEAP)
    assert len(res.actions) >= 2
    found = set()
    for a in res.actions:
        regions = [region((c.r[0] + c.r[1]) / 2, (c.l[0] + c.l[1]) / 2) for c in a.cells]
        main = max(set(regions), key=regions.count)
        assert regions.count(main) / len(regions) >= 0.7
        found.add(main)
    assert {"left", "right"} <= found
    every_p = [a.p_value for a in res.actions] + [c.p_value for a in res.actions for c in a.cells]
    every_p += list(res.centroid_tests.p.ravel()) + list(res.distinctive.p.ravel())
    assert all(0 < p <= 1 for p in every_p)


def test_planted_with_shuffled_parameters_yields_nothing(planted):
    res = planted.shuffled(seed=0).run(CHEAP)
    assert res.actions == ()
    assert "no significant discrete action" in " ".join(res.notes)


def test_null_calibration_of_the_kl_test(planted):
    """Parameters shuffled among the wheels runs: the KL test rejects at rate <= alpha + 3 SE."""
    alpha, shuffles = 0.05, 150
    cfg = CHEAP.replace(randomizations=400)
    rejections, tests, empty = 0, 0, 0
    for s in range(shuffles):
        res = planted.shuffled(seed=100 + s).run(cfg.replace(alpha=alpha))
        ps = [t.p_value for t in res.tests.values() if t.m > 0]
        rejections += sum(p < alpha for p in ps)
        tests += len(ps)
        strict = planted.shuffled(seed=100 + s).run(cfg)  # alpha = 0.01, as reproduce
        empty += strict.actions == ()
    rate = rejections / tests
    assert rate <= alpha + 3 * np.sqrt(alpha * (1 - alpha) / tests)
    assert empty / shuffles > 0.8


# -- the cache --------------------------------------------------------------------------------------
def test_cache_recomputes_only_what_changed(planted):
    p = Pipeline(planted.es)
    p.run(CHEAP)
    first = list(p.computed)
    assert first[:3] == ["sequences", "alphabet", "tokens"]
    for change in ({"alpha": 0.05}, {"correction": "holm"}):
        p.computed.clear()
        p.run(CHEAP.replace(**change))
        assert p.computed == []  # statistics only: every cached stage reused
    p.computed.clear()
    p.run(CHEAP.replace(grid=4))
    assert set(p.computed) == {"grid_test"}
    p.computed.clear()
    p.run(CHEAP.replace(k=3))
    assert "sequences" not in p.computed and "alphabet" in p.computed


def test_same_seed_same_result(planted, tmp_path):
    from discrete_actions import report

    a = report.to_dict(Pipeline(planted.es).run(CHEAP), planted.es)
    b = report.to_dict(Pipeline(planted.es).run(CHEAP), planted.es)
    assert json.dumps(a) == json.dumps(b)


# -- bad input and empty results ----------------------------------------------------------------------
@pytest.mark.parametrize(
    "change, match",
    [
        ({"grid": 0}, "grid must be in"),
        ({"alpha": 0.0}, "alpha must be in"),
        ({"alpha": 1.0}, "alpha must be in"),
        ({"experience_alpha": -0.1}, "experience_alpha"),
        ({"correction": "bonferroni"}, "correction must be one of"),
        ({"test": "t"}, "test must be one of"),
        ({"k": 0}, "k must be in"),
        ({"band": 30}, "band must be in"),
    ],
)
def test_config_rejects_bad_values(change, match):
    with pytest.raises(DiscreteActionsError, match=match):
        Config(**(CHEAP.__dict__ | change))


def test_data_dependent_checks(planted):
    with pytest.raises(DiscreteActionsError, match="L must be at most 600"):
        planted.run(CHEAP.replace(L=601))
    with pytest.raises(DiscreteActionsError, match="k must be at most M = 50"):
        planted.run(CHEAP.replace(M=50, k=60))
    es = planted.es
    no_wheels = es.__class__(
        **(
            es.__dict__
            | {
                "controller": np.where(es.controller == "wheels", "null", es.controller),
                "params": np.full_like(es.params, np.nan),
            }
        )  # null runs have no parameters
    )
    with pytest.raises(DiscreteActionsError, match="no wheels experiences"):
        Pipeline(no_wheels)


def test_a_centroid_without_distinctive_experiences_is_a_normal_result():
    cells = np.arange(10) % 3
    t = act.test_action(np.zeros(10, bool), cells, 3, randomizations=100)
    assert t.m == 0 and t.p_value == 1.0 and np.all(t.cell_p == 1.0)


def test_figures_draw_with_no_screened_centroid(planted):
    import matplotlib.pyplot as plt

    from discrete_actions import figures

    res = planted.run(CHEAP.replace(screen="significant", alpha=1e-9))
    assert res.tests == {} and res.actions == ()
    for fig in (figures.figure1(res, planted.es), figures.figure2(res)):
        fig.canvas.draw()
        plt.close(fig)


def test_window_count_matches_the_starts(planted):
    for L in (2, 20, 600):
        assert lseq.n_windows(planted.es, L) == len(lseq.valid_starts(planted.es, L))
    with pytest.raises(DiscreteActionsError, match="L must be at most 600"):
        lseq.n_windows(planted.es, 601)


# -- the records the stages pass on -------------------------------------------------------------------
def test_result_carries_the_tokens_it_was_found_with(planted):
    res = planted.run(CHEAP)
    tokens = planted.tokens(CHEAP)
    assert np.array_equal(res.window_labels, tokens.labels) and np.array_equal(res.window_owner, tokens.owner)
    assert np.array_equal(res.window_counts, outcomes.counts(tokens.labels, tokens.owner, planted.es.n, CHEAP.k))
    seqs = planted.sequences(CHEAP)
    assert seqs.X.shape == (CHEAP.M, CHEAP.L, 5) and len(seqs.starts) == CHEAP.M
    assert res.check_data(planted.es) is planted.es
    other = planted_set(seed=1, n_wheels=10, n_other=2)
    with pytest.raises(DiscreteActionsError, match="es must be the experience set of this result"):
        res.check_data(other)


def test_select_actions_keeps_significant_cells_most_significant_first():
    grid = act.Grid(3)
    cells = np.repeat(np.arange(9), 6)  # 6 wheels runs per cell
    planted_cells = cells == 4  # the outcome happens in the centre cell only
    tests = {
        0: act.test_action(planted_cells, cells, 9, randomizations=500, centroid=0),
        1: act.test_action(np.zeros(len(cells), bool), cells, 9, randomizations=500, centroid=1),
    }
    chosen = act.select_actions(tests, grid, ["forward", "still"], alpha=0.01)
    assert [a.centroid for a in chosen.actions] == [0]
    (a,) = chosen.actions
    assert [c.r for c in a.cells] == [grid.bounds(4)[0]] and a.outcome_label == "forward"
    assert a.label == naming.name_command(*grid.centre(4)) and a.purity == 1.0
    assert set(chosen.kl_p_adjusted) == {0} and chosen.kl_p_adjusted[0] < 0.01
    assert chosen.notes == ("centroid 1: no distinctive wheels experience, so nothing to test",)
    none = act.select_actions({1: tests[1]}, grid, ["forward", "still"])
    assert none.actions == () and none.notes[-1] == "no significant discrete action at these settings"


def test_delayed_holds_the_first_sample_then_replays_the_window():
    x = np.arange(10.0)[:, None] * [1.0, -1.0]
    y = lseq.delayed(x, 3)
    assert y.shape == x.shape and np.array_equal(y[:4], np.repeat(x[:1], 4, axis=0))
    assert np.array_equal(y[3:], x[:7]) and np.array_equal(lseq.delayed(x, 0), x)
    with pytest.raises(DiscreteActionsError, match="d must be in"):
        lseq.delayed(x, 10)


# -- the sign test: two one-sided randomization tests (METHOD section 4, revised) ------------------
def real_looking_counts(seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Window counts shaped like the shipped set's: 96/12/12 runs of 20-39 windows, k = 8
    outcomes of unequal frequency, each run dominated by a few, the controllers different."""
    rng = np.random.default_rng(seed)
    controller = np.array(["wheels"] * 96 + ["null"] * 12 + ["open_space"] * 12)[rng.permutation(120)]
    base = {"wheels": np.array([4, 1, 4, 3, 3, 3, 3, 1.0]), "null": np.array([0.2, 10, 0.2, 0.2, 0, 0, 0, 0.1])}
    base["open_space"] = np.array([1, 0.5, 1, 2, 1, 1, 1, 6.0])
    n = np.zeros((120, 8), dtype=np.int64)
    for i, c in enumerate(controller):
        shares = rng.dirichlet(0.3 * base[c] / base[c].mean() + 1e-3)
        n[i] = rng.multinomial(rng.integers(20, 40), shares)
    return n, controller


def test_one_sided_sign_test_is_calibrated_on_label_shuffles():
    """Null data: the controller labels of real-looking counts shuffled. Rejection rate at
    alpha = 0.05 at most alpha + 3 standard errors (and not absurdly conservative). The tests
    within one shuffle share their data, so the standard error is that of the per-shuffle
    rates (at least the binomial one)."""
    n, controller = real_looking_counts(0)
    alpha, shuffles = 0.05, 250
    rng = np.random.default_rng(1)
    rates = np.empty(shuffles)
    for s in range(shuffles):
        res = outcomes.test_centroids(n, rng.permutation(controller), "randomization", 499, rng)
        assert np.allclose(res.p, np.minimum(1, 2 * np.minimum(res.p_plus, res.p_minus)))
        rates[s] = np.mean(res.p < alpha)
    rate = rates.mean()
    se = max(rates.std(ddof=1), np.sqrt(alpha * (1 - alpha) / n.shape[1])) / np.sqrt(shuffles)
    assert rate <= alpha + 3 * se
    assert rate >= alpha / 2  # a p-value stuck near 1 would pass the upper bound


def test_one_sided_tail_reaches_the_power_limit_and_the_two_sided_d_does_not():
    """K = 20 equal-length runs, all wheels, are the only ones with outcome 0: d* >= d exactly
    when all 20 land among the 96 wheels runs, so p+ = C(96, 20) / C(120, 20)."""
    K, R = 20, 20000
    controller = np.array(["wheels"] * 96 + ["null"] * 24)
    n = np.zeros((120, 2), dtype=np.int64)
    n[:, 1] = 30
    n[:K] = [30, 0]
    ct = outcomes.test_centroids(n, controller, randomizations=R, seed=0)
    best = outcomes.best_p_value(K, 96, 120)
    assert abs(ct.p_plus[0, 0] - best) <= 4 * np.sqrt(best / R) + 1 / R
    assert ct.p[0, 0] == pytest.approx(2 * ct.p_plus[0, 0])
    assert ct.p_minus[0, 0] == 1.0
    # The old |d| statistic: with k of the 20 runs among the wheels runs, d*(k) = k/96 - (20-k)/24,
    # and |d*| >= d also for k <= 12 (the outcome crowding the small group): p = 0.028, more
    # than the doubled one-sided p = 0.015.
    h = stats.hypergeom(M=120, n=96, N=K)
    k = np.arange(K + 1)
    old_p = h.pmf(k)[np.abs(k / 96 - (K - k) / 24) >= ct.d[0, 0] - 1e-12].sum()
    assert old_p == pytest.approx(h.pmf(K) + h.cdf(12))
    assert old_p > ct.p[0, 0] + 4 * np.sqrt(best / R)
    assert list(ct.signs(0.05)[0]) == ["+", "-"] and list(ct.signs(0.01)[0]) == ["0", "0"]


def test_signs_are_the_rejecting_tail_and_gtest_signs_follow_d():
    n, controller = real_looking_counts(3)
    ct = outcomes.test_centroids(n, controller, randomizations=2000, seed=0)
    signs = ct.signs(0.05)
    assert np.all((signs == "+") == ((ct.p < 0.05) & (ct.p_plus < ct.p_minus)))
    assert np.all((signs == "-") == ((ct.p < 0.05) & (ct.p_minus < ct.p_plus)))
    assert np.all(ct.d[signs == "+"] > 0) and np.all(ct.d[signs == "-"] < 0)
    assert (signs != "0").sum() >= 3  # the controllers differ by construction
    g = outcomes.test_centroids(n, controller, "gtest")
    assert g.p_plus is None
    gs = g.signs(0.05)
    assert np.all((gs == "+") == ((g.p < 0.05) & (g.d > 0)))


def test_a_centroid_nobody_shows_is_neutral_with_p_one():
    n, controller = real_looking_counts(4)
    n[:, 7] = 0
    ct = outcomes.test_centroids(n, controller, randomizations=300, seed=0)
    assert np.all(ct.p[:, 7] == 1.0) and np.all(ct.signs(0.5)[:, 7] == "0")


# -- the power limit, computed ---------------------------------------------------------------------
def test_best_p_value_and_min_runs():
    from scipy.special import comb

    assert outcomes.best_p_value(19, 96, 120) == pytest.approx(comb(96, 19, exact=True) / comb(120, 19, exact=True))
    assert outcomes.best_p_value(1, 96, 120) == pytest.approx(0.8)
    assert outcomes.min_runs(96, 120, 0.01) == 19
    assert outcomes.min_runs(96, 120, 0.01, tails=2) == 22
    assert outcomes.best_p_value(18, 96, 120) >= 0.01 > outcomes.best_p_value(19, 96, 120)
    assert outcomes.min_runs(120, 120) is None  # one controller only: nothing to compare with
    assert outcomes.min_runs(12, 120, 0.01) == 2  # a rare controller is easy to tell apart
    with pytest.raises(DiscreteActionsError, match="K must be in"):
        outcomes.best_p_value(97, 96, 120)
    with pytest.raises(DiscreteActionsError, match="n_P must be in"):
        outcomes.min_runs(121, 120)
    with pytest.raises(DiscreteActionsError, match="tails must be in"):
        outcomes.min_runs(96, 120, tails=3)


def test_docs_state_the_computed_power_numbers():
    """docs/method.md quotes the power limit; it must be the computed one."""
    import re
    from pathlib import Path

    text = " ".join((Path(__file__).parents[1] / "docs" / "method.md").read_text().split())
    one = re.search(r"below 0\.01 only from K >= (\d+) for a one-sided test", text)
    two = re.search(r"the package's sign test\b.*? needs K >= (\d+)", text)
    assert one and int(one.group(1)) == outcomes.min_runs(96, 120, 0.01)
    assert two and int(two.group(1)) == outcomes.min_runs(96, 120, 0.01, tails=2)
    assert "21" not in re.findall(r"K >= (\d+)", text)
