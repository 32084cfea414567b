"""Names a person would give a wheel command, and the ground truth the paper lacked.

The simulator knows what a command does: translation (r + l) / 2 and rotation (r - l) / b. A
person watching names (r, l) by the first rule that holds: still (both within 40 mm/s of 0);
backward (both < 0); hard-left (r > 0 > l); hard-right (l > 0 > r); forward
(|r - l| < 0.35 max(r, l)); otherwise forward-left (r > l) or forward-right (r < l).
Remember the convention: r > l turns left.

An action is named twice: from its cells' commands (which restates the parameters), and,
independently, from the velocities its outcome centroid actually measured. Where the two
names agree, the method found what the robot does. (docs/method.md, "Naming (ground truth the
paper did not have)".)
"""

from __future__ import annotations

import math
from collections import Counter

import numpy as np

from .robot import RobotSpec

MOTIONS = ("still", "backward", "hard-left", "hard-right", "forward", "forward-left", "forward-right")
STILL_SPEED = 40.0  # mm/s


def name_command(r: float, l: float) -> str:
    """The motion a person would see for wheel speeds (r, l) in mm/s."""
    if abs(r) <= STILL_SPEED and abs(l) <= STILL_SPEED:
        return "still"
    if r < 0 and l < 0:
        return "backward"
    if r > 0 > l:
        return "hard-left"
    if l > 0 > r:
        return "hard-right"
    if abs(r - l) < 0.35 * max(r, l):
        return "forward"
    return "forward-left" if r > l else "forward-right"


def name_cells(centres: list[tuple[float, float]]) -> tuple[str, float]:
    """Majority name over cell centres (r, l), and the share of cells that have it.

    Give the centres most significant first: a tie goes to the name that comes first.
    """
    names = [name_command(r, l) for r, l in centres]
    counts = Counter(names)
    label = max(counts, key=lambda n: (counts[n], -names.index(n)))
    return label, counts[label] / len(centres)


def name_outcome(translational: float, rotational_deg: float, wheelbase: float = RobotSpec().wheelbase) -> str:
    """Name an outcome from its mean measured velocities (mm/s and deg/s)."""
    half = math.radians(rotational_deg) * wheelbase * 1000.0 / 2
    return name_command(translational + half, translational - half)


def name_centroid(centroid_physical: np.ndarray, wheelbase: float = RobotSpec().wheelbase) -> str:
    """Name a centroid (L, 5) in physical units from its translational and rotational velocity."""
    return name_outcome(float(centroid_physical[:, 3].mean()), float(centroid_physical[:, 4].mean()), wheelbase)
