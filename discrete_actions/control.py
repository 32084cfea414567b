"""A discreteness control: experiences whose sensors are a smooth map of the command (issue 15, 5b).

The paper (2.4) calls an action discrete when a range of parameters reliably leads to one
outcome, and ranges that lead to different outcomes are what make the parameter space fall
into qualitative regimes. But k-means always returns k clusters, and if the outcome varies
with (r, l) at all, each cluster will be caused by *some* range of parameters: the KL test of
paper 2.4 can then find "actions" that are only the clustering's cuts through a continuum.
The question "discrete, or cut by k?" needs data where the answer is known to be "cut by k".

``smooth_set(seed)`` makes such data. It has the experience set's exact shape (``experiences.
collect``: 96 wheels, 12 null and 12 open-space runs in random order, r and l uniform in the
parameter range, each 10-20 s at 10 ms), the same channels in the same units, and noise like
the simulated robot's, but no world: no walls, objects or contact, so nothing can stop,
push or wedge the robot. What is smooth, exactly:

1. The static response of each wheel to the command, ``steady_wheels(r, l)``: a cubic speed
   loss (``x (1 - c (x / 400)^2)``, c = ``gain_curvature``) plus a small cross-coupling from the
   other wheel. It is a polynomial in (r, l): infinitely differentiable, no threshold, and the
   same formula across the whole parameter range, including near zero (the robot's motors hold
   a zero command still, which is a kink at 0; the control's do not).
2. Its dynamics: a first-order lag (``lag_time``) from the previous run's wheel speeds, which
   stands for the robot's limited acceleration: linear in the commands.
3. The drive wander of ``robot.RobotSpec`` (per wheel an Ornstein-Uhlenbeck process with a
   relative and an absolute part, the same sizes and correlation time) and its encoder model
   (Gaussian noise, a 1% scale difference between the wheels), applied everywhere, also to a
   zero command, so the noise's distribution changes smoothly with (r, l) too.
4. The other channels follow from the measured wheels exactly as the robot's odometry computes
   them: translational = (r + l) / 2, rotational = (r - l) / b in deg/s, heading dead-reckoned
   from the rotational velocity and wrapped to [-180, 180).

Null runs are the same map at the command (0, 0); open-space runs drive a smooth, slowly
swinging command (forward speed and turn rate sines of time with random phases) through it.
The true pose is integrated kinematically (a unicycle, from the wheels' true speeds, in an
unbounded plane starting at the pen's centre), every sonar reads its maximum range (nothing in
reach), and the contact channel, where the experience set has one, is False throughout.

Why this is the right null. Everything the pipeline sees has the real data's shape and noise,
and its windows depend on (r, l), so the grid tests will find parameter dependence on it; but
the dependence is continuous, so there are no qualitative regimes for a clustering to
discover. A method whose actions are discrete should behave *differently* on real data: the
map from parameter cells to actions should be stable across clustering seeds and across k, and
the number of actions should not simply follow k. On this control it can only follow k and be
reshuffled by the seed. Where the real data cannot be told from this control, the actions are
not shown to be discrete.

The controller plan (order, durations, parameters) is drawn from the same random stream and in
the same order as ``experiences.collect(seed)``, so up to collect's first intervention (which
draws from that stream to lift the robot) the control repeats the real set's plan run for run.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields

import numpy as np
from scipy.signal import lfilter

from . import __version__
from .checks import DiscreteActionsError, check_float, check_int
from .controllers import CONTROLLERS
from .experiences import DURATION_RANGE, PARAM_RANGE, ExperienceSet, check_plan
from .robot import CHANNEL_UNITS, CHANNELS, DT, MAX_WHEEL_SPEED, RobotSpec

KIND = "smooth-control"


@dataclass(frozen=True)
class ControlSpec:
    """The smooth map and its noise. Noise sizes default to ``robot.RobotSpec``'s."""

    wheelbase: float = RobotSpec().wheelbase  # m
    gain_curvature: float = 0.10  # relative speed loss at 400 mm/s (cubic, smooth)
    cross_coupling: float = 0.02  # share of the other wheel's command felt by a wheel
    lag_time: float = 0.15  # s, first-order response to a new command
    drive_wander: float = RobotSpec().drive_wander
    drive_wander_abs: float = RobotSpec().drive_wander_abs  # mm/s
    drive_wander_time: float = RobotSpec().drive_wander_time  # s
    wheel_noise: float = RobotSpec().wheel_noise  # mm/s
    wheel_scale: tuple[float, float] = RobotSpec().wheel_scale
    sonar_range: float = RobotSpec().sonar_max_range  # m, every sonar, always
    n_sonars: int = len(RobotSpec().sonar_headings_deg)
    open_space_speed: float = 180.0  # mm/s, mean forward speed of an open-space run
    open_space_swing: float = 40.0  # mm/s, amplitude of its slow speed change
    open_space_turn: float = 0.4  # rad/s, amplitude of its slow turning
    open_space_period: float = 8.0  # s, period of both

    def __post_init__(self) -> None:
        check_float("wheelbase", self.wheelbase, 0.05, 2.0)
        check_float("gain_curvature", self.gain_curvature, 0.0, 0.5)
        check_float("cross_coupling", self.cross_coupling, 0.0, 0.5)
        check_float("lag_time", self.lag_time, 0.0, 10.0, open_lo=True)
        check_float("drive_wander", self.drive_wander, 0.0, 1.0)
        check_float("drive_wander_abs", self.drive_wander_abs, 0.0, 100.0)
        check_float("drive_wander_time", self.drive_wander_time, 0.01, 100.0)
        check_float("wheel_noise", self.wheel_noise, 0.0, 100.0)
        for s in self.wheel_scale:
            check_float("wheel_scale", s, 0.5, 1.5)
        check_float("sonar_range", self.sonar_range, 0.1, 100.0)
        check_int("n_sonars", self.n_sonars, 1, 64)
        check_float("open_space_speed", self.open_space_speed, 0.0, MAX_WHEEL_SPEED)
        check_float("open_space_swing", self.open_space_swing, 0.0, MAX_WHEEL_SPEED)
        check_float("open_space_turn", self.open_space_turn, 0.0, 2.0)
        check_float("open_space_period", self.open_space_period, 0.1, 1000.0)


def steady_wheels(r: np.ndarray, l: np.ndarray, spec: ControlSpec | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The noiseless steady wheel speeds (mm/s) for commands (r, l): the smooth map (item 1).

    A polynomial in (r, l), so neighbouring commands give neighbouring outcomes everywhere.
    """
    spec = spec or ControlSpec()
    r = np.asarray(r, dtype=float)
    l = np.asarray(l, dtype=float)

    def loss(x: np.ndarray) -> np.ndarray:
        return x * (1.0 - spec.gain_curvature * (x / MAX_WHEEL_SPEED) ** 2)

    c = spec.cross_coupling
    return loss(r) + c * (l - r), loss(l) + c * (r - l)


def _ou(n: int, rng: np.random.Generator, corr_time: float) -> np.ndarray:
    """Unit-variance Ornstein-Uhlenbeck samples every DT: x <- a x + sqrt(1 - a^2) e."""
    a = math.exp(-DT / corr_time)
    e = rng.standard_normal(n)
    x0 = rng.standard_normal()  # start in the stationary distribution
    return lfilter([math.sqrt(1.0 - a * a)], [1.0, -a], e, zi=[a * x0])[0]


def _commands(names: np.ndarray, params: np.ndarray, lengths: list[int], spec: ControlSpec, rng) -> np.ndarray:
    """(total, 2) commanded (r, l) per tick: constant per wheels/null run, smooth for open space."""
    out = []
    half_b = spec.wheelbase * 1000.0 / 2
    for name, p, n in zip(names, params, lengths):
        if name == "wheels":
            out.append(np.broadcast_to(p, (n, 2)))
        elif name == "null":
            out.append(np.zeros((n, 2)))
        else:
            t = np.arange(n) * DT
            ph_v, ph_w = rng.uniform(0.0, 2 * np.pi, 2)
            omega = 2 * np.pi / spec.open_space_period
            v = spec.open_space_speed + spec.open_space_swing * np.sin(omega * t + ph_v)
            w = spec.open_space_turn * np.sin(omega * t + ph_w)
            out.append(np.clip(np.column_stack([v + w * half_b, v - w * half_b]), -MAX_WHEEL_SPEED, MAX_WHEEL_SPEED))
    return np.concatenate(out)


def smooth_set(
    seed: int = 0,
    n_wheels: int = 96,
    n_null: int = 12,
    n_open_space: int = 12,
    param_range: tuple[float, float] = PARAM_RANGE,
    duration_range: tuple[float, float] = DURATION_RANGE,
    spec: ControlSpec | None = None,
) -> ExperienceSet:
    """A control experience set with no qualitative regimes (see the module docstring).

    Same controller mix and plan as ``experiences.collect`` (paper 3.1); every channel a smooth
    function of the command plus noise. The same ``seed`` gives the same set, bit for bit.
    """
    seed, counts, (lo, hi), (dlo, dhi) = check_plan(seed, n_wheels, n_null, n_open_space, param_range, duration_range)
    spec = spec or ControlSpec()
    if not isinstance(spec, ControlSpec):
        raise DiscreteActionsError(f"spec must be a ControlSpec, got {type(spec).__name__}")

    # The plan: collect's streams and draw order (sim_ss there seeds the simulator; here the noise).
    noise_ss, plan_ss = np.random.SeedSequence(seed).spawn(2)
    rng = np.random.default_rng(plan_ss)
    names = np.array([c for c in CONTROLLERS for _ in range(counts[c])])
    names = names[rng.permutation(len(names))]
    params = np.full((len(names), 2), np.nan)
    lengths = []
    for i, name in enumerate(names):
        duration = float(rng.uniform(dlo, dhi))
        lengths.append(int(round(duration / DT)))
        if name == "wheels":
            params[i] = rng.uniform(lo, hi, size=2)
    noise = np.random.default_rng(noise_ss)

    cmd = _commands(names, params, lengths, spec, noise)
    total = len(cmd)
    shaped = np.column_stack(steady_wheels(cmd[:, 0], cmd[:, 1], spec))
    # The lag runs over the whole stream: a run starts from the previous run's wheel speeds.
    b = math.exp(-DT / spec.lag_time)
    drive = lfilter([1.0 - b], [1.0, -b], shaped, axis=0, zi=np.zeros((1, 2)))[0]
    rel = np.column_stack([_ou(total, noise, spec.drive_wander_time) for _ in range(2)])
    absolute = np.column_stack([_ou(total, noise, spec.drive_wander_time) for _ in range(2)])
    true = drive * (1.0 + spec.drive_wander * rel) + spec.drive_wander_abs * absolute  # mm/s
    measured = true * np.asarray(spec.wheel_scale) + noise.normal(0.0, spec.wheel_noise, (total, 2))

    bm = spec.wheelbase * 1000.0  # mm
    rot = np.degrees((measured[:, 0] - measured[:, 1]) / bm)  # deg/s, r > l turns left
    heading = (np.cumsum(rot) * DT + 180.0) % 360.0 - 180.0
    samples = np.column_stack([heading, measured[:, 0], measured[:, 1], measured.mean(axis=1), rot])

    v = true.mean(axis=1) / 1000.0  # m/s
    theta0 = float(noise.uniform(-np.pi, np.pi))
    theta = theta0 + np.cumsum((true[:, 0] - true[:, 1]) / bm) * DT
    pose = np.column_stack([2.5 + np.cumsum(v * np.cos(theta)) * DT, 2.5 + np.cumsum(v * np.sin(theta)) * DT, theta])
    pose[:, 2] = (pose[:, 2] + np.pi) % (2 * np.pi) - np.pi

    robot = RobotSpec()
    meta = {
        "kind": KIND,
        "control": {k: list(v) if isinstance(v, tuple) else v for k, v in asdict(spec).items()},
        "units": dict(zip(CHANNELS, CHANNEL_UNITS)) | {"sonar": "m", "pose": "m, m, rad", "params": "mm/s"},
        "params_columns": ["r", "l"],
        "param_range": [lo, hi],
        "duration_range": [dlo, dhi],
        "sonar_headings_deg": list(robot.sonar_headings_deg)[: spec.n_sonars],
        "convention": "r > l turns left (counter-clockwise, positive rotational velocity)",
        "package_version": __version__,
        "interventions": [],
    }
    offsets = np.concatenate([[0], np.cumsum(lengths)]).astype(np.int64)
    kwargs: dict = {}  # ExperienceSet's optional fields by name (mixed types)
    if "contact" in {f.name for f in fields(ExperienceSet)}:  # schema 2: every truth field, or none
        kwargs = {
            "contact": np.zeros(total, dtype=bool),  # no world, so never
            "command": cmd.astype(np.float64),
            "start_pose": pose[offsets[:-1]].astype(np.float64),  # the first tick's pose: no world to start in
            "start_sonar": np.full((len(names), spec.n_sonars), spec.sonar_range),
            "pen_seed": np.full(len(names), seed, dtype=np.int64),  # no pen: the control's own seed
        }
    return ExperienceSet(
        controller=names.astype("<U10"),
        params=params,
        offsets=offsets,
        samples=samples,
        sonar=np.full((total, spec.n_sonars), spec.sonar_range),
        pose=pose,
        seed=seed,
        meta=meta,
        **kwargs,
    )


def run_means(es: ExperienceSet, skip: float = 1.0) -> np.ndarray:
    """(n_wheels, 4) mean of the four velocity channels over each wheels run, after ``skip`` s.

    The first second holds the response to the new command (the lag here, the acceleration
    limit on the robot); after it a run's mean is its steady outcome.
    """
    skip = check_float("skip", skip, 0.0, DURATION_RANGE[0] - 1.0)
    s = int(round(skip / DT))
    w = es.indices("wheels")
    return np.array([es.samples[es.offsets[i] + s : es.offsets[i + 1], 1:5].mean(axis=0) for i in w])


def neighbour_jumps(es: ExperienceSet, radius: float = 20.0, skip: float = 1.0) -> np.ndarray:
    """|difference| of ``run_means`` (pairs, 4) between every two wheels runs whose commands
    (r, l) lie within ``radius`` mm/s of each other: small everywhere for a smooth map.

    On the control the largest is about the noise of a run mean plus ``radius`` times the
    map's slope (about 1); on the simulator, a run stopped by a wall next to one that was not
    gives a jump of the size of the command.
    """
    radius = check_float("radius", radius, 0.0, 1000.0, open_lo=True)
    means = run_means(es, skip)
    p = es.params[es.indices("wheels")]
    i, j = np.triu_indices(len(p), 1)
    near = np.hypot(*(p[i] - p[j]).T) < radius
    return np.abs(means[i[near]] - means[j[near]])
