"""What the paper could not check: the actions against the simulator's truth, and null data.

The paper's robot had no ground truth: nobody measured what each command really did, and
nobody ran the method on data where the parameters cannot matter. In simulation we can do both
(docs/method.md, "Naming (ground truth the paper did not have)"):

- ``measured_motion`` drives a command in an empty pen and names what the robot actually did,
  independently of the sensors the method clustered and of the naming of the command itself;
- ``truth_table`` sets every discovered action beside those measurements;
- ``effect_errors`` compares a planner's action models (``planning``) with what their commands
  really do;
- ``null_actions`` reruns the parameter analysis with the wheels parameters shuffled among the
  wheels runs, where any action found is a false discovery, for each multiple-comparison
  correction, and ``real_actions`` counts the actions of the real data beside them.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from . import naming
from .actions import CORRECTIONS
from .checks import check_choice, check_float, check_int
from .pipeline import Config, Pipeline, Result
from .robot import DT, Simulator
from .world import PenSpec

if TYPE_CHECKING:
    from .planning import ActionModel

EMPTY_PEN = PenSpec(n_light=0, n_heavy=0)


@dataclass(frozen=True)
class Motion:
    """What a command did in free space: mean translational (mm/s) and rotational (deg/s)
    velocity, from the simulator's true pose, and the name a person would give it."""

    r: float
    l: float
    v: float
    w: float
    name: str


def measured_motion(r: float, l: float, seconds: float = 5.0, seed: int = 0) -> Motion:  # noqa: E741
    """Drive wheels(r, l) from the centre of an empty pen for ``seconds`` (1-10) and measure
    its true motion. The first second (the motors accelerating) is left out; 5 s at the
    fastest command stays clear of the walls. Velocities come from the pose, which the robot
    never sees, not from its odometry.
    """
    seconds = check_float("seconds", seconds, 1.5, 10.0)
    sim = Simulator(seed=seed, pen=EMPTY_PEN)
    poses = []
    for _ in range(int(round(seconds / DT))):
        sim.step(r, l)
        poses.append(sim.pose)
    pose = np.array(poses[int(round(1.0 / DT)) :])
    heading = np.unwrap(pose[:, 2])
    step = np.diff(pose[:, :2], axis=0)
    forward = np.sum(step * np.c_[np.cos(heading[:-1]), np.sin(heading[:-1])], axis=1)
    v = float(forward.mean() / DT * 1000.0)
    w = float(np.degrees(np.diff(heading).mean() / DT))
    return Motion(float(r), float(l), v, w, naming.name_outcome(v, w))


@dataclass(frozen=True)
class TruthRow:
    """One discovered action beside the truth for its cells' centre commands."""

    centroid: int
    label: str  # the action's name, from its cells' commands
    outcome_label: str  # named from the outcome centroid's measured velocities
    cell_names: tuple[str, ...]  # per significant cell: the name of its centre command
    measured: tuple[Motion, ...]  # per significant cell: what its centre command did

    @property
    def measured_agree(self) -> float:
        """Share of cells whose centre command, driven in free space, does the outcome's motion."""
        return float(np.mean([m.name == self.outcome_label for m in self.measured]))


def truth_table(result: Result, seconds: float = 5.0) -> list[TruthRow]:
    """For each action of ``result``: its names, and what each cell's centre command really does."""
    rows = []
    for a in result.actions:
        centres = [((c.r[0] + c.r[1]) / 2, (c.l[0] + c.l[1]) / 2) for c in a.cells]
        rows.append(
            TruthRow(
                centroid=a.centroid,
                label=a.label,
                outcome_label=a.outcome_label,
                cell_names=tuple(c.name for c in a.cells),
                measured=tuple(measured_motion(r, l, seconds) for r, l in centres),
            )
        )
    return rows


def effect_errors(models: Sequence[ActionModel], seconds: float = 5.0) -> np.ndarray:
    """For each action model, its predicted effect minus what its command really does in an
    empty pen (``measured_motion``): rows (forward speed in mm/s, turning rate in deg/s).

    A model's effect comes from the robot's odometry in the pen, the truth from the simulator's
    pose in free space. A planner predicts every step with the effect, so these errors are how
    far off its predictions start, before any object gets in the way.
    """
    out = np.zeros((len(models), 2))
    for i, m in enumerate(models):
        truth = measured_motion(*m.command, seconds=seconds)
        out[i] = m.effect[0] - truth.v, m.effect[1] - truth.w
    return out


def experience_agreement(result: Result, es_params: np.ndarray) -> tuple[int, int]:
    """Over the wheels experiences that are distinctive for a tested centroid: how many carry
    the name of their own command on their most significant outcome, and how many there are."""
    best = result.distinctive.best(sorted(result.tests))[result.wheels]
    labels = result.outcome_labels
    params = es_params[result.wheels]
    hits = total = 0
    for b, (r, l) in zip(best, params):
        if b < 0:
            continue
        total += 1
        hits += labels[b] == naming.name_command(r, l)
    return hits, total


def shuffled_pipelines(pipe: Pipeline, shuffles: int = 20, seed: int = 1000) -> list[Pipeline]:
    """``shuffles`` copies of ``pipe`` whose wheels parameters are permuted among the wheels
    runs (seeds seed, seed + 1, ...). They share every cache of ``pipe`` but the grid tests."""
    shuffles = check_int("shuffles", shuffles, 1, 10_000)
    seed = check_int("seed", seed, 0)
    return [pipe.shuffled(seed=seed + s) for s in range(shuffles)]


def null_actions(
    pipes: Sequence[Pipeline],
    cfg: Config | None = None,
    corrections: tuple[str, ...] = CORRECTIONS,
    progress: Callable[[int, int], None] | None = None,
) -> dict[str, np.ndarray]:
    """Per correction: the number of actions found on each null data set of ``pipes`` (see
    ``shuffled_pipelines``). Any action found there is a false discovery.

    The clustering and the outcome tests never look at the parameters, so they are reused;
    only the grid tests are recomputed, once per shuffle for all corrections and alphas.
    ``progress(i, n)`` is called before each shuffle.
    """
    cfg = cfg or Config()
    for c in corrections:
        check_choice("corrections", c, CORRECTIONS)
    found = {c: np.zeros(len(pipes), dtype=int) for c in corrections}
    for s, null in enumerate(pipes):
        if progress is not None:
            progress(s, len(pipes))
        for c in corrections:
            found[c][s] = len(null.run(cfg.replace(correction=c)).actions)
    return found


def real_actions(
    pipe: Pipeline, cfg: Config | None = None, corrections: tuple[str, ...] = CORRECTIONS
) -> dict[str, int]:
    """Per correction: the number of actions ``pipe``'s own (real) data give at ``cfg``, to set
    beside ``null_actions``."""
    cfg = cfg or Config()
    for c in corrections:
        check_choice("corrections", c, CORRECTIONS)
    return {c: len(pipe.run(cfg.replace(correction=c)).actions) for c in corrections}
