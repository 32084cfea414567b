"""Ground truth and null data (notebook 08), and the helpers the notebooks lean on."""

import matplotlib.pyplot as plt
import numpy as np
import pytest

from discrete_actions import figures, outcomes, plots, report, validation
from discrete_actions import lsequences as lseq
from discrete_actions.checks import DiscreteActionsError
from discrete_actions.pipeline import Pipeline
from tests.planted import planted_set
from tests.test_method import CHEAP


@pytest.fixture(scope="module")
def pipe():
    return Pipeline(planted_set(seed=2))


@pytest.mark.parametrize(
    ("r", "l", "name"),
    [(150, 150, "forward"), (-80, -80, "backward"), (100, -100, "hard-left"), (-100, 100, "hard-right"),
     (180, 60, "forward-left"), (20, 90, "forward-right"), (10, -20, "still")],
)  # fmt: skip
def test_measured_motion_names_what_the_robot_really_did(r, l, name):
    m = validation.measured_motion(r, l)
    assert m.name == name
    v, w = (r + l) / 2, np.degrees((r - l) / 330)
    assert abs(m.v - v) < 0.1 * abs(v) + 8 and abs(m.w - w) < 0.1 * abs(w) + 3


def test_measured_motion_bad_input():
    with pytest.raises(DiscreteActionsError, match="seconds must be in"):
        validation.measured_motion(100, 100, seconds=60)


def test_effect_errors_are_small_for_the_kinematics_and_large_for_a_wrong_model():
    from discrete_actions.planning import ActionModel, handcoded_models

    err = validation.effect_errors(handcoded_models())
    assert err.shape == (4, 2)
    assert np.all(np.abs(err[:, 0]) < 15) and np.all(np.abs(err[:, 1]) < 5)
    wrong = ActionModel("left, it says", (-100.0, 100.0), (0.0, 35.0), (0.0, 0.0))  # turns right
    assert validation.effect_errors([wrong])[0, 1] > 60


def test_truth_table_rows_match_the_actions(pipe):
    res = pipe.run(CHEAP)
    rows = validation.truth_table(res)
    assert [r.centroid for r in rows] == [a.centroid for a in res.actions]
    for row, a in zip(rows, res.actions):
        assert len(row.measured) == len(a.cells) and 0.0 <= row.measured_agree <= 1.0
    hits, total = validation.experience_agreement(res, pipe.es.params)
    assert 0 <= hits <= total <= len(res.wheels)


def test_null_actions_are_rare_and_the_corrections_find_fewer(pipe):
    pipes = validation.shuffled_pipelines(pipe, shuffles=8, seed=5)
    seen = []
    found = validation.null_actions(pipes, CHEAP, progress=lambda i, n: seen.append((i, n)))
    assert seen == [(i, 8) for i in range(8)]
    assert set(found) == {"none", "holm", "bh"} and all(v.shape == (8,) for v in found.values())
    assert found["none"].mean() < 1.0  # the planted set's real data give several actions
    assert np.all(found["holm"] <= found["none"]) and np.all(found["bh"] <= found["none"])
    assert len(pipe.run(CHEAP).actions) > found["none"].max()
    with pytest.raises(DiscreteActionsError, match="corrections"):
        validation.null_actions(pipes, CHEAP, corrections=("bonferroni",))


def test_null_rejection_rate_separates_the_tests(pipe):
    n = pipe.run(CHEAP).window_counts
    g = outcomes.null_rejection_rate(n, pipe.es.controller, "gtest", 0.01, shuffles=30, randomizations=200)
    r = outcomes.null_rejection_rate(n, pipe.es.controller, "randomization", 0.01, shuffles=30, randomizations=200)
    assert g > 0.2 and r < 0.06


def test_window_is_the_scaled_tile(pipe):
    es = pipe.es
    scaler = lseq.fit_scaler(es, 20)
    windows, owner = lseq.tile(es, scaler)
    first_of_3 = np.flatnonzero(owner == 3)[0]
    np.testing.assert_allclose(lseq.window(es, scaler, 3, 0), windows[first_of_3])
    with pytest.raises(DiscreteActionsError, match="start must be in"):
        lseq.window(es, scaler, 3, int(es.lengths[3]))


def test_text_reports(pipe):
    res = pipe.run(CHEAP)
    table = report.outcome_table(res).splitlines()
    # a legend line, the header, one row per controller, the outcome names
    assert len(table) == 3 + len(res.centroid_tests.controllers) and table[-1].split()[1:] == res.outcome_labels
    line = report.actions_line(res)
    assert line.startswith(f"{len(res.actions)} action") and all(a.label in line for a in res.actions)
    none = pipe.run(CHEAP.replace(alpha=1e-9))
    assert report.actions_line(none).startswith("No significant discrete action")


def test_notebook_figures_draw(pipe):
    es, res = pipe.es, pipe.run(CHEAP)
    figs = [
        figures.centroids(res),
        figures.token_strip(res, es, 0),
        figures.outcome_shares(res, es),
        figures.null_distribution(res, res.actions[0].centroid),
        figures.null_counts({"none": np.array([0, 1, 0]), "holm": np.zeros(3, int)}, {"none": 3, "holm": 2}),
        plots.parameters(es),
        plots.all_paths(es),
        figures.pipeline_diagram(),
        figures.dtw_alignment(*lseq.tile(es, lseq.fit_scaler(es, 20))[0][:2], band=3),
        plots.experience(es, 0),
        figures.inertia([2, 3, 4], [3.0, 2.0, 1.5]),
        figures.null_distributions({"real": res, "again": res}, res.actions[0].centroid),
    ]
    assert all(isinstance(fig, plt.Figure) for fig in figs)
    assert len(figs[0].axes) == 4 * res.alphabet.k  # one column of four rows per centroid
    assert len(figs[-1].axes) == 2 and figs[-1].axes[1].get_title().startswith("again: C")
    # A one-panel picture draws into the axes it is given, and returns that axes' figure.
    fig, (left, right) = plt.subplots(1, 2)
    assert figures.outcome_shares(res, es, ax=left) is fig and plots.parameters(es, ax=right) is fig
    assert len(fig.axes) == 2
    plt.close(fig)
    assert len(figs[1].axes[1].patches) == int(np.sum(res.window_owner == 0))  # one token per window
    for fig in figs:
        plt.close(fig)
