"""World truth (METHOD section 8): true motion from planted poses, action scores, survivors."""

import math
from types import SimpleNamespace

import numpy as np
import pytest

from discrete_actions import truth
from discrete_actions.actions import Grid
from discrete_actions.checks import DiscreteActionsError
from discrete_actions.distinctive_experiences import Distinctive
from discrete_actions.experiences import ExperienceSet

try:  # the records branch moves Cell and Action to actions.py
    from discrete_actions.actions import Action, Cell
except ImportError:
    from discrete_actions.pipeline import Action, Cell

B = 0.33  # m
DT = 0.01


def drive(r: float, l: float, T: int = 1500, theta0: float = 2.8, seed: int = 0) -> np.ndarray:  # noqa: E741
    """(T, 3) true pose of a robot driving wheels (r, l) mm/s from rest: the speed ramps up
    over 0.3 s (motors accelerating), then the exact unicycle arc; a little pose noise, and
    theta wrapped to (-pi, pi] as the simulator reports it."""
    rng = np.random.default_rng(seed)
    t = np.arange(T) * DT
    ramp = np.minimum(t / 0.3, 1.0)
    v = (r + l) / 2000.0 * ramp  # m/s
    w = (r - l) / (1000.0 * B) * ramp  # rad/s
    theta = theta0 + np.concatenate([[0.0], np.cumsum((w[:-1] + w[1:]) / 2) * DT])
    mid = (theta[:-1] + theta[1:]) / 2
    ds = (v[:-1] + v[1:]) / 2 * DT
    xy = np.vstack([[2.5, 2.5], 2.5 + np.cumsum(np.c_[ds * np.cos(mid), ds * np.sin(mid)], axis=0)])
    pose = np.c_[xy + rng.normal(0, 2e-5, xy.shape), theta + rng.normal(0, 1e-5, T)]
    pose[:, 2] = (pose[:, 2] + np.pi) % (2 * np.pi) - np.pi
    return pose


@pytest.mark.parametrize(
    "r, l, name",
    [
        (100, -100, "hard-left"),  # spin in place, counter-clockwise
        (-100, 100, "hard-right"),
        (180, 60, "forward-left"),  # arcs
        (60, 180, "forward-right"),
        (150, 150, "forward"),
        (-80, -80, "backward"),
        (15, -10, "still"),
    ],
)
def test_true_motion_of_planted_runs(r, l, name):  # noqa: E741
    m = truth.true_motion(drive(r, l), None, DT, B)
    assert m.name == name
    assert m.v == pytest.approx((r + l) / 2, abs=1.0)
    assert m.w == pytest.approx(math.degrees((r - l) / (1000 * B)), abs=0.5)
    assert truth.true_motion(drive(r, l), np.zeros(1500, bool), DT, B) == m  # no contact = unknown


def test_blocked_and_half_contact_runs():
    still = np.tile([1.0, 1.0, 0.5], (1500, 1))
    all_contact = np.ones(1500, bool)
    m = truth.true_motion(still, all_contact, DT, B)
    assert m.name == "blocked" and math.isnan(m.v) and math.isnan(m.w)
    # Pinned (not moving, in contact) for the first 60% of the run, then driving forward.
    pose = np.vstack([np.tile(drive(150, 150)[0], (900, 1)), drive(150, 150, T=600)])
    contact = np.arange(1500) < 900
    assert truth.true_motion(pose, contact, DT, B).name == "forward"
    # Contact unknown: the pinned ticks count, and the median run reads as standing still.
    assert truth.true_motion(pose, None, DT, B).name == "still"
    # The threshold: under MIN_FREE_SECONDS (1 s) of contact-free steps is blocked.
    free_steps = int(truth.MIN_FREE_SECONDS / DT)
    for free, name in ((free_steps - 1, "blocked"), (free_steps, "forward")):
        c = np.ones(1500, bool)
        c[-(free + 1) :] = False  # free + 1 free ticks make free free steps
        assert truth.true_motion(drive(150, 150), c, DT, B).name == name


def test_true_motion_rejects_bad_input():
    with pytest.raises(DiscreteActionsError, match="pose must have shape"):
        truth.true_motion(np.zeros((50, 3)), None, DT, B)
    with pytest.raises(DiscreteActionsError, match="contact must be"):
        truth.true_motion(drive(100, 100), np.zeros(1500), DT, B)
    with pytest.raises(DiscreteActionsError, match="wheelbase must be in"):
        truth.true_motion(drive(100, 100), None, DT, 0.0)
    short = SimpleNamespace(n=2, offsets=np.array([0, 1500, 1550]), pose=drive(100, 100, T=1550), dt=DT)
    with pytest.raises(DiscreteActionsError, match="experience 1: pose must have shape"):
        truth.true_motion_names(short)


def planted_es(commands, contact_runs=()):
    """One experience per (controller, r, l) with its true pose; runs in ``contact_runs`` are
    pinned (standing still, in contact) throughout."""
    poses, contact, controller, params = [], [], [], []
    for i, (c, r, l) in enumerate(commands):  # noqa: E741
        pinned = i in contact_runs
        poses.append(np.tile(drive(r, l)[0], (1500, 1)) if pinned else drive(r, l, seed=i))
        contact.append(np.full(1500, pinned))
        controller.append(c)
        params.append((r, l) if c == "wheels" else (np.nan, np.nan))
    total = 1500 * len(commands)
    es = ExperienceSet(
        controller=np.array(controller, dtype="<U10"),
        params=np.array(params, dtype=float),
        offsets=np.arange(len(commands) + 1) * 1500,
        samples=np.zeros((total, 5)),
        sonar=np.full((total, 7), 2.0),
        pose=np.concatenate(poses),
    )
    return es, np.concatenate(contact)


def test_true_motion_names_with_and_without_contact():
    commands = [("wheels", 150, 150), ("wheels", -80, -80), ("null", 0, 0), ("wheels", 100, 100)]
    es, contact = planted_es(commands, contact_runs={3})
    assert getattr(es, "contact", None) is None  # schema 1: contact unknown
    assert list(truth.true_motion_names(es)) == ["forward", "backward", "still", "still"]
    with_contact = SimpleNamespace(**{k: getattr(es, k) for k in ("n", "offsets", "pose", "dt")}, contact=contact)
    assert list(truth.true_motion_names(with_contact)) == ["forward", "backward", "still", "blocked"]


def action(centroid: int, cells: tuple, label: str) -> Action:
    return Action(
        controller="wheels", centroid=centroid, p_value=1e-3, D=0.5, n_experiences=4, cells=cells,
        label=label, purity=1.0, outcome_label=label,
    )  # fmt: skip


def test_score_action_by_hand():
    """G = 2 over [-100, 200]: cell 3 is r, l in [50, 200]. Runs 0-3 lie in it: 0 and 1 drive
    forward, 2 arcs left, 3 is pinned (blocked). Distinctive for centroid 0: runs 0, 2, 3, plus
    run 4 (backward, outside the cell) and run 5 (null)."""
    commands = [
        ("wheels", 150, 150),
        ("wheels", 140, 120),
        ("wheels", 190, 60),
        ("wheels", 100, 100),
        ("wheels", -50, -50),
        ("null", 0, 0),
    ]
    es, contact = planted_es(commands, contact_runs={3})
    grid = Grid(2, -100.0, 200.0)
    p = np.ones((6, 2))
    p[[0, 2, 3, 4, 5], 0] = 1e-4
    result = SimpleNamespace(grid=grid, wheels=np.arange(5), distinctive=Distinctive(p, 0.05))
    names = np.array(["forward", "forward", "forward-left", "blocked", "backward", "still"])
    cell = Cell(r=(50.0, 200.0), l=(50.0, 200.0), p_value=1e-3, name="forward")
    forward = action(0, (cell,), "forward")
    s = truth.score_action(forward, result, es, names)
    assert s.experiences == (0, 2, 3)
    assert s.experience_purity == pytest.approx(1 / 3)
    assert s.recall == pytest.approx(1 / 2)  # of runs 0 and 1, it selected 0
    # Truth from the poses themselves gives the same here (run 3 reads still, not blocked).
    s2 = truth.score_action(forward, result, es)
    assert s2.experiences == s.experiences and s2.experience_purity == pytest.approx(1 / 3)
    # Centroid 1 selected nothing: purity has no denominator (NaN), recall is 0 of 2.
    empty = action(1, forward.cells, "forward")
    e = truth.score_action(empty, result, es, names)
    assert e.experiences == () and math.isnan(e.experience_purity) and e.recall == 0.0
    # No run in the cell truly spins left: recall has no denominator.
    spin = action(0, forward.cells, "hard-left")
    assert math.isnan(truth.score_action(spin, result, es, names).recall)
    with pytest.raises(DiscreteActionsError, match="truth must have shape"):
        truth.score_action(forward, result, es, names[:3])


@pytest.mark.parametrize(
    "p, alpha, holm, bh",
    [
        # Holm: 5 x 0.001, 4 x 0.004 pass, 3 x 0.02 = 0.06 stops. BH: 0.03 x 5/4 = 0.0375 passes.
        ([0.02, 0.001, 0.2, 0.004, 0.03], 0.05, [0, 1, 0, 1, 0], [1, 1, 0, 1, 1]),
        ([0.004, 0.008], 0.01, [1, 1], [1, 1]),  # Holm: 0.008 and max(0.008, 0.008)
        ([0.006, 0.009, 0.5], 0.01, [0, 0, 0], [0, 0, 0]),  # uncorrected, two would pass
        ([], 0.01, [], []),
    ],
)
def test_survivors_by_hand(p, alpha, holm, bh):
    s = truth.survivors(np.array(p), alpha)
    assert s.holm.tolist() == [bool(x) for x in holm] and s.bh.tolist() == [bool(x) for x in bh]


def test_survivors_rejects_bad_input():
    with pytest.raises(DiscreteActionsError, match="p_values must be"):
        truth.survivors(np.array([0.5, 1.5]))
    with pytest.raises(DiscreteActionsError, match="alpha must be in"):
        truth.survivors(np.array([0.5]), 0.0)
