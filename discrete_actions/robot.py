"""A Pioneer-1-like differential-drive robot in the pen, stepped every 10 ms (paper 3.1).

Geometry and sensors follow docs/method.md, "Robot, world, controllers": a 500 x 400 mm base,
wheelbase 0.33 m, wheel speeds in mm/s within [-400, 400], seven sonars at -90, -30, -15, 0, 15,
30, 90 degrees. The robot is driven *through the physics*: a kinematic "motor" body moves at
the commanded velocity and pulls the robot with force-limited joints, so a wall or a heavy
object simply stops it. The sensors are the robot's own odometry: wheel velocities from what
the wheels actually did (a robot pinned against a wall reads near zero), with noise and a small
calibration error, and a heading dead-reckoned from them, which therefore drifts. ``contact`` says whether the body
touches a wall or an object (pymunk's contacts of the robot's body after the tick): the world's
truth, like ``pose``, for scoring and counting bumps, never for the robot.

Convention: r > l turns the robot left (counter-clockwise, positive rotational velocity).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pymunk

from .checks import DiscreteActionsError, check_float, check_int
from .world import CAT_ROBOT, PenSpec, build_pen

try:  # pymunk's own C bindings, for the few calls made every tick (see Simulator._bind)
    from pymunk._chipmunk import ffi as _ffi
    from pymunk._chipmunk import lib as _lib
except ImportError:  # pragma: no cover -- a pymunk without them: the public API, slower
    _ffi = _lib = None

CHANNELS = (
    "heading",
    "right_wheel_velocity",
    "left_wheel_velocity",
    "translational_velocity",
    "rotational_velocity",
)
CHANNEL_UNITS = ("deg", "mm/s", "mm/s", "mm/s", "deg/s")
MAX_WHEEL_SPEED = 400.0  # mm/s
DT = 0.01  # s, the paper's sampling period
# Noise is drawn in blocks of this many ticks: one Generator call per block instead of one per
# tick (a call costs as much as a tick's bookkeeping).
NOISE_BLOCK = 1024


@dataclass(frozen=True)
class RobotSpec:
    """The robot's body, motors and sensors (SI units unless the name says otherwise)."""

    length: float = 0.50
    width: float = 0.40
    wheelbase: float = 0.33
    mass: float = 9.0
    max_accel: float = 1.0  # m/s^2 the motors can give the bare robot
    max_angular_accel: float = 8.0  # rad/s^2
    sonar_headings_deg: tuple[float, ...] = (-90.0, -30.0, -15.0, 0.0, 15.0, 30.0, 90.0)
    sonar_max_range: float = 4.3
    sonar_min_range: float = 0.10
    sonar_noise: float = 0.01  # m, standard deviation
    # The ring fires its transducers in turn; each reading is held until it fires again.
    sonars_per_tick: int = 2
    wheel_noise: float = 4.0  # mm/s, standard deviation of each encoder reading
    # Encoder calibration (right, left): unequal scales make dead-reckoned heading drift.
    wheel_scale: tuple[float, float] = (1.0, 0.99)
    # What the wheels really do wanders around the command (motor control under load, an
    # uneven floor): per wheel an Ornstein-Uhlenbeck process, relative and absolute parts.
    drive_wander: float = 0.10  # relative standard deviation
    drive_wander_abs: float = 8.0  # mm/s standard deviation
    drive_wander_time: float = 1.0  # s, correlation time

    def __post_init__(self) -> None:
        check_float("wheelbase", self.wheelbase, 0.05, 2.0)
        check_float("mass", self.mass, 0.1, 1000.0)
        check_int("sonars_per_tick", self.sonars_per_tick, 1, len(self.sonar_headings_deg))
        check_float("wheel_noise", self.wheel_noise, 0.0, 100.0)
        check_float("sonar_noise", self.sonar_noise, 0.0, 1.0)
        check_float("drive_wander", self.drive_wander, 0.0, 1.0)
        check_float("drive_wander_abs", self.drive_wander_abs, 0.0, 100.0)
        check_float("drive_wander_time", self.drive_wander_time, 0.01, 100.0, open_lo=True)


@dataclass(frozen=True)
class SimState:
    """What a simulator is at one moment: equal states, with equal specs, run on identically.

    ``Simulator.state()`` returns one; tests compare them (``Simulator`` itself compares by
    identity, since its pymunk space cannot be compared). Positions in metres, angles in
    radians, velocities in m/s and rad/s; ``sensors`` and ``sonar`` as in ``Simulator``. pymunk's
    internal contact caches (which warm-start its solver) are not part of it.
    """

    seed: int
    time: float  # s of robot time since reset
    pose: tuple[float, float, float]  # true x, y, theta of the robot
    velocity: tuple[float, float, float]  # true vx, vy, angular velocity of the robot
    heading: float  # dead-reckoned heading, degrees
    sensors: tuple[float, ...]  # the five recorded channels
    sonar: tuple[float, ...]  # the held sonar ranges, metres
    next_sonar: int  # the transducer that fires next
    wander: tuple[float, ...]  # the drive's Ornstein-Uhlenbeck states
    noise_index: int  # the tick's row in the current noise block
    contact: bool  # the body touched a wall or an object in the last tick
    objects: tuple[tuple[float, ...], ...]  # per object: x, y, angle, vx, vy, angular velocity


@dataclass(eq=False)
class Simulator:
    """The robot in its pen: ``step(r, l)`` advances one 10 ms tick (paper 3.1).

    After each step, ``sensors`` (the five recorded channels, see ``CHANNELS``), ``sonar``
    (seven ranges in metres) and ``pose`` (true x, y in metres and theta in radians, for plots
    and scoring: the robot itself never sees it, nor ``contact``) describe the new state; ``readings()`` gives the same
    rows as plain tuples for a loop that records every tick. All randomness (layout, start,
    noise) comes from ``seed``. Two simulators are ``==`` only if they are the same object;
    compare ``state()`` to ask whether they are in the same state.
    """

    seed: int = 0
    pen: PenSpec = field(default_factory=PenSpec)
    robot: RobotSpec = field(default_factory=RobotSpec)

    def __post_init__(self) -> None:
        check_int("seed", self.seed, 0)
        self.reset(self.seed)

    # -- public API -------------------------------------------------------------------------
    def reset(self, seed: int | None = None) -> None:
        """Rebuild the pen and put the robot at its centre, facing a random direction."""
        if seed is not None:
            self.seed = check_int("seed", seed, 0)
        layout_ss, start_ss, noise_ss = np.random.SeedSequence(self.seed).spawn(3)
        self._noise_rng = np.random.default_rng(noise_ss)
        space = pymunk.Space()
        space.gravity = (0.0, 0.0)
        space.iterations = 10
        self.objects = build_pen(space, self.pen, np.random.default_rng(layout_ss))

        spec = self.robot
        body = pymunk.Body(spec.mass, pymunk.moment_for_box(spec.mass, (spec.length, spec.width)))
        body.position = (self.pen.size / 2, self.pen.size / 2)
        body.angle = float(np.random.default_rng(start_ss).uniform(-np.pi, np.pi))
        shape = pymunk.Poly.create_box(body, (spec.length, spec.width), radius=0.005)
        shape.friction = 0.6
        shape.filter = pymunk.ShapeFilter(categories=CAT_ROBOT)
        motor = pymunk.Body(body_type=pymunk.Body.KINEMATIC)
        drive = pymunk.PivotJoint(motor, body, (0, 0), (0, 0))
        drive.max_bias = 0.0  # correct velocity only: a motor, not a spring
        drive.max_force = spec.mass * spec.max_accel
        steer = pymunk.GearJoint(motor, body, 0.0, 1.0)
        steer.max_bias = 0.0
        steer.max_force = body.moment * spec.max_angular_accel
        space.add(body, shape, motor, drive, steer)
        self.space, self.body, self._motor, self._shape = space, body, motor, shape

        self.time = 0.0
        self._heading = 0.0  # dead-reckoned, degrees; the robot's own frame starts at 0
        self._sensors = (0.0,) * len(CHANNELS)
        self._headings = [math.radians(h) for h in spec.sonar_headings_deg]
        # Distance from the body centre to its edge along each sonar heading.
        hl, hw = spec.length / 2, spec.width / 2
        self._edge = [min(hl / max(abs(math.cos(a)), 1e-9), hw / max(abs(math.sin(a)), 1e-9)) for a in self._headings]
        self._sonar_filter = pymunk.ShapeFilter(mask=pymunk.ShapeFilter.ALL_MASKS() ^ CAT_ROBOT)
        self._next_sonar = 0
        self._wander = [0.0, 0.0, 0.0, 0.0]
        self._wander_a = math.exp(-DT / spec.drive_wander_time)
        self._wander_c = math.sqrt(1.0 - self._wander_a**2)
        self._draw_noise()
        self._bind()
        self._sonar = [spec.sonar_max_range] * len(self._headings)
        self._fire_ring()

    def step(self, r: float, l: float) -> None:
        """Command wheel speeds ``r``, ``l`` (mm/s, each in [-400, 400]) for one tick."""
        if not (-MAX_WHEEL_SPEED <= r <= MAX_WHEEL_SPEED):
            raise DiscreteActionsError(f"r must be in [-400, 400] mm/s, got {r!r}")
        if not (-MAX_WHEEL_SPEED <= l <= MAX_WHEEL_SPEED):
            raise DiscreteActionsError(f"l must be in [-400, 400] mm/s, got {l!r}")
        b = self.robot.wheelbase
        k = self._k
        if k == len(self._wheel_noise):
            self._draw_noise()
            k = 0
        # Wander: x <- a x + sqrt(1 - a^2) e, unit variance, correlation time drive_wander_time.
        a = self._wander_a
        e = self._wander_noise[k]
        w = self._wander
        for i in range(4):
            w[i] = a * w[i] + self._wander_c * e[i]
        spec = self.robot
        # A wheel commanded to stand still is held still: the wander is a motor's, under way.
        r_drive = r * (1.0 + spec.drive_wander * w[0]) + (spec.drive_wander_abs * w[1] if r else 0.0)
        l_drive = l * (1.0 + spec.drive_wander * w[2]) + (spec.drive_wander_abs * w[3] if l else 0.0)
        th = self._angle()
        v = (r_drive + l_drive) / 2000.0  # m/s
        self._drive(v * math.cos(th), v * math.sin(th), (r_drive - l_drive) / (1000.0 * b))
        self.space.step(DT)
        self.time += DT

        # Odometry: encoders see what the wheels really did.
        x, y, th, vx, vy, w_true = self._state()
        v_true = vx * math.cos(th) + vy * math.sin(th)
        n_r, n_l = self._wheel_noise[k]
        sr, sl = self.robot.wheel_scale
        r_m = 1000.0 * (v_true + w_true * b / 2) * sr + n_r
        l_m = 1000.0 * (v_true - w_true * b / 2) * sl + n_l
        rot = math.degrees((r_m - l_m) / (1000.0 * b))
        heading = self._heading + rot * DT
        self._heading = (heading + 180.0) % 360.0 - 180.0
        self._sensors = (self._heading, r_m, l_m, (r_m + l_m) / 2, rot)

        n = len(self._headings)
        for noise in self._sonar_noise[k]:  # sonars_per_tick fires, each with its own draw
            self._fire(self._next_sonar, x, y, th, noise)
            self._next_sonar = (self._next_sonar + 1) % n
        self._k: int = k + 1  # the next row of the noise blocks (typed at its first assignment in the file)

    def place(self, x: float, y: float, theta: float) -> None:
        """Lift the robot to pose (x, y, theta) at rest, as an operator would.

        The whole sonar ring fires at the new pose, so ``sonar`` describes where the robot now
        stands (a run started here sees its surroundings, not the old pose's), as after
        ``reset``. ``contact`` keeps its value until the next ``step``.
        """
        self._move(x, y, theta)
        self._fire_ring()

    def _move(self, x: float, y: float, theta: float) -> None:
        size = self.pen.size
        x = check_float("x", x, 0.0, size)
        y = check_float("y", y, 0.0, size)
        theta = check_float("theta", theta)
        self.body.position = (x, y)
        self.body.angle = theta
        self.body.velocity = (0.0, 0.0)
        self.body.angular_velocity = 0.0
        self.space.reindex_shapes_for_body(self.body)

    def is_free(self) -> bool:
        """True if the robot's body overlaps no wall or object where it stands."""
        return not self.space.shape_query(self._shape)

    def free_pose(self, rng: np.random.Generator, attempts: int = 1000) -> tuple[float, float, float]:
        """A random pose where the robot touches nothing (for interventions)."""
        x0, y0, th0 = self.pose
        margin = max(self.robot.length, self.robot.width)
        try:  # trial poses move the body only: the robot stays, and its sonar with it
            for _ in range(attempts):
                x, y = rng.uniform(margin, self.pen.size - margin, 2)
                th = float(rng.uniform(-np.pi, np.pi))
                self._move(float(x), float(y), th)
                if self.is_free():
                    return float(x), float(y), th
        finally:
            self._move(x0, y0, th0)
        raise DiscreteActionsError("could not find a free place for the robot: the pen is too crowded")

    def readings(self) -> tuple[tuple[float, ...], tuple[float, ...], tuple[float, float, float]]:
        """This tick's ``sensors``, ``sonar`` and true ``pose`` as tuples of floats.

        For a loop that records every tick (``experiences.record``): it copies them
        into its arrays, where the properties would build three NumPy arrays per tick.
        """
        return self._sensors, tuple(self._sonar), self._pose()

    @property
    def contact(self) -> bool:
        """True if the robot's body touched a wall, a box or a disc in the last tick.

        From pymunk's contacts of the body after ``step`` (its arbiters with contact points: the
        shapes touch or overlap, by about 2 mm while it pushes a wall): what an observer of the
        world sees, not a sensor the robot has. One C call per query when nothing touches.
        """
        return self._touching()

    def state(self) -> SimState:
        """The simulator's state now, as a frozen record (see ``SimState``)."""
        body = self.body
        return SimState(
            seed=self.seed,
            time=self.time,
            pose=self._pose(),
            velocity=(*body.velocity, body.angular_velocity),
            heading=self._heading,
            sensors=self._sensors,
            sonar=tuple(self._sonar),
            next_sonar=self._next_sonar,
            wander=tuple(self._wander),
            noise_index=self._k,
            contact=self._touching(),
            objects=tuple((*b.position, b.angle, *b.velocity, b.angular_velocity) for b in self.objects),
        )

    @property
    def sensors(self) -> np.ndarray:
        """The five recorded channels, in the order of ``CHANNELS``."""
        return np.array(self._sensors)

    @property
    def sonar(self) -> np.ndarray:
        """The seven sonar ranges in metres (headings in ``RobotSpec.sonar_headings_deg``)."""
        return np.array(self._sonar)

    @property
    def pose(self) -> np.ndarray:
        """True pose (x, y in metres, theta in radians): for plots, never for the robot."""
        return np.array(self._pose())

    # -- internals --------------------------------------------------------------------------
    def _draw_noise(self) -> None:
        spec = self.robot
        self._wheel_noise = self._noise_rng.normal(0.0, spec.wheel_noise, (NOISE_BLOCK, 2)).tolist()
        # One row of sonars_per_tick draws per tick, indexed like the wheels' by the tick's row.
        self._sonar_noise = self._noise_rng.normal(0.0, spec.sonar_noise, (NOISE_BLOCK, spec.sonars_per_tick)).tolist()
        self._wander_noise = self._noise_rng.normal(0.0, 1.0, (NOISE_BLOCK, 4)).tolist()
        self._k = 0

    def _bind(self) -> None:
        """The calls made every tick: reading the robot's state, setting the motor's velocity,
        casting a sonar ray. pymunk's Python wrappers around them cost more than the C calls
        themselves (a ray: 3.5 us against 1.0), so they go straight to pymunk's C bindings
        when those are there (tests/test_physics.py holds them to the public API)."""
        body, motor, space = self.body, self._motor, self.space
        fast = _lib is not None and hasattr(body, "_body") and hasattr(motor, "_body") and hasattr(space, "_space")
        if not fast:  # pragma: no cover -- exercised by the tests through _bind_public
            self._bind_public()
            return
        cb, cm, cs = body._body, motor._body, space._space  # noqa: SLF001 -- pymunk's C handles, on purpose (above)
        info = _ffi.new("cpSegmentQueryInfo *")
        query, null, shape_filter = _lib.cpSpaceSegmentQueryFirst, _ffi.NULL, self._sonar_filter
        get_p, get_a, get_v = _lib.cpBodyGetPosition, _lib.cpBodyGetAngle, _lib.cpBodyGetVelocity
        get_w, set_v, set_w = _lib.cpBodyGetAngularVelocity, _lib.cpBodySetVelocity, _lib.cpBodySetAngularVelocity

        def state() -> tuple[float, float, float, float, float, float]:
            p, v = get_p(cb), get_v(cb)
            return p.x, p.y, get_a(cb), v.x, v.y, get_w(cb)

        def pose() -> tuple[float, float, float]:
            p = get_p(cb)
            return p.x, p.y, get_a(cb)

        def drive(vx: float, vy: float, w: float) -> None:
            set_v(cm, (vx, vy))
            set_w(cm, w)

        def ray(start: tuple[float, float], end: tuple[float, float]) -> float | None:
            return None if query(cs, start, end, 0.0, shape_filter, info) == null else info.alpha

        # The body's arbiters (its current contacts), visited by a C callback of our own: pymunk's
        # iterator builds an Arbiter object per contact (1.4 us a tick in contact, against 0.6).
        each_arbiter, get_count = _lib.cpBodyEachArbiter, _lib.cpArbiterGetCount
        touched: list[int] = []
        try:
            visit = _ffi.callback(
                "void(cpBody *, cpArbiter *, void *)", lambda _body, arbiter, _data: touched.append(get_count(arbiter))
            )
            data = null
        except (MemoryError, RuntimeError):  # pragma: no cover -- no C callbacks here: pymunk's
            visit = _lib.ext_cpBodyArbiterIteratorFunc
            data = _ffi.new_handle((body, lambda arbiter: touched.append(get_count(arbiter._arbiter)), (), {}))  # noqa: SLF001 -- its C handle
        self._arbiter_visit = (visit, data)  # kept alive with the simulator

        def touching() -> bool:
            touched.clear()
            each_arbiter(cb, visit, data)
            return any(touched)

        self._state, self._pose, self._angle, self._drive, self._ray = state, pose, (lambda: get_a(cb)), drive, ray
        self._touching = touching

    def _bind_public(self) -> None:
        """The same calls through pymunk's public API."""
        body, motor, space = self.body, self._motor, self.space

        def state() -> tuple[float, float, float, float, float, float]:
            (x, y), (vx, vy) = body.position, body.velocity
            return x, y, body.angle, vx, vy, body.angular_velocity

        def drive(vx: float, vy: float, w: float) -> None:
            motor.velocity = (vx, vy)
            motor.angular_velocity = w

        def ray(start: tuple[float, float], end: tuple[float, float]) -> float | None:
            hit = space.segment_query_first(start, end, 0.0, self._sonar_filter)
            return None if hit is None else hit.alpha

        def touching() -> bool:
            points: list[int] = []
            body.each_arbiter(lambda arbiter: points.append(len(arbiter.contact_point_set.points)))
            return any(points)

        self._state, self._pose, self._angle = state, (lambda: (*body.position, body.angle)), (lambda: body.angle)
        self._drive, self._ray, self._touching = drive, ray, touching

    def _fire_ring(self) -> None:
        """Fire every transducer at the current pose, each with its own noise draw."""
        x, y, th = self._pose()
        noise = self._noise_rng.normal(0.0, self.robot.sonar_noise, len(self._headings)).tolist()
        for j, e in enumerate(noise):
            self._fire(j, x, y, th, e)

    def _fire(self, j: int, x: float, y: float, th: float, noise: float) -> None:
        spec = self.robot
        a = th + self._headings[j]
        c, s = math.cos(a), math.sin(a)
        e = self._edge[j]
        rmax = spec.sonar_max_range
        alpha = self._ray((x + e * c, y + e * s), (x + (e + rmax) * c, y + (e + rmax) * s))
        d = rmax if alpha is None else alpha * rmax
        d += noise
        self._sonar[j] = min(max(d, spec.sonar_min_range), rmax)
