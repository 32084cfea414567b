"""The PDDL route: the files parse, pyperplan's grounding is ours, a tiny task has its known plan."""

import math
import subprocess
import sys

import pytest

from discrete_actions import symbols
from discrete_actions.checks import DiscreteActionsError
from discrete_actions.planning import ActionModel, handcoded_models
from discrete_actions.preconditions import Precondition

CELL = 1.2  # 4 x 4 cells x 8 headings: 128 poses, small enough for pyperplan's own grounder


def tiny(preconditions=None, goal=(3.13, 0.73), models=None):
    models = models or handcoded_models()
    lattice = symbols.lattice_for(models, cell=CELL)
    start = (*lattice.centre(0, 0), 0.0)
    return symbols.make_problem(models, lattice, start, goal, preconditions=preconditions, sonar_map=_Open())


class _Open:
    """A map whose sonar reads 4 m everywhere except facing east from the first column."""

    def sonar(self, pose):
        x, _, th = pose
        return (4.0,) * 3 + ((0.2 if x < 1 and abs(math.remainder(th, 2 * math.pi)) < 0.1 else 4.0),) + (4.0,) * 3


def test_the_lattice_follows_the_actions():
    lat = symbols.lattice_for(handcoded_models())
    assert lat.cell == symbols.MIN_CELL and lat.states <= symbols.MAX_STATES
    assert math.isclose(lat.tau, 0.4 / 0.150)
    assert lat.snap(lat.pose((3, 4, 5))) == (3, 4, 5)
    moves = symbols.lattice_moves(handcoded_models(), lat)
    assert moves[0][0] == (1, 0, 0) and moves[0][2] == (0, 1, 0)  # forward, east then north
    assert moves[2][0] == (0, 0, 2)  # turn left: a quarter turn in tau


def test_a_tiny_task_is_solved_to_its_known_plan(tmp_path):
    problem = tiny()
    lat = problem.lattice
    assert lat.n == 4 and problem.start == (0, 0, 0)
    sol = symbols.solve(problem)
    assert sol.steps == ((0, (0, 0, 0), (1, 0, 0)), (0, (1, 0, 0), (2, 0, 0)))


def test_the_files_parse_and_pyperplan_grounds_them_as_we_do(tmp_path):
    from pddl import parse_domain, parse_problem
    from pyperplan.grounding import ground
    from pyperplan.pddl.parser import Parser

    ok = Precondition("forward", (3, -2, -2), (0.5, 0.0, 0.0), (1, -1, -1), (2, -1, -1), (1, 1, 0))
    pres = [ok] + [Precondition.always(m.name) for m in handcoded_models()[1:]]
    problem = tiny(pres)
    dom, prob = tmp_path / "domain.pddl", tmp_path / "problem.pddl"
    dom.write_text(symbols.domain_text(problem))
    prob.write_text(symbols.problem_text(problem))
    d = parse_domain(dom)
    assert {a.name for a in d.actions} == {"forward", "back", "turn-left", "turn-right", "arrive"}
    assert len(parse_problem(prob).objects) == problem.lattice.states
    parser = Parser(str(dom), str(prob))
    theirs = ground(parser.parse_problem(parser.parse_domain()), remove_irrelevant_operators=False)
    ours = symbols.ground(problem)

    def ops(task):
        return {(o.name, o.preconditions, o.add_effects, o.del_effects) for o in task.operators}

    assert ops(theirs) == ops(ours)
    assert theirs.initial_state == ours.initial_state and theirs.goals == ours.goals
    # forward is blocked facing east from the first column: the plan goes round.
    assert "(clear-forward ?from)" in dom.read_text()
    steps = symbols.solve(problem).steps
    assert steps[0][0] != 0 and len(steps) > 2


def test_bad_input_is_a_clear_message():
    with pytest.raises(DiscreteActionsError, match="--cell 0.1 m is too fine.*at least 0.31"):
        symbols.lattice_for(handcoded_models(), cell=0.1, name="--cell")
    still = [ActionModel("still", (10.0, -10.0), (2.0, 3.0), (0.0, 0.0))]
    with pytest.raises(DiscreteActionsError, match="no moving action"):
        symbols.lattice_for(still)
    # Only forward: the goal off its row is unreachable; the solution says so, no crash.
    sol = symbols.solve(tiny(goal=(3.13, 3.13), models=handcoded_models()[:1]))
    assert sol.steps is None and sol.operators > 0


@pytest.mark.parametrize(
    "args, needle",
    [
        (["practice", "--runs", "0", "--out", "p.npz"], "--runs must be in [1, 100000], got 0"),
        (["practice", "--runs", "3", "--duration", "0.5", "--out", "p.npz"], "--duration"),
        (["practice", "--runs", "3", "--layouts", "1", "--out", "p.npz"], "--layouts"),
        (["practice", "--runs", "3", "--out", "p.csv"], "--out"),
        (["pddl", "--preconditions", "missing.npz", "--out", "d"], "does not exist"),
        (["pddl", "--preconditions", "data/experiences.npz", "--out", "d"], "without practice runs"),
        (["pddl", "--preconditions", "x.npz", "--cell", "-1", "--out", "d"], "--cell"),
    ],
)
def test_the_commands_refuse_bad_input_in_one_line(args, needle, tmp_path):
    import os

    args = [a if a not in ("p.npz", "p.csv", "d") else str(tmp_path / a) for a in args]
    res = subprocess.run([sys.executable, "-m", "discrete_actions", *args], capture_output=True, text=True,
                         timeout=120, cwd=os.path.dirname(os.path.dirname(__file__)))  # fmt: skip
    assert res.returncode == 2, res.stderr
    assert needle in res.stderr and len(res.stderr.strip().splitlines()) == 1, res.stderr


def test_the_notebook_graders():
    from discrete_actions import exercises

    lat = symbols.lattice_for(handcoded_models())
    assert exercises.lattice_states(lat, 968) and not exercises.lattice_states(lat, 121)
    assert not exercises.lattice_states(lat, ...).answered
    pre = Precondition("forward", (3, -2, -2), (0.5, 0.0, 0.0), (1, -1, -1), (2, -1, -1), (1, 1, 0))
    assert exercises.root_threshold(pre, 0.5) and not exercises.root_threshold(pre, 0.8)
    with pytest.raises(DiscreteActionsError, match="no split"):
        exercises.root_threshold(Precondition.always("x"), 0.5)
