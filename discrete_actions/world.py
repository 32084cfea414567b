"""The robot's world: a convex walled pen with small movable objects (paper section 3.1).

The paper's Pioneer-1 ran in "a convex space containing numerous small objects"; once it got
stuck on conduit along a wall. Our pen is a top-down pymunk space with no gravity: walls are
static segments, and every object is a dynamic body held back by a friction joint to the static
body (pymunk's usual top-down friction), so the robot can push light objects and gets stuck on
heavy ones. See docs/method.md, "Robot, world, controllers".
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pymunk

from .checks import DiscreteActionsError, check_float, check_int

GRAVITY = 9.81  # m/s^2, only to turn a friction coefficient into a force

# Collision categories, so the sonar can ignore the robot's own body.
CAT_WALL = 0b001
CAT_OBJECT = 0b010
CAT_ROBOT = 0b100


@dataclass(frozen=True)
class PenSpec:
    """The pen and its clutter. Lengths in metres, masses in kg.

    ``n_light`` discs are pushable; ``n_heavy`` boxes are too heavy for the robot's motors and so
    are places to get stuck, like the paper's conduit.
    """

    size: float = 5.0
    n_light: int = 18
    n_heavy: int = 5
    light_radius: tuple[float, float] = (0.04, 0.09)
    light_mass: tuple[float, float] = (0.2, 0.8)
    heavy_size: tuple[float, float] = (0.15, 0.30)
    heavy_mass: float = 40.0
    ground_friction: float = 0.5
    wall_friction: float = 0.2  # plastic bumper on a painted wall: the robot slides along it
    margin: float = 0.5  # keep objects this far from the walls and the pen centre

    def __post_init__(self) -> None:
        check_float("size", self.size, 2.0, 50.0)
        check_int("n_light", self.n_light, 0, 500)
        check_int("n_heavy", self.n_heavy, 0, 500)
        check_float("ground_friction", self.ground_friction, 0.0, 5.0)
        check_float("wall_friction", self.wall_friction, 0.0, 5.0)


def build_pen(space: pymunk.Space, spec: PenSpec, rng: np.random.Generator) -> list[pymunk.Body]:
    """Add the walls and the objects of ``spec`` to ``space``; return the object bodies.

    Object placement draws from ``rng`` only, so a seed fixes the layout.
    """
    s = spec.size
    corners = [(0.0, 0.0), (s, 0.0), (s, s), (0.0, s)]
    for a, b in zip(corners, corners[1:] + corners[:1]):
        wall = pymunk.Segment(space.static_body, a, b, 0.02)
        wall.friction = spec.wall_friction
        wall.filter = pymunk.ShapeFilter(categories=CAT_WALL)
        space.add(wall)

    bodies: list[pymunk.Body] = []
    placed: list[tuple[float, float, float]] = []
    centre = np.array([s / 2, s / 2])

    def free_spot(radius: float) -> tuple[float, float]:
        # Rejection sampling: no overlap with other objects, and the pen centre stays clear
        # for the robot's start.
        for _ in range(1000):
            p = rng.uniform(spec.margin, s - spec.margin, size=2)
            if np.hypot(*(p - centre)) < 0.8:
                continue
            if all(np.hypot(p[0] - x, p[1] - y) > radius + r + 0.05 for x, y, r in placed):
                placed.append((float(p[0]), float(p[1]), radius))
                return float(p[0]), float(p[1])
        raise DiscreteActionsError(
            f"could not place an object: the pen is too crowded (n_light={spec.n_light}, n_heavy={spec.n_heavy} "
            f"in a {spec.size} m pen with margin {spec.margin} m); use fewer objects or a larger size"
        )

    for _ in range(spec.n_light):
        r = float(rng.uniform(*spec.light_radius))
        m = float(rng.uniform(*spec.light_mass))
        body = pymunk.Body(m, pymunk.moment_for_circle(m, 0.0, r))
        body.position = free_spot(r)
        shape: pymunk.Shape = pymunk.Circle(body, r)  # a Poly in the loop below
        shape.friction = 0.5
        _add_object(space, body, shape, m, r, spec.ground_friction)
        bodies.append(body)

    for _ in range(spec.n_heavy):
        w, h = (float(v) for v in rng.uniform(*spec.heavy_size, size=2))
        m = spec.heavy_mass
        body = pymunk.Body(m, pymunk.moment_for_box(m, (w, h)))
        body.position = free_spot(float(np.hypot(w, h)) / 2)
        body.angle = float(rng.uniform(0, np.pi))
        shape = pymunk.Poly.create_box(body, (w, h))
        shape.friction = 0.8
        _add_object(space, body, shape, m, float(np.hypot(w, h)) / 2, spec.ground_friction)
        bodies.append(body)
    return bodies


def _add_object(
    space: pymunk.Space, body: pymunk.Body, shape: pymunk.Shape, mass: float, radius: float, mu: float
) -> None:
    shape.filter = pymunk.ShapeFilter(categories=CAT_OBJECT)
    # Top-down friction: joints to the static body that only resist velocity (max_bias = 0),
    # with a force cap of mu * m * g, so an object slides when pushed hard enough.
    slide = pymunk.PivotJoint(space.static_body, body, (0, 0), (0, 0))
    slide.max_bias = 0.0
    slide.max_force = mu * mass * GRAVITY
    spin = pymunk.GearJoint(space.static_body, body, 0.0, 1.0)
    spin.max_bias = 0.0
    spin.max_force = mu * mass * GRAVITY * radius
    space.add(body, shape, slide, spin)
