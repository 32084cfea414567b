"""Plotting verbs for the notebooks: the pen, trajectories, sensor traces, an animation.

Plotting chores live here so that a notebook cell shows the idea in a line or two. Colours come
from the Okabe-Ito palette, which colour-blind readers can tell apart.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import matplotlib.pyplot as plt
import numpy as np
import pymunk
from matplotlib import animation
from matplotlib.patches import Circle, Polygon

from .robot import CHANNEL_UNITS, CHANNELS, DT, Simulator

OKABE_ITO = (
    "#E69F00", "#56B4E9", "#009E73", "#F0E442", "#0072B2", "#D55E00", "#CC79A7", "#000000",
)  # fmt: skip
CONTROLLER_COLOURS = {"wheels": "#0072B2", "null": "#999999", "open_space": "#D55E00"}


def draw_pen(ax: plt.Axes, sim: Simulator, robot: bool = True) -> list:
    """Draw the walls, the objects at their current places and (optionally) the robot."""
    s = sim.pen.size
    ax.plot([0, s, s, 0, 0], [0, 0, s, s, 0], color="black", lw=2)
    artists = []
    for shape in sim.space.shapes:
        body = shape.body
        if body.body_type != pymunk.Body.DYNAMIC or body is sim.body:
            continue
        heavy = body.mass >= 10.0  # too heavy to push: where the robot gets stuck
        face = "#555555" if heavy else "#bbbbbb"
        artists.append(_shape_patch(ax, shape, facecolor=face, edgecolor="#333333"))
    if robot:
        artists.append(draw_robot(ax, sim.pose, sim))
    ax.set_xlim(-0.1, s + 0.1)
    ax.set_ylim(-0.1, s + 0.1)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    return artists


def draw_robot(ax: plt.Axes, pose: Sequence[float], sim: Simulator, color: str = "#0072B2") -> Polygon:
    """The robot's 500 x 400 mm body at ``pose`` with a notch marking its front."""
    patch = Polygon(_robot_outline(pose, sim), closed=True, facecolor=color, edgecolor="black", alpha=0.8)
    ax.add_patch(patch)
    return patch


def _robot_outline(pose: Sequence[float], sim: Simulator) -> np.ndarray:
    x, y, th = pose
    hl, hw = sim.robot.length / 2, sim.robot.width / 2
    local = np.array([[-hl, -hw], [hl, -hw], [hl + 0.08, 0.0], [hl, hw], [-hl, hw]])
    c, s = math.cos(th), math.sin(th)
    return local @ np.array([[c, s], [-s, c]]) + [x, y]


def _shape_patch(ax: plt.Axes, shape: pymunk.Shape, **style):
    if isinstance(shape, pymunk.Circle):
        patch = Circle(tuple(shape.body.position), shape.radius, **style)
    else:
        patch = Polygon([tuple(shape.body.local_to_world(v)) for v in shape.get_vertices()], closed=True, **style)
    ax.add_patch(patch)
    return patch


def trajectories(
    sim: Simulator, poses: Sequence[np.ndarray], labels: Sequence[str], ax: plt.Axes | None = None
) -> plt.Axes:
    """Draw the pen of ``sim`` and one path per pose array (n x 3), start marked by a dot."""
    if ax is None:
        _, ax = plt.subplots(figsize=(5.5, 5.5))
    draw_pen(ax, sim, robot=False)
    for i, (pose, label) in enumerate(zip(poses, labels)):
        colour = OKABE_ITO[i % len(OKABE_ITO)]
        ax.plot(pose[:, 0], pose[:, 1], color=colour, lw=2, label=label)
        ax.plot(pose[0, 0], pose[0, 1], "o", color=colour)
        draw_robot(ax, pose[-1], sim, color=colour)
    ax.legend(loc="upper left", fontsize=8, framealpha=0.9)
    ax.set_title("Where the robot went")
    return ax


def traces(samples: np.ndarray, title: str = "Sensor traces", sonar: np.ndarray | None = None) -> plt.Figure:
    """The five recorded channels (and optionally the sonars) of one run against time."""
    n = len(CHANNELS) + (sonar is not None)
    fig, axes = plt.subplots(n, 1, figsize=(8, 1.5 * n), sharex=True)
    t = np.arange(len(samples)) * DT
    for ax, name, unit, col in zip(axes, CHANNELS, CHANNEL_UNITS, samples.T):
        ax.plot(t, col, color="#0072B2", lw=1)
        ax.set_ylabel(f"{name.replace('_', ' ')}\n({unit})", fontsize=8)
    if sonar is not None:
        for j, colour in zip(range(sonar.shape[1]), OKABE_ITO):
            axes[-1].plot(t, sonar[:, j], color=colour, lw=1, label=f"sonar {j}")
        axes[-1].set_ylabel("sonar (m)", fontsize=8)
        axes[-1].legend(ncol=7, fontsize=6, loc="upper right")
    axes[-1].set_xlabel("time (s)")
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def animate_run(sim: Simulator, r: float, l: float, seconds: float = 8.0, every: int = 20) -> animation.FuncAnimation:
    """Run wheels(r, l) on ``sim`` and return an animation of the pen (one frame per ``every`` ticks)."""
    frames = []
    movable = [s for s in sim.space.shapes if s.body.body_type == pymunk.Body.DYNAMIC and s.body is not sim.body]
    for t in range(int(round(seconds / DT))):
        if t % every == 0:
            frames.append((sim.pose, [(tuple(s.body.position), s.body.angle) for s in movable]))
        sim.step(r, l)
    fig, ax = plt.subplots(figsize=(4.0, 4.0), dpi=60)  # small frames: the notebook embeds them
    patches = draw_pen(ax, sim, robot=False)
    robot = draw_robot(ax, frames[0][0], sim)
    (path,) = ax.plot([], [], color="#0072B2", lw=1)
    ax.set_title(f"wheels(r={r:g}, l={l:g}) mm/s")
    plt.close(fig)
    xs, ys = [], []

    def update(k: int):
        pose, objects = frames[k]
        robot.set_xy(_robot_outline(pose, sim))
        xs.append(pose[0])
        ys.append(pose[1])
        path.set_data(xs[: k + 1], ys[: k + 1])
        for patch, shape, (pos, angle) in zip(patches, movable, objects):
            if isinstance(patch, Circle):
                patch.center = pos
            else:
                c, s = math.cos(angle), math.sin(angle)
                verts = np.array([tuple(v) for v in shape.get_vertices()])
                patch.set_xy(verts @ np.array([[c, s], [-s, c]]) + pos)
        return [robot, path, *patches]

    return animation.FuncAnimation(fig, update, frames=len(frames), interval=every * DT * 1000, blit=False)
