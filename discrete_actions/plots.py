"""Pictures of the robot, its world and its runs: the pen, trajectories, sensor traces, the
recorded experiences and their commands, planned paths, an animation (paper 2.1, 3.1).

The split with ``figures``: this module draws what the robot did and where (the simulator and
the data it recorded, before any method step); ``figures`` draws the method, its steps and what
it found. Every public function returns the matplotlib ``Figure`` (``animate_run`` an animation)
and takes an ``ax`` when it draws a single panel, so a notebook can place it in a larger figure.
Colours come from the Okabe-Ito palette, which colour-blind readers can tell apart.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import matplotlib.pyplot as plt
import numpy as np
import pymunk
from matplotlib import animation
from matplotlib.figure import SubFigure
from matplotlib.patches import Circle, Polygon

from .experiences import PARAM_RANGE, ExperienceSet
from .robot import CHANNEL_UNITS, CHANNELS, DT, Simulator
from .world import PenSpec

OKABE_ITO = (
    "#E69F00", "#56B4E9", "#009E73", "#F0E442", "#0072B2", "#D55E00", "#CC79A7", "#000000",
)  # fmt: skip
MARKERS = ("o", "s", "^", "D", "v", "P", "X", "*", "<", ">", "h", "p")  # shapes that tell the colours apart too
CONTROLLER_COLOURS = {"wheels": "#0072B2", "null": "#999999", "open_space": "#D55E00"}


def pen(sim: Simulator, ax: plt.Axes | None = None, robot: bool = True, title: str | None = None) -> plt.Figure:
    """The pen of ``sim``: walls, the objects at their current places and (optionally) the robot."""
    fig, ax = axes_or_new(ax, (5.0, 5.0))
    draw_pen(ax, sim, robot)
    if title is not None:
        ax.set_title(title)
    return fig


def axes_or_new(
    ax: plt.Axes | None, size: tuple[float, float], dpi: float | None = None
) -> tuple[plt.Figure, plt.Axes]:
    """``ax``'s figure and ``ax``, or a new figure of ``size`` inches with one axes (how every
    one-panel picture of ``plots`` and ``figures`` takes its ``ax``)."""
    if ax is not None:
        fig = ax.figure  # a SubFigure if ax is in one: return the Figure it belongs to
        return (fig.figure if isinstance(fig, SubFigure) else fig), ax
    fig, ax = plt.subplots(figsize=size, dpi=dpi)
    return fig, ax


def draw_pen(ax: plt.Axes, sim: Simulator, robot: bool = True) -> list:
    """Draw the walls, the objects at their current places and (optionally) the robot on
    ``ax``; returns the objects' patches (``animate_run`` moves them). A building block: the
    picture itself is ``pen``."""
    s = sim.pen.size
    ax.plot([0, s, s, 0, 0], [0, 0, s, s, 0], color="black", lw=2)
    artists = []
    for shape in sim.space.shapes:
        body = _body(shape)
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


def draw_robot(ax: plt.Axes, pose: Sequence[float] | np.ndarray, sim: Simulator, color: str = "#0072B2") -> Polygon:
    """Draw the robot's body at ``pose`` on ``ax``, a notch marking its front; returns its patch."""
    patch = Polygon(_robot_outline(pose, sim), closed=True, facecolor=color, edgecolor="black", alpha=0.8)
    ax.add_patch(patch)
    return patch


def _robot_outline(pose: Sequence[float] | np.ndarray, sim: Simulator) -> np.ndarray:
    x, y, th = pose
    hl, hw = sim.robot.length / 2, sim.robot.width / 2
    local = np.array([[-hl, -hw], [hl, -hw], [hl + 0.08, 0.0], [hl, hw], [-hl, hw]])
    c, s = math.cos(th), math.sin(th)
    return local @ np.array([[c, s], [-s, c]]) + [x, y]


def _body(shape: pymunk.Shape) -> pymunk.Body:
    """The body of a shape in a space (pymunk types it optional: a shape may be made without one)."""
    assert shape.body is not None
    return shape.body


def _shape_patch(ax: plt.Axes, shape: pymunk.Shape, **style) -> Circle | Polygon:
    patch: Circle | Polygon
    if isinstance(shape, pymunk.Circle):
        patch = Circle(_body(shape).position, shape.radius, **style)  # a Vec2d is an (x, y) tuple
    else:
        patch = Polygon([tuple(_body(shape).local_to_world(v)) for v in shape.get_vertices()], closed=True, **style)
    ax.add_patch(patch)
    return patch


def trajectories(
    sim: Simulator, poses: Sequence[np.ndarray], labels: Sequence[str], ax: plt.Axes | None = None
) -> plt.Figure:
    """The pen of ``sim`` and one path per pose array (n x 3), start marked by a dot."""
    fig, ax = axes_or_new(ax, (5.5, 5.5))
    draw_pen(ax, sim, robot=False)
    for i, (pose, label) in enumerate(zip(poses, labels)):
        colour = OKABE_ITO[i % len(OKABE_ITO)]
        ax.plot(pose[:, 0], pose[:, 1], color=colour, lw=2, label=label)
        ax.plot(pose[0, 0], pose[0, 1], "o", color=colour)
        draw_robot(ax, pose[-1], sim, color=colour)
    ax.legend(loc="upper left", fontsize=8, framealpha=0.9)
    ax.set_title("Where the robot went")
    return fig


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
    movable = [s for s in sim.space.shapes if _body(s).body_type == pymunk.Body.DYNAMIC and s.body is not sim.body]
    for t in range(int(round(seconds / DT))):
        if t % every == 0:
            frames.append((sim.pose, [(tuple(_body(s).position), _body(s).angle) for s in movable]))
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


def experience(es: ExperienceSet, i: int) -> plt.Figure:
    """Experience ``i`` of a recorded set: where the robot went (in a pen drawn without its
    objects, which moved during collection) and its four velocity channels against time."""
    e = es.experience(i)
    samples, pose = e.samples, e.pose
    fig = plt.figure(figsize=(11, 4.2), dpi=80)
    ax = fig.add_axes((0.03, 0.12, 0.3, 0.78))
    s = float(es.meta.get("pen", {}).get("size", PenSpec().size))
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


def velocity_panels(fig: plt.Figure, samples: np.ndarray, dt: float = DT) -> plt.Figure:
    """Add the right half of a run picture to ``fig``: wheel speeds above, translational and
    rotational velocity below, against time (notebook 01's panel, notebook 02's experiences)."""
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
    return fig


def all_paths(es: ExperienceSet, ax: plt.Axes | None = None) -> plt.Figure:
    """Every experience's path in the pen, coloured by controller (true poses, for plots only)."""
    fig, ax = axes_or_new(ax, (5.5, 5.5), dpi=80)
    s = float(es.meta.get("pen", {}).get("size", PenSpec().size))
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
    return fig


def parameters(es: ExperienceSet, ax: plt.Axes | None = None) -> plt.Figure:
    """The wheels commands the robot drew, (l, r) as in Figure 1, marked by the name a person
    would give each command (the ground truth the method never sees)."""
    from .naming import MOTIONS, name_command

    fig, ax = axes_or_new(ax, (6.2, 5.2), dpi=80)
    w = es.indices("wheels")
    names = np.array([name_command(r, l) for r, l in es.params[w]])
    for j, motion in enumerate(MOTIONS):
        mine = names == motion
        if np.any(mine):
            ax.scatter(es.params[w][mine, 1], es.params[w][mine, 0], s=30, color=OKABE_ITO[j], edgecolor="black",
                       linewidth=0.4, marker=MARKERS[j], label=f"{motion} ({mine.sum()})")  # fmt: skip
    lo, hi = es.meta.get("param_range", PARAM_RANGE)
    ax.plot([lo, hi], [lo, hi], ls=":", color="#777777", lw=1)
    ax.axhline(0, color="#dddddd", lw=0.8, zorder=0)
    ax.axvline(0, color="#dddddd", lw=0.8, zorder=0)
    ax.set_aspect("equal")
    ax.set_xlabel("left wheel speed l (mm/s)")
    ax.set_ylabel("right wheel speed r (mm/s)")
    ax.set_title(f"The {len(w)} wheels commands, named by what they should do")
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    return fig


def planned_paths(tasks, results: dict, n: int = 4) -> plt.Figure:
    """The first ``n`` tasks: the pen, the goal disc and each action set's path (plan notebook,
    ``plan`` command). A path ends with a square where its trial ended."""
    from .planning import GOAL_RADIUS

    n = min(n, len(tasks))
    fig, axes = plt.subplots(1, n, figsize=(3.6 * n, 3.9), dpi=80, squeeze=False)
    colours = {"learned": "#0072B2", "handcoded": "#009E73", "random": "#D55E00"}
    for k, ax in enumerate(axes[0]):
        task = tasks[k]
        sim = Simulator(seed=task.seed)
        draw_pen(ax, sim, robot=False)
        ax.add_patch(Circle(task.goal, GOAL_RADIUS, facecolor="#F0E442", edgecolor="black", alpha=0.8, zorder=1))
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


def lattice_plan(lattice, problem, steps, ax: plt.Axes | None = None, trial=None) -> plt.Figure:
    """Notebook 11: the pen of the task, the lattice's cell centres, the goal cells, the
    planned lattice path (``symbols.Solution.steps``, arrows) and, if given, the driven path
    of ``trial`` (a ``symbols.Trial``)."""
    fig, ax = axes_or_new(ax, (4.6, 4.6))
    xs = [lattice.centre(i, j) for i in range(lattice.n) for j in range(lattice.n)]
    ax.plot(*np.array(xs).T, ".", color="#999999", ms=3, zorder=1)
    goal = np.array([lattice.centre(p[0], p[1]) for p in problem.goal])
    ax.plot(*goal.T, "s", color="#F0E442", mec="black", ms=7, zorder=2, label="goal cells")
    if steps:
        pts = np.array([lattice.centre(*steps[0][1][:2])] + [lattice.centre(*s[2][:2]) for s in steps])
        ax.plot(*pts.T, "-o", color="#CC79A7", lw=2, ms=4, zorder=3, label=f"plan ({len(steps)} steps)")
    if trial is not None:
        what = f"driven: {'reached' if trial.success else 'missed'} ({trial.time:.0f} s, {trial.bumps} bumps)"
        ax.plot(trial.path[:, 0], trial.path[:, 1], color="#0072B2", lw=1.4, zorder=4, label=what)
    ax.legend(fontsize=7, loc="upper left", framealpha=0.9)
    return fig


def animate_path(sim: Simulator, path: np.ndarray, every: int = 50, title: str = "") -> animation.FuncAnimation:
    """Replay a driven ``path`` ((n, 3) poses every 10 ms) in ``sim``'s pen, one frame per
    ``every`` ticks (the discs are drawn where they started)."""
    fig, ax = plt.subplots(figsize=(4.0, 4.0), dpi=60)
    draw_pen(ax, sim, robot=False)
    frames = path[::every]
    robot = draw_robot(ax, frames[0], sim)
    (line,) = ax.plot([], [], color="#0072B2", lw=1)
    ax.set_title(title, fontsize=9)
    plt.close(fig)

    def update(k: int):
        robot.set_xy(_robot_outline(frames[k], sim))
        line.set_data(frames[: k + 1, 0], frames[: k + 1, 1])
        return [robot, line]

    return animation.FuncAnimation(fig, update, frames=len(frames), interval=every * DT * 1000, blit=False)
