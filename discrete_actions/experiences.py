"""The experience set E: controller runs with random parameters, recorded (paper 2.1, 3.1).

``collect`` lets the robot pick a controller and its parameters at random and run it for a
random 10-20 s, recording every 10 ms. The robot continues from wherever the previous run left
it (docs/method.md, "Experiences"), so consecutive experiences are not independent: a run that starts
pinned against a wall may read "still" whatever its command.

Besides what the robot senses, each tick records the world's truth the robot never sees: its
true pose and whether its body touches a wall or an object (``contact``), and the command it
was given; each run records where it started and in which pen layout. Later steps score the
learned actions against that truth (docs/method.md, "Naming") and practise them in other pens.

The file format is one ``.npz`` readable with ``numpy.load(path, allow_pickle=False)``; see
``data/README.md`` for every key. ``save`` writes atomically, ``load`` checks everything and
reads schema-1 files too (they lack the truth fields, which load as None: unknown).
"""

from __future__ import annotations

import json
import math
import os
import zipfile
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import __version__
from .checks import DiscreteActionsError, check_choice, check_float, check_int
from .controllers import CONTROLLERS, Controller, Null, OpenSpace, Wheels
from .files import atomic_write, package_dir
from .naming import STILL_SPEED
from .robot import CHANNEL_UNITS, CHANNELS, DT, MAX_WHEEL_SPEED, RobotSpec, Simulator
from .world import PenSpec

SCHEMA = "discrete-actions/experiences/2"
SCHEMA_V1 = "discrete-actions/experiences/1"
SCHEMAS = (SCHEMA_V1, SCHEMA)  # the versions ``load`` reads
KEYS_V1 = (
    "schema", "channels", "dt", "controller", "params", "offsets",
    "samples", "sonar", "pose", "seed", "meta",
)  # fmt: skip
# Schema 2 adds the world's truth per tick and each run's context; they come together.
TRUTH_KEYS = ("contact", "command", "start_pose", "start_sonar", "pen_seed")
KEYS = KEYS_V1 + TRUTH_KEYS
PARAM_RANGE = (-100.0, 200.0)  # mm/s, paper 3.1
DURATION_RANGE = (10.0, 20.0)  # s, paper 2.1
MAX_RECORD_DURATION = 3600.0  # s: ``record`` serves short practice runs and long tests alike


@dataclass(frozen=True, eq=False)  # identity equality: field-wise == on arrays has no truth value
class Experience:
    """One experience of a set (paper 2.1): its controller run and what was recorded.

    ``samples``, ``sonar`` and ``pose`` are views into the set's arrays, one row per 10 ms
    tick; ``params`` is (r, l) in mm/s for a wheels run and NaN for the others. The truth
    fields (``contact`` to ``pen_seed``, see ``ExperienceSet``) are None where the set does not
    record them (schema-1 files).
    """

    index: int
    controller: str
    params: np.ndarray  # (2,) float
    samples: np.ndarray  # (T, 5) float
    sonar: np.ndarray  # (T, 7) float, metres
    pose: np.ndarray  # (T, 3) float: x, y (m), theta (rad)
    contact: np.ndarray | None = None  # (T,) bool
    command: np.ndarray | None = None  # (T, 2) float: commanded r, l (mm/s)
    start_pose: np.ndarray | None = None  # (3,) float: the true pose before the first tick
    start_sonar: np.ndarray | None = None  # (7,) float: the sonar the controller saw first
    pen_seed: int | None = None  # the simulator seed whose pen layout the run was in


@dataclass(frozen=True, eq=False)
class Recording:
    """One controller run as ``record`` made it: every row the data file keeps of a run.

    Per 10 ms tick (one row each, after the tick): ``samples`` (the five channels), ``sonar``
    (m), true ``pose`` (x, y in m, theta in rad), ``contact`` (the body touched a wall or an
    object) and ``command`` (the (r, l) in mm/s given for the tick). Per run: ``start_pose`` and
    ``start_sonar`` before the first tick, and ``pen_seed``, the simulator's seed (its layout).
    """

    samples: np.ndarray  # (T, 5) float
    sonar: np.ndarray  # (T, 7) float
    pose: np.ndarray  # (T, 3) float
    contact: np.ndarray  # (T,) bool
    command: np.ndarray  # (T, 2) float
    start_pose: np.ndarray  # (3,) float
    start_sonar: np.ndarray  # (7,) float
    pen_seed: int


@dataclass(frozen=True)
class ExperienceSet:
    """A recorded experience set: n experiences concatenated, with their controllers.

    Experience i is ``samples[offsets[i]:offsets[i + 1]]`` (likewise ``sonar``, ``pose``,
    ``contact`` and ``command``). ``params`` holds (r, l) in mm/s for wheels runs and NaN for the
    others. The truth fields (schema 2; None where unknown, as in schema-1 files and planted
    sets) are the world's, never the robot's: per sample ``contact`` (the body touches a wall, a
    box or a disc) and ``command`` (the commanded r, l in mm/s, which vary under open_space);
    per experience ``start_pose`` (true x, y, theta before its first tick), ``start_sonar`` (the
    ranges its controller saw first) and ``pen_seed`` (the simulator seed, which fixes the pen's
    layout: equal seeds, the same pen).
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
    contact: np.ndarray | None = None  # (total,) bool
    command: np.ndarray | None = None  # (total, 2) float, mm/s
    start_pose: np.ndarray | None = None  # (n, 3) float
    start_sonar: np.ndarray | None = None  # (n, 7) float, metres
    pen_seed: np.ndarray | None = None  # (n,) int64

    def __post_init__(self) -> None:
        _validate(self, "ExperienceSet")

    @classmethod
    def from_recordings(
        cls,
        recordings: Sequence[Recording],
        controller: Sequence[str] | np.ndarray,
        params: np.ndarray,
        seed: int = 0,
        meta: dict | None = None,
    ) -> ExperienceSet:
        """The set of ``recordings`` (one per experience, in order) with their controller names
        and (n, 2) parameters: everything schema 2 records."""
        if len(recordings) != len(controller):
            raise DiscreteActionsError(
                f"recordings and controller must have the same length, got {len(recordings)} and {len(controller)}"
            )
        if not recordings:
            raise DiscreteActionsError("recordings must hold at least one run")
        lengths = [len(rec.samples) for rec in recordings]

        def stack(name: str) -> np.ndarray:
            return np.concatenate([getattr(rec, name) for rec in recordings])

        return cls(
            controller=np.asarray(controller, dtype="<U10"),
            params=np.asarray(params, dtype=np.float64),
            offsets=np.concatenate([[0], np.cumsum(lengths)]).astype(np.int64),
            samples=stack("samples"),
            sonar=stack("sonar"),
            pose=stack("pose"),
            seed=seed,
            meta=dict(meta or {}),
            contact=stack("contact"),
            command=stack("command"),
            start_pose=np.array([rec.start_pose for rec in recordings]),
            start_sonar=np.array([rec.start_sonar for rec in recordings]),
            pen_seed=np.array([rec.pen_seed for rec in recordings], dtype=np.int64),
        )

    @property
    def schema(self) -> str | None:
        """The file schema this set is saved as: schema 2 with all truth fields, schema 1
        with none of them, None if only some are known (``save`` refuses it)."""
        known = [getattr(self, k) is not None for k in TRUTH_KEYS]
        return SCHEMA if all(known) else SCHEMA_V1 if not any(known) else None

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
    def intervention(self) -> np.ndarray:
        """(n,) bool: the operator lifted the robot to a free spot after this experience
        (``meta["interventions"]``; paper 3.1), so the next one does not continue from it."""
        flags = np.zeros(self.n, dtype=bool)
        flags[np.asarray(self.meta.get("interventions", []), dtype=np.int64)] = True
        return flags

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
            contact=None if self.contact is None else self.contact[a:b],
            command=None if self.command is None else self.command[a:b],
            start_pose=None if self.start_pose is None else self.start_pose[i],
            start_sonar=None if self.start_sonar is None else self.start_sonar[i],
            pen_seed=None if self.pen_seed is None else int(self.pen_seed[i]),
        )

    def counts(self) -> dict[str, int]:
        """Experiences per controller."""
        return {c: int(np.sum(self.controller == c)) for c in CONTROLLERS}


def run_experience(
    sim: Simulator, controller: Controller, duration: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Run ``controller`` on ``sim`` for ``duration`` seconds (10-20, paper 2.1).

    Returns (samples, sonar, pose) with one row per 10 ms tick; ``record`` returns the whole
    ``Recording`` (contact, commands, start).
    """
    duration = check_float("duration", duration, *DURATION_RANGE)
    rec = record(sim, controller, duration)
    return rec.samples, rec.sonar, rec.pose


def record(sim: Simulator, controller: Controller, duration: float) -> Recording:
    """Run ``controller`` on ``sim`` for ``duration`` seconds (0.01-3600) and record every tick.

    An experience of the paper (2.1) lasts 10-20 s (``run_experience`` holds it to that); a
    practice run of a learned action may be shorter. The robot starts where ``sim`` stands.
    """
    duration = check_float("duration", duration, DT, MAX_RECORD_DURATION)
    if not isinstance(controller, (Wheels, Null, OpenSpace)):
        raise DiscreteActionsError(f"controller must be Wheels, Null or OpenSpace, got {type(controller).__name__}")
    n = int(round(duration / DT))
    samples = np.empty((n, len(CHANNELS)))
    sonar = np.empty((n, len(sim.robot.sonar_headings_deg)))
    pose = np.empty((n, 3))
    contact = np.empty(n, dtype=bool)
    command = np.empty((n, 2))
    _, start_sonar, start_pose = sim.readings()
    # A fixed command is computed once: wheels and null never look at the sonar.
    fixed = controller.command(sim.sonar) if isinstance(controller, (Wheels, Null)) else None
    if fixed is not None:
        command[:] = fixed
    for t in range(n):
        if fixed is None:
            r, l = command[t] = controller.command(sim.sonar)  # noqa: E741
        else:
            r, l = fixed  # noqa: E741
        sim.step(r, l)
        samples[t], sonar[t], pose[t] = sim.readings()
        contact[t] = sim.contact
    return Recording(
        samples=samples,
        sonar=sonar,
        pose=pose,
        contact=contact,
        command=command,
        start_pose=np.array(start_pose),
        start_sonar=np.array(start_sonar),
        pen_seed=sim.seed,
    )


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
    recordings: list[Recording] = []
    interventions: list[int] = []
    for i, name in enumerate(names):
        duration = float(rng.uniform(dlo, dhi))
        if name == "wheels":
            params[i] = rng.uniform(lo, hi, size=2)
            ctrl: Controller = Wheels(*params[i])
        else:
            ctrl = Null() if name == "null" else OpenSpace()
        recordings.append(record(sim, ctrl, duration))
        if _wedged(ctrl, recordings[-1].pose):
            # Paper 3.1: "Intervention was required once ... when the robot became stuck."
            # Like the operator, lift it to a free spot before the next run.
            sim.place(*sim.free_pose(rng))
            interventions.append(i)

    meta = {
        "units": dict(zip(CHANNELS, CHANNEL_UNITS))
        | {"sonar": "m", "pose": "m, m, rad", "params": "mm/s", "command": "mm/s"}
        | {"start_pose": "m, m, rad", "start_sonar": "m"},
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
    return ExperienceSet.from_recordings(recordings, names, params, seed=seed, meta=meta)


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

    A set with every truth field (``collect``'s) is written as schema 2; one with none of them
    (a schema-1 file read back, a planted set) as schema 1, which says they are unknown; one with
    some of them is refused, since schema 2 records them together. Dtypes keep the file small
    where precision allows (data/README.md). An interrupted or failed write leaves ``path`` as
    it was (absent or the old file).
    """
    path = check_out_path(path)
    schema = es.schema
    if schema is None:
        have = [k for k in TRUTH_KEYS if getattr(es, k) is not None]
        lack = [k for k in TRUTH_KEYS if getattr(es, k) is None]
        raise DiscreteActionsError(
            f"cannot save an experience set with {', '.join(have)} but without {', '.join(lack)}: "
            f"schema {SCHEMA!r} records all of {', '.join(TRUTH_KEYS)} (give them all, or none for {SCHEMA_V1!r})"
        )
    arrays = {
        "schema": np.array(schema),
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
    if schema == SCHEMA:
        assert es.contact is not None and es.command is not None and es.pen_seed is not None  # schema 2: all known
        assert es.start_pose is not None and es.start_sonar is not None
        arrays |= {
            "contact": es.contact.astype(bool),
            # float32: 1e-5 mm/s resolution at 400 mm/s, far below the motors' wander
            "command": es.command.astype(np.float32),
            "start_pose": es.start_pose.astype(np.float32),  # as pose
            "start_sonar": es.start_sonar.astype(np.float32),  # as sonar
            "pen_seed": es.pen_seed.astype(np.int64),
        }
    with atomic_write(path) as f:
        np.savez_compressed(f, **arrays)  # type: ignore[arg-type]  # numpy's stub: a key might be allow_pickle (bool)
    return path


def load(path: str | os.PathLike) -> ExperienceSet:
    """Read an experience set written by ``save``; every problem is one clear error line.

    Schema 2 and schema 1 files are read; a schema-1 set has its truth fields (``contact``,
    ``command``, ``start_pose``, ``start_sonar``, ``pen_seed``) None: unknown, not absent.
    """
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
            schema = str(z["schema"]) if "schema" in z.files else SCHEMA
            if schema not in SCHEMAS:
                raise DiscreteActionsError(
                    f"{where} has schema {schema!r}; this version of discrete-actions reads "
                    f"{' and '.join(repr(v) for v in SCHEMAS)} (a newer version may read it)"
                )
            keys = KEYS if schema == SCHEMA else KEYS_V1
            missing = [k for k in keys if k not in z.files]
            if missing:
                raise DiscreteActionsError(f"{where} lacks the keys {', '.join(missing)}")
            d = {k: z[k] for k in keys}
    except DiscreteActionsError:
        raise
    except (zipfile.BadZipFile, EOFError, OSError, ValueError, KeyError) as e:
        raise DiscreteActionsError(f"{where} is not a readable .npz archive (truncated or corrupt: {e})") from None
    try:
        meta = json.loads(str(d["meta"]))
    except json.JSONDecodeError:
        raise DiscreteActionsError(f"{where} has a meta entry that is not JSON") from None
    truth: dict[str, np.ndarray] = {}
    if schema == SCHEMA:
        if d["contact"].dtype != bool:
            raise DiscreteActionsError(f"{where} is inconsistent: contact must be bool, got {d['contact'].dtype}")
        if not np.issubdtype(d["pen_seed"].dtype, np.integer):
            raise DiscreteActionsError(f"{where} is inconsistent: pen_seed must be integers, got {d['pen_seed'].dtype}")
        truth = {
            "contact": d["contact"],
            "command": d["command"].astype(np.float64),
            "start_pose": d["start_pose"].astype(np.float64),
            "start_sonar": d["start_sonar"].astype(np.float64),
            "pen_seed": d["pen_seed"].astype(np.int64),
        }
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
            **truth,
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
    _validate_truth(es, where, n, total)


def _validate_truth(es: ExperienceSet, where: str, n: int, total: int) -> None:
    """The schema-2 fields, each where it is known."""
    if es.contact is not None and (es.contact.shape != (total,) or es.contact.dtype != bool):
        raise DiscreteActionsError(
            f"{where}: contact must be a ({total},) bool array, got shape {es.contact.shape}, dtype {es.contact.dtype}"
        )
    if es.command is not None:
        if es.command.shape != (total, 2):
            raise DiscreteActionsError(f"{where}: command must have shape ({total}, 2), got {es.command.shape}")
        if not np.all(np.abs(es.command) <= MAX_WHEEL_SPEED):
            raise DiscreteActionsError(f"{where}: command must be finite wheel speeds in [-400, 400] mm/s")
    if es.start_pose is not None and (es.start_pose.shape != (n, 3) or not np.all(np.isfinite(es.start_pose))):
        raise DiscreteActionsError(
            f"{where}: start_pose must be ({n}, 3) finite poses, got shape {es.start_pose.shape}"
        )
    width = es.sonar.shape[1]
    if es.start_sonar is not None and es.start_sonar.shape != (n, width):
        raise DiscreteActionsError(f"{where}: start_sonar must have shape ({n}, {width}), got {es.start_sonar.shape}")
    if es.pen_seed is not None:
        seeds = es.pen_seed
        if seeds.shape != (n,) or not np.issubdtype(seeds.dtype, np.integer) or np.any(seeds < 0):
            raise DiscreteActionsError(f"{where}: pen_seed must be {n} integers >= 0, got shape {seeds.shape}")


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
