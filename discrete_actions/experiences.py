"""The experience set E: controller runs with random parameters, recorded (paper 2.1, 3.1).

``collect`` lets the robot pick a controller and its parameters at random and run it for a
random 10-20 s, recording every 10 ms. The robot continues from wherever the previous run left
it (docs/method.md, "Experiences"), so consecutive experiences are not independent: a run that starts
pinned against a wall may read "still" whatever its command.

The file format is one ``.npz`` readable with ``numpy.load(path, allow_pickle=False)``; see
``data/README.md`` for every key. ``save`` writes atomically, ``load`` checks everything.
"""

from __future__ import annotations

import json
import math
import os
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import __version__
from .checks import DiscreteActionsError, check_choice, check_float, check_int
from .controllers import CONTROLLERS, Controller, Null, OpenSpace, Wheels
from .files import atomic_write, package_dir
from .naming import STILL_SPEED
from .robot import CHANNEL_UNITS, CHANNELS, DT, RobotSpec, Simulator
from .world import PenSpec

SCHEMA = "discrete-actions/experiences/1"
KEYS = (
    "schema", "channels", "dt", "controller", "params", "offsets",
    "samples", "sonar", "pose", "seed", "meta",
)  # fmt: skip
PARAM_RANGE = (-100.0, 200.0)  # mm/s, paper 3.1
DURATION_RANGE = (10.0, 20.0)  # s, paper 2.1


@dataclass(frozen=True, eq=False)  # identity equality: field-wise == on arrays has no truth value
class Experience:
    """One experience of a set (paper 2.1): its controller run and what was recorded.

    ``samples``, ``sonar`` and ``pose`` are views into the set's arrays, one row per 10 ms
    tick; ``params`` is (r, l) in mm/s for a wheels run and NaN for the others. ``contact`` is
    the per-tick contact flag, None where the file does not record it.
    """

    index: int
    controller: str
    params: np.ndarray  # (2,) float
    samples: np.ndarray  # (T, 5) float
    sonar: np.ndarray  # (T, 7) float, metres
    pose: np.ndarray  # (T, 3) float: x, y (m), theta (rad)
    contact: np.ndarray | None = None  # (T,) bool


@dataclass(frozen=True)
class ExperienceSet:
    """A recorded experience set: n experiences concatenated, with their controllers.

    Experience i is ``samples[offsets[i]:offsets[i + 1]]`` (likewise ``sonar`` and ``pose``).
    ``params`` holds (r, l) in mm/s for wheels runs and NaN for the others.
    """

    controller: np.ndarray  # (n,) str
    params: np.ndarray  # (n, 2) float
    offsets: np.ndarray  # (n + 1,) int
    samples: np.ndarray  # (total, 5) float
    sonar: np.ndarray  # (total, 7) float, metres
    pose: np.ndarray  # (total, 3) float: x, y (m), theta (rad)
    seed: int = 0
    dt: float = DT
    channels: tuple[str, ...] = CHANNELS
    meta: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        _validate(self, "ExperienceSet")

    @property
    def n(self) -> int:
        """Number of experiences."""
        return len(self.controller)

    @property
    def lengths(self) -> np.ndarray:
        """Samples per experience."""
        return np.diff(self.offsets)

    @property
    def durations(self) -> np.ndarray:
        """Seconds per experience."""
        return self.lengths * self.dt

    def indices(self, controller: str) -> np.ndarray:
        """Indices of the experiences run with ``controller``."""
        check_choice("controller", controller, CONTROLLERS)
        return np.flatnonzero(self.controller == controller)

    @property
    def owner(self) -> np.ndarray:
        """(total,) int64: the index of the experience each sample belongs to."""
        return np.repeat(np.arange(self.n, dtype=np.int64), self.lengths)

    def experience(self, i: int) -> Experience:
        """Experience ``i``, its arrays as views into the set's."""
        i = check_int("i", i, 0, self.n - 1)
        a, b = self.offsets[i], self.offsets[i + 1]
        return Experience(
            index=i,
            controller=str(self.controller[i]),
            params=self.params[i],
            samples=self.samples[a:b],
            sonar=self.sonar[a:b],
            pose=self.pose[a:b],
        )

    def counts(self) -> dict[str, int]:
        """Experiences per controller."""
        return {c: int(np.sum(self.controller == c)) for c in CONTROLLERS}


def run_experience(
    sim: Simulator, controller: Controller, duration: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Run ``controller`` on ``sim`` for ``duration`` seconds (10-20, paper 2.1).

    Returns (samples, sonar, pose) with one row per 10 ms tick.
    """
    duration = check_float("duration", duration, *DURATION_RANGE)
    if not isinstance(controller, (Wheels, Null, OpenSpace)):
        raise DiscreteActionsError(f"controller must be Wheels, Null or OpenSpace, got {type(controller).__name__}")
    return _run(sim, controller, duration)


def _run(sim: Simulator, controller: Controller, duration: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    n = int(round(duration / DT))
    samples = np.empty((n, len(CHANNELS)))
    sonar = np.empty((n, len(sim.robot.sonar_headings_deg)))
    pose = np.empty((n, 3))
    fixed = controller.command(sim.sonar) if isinstance(controller, (Wheels, Null)) else None
    for t in range(n):
        r, l = fixed if fixed is not None else controller.command(sim.sonar)  # noqa: E741
        sim.step(r, l)
        samples[t], sonar[t], pose[t] = sim.readings()
    return samples, sonar, pose


def collect(
    seed: int = 0,
    n_wheels: int = 96,
    n_null: int = 12,
    n_open_space: int = 12,
    param_range: tuple[float, float] = PARAM_RANGE,
    duration_range: tuple[float, float] = DURATION_RANGE,
    pen: PenSpec | None = None,
    robot: RobotSpec | None = None,
) -> ExperienceSet:
    """Record an experience set (paper 3.1: 96 wheels, 12 null, 12 open-space runs).

    Controllers come in a random order; wheels parameters r and l are drawn independently and
    uniformly from ``param_range``; each run lasts a uniform random time in ``duration_range``.
    The same ``seed`` gives the same set, bit for bit, on one machine.
    """
    seed = check_int("seed", seed, 0)
    counts = {
        "wheels": check_int("n_wheels", n_wheels, 0, 100_000),
        "null": check_int("n_null", n_null, 0, 100_000),
        "open_space": check_int("n_open_space", n_open_space, 0, 100_000),
    }
    if sum(counts.values()) == 0:
        raise DiscreteActionsError("the experience set is empty: n_wheels + n_null + n_open_space must be at least 1")
    lo, hi = (check_float("param_range", v, -400.0, 400.0) for v in param_range)
    if lo > hi:
        raise DiscreteActionsError(f"param_range must be (low, high) with low <= high, got {param_range!r}")
    dlo, dhi = (check_float("duration_range", v, *DURATION_RANGE) for v in duration_range)
    if dlo > dhi:
        raise DiscreteActionsError(f"duration_range must be (low, high) with low <= high, got {duration_range!r}")
    pen = pen or PenSpec()
    robot = robot or RobotSpec()

    sim_ss, plan_ss = np.random.SeedSequence(seed).spawn(2)
    rng = np.random.default_rng(plan_ss)
    names = np.array([c for c in CONTROLLERS for _ in range(counts[c])])
    names = names[rng.permutation(len(names))]
    sim = Simulator(int(sim_ss.generate_state(1)[0]), pen, robot)

    params = np.full((len(names), 2), np.nan)
    chunks: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []
    interventions: list[int] = []
    for i, name in enumerate(names):
        duration = float(rng.uniform(dlo, dhi))
        if name == "wheels":
            params[i] = rng.uniform(lo, hi, size=2)
            ctrl: Controller = Wheels(*params[i])
        else:
            ctrl = Null() if name == "null" else OpenSpace()
        chunks.append(_run(sim, ctrl, duration))
        if _wedged(ctrl, chunks[-1][2]):
            # Paper 3.1: "Intervention was required once ... when the robot became stuck."
            # Like the operator, lift it to a free spot before the next run.
            sim.place(*sim.free_pose(rng))
            interventions.append(i)

    lengths = [len(c[0]) for c in chunks]
    meta = {
        "units": dict(zip(CHANNELS, CHANNEL_UNITS)) | {"sonar": "m", "pose": "m, m, rad", "params": "mm/s"},
        "params_columns": ["r", "l"],
        "param_range": [lo, hi],
        "duration_range": [dlo, dhi],
        "sonar_headings_deg": list(robot.sonar_headings_deg),
        "convention": "r > l turns left (counter-clockwise, positive rotational velocity)",
        "package_version": __version__,
        "pymunk_version": _pymunk_version(),
        "pen": {"size": pen.size, "n_light": pen.n_light, "n_heavy": pen.n_heavy},
        "interventions": interventions,
    }
    return ExperienceSet(
        controller=names.astype("<U10"),
        params=params,
        offsets=np.concatenate([[0], np.cumsum(lengths)]).astype(np.int64),
        samples=np.concatenate([c[0] for c in chunks]),
        sonar=np.concatenate([c[1] for c in chunks]),
        pose=np.concatenate([c[2] for c in chunks]),
        seed=seed,
        meta=meta,
    )


WEDGED_DISTANCE = 0.02  # m
WEDGED_TURN = math.radians(2.0)


def _wedged(ctrl: Controller, pose: np.ndarray) -> bool:
    """A run that asked the robot to move and left it where it was: it is wedged.

    A command a person would call still (naming.STILL_SPEED) never asked it to move.
    """
    if isinstance(ctrl, Null) or (isinstance(ctrl, Wheels) and max(abs(ctrl.r), abs(ctrl.l)) <= STILL_SPEED):
        return False
    moved = float(np.hypot(*(pose[:, :2] - pose[0, :2]).T).max())
    turned = float(np.abs(np.unwrap(pose[:, 2]) - pose[0, 2]).max())
    return moved < WEDGED_DISTANCE and turned < WEDGED_TURN


def _pymunk_version() -> str:
    import pymunk

    return pymunk.version


# -- file format -----------------------------------------------------------------------------
def check_out_path(path: str | os.PathLike, name: str = "out") -> Path:
    """``path`` as a Path if an experience set can be written there (.npz, existing directory)."""
    path = Path(path)
    if path.suffix != ".npz":
        raise DiscreteActionsError(f"{name} must end in .npz, got {str(path)!r}")
    if not path.parent.is_dir():
        raise DiscreteActionsError(f"{name}: directory {str(path.parent)!r} does not exist")
    return path


def save(es: ExperienceSet, path: str | os.PathLike) -> Path:
    """Write ``es`` to ``path`` (.npz) atomically: a temporary file, then a rename.

    An interrupted or failed write leaves ``path`` as it was (absent or the old file).
    """
    path = check_out_path(path)
    arrays = {
        "schema": np.array(SCHEMA),
        "channels": np.array(es.channels),
        "dt": np.array(es.dt),
        "controller": np.asarray(es.controller, dtype="<U10"),
        "params": es.params.astype(np.float64),
        "offsets": es.offsets.astype(np.int64),
        "samples": es.samples.astype(np.float64),
        "sonar": es.sonar.astype(np.float32),
        "pose": es.pose.astype(np.float32),
        "seed": np.array(es.seed, dtype=np.int64),
        "meta": np.array(json.dumps(es.meta, sort_keys=True)),
    }
    with atomic_write(path) as f:
        np.savez_compressed(f, **arrays)
    return path


def load(path: str | os.PathLike) -> ExperienceSet:
    """Read an experience set written by ``save``; every problem is one clear error line."""
    path = Path(path)
    where = f"data file {str(path)!r}"
    if not path.exists():
        raise DiscreteActionsError(f"{where} does not exist")
    if not path.is_file():
        raise DiscreteActionsError(f"{where} is not a file")
    try:
        z = np.load(path, allow_pickle=False)
        if not isinstance(z, np.lib.npyio.NpzFile):
            raise DiscreteActionsError(f"{where} is not an .npz archive (a single .npy array?)")
        with z:
            if "schema" in z.files and str(z["schema"]) != SCHEMA:
                raise DiscreteActionsError(f"{where} has schema {str(z['schema'])!r}, expected {SCHEMA!r}")
            missing = [k for k in KEYS if k not in z.files]
            if missing:
                raise DiscreteActionsError(f"{where} lacks the keys {', '.join(missing)}")
            d = {k: z[k] for k in KEYS}
    except DiscreteActionsError:
        raise
    except (zipfile.BadZipFile, EOFError, OSError, ValueError, KeyError) as e:
        raise DiscreteActionsError(f"{where} is not a readable .npz archive (truncated or corrupt: {e})") from None
    try:
        meta = json.loads(str(d["meta"]))
    except json.JSONDecodeError:
        raise DiscreteActionsError(f"{where} has a meta entry that is not JSON") from None
    try:
        return ExperienceSet(
            controller=d["controller"].astype(str),
            params=d["params"].astype(np.float64),
            offsets=d["offsets"].astype(np.int64),
            samples=d["samples"].astype(np.float64),
            sonar=d["sonar"].astype(np.float64),
            pose=d["pose"].astype(np.float64),
            seed=int(d["seed"]),
            dt=float(d["dt"]),
            channels=tuple(str(c) for c in d["channels"]),
            meta=meta,
        )
    except DiscreteActionsError as e:
        raise DiscreteActionsError(f"{where} is inconsistent: {e}") from None


def _validate(es: ExperienceSet, where: str) -> None:
    n = es.controller.shape[0] if es.controller.ndim == 1 else -1
    if n < 1:
        raise DiscreteActionsError(f"{where}: controller must be a non-empty 1-d array of names")
    unknown = sorted(set(es.controller.tolist()) - set(CONTROLLERS))
    if unknown:
        raise DiscreteActionsError(f"{where}: unknown controller {unknown[0]!r} (valid: {', '.join(CONTROLLERS)})")
    if es.params.shape != (n, 2):
        raise DiscreteActionsError(f"{where}: params must have shape ({n}, 2), got {es.params.shape}")
    off = es.offsets
    if off.shape != (n + 1,) or off[0] != 0 or np.any(np.diff(off) < 1):
        raise DiscreteActionsError(f"{where}: offsets must be {n + 1} increasing integers from 0")
    total = int(off[-1])
    for name, arr, width in (
        ("samples", es.samples, len(CHANNELS)),
        ("sonar", es.sonar, None),
        ("pose", es.pose, 3),
    ):
        if arr.ndim != 2 or arr.shape[0] != total or (width is not None and arr.shape[1] != width):
            raise DiscreteActionsError(f"{where}: {name} must have {total} rows, got shape {arr.shape}")
    if tuple(es.channels) != CHANNELS:
        raise DiscreteActionsError(f"{where}: channels must be {CHANNELS}, got {tuple(es.channels)}")
    if not math.isclose(es.dt, DT):
        raise DiscreteActionsError(f"{where}: dt must be {DT}, got {es.dt}")
    wheels = es.controller == "wheels"
    if np.any(~np.isfinite(es.params[wheels])):
        raise DiscreteActionsError(f"{where}: wheels experiences need finite params")
    if not np.all(np.isfinite(es.samples)):
        raise DiscreteActionsError(f"{where}: samples contain NaN or infinity")


SHIPPED_ENV = "DISCRETE_ACTIONS_DATA"


def shipped_path() -> Path:
    """Where the shipped experience set is: ``$DISCRETE_ACTIONS_DATA`` if set, else the
    package's ``data/experiences.npz`` (in the checkout, or inside the installed wheel)."""
    if os.environ.get(SHIPPED_ENV):
        return Path(os.environ[SHIPPED_ENV])
    return package_dir("data") / "experiences.npz"


def load_shipped() -> ExperienceSet:
    """The shipped experience set (seed 0, the one every notebook and ``reproduce`` use)."""
    return load(shipped_path())
