"""Beyond the paper: learned preconditions, a decision tree per action (paper section 4).

The paper's section 4 asks when an action has the outcome it usually has. Following the
authors' group (cluster the outcomes, then induce decision trees over the sensors before the
action; Schmill, Oates and Cohen 2000), each action's practice runs (``practice.py``) train a
scikit-learn ``DecisionTreeClassifier`` (``max_depth=3``) from the **context**, the seven
sonar ranges at the run's start, to the **outcome**, ``"moves"`` or ``"blocked"``
(``practice.is_blocked``). The tree is read back as rules (``rules_text``) and as a
``Precondition`` that a planner evaluates in pure Python (a microsecond, where sklearn's
``predict`` costs a hundred for one sample).

Evaluation (``evaluate``): the tree is trained on the runs of some pen layouts and scored on
the runs of the others (held out: new layouts, not new runs of known ones), by balanced
accuracy (the mean of the per-class recalls, so a tree that always says "moves" scores 0.5).
The control is the same with the training outcomes shuffled (``shuffles`` >= 999 times, so
p < 0.01 is reachable): p = (1 + shuffles scoring at least as well) / (1 + shuffles).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .checks import DiscreteActionsError, Seed, check_float, check_int, check_random_state
from .practice import OUTCOMES, Practice
from .robot import RobotSpec

MAX_DEPTH = 3
SHUFFLES = 999
MIN_LEAF = 5  # runs per leaf: a rule resting on fewer is noise


def sonar_names(headings: tuple[float, ...] = RobotSpec().sonar_headings_deg) -> tuple[str, ...]:
    """A readable name per sonar: "front (0°)", "left (90°)", "front-right (-15°)"..."""

    def name(h: float) -> str:
        if h == 0:
            return "front"
        side = "left" if h > 0 else "right"
        return side if abs(h) >= 60 else f"front-{side}"

    return tuple(f"{name(h)} ({h:+.0f}°)" if h else "front (0°)" for h in headings)


@dataclass(frozen=True)
class Precondition:
    """One action's learned tree, as plain arrays (sklearn's ``tree_``): node ``i`` splits on
    sonar ``feature[i]`` at ``threshold[i]`` (m; go ``left`` if <=), or is a leaf (``left`` is
    -1) predicting ``OUTCOMES[leaf[i]]``; ``support[i]`` counts training runs per outcome."""

    action: str
    feature: tuple[int, ...]
    threshold: tuple[float, ...]
    left: tuple[int, ...]
    right: tuple[int, ...]
    leaf: tuple[int, ...]
    support: tuple[tuple[int, int], ...] = field(default=())

    def predict(self, sonar) -> str:
        """``"moves"`` or ``"blocked"`` for one context (seven ranges, m)."""
        i = 0
        while self.left[i] != -1:
            i = self.left[i] if sonar[self.feature[i]] <= self.threshold[i] else self.right[i]
        return OUTCOMES[self.leaf[i]]

    def allows(self, sonar) -> bool:
        """True if the action is predicted to move from this context."""
        return self.predict(sonar) == OUTCOMES[0]

    @classmethod
    def always(cls, action: str) -> Precondition:
        """The precondition that always holds (no tree)."""
        return cls(action, (-2,), (0.0,), (-1,), (-1,), (0,), ((0, 0),))

    @classmethod
    def one_split(cls, action: str, sonar: int | str, metres: float) -> Precondition:
        """A hand-made one-split rule (section 4's "when does an action have its usual
        outcome?", written by hand rather than learned): blocked if sonar ``sonar`` (its index,
        0-6, or its name from ``sonar_names``, e.g. ``"front"``) reads <= ``metres``, else moves.
        (Named ``one_split`` because ``threshold`` is the field of split ranges.)"""
        names = sonar_names()
        if isinstance(sonar, str):
            short = [n.split(" (")[0] for n in names]
            if sonar not in names and sonar not in short:
                raise DiscreteActionsError(f"sonar={sonar!r} is not a sonar; valid: {', '.join(short)}")
            index = names.index(sonar) if sonar in names else short.index(sonar)
        else:
            index = check_int("sonar", sonar, 0, len(names) - 1)
        metres = check_float("metres", metres, 0.0, 10.0)
        return cls(action, (index, -2, -2), (metres, 0.0, 0.0), (1, -1, -1), (2, -1, -1), (1, 1, 0))


def _data(
    p: Practice, action: str, layouts: np.ndarray | None, target: str = "blocked"
) -> tuple[np.ndarray, np.ndarray]:
    i = p.action_index(action)
    mine = p.action == i
    if layouts is not None:
        mine &= np.isin(p.layout, layouts)
    if not np.any(mine):
        raise DiscreteActionsError(f"no practice runs of {action!r} in the chosen layouts: nothing to learn from")
    return p.context[mine], p.labels(target)[mine].astype(np.int64)


def _tree(X: np.ndarray, y: np.ndarray, max_depth: int, seed: int):
    from sklearn.tree import DecisionTreeClassifier

    return DecisionTreeClassifier(max_depth=max_depth, min_samples_leaf=MIN_LEAF, random_state=seed).fit(X, y)


def _from_tree(action: str, tree) -> Precondition:
    t = tree.tree_
    classes = [int(c) for c in tree.classes_]
    counts = t.value[:, 0, :]  # per node, the (weighted) share or count per class in ``classes``
    n = t.n_node_samples
    support = []
    for k in range(t.node_count):
        frac = counts[k] / counts[k].sum()
        per = [0, 0]
        for c, f in zip(classes, frac):
            per[c] = int(round(f * n[k]))
        support.append((per[0], per[1]))
    leaf = tuple(int(classes[int(np.argmax(counts[k]))]) for k in range(t.node_count))
    return Precondition(
        action=action,
        feature=tuple(int(f) for f in t.feature),
        threshold=tuple(float(v) for v in t.threshold),
        left=tuple(int(v) for v in t.children_left),
        right=tuple(int(v) for v in t.children_right),
        leaf=leaf,
        support=tuple(support),
    )


def fit(
    p: Practice, action: str, layouts=None, max_depth: int = MAX_DEPTH, seed: int = 0, target: str = "blocked"
) -> Precondition:
    """``action``'s precondition from its practice runs (in ``layouts`` only, if given); with
    ``target="touched"`` the tree's "blocked" reads "touches something" (``practice.TARGETS``)."""
    max_depth = check_int("max_depth", max_depth, 1, 10)
    X, y = _data(p, action, None if layouts is None else np.asarray(layouts), target)
    return _from_tree(action, _tree(X, y, max_depth, seed))


def fit_all(p: Practice, layouts=None, max_depth: int = MAX_DEPTH, target: str = "blocked") -> list[Precondition]:
    """A precondition per model of ``p``, in its order (``Precondition.always`` for an action
    with no runs in ``layouts``)."""
    out = []
    for m in p.models:
        try:
            out.append(fit(p, m.name, layouts, max_depth, target=target))
        except DiscreteActionsError:
            out.append(Precondition.always(m.name))
    return out


def rules_text(pre: Precondition, names: tuple[str, ...] | None = None) -> str:
    """The tree as rules, one line per leaf: "moves if front (0°) > 0.31 m" style."""
    names = names or sonar_names()
    if pre.left[0] == -1:
        return f"{pre.action}: always {OUTCOMES[pre.leaf[0]]} (no split)"
    lines = [f"{pre.action}:"]

    def leaves(i: int) -> list[int]:
        return [i] if pre.left[i] == -1 else leaves(pre.left[i]) + leaves(pre.right[i])

    def tidy(conds: list[tuple[int, bool, float]]) -> str:
        # The tightest bound per sonar and side: "front <= 0.20 and front <= 0.17" reads "front <= 0.17".
        best: dict[tuple[int, bool], float] = {}
        for f, le, t in conds:
            best[(f, le)] = min(best.get((f, le), t), t) if le else max(best.get((f, le), t), t)
        return " and ".join(f"{names[f]} {'<=' if le else '>'} {t:.2f} m" for (f, le), t in best.items())

    def walk(i: int, conds: list[tuple[int, bool, float]]) -> None:
        below = leaves(i)
        if len({pre.leaf[k] for k in below}) == 1:  # one outcome under this node: one rule
            cond = tidy(conds)
            when = f"if {cond}" if cond else "always"
            seen = ""
            if pre.support:  # a learned tree: how many training runs each rule rests on
                n0, n1 = (sum(pre.support[k][c] for k in below) for c in (0, 1))
                seen = f"  ({n0} moved, {n1} blocked)"
            lines.append(f"  {OUTCOMES[pre.leaf[below[0]]]:7s} {when}{seen}")
            return
        f, t = pre.feature[i], pre.threshold[i]
        walk(pre.left[i], [*conds, (f, True, t)])
        walk(pre.right[i], [*conds, (f, False, t)])

    walk(0, [])
    return "\n".join(lines)


@dataclass(frozen=True)
class Evaluation:
    """One action's tree on held-out layouts, against its shuffled-outcome null."""

    action: str
    train_layouts: tuple[int, ...]
    test_layouts: tuple[int, ...]
    n_train: int
    n_test: int
    blocked_share: float  # of the test runs
    balanced_accuracy: float
    null: np.ndarray = field(repr=False)  # (shuffles,) balanced accuracies with shuffled outcomes
    p_value: float = 1.0
    target: str = "blocked"  # the outcome predicted (practice.TARGETS)

    @property
    def null_mean(self) -> float:
        return float(self.null.mean())

    def line(self) -> str:
        if math.isnan(self.balanced_accuracy):
            return (
                f"{self.action:22s} {self.n_test} held-out runs, all {self.target if self.blocked_share else 'moved'}: "
                "balanced accuracy not measurable"
            )
        return (
            f"{self.action:22s} balanced accuracy {self.balanced_accuracy:.3f} on {self.n_test} held-out runs "
            f"({self.blocked_share:.0%} {self.target}); shuffled null {self.null_mean:.3f} "
            f"(95% {np.quantile(self.null, 0.95):.3f}), p = {self.p_value:.4f} ({len(self.null)} shuffles)"
        )


def split_layouts(p: Practice, test_fraction: float = 0.25) -> tuple[np.ndarray, np.ndarray]:
    """(train, test) layouts: the last ``test_fraction`` of ``p``'s layouts, in order of first
    appearance, are held out (at least one each)."""
    test_fraction = check_float("test_fraction", test_fraction, 0.0, 1.0, open_lo=True, open_hi=True)
    _, first = np.unique(p.layout, return_index=True)
    layouts = p.layout[np.sort(first)]
    if len(layouts) < 2:
        raise DiscreteActionsError(f"held-out evaluation needs practice in at least 2 pen layouts, got {len(layouts)}")
    k = min(len(layouts) - 1, max(1, int(round(test_fraction * len(layouts)))))
    return layouts[:-k], layouts[-k:]


def evaluate(
    p: Practice,
    action: str,
    test_fraction: float = 0.25,
    shuffles: int = SHUFFLES,
    max_depth: int = MAX_DEPTH,
    seed: Seed = 0,
    target: str = "blocked",
) -> Evaluation:
    """``action``'s tree trained on some layouts, scored on the held-out rest (module docstring)."""
    from sklearn.metrics import balanced_accuracy_score

    shuffles = check_int("shuffles", shuffles, 1, 1_000_000)
    rng = check_random_state(seed)
    train, test = split_layouts(p, test_fraction)
    X, y = _data(p, action, train, target)
    Xt, yt = _data(p, action, test, target)

    def score(labels: np.ndarray) -> float:
        if len(np.unique(labels)) < 2:  # one class: the tree can only say it
            pred = np.full(len(yt), labels[0])
        else:
            pred = _tree(X, labels, max_depth, 0).predict(Xt)
        return float(balanced_accuracy_score(yt, pred))

    if len(np.unique(yt)) < 2:  # one outcome held out: no recall of the other to average
        nan = float("nan")
        return Evaluation(action, tuple(int(v) for v in train), tuple(int(v) for v in test), len(y), len(yt),
                          float(yt.mean()), nan, np.full(shuffles, nan), nan, target)  # fmt: skip
    observed = score(y)
    null = np.array([score(rng.permutation(y)) for _ in range(shuffles)])
    p_value = (1 + int(np.sum(null >= observed - 1e-12))) / (1 + shuffles)
    return Evaluation(action, tuple(int(v) for v in train), tuple(int(v) for v in test), len(y), len(yt),
                      float(yt.mean()), observed, null, p_value, target)  # fmt: skip


def most_context_dependent(p: Practice) -> str:
    """The action whose outcome depends most on context: the one blocked most often in
    practice (ties: the faster predicted speed), the issue's "fastest moving action" expected."""
    shares = [(p.blocked[p.action == i].mean() if np.any(p.action == i) else -1.0, abs(m.effect[0]), m.name)
              for i, m in enumerate(p.models)]  # fmt: skip
    return max(shares)[2]
