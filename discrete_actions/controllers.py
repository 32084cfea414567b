"""The robot's three innate controllers (paper section 2.1).

``Wheels(r, l)`` holds the two wheel speeds; ``Null`` does nothing (the motors hold zero, as a
Pioneer's do when no one commands them); ``OpenSpace`` reads the sonars and heads for open
space. A controller maps the current sonar ranges to a wheel command ``(r, l)`` in mm/s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .checks import check_choice, check_float
from .robot import MAX_WHEEL_SPEED, RobotSpec

CONTROLLERS = ("wheels", "null", "open_space")


@dataclass(frozen=True)
class Wheels:
    """Psi_RL(r, l): constant right and left wheel speeds, mm/s, each in [-400, 400]."""

    r: float
    l: float  # noqa: E741 -- the paper's name
    name: str = "wheels"

    def __post_init__(self) -> None:
        object.__setattr__(self, "r", check_float("r", self.r, -MAX_WHEEL_SPEED, MAX_WHEEL_SPEED))
        object.__setattr__(self, "l", check_float("l", self.l, -MAX_WHEEL_SPEED, MAX_WHEEL_SPEED))

    @property
    def params(self) -> tuple[float, float]:
        return (self.r, self.l)

    def command(self, sonar: np.ndarray) -> tuple[float, float]:
        return (self.r, self.l)


@dataclass(frozen=True)
class Null:
    """Psi_null: does nothing; the wheels stay at zero."""

    name: str = "null"

    @property
    def params(self) -> tuple[float, float]:
        return (math.nan, math.nan)

    def command(self, sonar: np.ndarray) -> tuple[float, float]:
        return (0.0, 0.0)


@dataclass(frozen=True)
class OpenSpace:
    """Psi_OS: turn toward the longest sonar reading, drive faster the clearer the front is.

    The paper gives no rule; ours (docs/method.md, "Robot, world, controllers") steers toward
    a bearing that averages the sonar headings with weights ``(range / longest) ** sharpness``:
    with a high sharpness that is the longest reading's heading, but it moves smoothly as
    readings change, so two nearly equal readings cannot make the robot dither between them.
    The forward speed is
    ``max_speed * clip((front - stop) / span, 0, 1) * max(cos(bearing), 0)``, with ``front``
    the shortest of the three front sonars: blocked in front, it turns in place.
    """

    max_speed: float = 250.0  # mm/s
    turn_gain: float = 1.5  # rad/s per rad of bearing error
    max_turn: float = 1.0  # rad/s
    stop: float = 0.4  # m of front clearance below which it does not advance
    span: float = 1.5  # m over which the speed rises to max_speed
    sharpness: float = 8.0
    wheelbase: float = RobotSpec().wheelbase
    headings_deg: tuple[float, ...] = RobotSpec().sonar_headings_deg
    name: str = "open_space"

    @property
    def params(self) -> tuple[float, float]:
        return (math.nan, math.nan)

    def command(self, sonar: np.ndarray) -> tuple[float, float]:
        s = np.asarray(sonar, dtype=float)
        weights = (s / s.max()) ** self.sharpness
        bearing = float(np.dot(weights, np.radians(self.headings_deg)) / weights.sum())
        w = max(-self.max_turn, min(self.max_turn, self.turn_gain * bearing))
        front = float(min(s[2], s[3], s[4]))
        clearance = max(0.0, min(1.0, (front - self.stop) / self.span))
        v = self.max_speed * clearance * max(math.cos(bearing), 0.0)
        half = w * self.wheelbase * 1000.0 / 2
        return (_clip_wheel(v + half), _clip_wheel(v - half))


def _clip_wheel(x: float) -> float:
    return max(-MAX_WHEEL_SPEED, min(MAX_WHEEL_SPEED, x))


Controller = Wheels | Null | OpenSpace


def make_controller(name: str, r: float = math.nan, l: float = math.nan) -> Controller:  # noqa: E741
    """Build a controller by name: ``"wheels"`` (needs r, l), ``"null"`` or ``"open_space"``."""
    check_choice("controller", name, CONTROLLERS)
    if name == "wheels":
        return Wheels(r, l)
    return Null() if name == "null" else OpenSpace()
