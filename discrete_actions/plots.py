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


def experience(es, i: int) -> plt.Figure:
    """Experience ``i`` of a recorded set: where the robot went (in a pen drawn without its
    objects, which moved during collection) and its four velocity channels against time."""
    e = es.experience(i)
    samples, pose = e.samples, e.pose
    fig = plt.figure(figsize=(11, 4.2), dpi=80)
    ax = fig.add_axes((0.03, 0.12, 0.3, 0.78))
    s = float(es.meta.get("pen", {}).get("size", 5.0))
    ax.plot([0, s, s, 0, 0], [0, 0, s, s, 0], color="black", lw=2)
    colour = CONTROLLER_COLOURS[e.controller]
    ax.plot(pose[:, 0], pose[:, 1], color=colour, lw=2)
    ax.plot(pose[0, 0], pose[0, 1], "o", color=colour, label="start")
    ax.plot(pose[-1, 0], pose[-1, 1], "s", color=colour, label="end")
    ax.set_xlim(-0.1, s + 0.1)
    ax.set_ylim(-0.1, s + 0.1)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.legend(fontsize=7, loc="upper left")
    params = "" if e.controller != "wheels" else f"(r={e.params[0]:.0f}, l={e.params[1]:.0f})"
    ax.set_title(f"experience {i}: {e.controller}{params}", fontsize=10)
    velocity_panels(fig, samples, es.dt)
    return fig


def velocity_panels(fig: plt.Figure, samples: np.ndarray, dt: float = DT) -> None:
    """The right half of a run picture: wheel speeds above, translational and rotational
    velocity below, against time (notebook 01's panel, notebook 02's experiences)."""
    t = np.arange(len(samples)) * dt
    rows = (
        ("right and left wheel speed (mm/s)", (1, 2), ("right", "left"), (0.42, 0.57, 0.55, 0.33)),
        ("translational (mm/s) and rotational (deg/s) velocity", (3, 4), ("translational", "rotational"),
         (0.42, 0.12, 0.55, 0.33)),
    )  # fmt: skip
    for k, (title, cols, names, rect) in enumerate(rows):
        a = fig.add_axes(rect)
        for c, n, col in zip(cols, names, ("#0072B2", "#D55E00")):
            a.plot(t, samples[:, c], color=col, lw=1, label=n)
        a.axhline(0, color="#cccccc", lw=0.6, zorder=0)
        a.set_title(title, fontsize=9)
        a.legend(fontsize=7, loc="upper right")
        if k == 0:
            a.tick_params(labelbottom=False)
    a.set_xlabel("time (s)")


def dtw_alignment(x: np.ndarray, y: np.ndarray, band: int | None = None, channel: int = 3,
                  names: tuple[str, str] = ("x", "y")) -> plt.Figure:  # fmt: skip
    """How DTW matches two windows (L, d): the two series of one ``channel`` with the matched
    samples joined (left) and the warping path over the cost matrix (right). The path is
    DTW path over all channels (``dtw.path``, as tslearn's), with a Sakoe-Chiba ``band`` if given."""
    from . import dtw

    path, dist = dtw.path(x, y, band)
    euclid = float(np.linalg.norm(x - y))
    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 3.8), dpi=80, gridspec_kw={"width_ratios": [2.2, 1]})
    t = np.arange(len(x))
    gap = 1.2 * (np.ptp(np.r_[x[:, channel], y[:, channel]]) or 1.0)
    for i, j in path[:: max(1, len(path) // 60)]:
        left.plot([i, j], [x[i, channel] + gap, y[j, channel]], color="#bbbbbb", lw=0.7, zorder=1)
    left.plot(t, x[:, channel] + gap, color="#0072B2", lw=2, label=f"{names[0]} (raised by {gap:.2g})")
    left.plot(t, y[:, channel], color="#D55E00", lw=2, label=names[1])
    left.set_xlabel("sample (10 ms each)")
    left.set_ylabel(f"{CHANNELS[channel].replace('_', ' ')} (scaled)")
    left.legend(fontsize=8, loc="upper left")
    left.set_title(f"DTW = {dist:.2f}, Euclidean = {euclid:.2f}  (grey: matched samples)", fontsize=10)
    cost = ((x[:, None, :] - y[None, :, :]) ** 2).sum(axis=-1)
    right.imshow(cost, origin="lower", cmap="Greys", aspect="equal")
    p = np.array(path)
    right.plot(p[:, 1], p[:, 0], color="#D55E00", lw=2)
    if band is not None:
        right.plot(t, t + band, color="#56B4E9", ls="--", lw=1)
        right.plot(t, t - band, color="#56B4E9", ls="--", lw=1)
        right.set_xlim(-0.5, len(y) - 0.5)
        right.set_ylim(-0.5, len(x) - 0.5)
    right.set_xlabel(f"sample of {names[1]}")
    right.set_ylabel(f"sample of {names[0]}")
    right.set_title("warping path over the cost matrix" + ("" if band is None else f" (band {band})"), fontsize=10)
    fig.tight_layout()
    return fig


def all_paths(es, ax: plt.Axes | None = None) -> plt.Axes:
    """Every experience's path in the pen, coloured by controller (true poses, for plots only)."""
    if ax is None:
        _, ax = plt.subplots(figsize=(5.5, 5.5), dpi=80)
    s = float(es.meta.get("pen", {}).get("size", 5.0))
    ax.plot([0, s, s, 0, 0], [0, 0, s, s, 0], color="black", lw=2)
    seen = set()
    for i in range(es.n):
        e = es.experience(i)
        name = e.controller
        ax.plot(e.pose[:, 0], e.pose[:, 1], color=CONTROLLER_COLOURS[name], lw=0.9, alpha=0.8,
                label=None if name in seen else name)  # fmt: skip
        seen.add(name)
    ax.set_xlim(-0.1, s + 0.1)
    ax.set_ylim(-0.1, s + 0.1)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.legend(fontsize=8, loc="upper left", framealpha=0.9)
    ax.set_title(f"Where the robot went in all {es.n} experiences")
    return ax


PIPELINE_STEPS = (
    ("experiences", "120 runs of 3 controllers,\nsensors every 10 ms", "01-02"),
    ("L-sequences", "M windows of L samples,\nscaled channels", "04"),
    ("alphabet", "DTW k-means:\nk centroids", "03-04"),
    ("distinctive\noutcomes", "p(C | P) vs p(C | not P)", "05"),
    ("distinctive\nexperiences", "runs where C is\nover-represented", "06"),
    ("discrete\nactions", "grid of (r, l), KL test,\nsignificant cells", "07"),
)


def pipeline_diagram() -> plt.Figure:
    """The method as one picture: its steps left to right, with the notebook of each."""
    fig, ax = plt.subplots(figsize=(12, 2.6), dpi=80)
    n = len(PIPELINE_STEPS)
    for i, (name, what, nb) in enumerate(PIPELINE_STEPS):
        x = i * 2.0
        ax.add_patch(plt.Rectangle((x, 0.9), 1.6, 1.0, facecolor=OKABE_ITO[i % 7], alpha=0.35, edgecolor="black"))
        ax.text(x + 0.8, 1.4, name, ha="center", va="center", fontsize=10, fontweight="bold")
        ax.text(x + 0.8, 0.55, what, ha="center", va="center", fontsize=8)
        ax.text(x + 0.8, 2.1, f"notebook {nb}", ha="center", va="center", fontsize=8, color="#555555")
        if i < n - 1:
            ax.annotate("", xy=(x + 2.0, 1.4), xytext=(x + 1.6, 1.4), arrowprops={"arrowstyle": "->", "lw": 1.5})
    ax.text(2 * n - 1.1, -0.15, "notebook 08: checked against the simulator's truth and shuffled data",
            ha="right", fontsize=8, color="#555555")  # fmt: skip
    ax.set_xlim(-0.2, 2 * n - 0.2)
    ax.set_ylim(-0.35, 2.4)
    ax.axis("off")
    ax.set_title("The method, step by step (the wheels parameters enter only at the last step)")
    return fig


def planned_paths(tasks, results: dict, n: int = 4) -> plt.Figure:
    """The first ``n`` tasks: the pen, the goal disc and each action set's path (plan notebook,
    ``plan`` command). A path ends with a square where its trial ended."""
    n = min(n, len(tasks))
    fig, axes = plt.subplots(1, n, figsize=(3.6 * n, 3.9), dpi=80, squeeze=False)
    colours = {"learned": "#0072B2", "handcoded": "#009E73", "random": "#D55E00"}
    for k, ax in enumerate(axes[0]):
        task = tasks[k]
        sim = Simulator(seed=task.seed)
        draw_pen(ax, sim, robot=False)
        ax.add_patch(Circle(task.goal, 0.3, facecolor="#F0E442", edgecolor="black", alpha=0.8, zorder=1))
        ax.plot(*task.start[:2], "o", color="black", ms=6, zorder=4)
        for name, trials in results.items():
            t = trials[k]
            ax.plot(t.path[:, 0], t.path[:, 1], color=colours.get(name, "#777777"), lw=1.6, zorder=3,
                    label=f"{name}: {'reached' if t.success else 'missed'} ({t.time:.0f} s)")  # fmt: skip
            ax.plot(*t.path[-1, :2], "s", color=colours.get(name, "#777777"), ms=5, zorder=4)
        ax.legend(fontsize=6.5, loc="upper left", framealpha=0.9)
        ax.set_title(f"task {k}: start (black dot) to goal (yellow)", fontsize=9)
        if k:
            ax.set_ylabel("")
    fig.tight_layout()
    return fig
