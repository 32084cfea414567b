"""Learned preconditions: a planted rule is recovered, the shuffled control finds nothing."""

import numpy as np
import pytest

from discrete_actions import preconditions as pc
from discrete_actions.checks import DiscreteActionsError
from discrete_actions.experiences import ExperienceSet, Recording
from discrete_actions.planning import ActionModel
from discrete_actions.practice import Practice

FORWARD = ActionModel("forward", (150.0, 150.0), (150.0, 0.0), (0.0, 0.0))
TURN = ActionModel("turn", (100.0, -100.0), (0.0, 35.0), (0.0, 0.0))


def planted(n: int = 240, seed: int = 0, rule: bool = True, layouts: int = 4) -> Practice:
    """Practice runs whose outcome is set by one sonar: ``forward`` is blocked when the front
    sonar (index 3) reads below 0.5 m (``rule``), or at random in a fifth of the runs."""
    rng = np.random.default_rng(seed)
    recs = []
    sonar = rng.uniform(0.1, 4.3, (n, 7))
    for i in range(n):
        T = 5
        recs.append(Recording(np.zeros((T, 5)), np.tile(sonar[i], (T, 1)), np.zeros((T, 3)), np.zeros(T, bool),
                              np.tile([150.0, 150.0], (T, 1)), np.zeros(3), sonar[i],
                              int((i // 4) % layouts)))  # fmt: skip
    action = np.where(np.arange(n) % 4 == 3, 1, 0)
    es = ExperienceSet.from_recordings(recs, ["wheels"] * n, np.array([[150.0, 150.0]] * n))
    if rule:
        blocked = (sonar[:, 3] < 0.5) & (action == 0)
    else:
        blocked = rng.uniform(size=n) < 0.2
    return Practice(es, (FORWARD, TURN), action, np.zeros(n, dtype=np.int64), blocked)


def test_the_planted_threshold_is_recovered_and_read_as_a_rule():
    p = planted()
    pre = pc.fit(p, "forward")
    assert pre.feature[0] == 3
    assert abs(pre.threshold[0] - 0.5) < 0.1
    assert pre.predict([4.0] * 7) == "moves" and pre.predict([4, 4, 4, 0.2, 4, 4, 4]) == "blocked"
    text = pc.rules_text(pre)
    assert "blocked if front (0°) <=" in text and "moves   if front (0°) >" in text
    # The turn was never blocked: one rule, always.
    assert "always moves" in pc.rules_text(pc.fit(p, "turn")).replace("moves   always", "always moves")


def test_the_pure_python_tree_agrees_with_sklearn():
    from sklearn.tree import DecisionTreeClassifier

    p = planted(rule=False, seed=3)
    X, y = p.context[p.action == 0], p.blocked[p.action == 0].astype(int)
    tree = DecisionTreeClassifier(max_depth=3, min_samples_leaf=pc.MIN_LEAF, random_state=0).fit(X, y)
    pre = pc.fit(p, "forward")
    Z = np.random.default_rng(1).uniform(0.1, 4.3, (300, 7))
    assert [pre.predict(z) for z in Z] == [("moves", "blocked")[k] for k in tree.predict(Z)]


def test_held_out_layouts_and_the_shuffled_null():
    ev = pc.evaluate(planted(), "forward", shuffles=199)  # the benchmark runs 999
    assert ev.balanced_accuracy > 0.95
    assert ev.null_mean < 0.6
    assert ev.p_value <= 0.01
    assert set(ev.train_layouts).isdisjoint(ev.test_layouts)
    assert len(ev.null) == 199


def test_the_shuffled_control_finds_nothing():
    ev = pc.evaluate(planted(rule=False, seed=1), "forward", shuffles=199)
    assert ev.balanced_accuracy < 0.7
    assert ev.p_value > 0.05


def test_bad_input_is_a_clear_error():
    p = planted()
    with pytest.raises(DiscreteActionsError, match="must be one of forward, turn"):
        pc.fit(p, "backward")
    with pytest.raises(DiscreteActionsError, match="no practice runs of 'forward'"):
        pc.fit(p, "forward", layouts=[99])
    with pytest.raises(DiscreteActionsError, match="at least 2 pen layouts"):
        pc.evaluate(planted(layouts=1), "forward", shuffles=9)
    assert pc.Precondition.always("x").allows([0.1] * 7)


def test_a_hand_made_one_split_rule():
    front = pc.sonar_names().index("front (0°)")
    strict = pc.Precondition.one_split("forward-left", "front", 0.6)
    assert strict == pc.Precondition.one_split("forward-left", front, 0.6)
    sonar = np.full(7, 2.0)
    assert strict.allows(sonar)
    sonar[front] = 0.6
    assert strict.predict(sonar) == "blocked"
    sonar[front], sonar[(front + 1) % 7] = 0.61, 0.1  # another sonar's range is not read
    assert strict.allows(sonar)
    assert "blocked if front (0°) <= 0.60 m" in pc.rules_text(strict)
    with pytest.raises(DiscreteActionsError, match="sonar='nose'"):
        pc.Precondition.one_split("forward-left", "nose", 0.6)
    with pytest.raises(DiscreteActionsError, match="metres"):
        pc.Precondition.one_split("forward-left", front, -1.0)
