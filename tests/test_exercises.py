"""Every self-check grader accepts the right answer and rejects wrong ones (issue 5)."""

import math
import re

import numpy as np
import pytest
from scipy import stats

from discrete_actions import exercises, outcomes
from discrete_actions.pipeline import Pipeline
from tests.planted import planted_set
from tests.test_method import CHEAP


@pytest.fixture(scope="module")
def es():
    return planted_set(seed=3)


@pytest.fixture(scope="module")
def result(es):
    return Pipeline(es).run(CHEAP)


def verdicts(grader, right, wrongs):
    """The grader's verdict on the right answer, on each wrong one, and on no answer."""
    ok = grader(right)
    assert ok.ok and bool(ok) and repr(ok).startswith("Right!"), repr(ok)
    assert exercises.ANSWER_KEY in ok._repr_mimebundle_()[1]  # the committed solution says what the answer is
    for wrong in wrongs:
        no = grader(wrong)
        assert not no.ok and repr(no).startswith("Not yet."), (wrong, repr(no))
        assert no._repr_mimebundle_()[1] == {}  # and a wrong verdict carries nothing to read back
        if isinstance(right, float) and not right.is_integer():
            # never gives the answer away
            assert not re.search(rf"(?<![\d.]){re.escape(f'{right:.3g}')}(?!\d)", no.message), no.message
    for nothing in (..., None):
        empty = grader(nothing)
        assert not empty.ok and not empty.answered and repr(empty) == exercises.UNANSWERED


def test_spin_in_place():
    verdicts(lambda a: exercises.spin_in_place(*a) if isinstance(a, tuple) else exercises.spin_in_place(a, a),
             (120, -120), [(100, 100), (100, -50), (500, -500), ("fast", 1)])  # fmt: skip


def test_spin_in_place_at_a_rate():
    # w = (r - l) / b: -45 deg/s is r = -l = -45 * pi / 180 * 0.33 / 2 m/s
    r = -math.radians(45) * 0.33 / 2 * 1000

    def grade(a):
        both = a if isinstance(a, tuple) else (a, a)
        return exercises.spin_in_place(*both, rate=-45)

    verdicts(grade, (r, -r), [(-r, r), (100, -100), (r + 10, -r - 10)])
    assert "clockwise" in exercises.spin_in_place(100, -100, rate=-45).message


def test_full_turn_time():
    truth = 2 * math.pi * 0.33 / 0.2
    verdicts(exercises.full_turn_time, truth, [truth / 2, truth * 1.2, 360 / 34.7 * 2, "ten", float("nan")])
    assert exercises.full_turn_time(10.4).ok  # within 5%: a number read off a plot is fine


def test_time_share(es):
    truth = es.durations[es.controller == "wheels"].sum() / es.durations.sum()
    verdicts(lambda a: exercises.time_share(es, "wheels", a), truth, [0.5, truth * 100, 96 / 120 + 0.05])
    assert "percentage" in exercises.time_share(es, "wheels", truth * 100).message


def test_dtw_by_hand_knows_the_two_usual_mistakes():
    verdicts(exercises.dtw_by_hand, math.sqrt(2), [2.0, math.sqrt(6), 1.0])
    assert "Euclidean" in exercises.dtw_by_hand(math.sqrt(6)).message
    assert "squared" in exercises.dtw_by_hand(2.0).message


def test_band_for_euclidean():
    verdicts(exercises.band_for_euclidean, 0, [1, 5, -1, 0.5])


def test_sequences_from_counts_starts_not_runs(es):
    starts = es.lengths - 20 + 1
    truth = 300 * starts[es.controller == "null"].sum() / starts.sum()
    by_runs = 300 * (es.controller == "null").mean()
    verdicts(lambda a: exercises.sequences_from(es, "null", 20, 300, a), truth, [truth * 1.2, truth * 0.8, 0.0])
    if abs(by_runs - truth) > 0.05 * truth:
        assert "counts runs" in exercises.sequences_from(es, "null", 20, 300, by_runs).message


def test_power_limit():
    truth = outcomes.min_runs(96, 120, 0.01)
    verdicts(lambda a: exercises.power_limit(96, 120, 0.01, a), truth, [truth - 1, truth + 1, 2.5, 0, 200])
    assert "at a smaller K" in exercises.power_limit(96, 120, 0.01, truth + 3).message
    assert "not below" in exercises.power_limit(96, 120, 0.01, truth - 3).message


def test_null_median_and_cell_p(es, result):
    c = next(iter(result.tests))
    t = result.tests[c]
    med = float(np.median(t.null_D))
    verdicts(lambda a: exercises.null_median(t, a), med, [med * 1.5, med * 0.5, 0.0])
    assert "uniform" in exercises.null_median(t, 0).message
    N = int(t.N_c.sum())
    right = np.where(t.N_c > 0, stats.hypergeom(M=N, n=t.N_c, N=t.m).sf(t.n_c - 1), 1.0)
    off_by_one = np.where(t.N_c > 0, stats.hypergeom(M=N, n=t.N_c, N=t.m).sf(t.n_c), 1.0)
    wrongs = [off_by_one, right[:-1], np.zeros_like(right), "p"]
    verdicts(lambda a: exercises.cell_p_values(t, N, a), right, wrongs)
    assert "sf(n_c - 1)" in exercises.cell_p_values(t, N, off_by_one).message


def test_a_right_verdict_carries_its_answer_in_metadata_and_a_wrong_one_nothing():
    right = exercises.kl_one_cell(36, math.log(36))
    data, meta = right._repr_mimebundle_()
    assert data == {"text/plain": repr(right)}
    assert meta[exercises.ANSWER_KEY]["answer"] == pytest.approx(math.log(36))
    data, meta = exercises.kl_one_cell(36, 1.0)._repr_mimebundle_()
    assert meta == {} and "3.58" not in data["text/plain"]
    assert "answer" not in repr(right) and "reveals" not in repr(right)
    band = exercises.band_for_euclidean(0)
    assert band.answer == 0 and any(re.search(p, "with band 0 DTW is Euclidean") for p in band.reveals)


def test_still_centroid(result):
    phys = result.centroids_physical
    truth = int(np.argmin(np.abs(phys[:, :, 3:]).mean(axis=(1, 2))))
    others = [c for c in range(result.alphabet.k) if c != truth]
    verdicts(lambda a: exercises.still_centroid(result, a), truth, [*others, 99])


def test_d_value(es, result):
    n = result.window_counts
    m = es.controller == "null"
    truth = n[m, 0].sum() / n[m].sum() - n[~m, 0].sum() / n[~m].sum()
    verdicts(lambda a: exercises.d_value(n, es.controller, "null", 0, a), truth, [-truth, truth + 0.1, 0.0])


def test_binomial_p_knows_the_off_by_one():
    truth = stats.binom.sf(5, 30, 0.1)
    verdicts(lambda a: exercises.binomial_p(30, 6, 0.1, a), truth, [stats.binom.sf(6, 30, 0.1), 0.5, 0.001])
    assert "sf(hits - 1)" in exercises.binomial_p(30, 6, 0.1, stats.binom.sf(6, 30, 0.1)).message


def test_kl_one_cell():
    verdicts(lambda a: exercises.kl_one_cell(36, a), math.log(36), [36, 1 / 36, -math.log(36), math.log(35)])


def test_familywise_error():
    truth = 1 - 0.99**8
    verdicts(lambda a: exercises.familywise_error(8, 0.01, a), truth, [0.08, 0.01, 0.99**8])
    assert "expected number" in exercises.familywise_error(8, 0.01, 0.08).message


def test_parameters_enter():
    verdicts(exercises.parameters_enter, 7, [4, 5, 6, 8])


def test_quarter_turn():
    from discrete_actions.planning import ActionModel

    models = [ActionModel("spin", (100, -100), (0.0, 36.0), (0, 0)), ActionModel("go", (100, 100), (100, 0), (0, 0))]
    verdicts(lambda a: exercises.quarter_turn(models, "spin", a), 2.5, [5.0, 1.25, 90 * 36])
    with pytest.raises(ValueError, match="name must be one of"):
        exercises.quarter_turn(models, "fly", 1.0)


def test_turn_radius_wants_metres_and_radians():
    from discrete_actions.planning import ActionModel

    models = [ActionModel("arc", (150, 50), (100.0, 20.0), (0, 0)), ActionModel("go", (100, 100), (100, 0), (0, 0))]
    truth = 0.1 / math.radians(20)
    verdicts(lambda a: exercises.turn_radius(models, "arc", a), truth, [5.0, truth * 1.5, 100 / 20 / 1000])
    assert "rad/s" in exercises.turn_radius(models, "arc", 5.0).message
    with pytest.raises(ValueError, match="does not turn"):
        exercises.turn_radius(models, "go", 1.0)


def test_a_prediction_is_told_only_right_or_wrong(es, result):
    t = result.tests[next(iter(result.tests))]
    med = float(np.median(t.null_D))
    for wrong in (med * 2, med / 2):
        assert "too" not in exercises.null_median(t, wrong).message


def test_fastest_turn(result):
    w = result.centroids_physical[:, :, 4].mean(axis=1)
    right, left = int(np.argmin(w)), int(np.argmax(w))
    verdicts(lambda a: exercises.fastest_turn(result, a), right, [left, len(w) + 3])
    verdicts(lambda a: exercises.fastest_turn(result, a, side="left"), left, [right])
    assert "other way" in exercises.fastest_turn(result, left).message
