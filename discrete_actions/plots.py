"""Pictures of the robot, its world and its runs: the pen, trajectories, sensor traces, the
recorded experiences and their commands, planned paths, an animation (paper 2.1, 3.1).

The split with ``figures``: this module draws what the robot did and where (the simulator and
the data it recorded, before any method step); ``figures`` draws the method, its steps and what
it found. Every public function returns the matplotlib ``Figure`` (``animate_run`` an animation)
and takes an ``ax`` when it draws a single panel, so a notebook can place it in a larger figure.
Colours, markers and sizes come from ``style`` (a motion name has one colour everywhere).
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence

import matplotlib.pyplot as plt
import numpy as np
import pymunk
from matplotlib import animation
from matplotlib.figure import SubFigure
from matplotlib.patches import Circle, Polygon

from . import style
from .experiences import PARAM_RANGE, ExperienceSet
from .naming import MOTIONS
from .robot import CHANNEL_UNITS, CHANNELS, DT, RobotSpec, Simulator
from .world import PenSpec

# The palette's names as older callers import them; their one home is ``style``.
OKABE_ITO, MARKERS, CONTROLLER_COLOURS = style.OKABE_ITO, style.MARKERS, style.CONTROLLER_COLOURS


def pen(sim: Simulator, ax: plt.Axes | None = None, robot: bool = True, title: str | None = None) -> plt.Figure:
    """The pen of ``sim``: walls, the objects at their current places and (optionally) the robot."""
    alone = ax is None
    fig, ax = axes_or_new(ax, (5.0, 5.0))
    draw_pen(ax, sim, robot)
    if title is not None:
        ax.set_title(title, fontsize=style.TEXT)
    if alone:
        fig.tight_layout()
    return fig


def axes_or_new(
    ax: plt.Axes | None, size: tuple[float, float], dpi: float | None = None
) -> tuple[plt.Figure, plt.Axes]:
    """``ax``'s figure and ``ax``, or a new figure of ``size`` inches with one axes (how every
    one-panel picture of ``plots`` and ``figures`` takes its ``ax``)."""
    if ax is not None:
        fig = ax.figure  # a SubFigure if ax is in one: return the Figure it belongs to
        return (fig.figure if isinstance(fig, SubFigure) else fig), ax
    fig, ax = plt.subplots(figsize=size, dpi=style.DPI if dpi is None else dpi)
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


def _line_colours(labels: Sequence[str]) -> list[str]:
    """A colour per label: a label that starts with a motion name (``naming.MOTIONS``) or is a
    controller's name takes its colour from ``style``; the others take ``style.OTHER_COLOURS``,
    which no motion uses (a reader must not take them for one)."""
    named: list[str | None] = []
    for label in labels:
        word = str(label).split(" ")[0].rstrip(":,;")
        named.append(style.motion_colour(word) if word in MOTIONS else style.CONTROLLER_COLOURS.get(word))
    free = iter(list(style.OTHER_COLOURS) * len(labels))
    return [c if c is not None else next(free) for c in named]


def trajectories(
    sim: Simulator,
    poses: Sequence[np.ndarray],
    labels: Sequence[str],
    ax: plt.Axes | None = None,
    colours: Sequence[str] | None = None,
) -> plt.Figure:
    """The pen of ``sim`` and one path per pose array (n x 3), start marked by a dot. A label
    that starts with a motion name (``forward-left (180, 60)``) is drawn in that motion's colour
    unless ``colours`` are given."""
    alone = ax is None
    fig, ax = axes_or_new(ax, (8.4, 5.4))
    draw_pen(ax, sim, robot=False)
    colours = _line_colours(labels) if colours is None else list(colours)
    for pose, label, colour in zip(poses, labels, colours):
        ax.plot(pose[:, 0], pose[:, 1], color=colour, lw=2, label=label)
        ax.plot(pose[0, 0], pose[0, 1], "o", color=colour)
        draw_robot(ax, pose[-1], sim, color=colour)
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=style.SMALL, borderaxespad=0,
              title="start: dot; end: robot", title_fontsize=style.SMALL)  # fmt: skip
    ax.set_title("Where the robot went", fontsize=style.TEXT)
    if alone:
        fig.tight_layout()
    return fig


def sonar_names(spec: RobotSpec | None = None) -> list[str]:
    """Each sonar's heading as a reader needs it: ``sonar 3: 0\u00b0 (front)``; positive turns
    left (paper 3.1's seven sonars)."""
    spec = RobotSpec() if spec is None else spec
    out = []
    for j, h in enumerate(spec.sonar_headings_deg):
        side = "front" if h == 0 else ("left" if h > 0 else "right")
        out.append(f"sonar {j}: {h:+.0f}\u00b0 ({side})" if h else f"sonar {j}: 0\u00b0 (front)")
    return out


def traces(samples: np.ndarray, title: str = "Sensor traces", sonar: np.ndarray | None = None) -> plt.Figure:
    """The five recorded channels (and optionally the sonars, each named by its heading) of one
    run against time."""
    n = len(CHANNELS) + (sonar is not None)
    ratios = [1.0] * len(CHANNELS) + [1.8] * (sonar is not None)  # the sonars' panel holds seven lines
    fig, axes = plt.subplots(n, 1, figsize=(9.6, 1.5 * sum(ratios) + 0.6), sharex=True, dpi=style.DPI,
                             gridspec_kw={"height_ratios": ratios})  # fmt: skip
    t = np.arange(len(samples)) * DT
    for ax, name, unit, col in zip(axes, CHANNELS, CHANNEL_UNITS, samples.T):
        ax.plot(t, col, color="#0072B2", lw=1)
        ax.set_ylabel(f"{name.replace('_', ' ')}\n({unit})", fontsize=style.SMALL)
    if sonar is not None:
        names = sonar_names()
        others = iter([c for c in style.OKABE_ITO if c != "#000000"] * sonar.shape[1])
        for j in range(sonar.shape[1]):
            name = names[j] if j < len(names) else f"sonar {j}"
            front = name.endswith("(front)")  # black and thicker: the one a reader looks for first
            axes[-1].plot(t, sonar[:, j], color="black" if front else next(others), lw=2.0 if front else 1.0,
                          label=name)  # fmt: skip
        axes[-1].set_ylabel("sonar (m)", fontsize=style.SMALL)
        axes[-1].legend(fontsize=style.SMALL, loc="lower left", bbox_to_anchor=(1.01, 0.0), borderaxespad=0,
                        title="heading (+ = left)", title_fontsize=style.SMALL)  # fmt: skip
    axes[-1].set_xlabel("time (s)")
    fig.suptitle(title, fontsize=style.TITLE)
    fig.tight_layout()
    return fig


def animate_run(sim: Simulator, r: float, l: float, seconds: float = 8.0, every: int = 20) -> animation.FuncAnimation:
    """Run wheels(r, l) on ``sim`` and return an animation of the pen (one frame per ``every``
    ticks), the robot time stamped on each frame."""
    frames = []
    movable = [s for s in sim.space.shapes if _body(s).body_type == pymunk.Body.DYNAMIC and s.body is not sim.body]
    for t in range(int(round(seconds / DT))):
        if t % every == 0:
            frames.append((sim.pose, [(tuple(_body(s).position), _body(s).angle) for s in movable]))
        sim.step(r, l)
    # 4.8 in at 100 dpi: 480 px frames, legible on a projector and still small to embed.
    fig, ax = plt.subplots(figsize=(4.8, 4.8), dpi=style.DPI)
    from .naming import name_command

    patches = draw_pen(ax, sim, robot=False)
    motion = name_command(r, l)  # the robot and its path in its motion's colour, as in every figure
    colour = style.motion_colour(motion)
    robot = draw_robot(ax, frames[0][0], sim, color=colour)
    (path,) = ax.plot([], [], color=colour, lw=1.5)
    ax.set_title(f"wheels(r={r:g}, l={l:g}) mm/s: {motion}", fontsize=style.TEXT)
    clock = ax.text(0.03, 0.97, "t = 0.0 s", transform=ax.transAxes, ha="left", va="top", fontsize=style.TEXT,
                    bbox={"facecolor": "white", "edgecolor": "none", "alpha": 0.8})  # fmt: skip
    fig.tight_layout()
    plt.close(fig)

    def update(k: int):
        pose, objects = frames[k]
        robot.set_xy(_robot_outline(pose, sim))
        path.set_data([f[0][0] for f in frames[: k + 1]], [f[0][1] for f in frames[: k + 1]])
        clock.set_text(f"t = {k * every * DT:.1f} s")
        for patch, shape, (pos, angle) in zip(patches, movable, objects):
            if isinstance(patch, Circle):
                patch.center = pos
            else:
                c, s = math.cos(angle), math.sin(angle)
                verts = np.array([tuple(v) for v in shape.get_vertices()])
                patch.set_xy(verts @ np.array([[c, s], [-s, c]]) + pos)
        return [robot, path, clock, *patches]

    return animation.FuncAnimation(fig, update, frames=len(frames), interval=every * DT * 1000, blit=False)


def experience(es: ExperienceSet, i: int) -> plt.Figure:
    """Experience ``i`` of a recorded set: where the robot went (in a pen drawn without its
    objects, which moved during collection) and its velocity channels against time, each unit
    on its own axes."""
    e = es.experience(i)
    samples, pose = e.samples, e.pose
    fig = plt.figure(figsize=(9.6, 5.4), dpi=style.DPI)
    ax = fig.add_axes(PEN_RECT)
    s = float(es.meta.get("pen", {}).get("size", PenSpec().size))
    ax.plot([0, s, s, 0, 0], [0, 0, s, s, 0], color="black", lw=2)
    colour = style.CONTROLLER_COLOURS[e.controller]
    ax.plot(pose[:, 0], pose[:, 1], color=colour, lw=2)
    ax.plot(pose[0, 0], pose[0, 1], "o", color=colour, label="start")
    ax.plot(pose[-1, 0], pose[-1, 1], "s", color=colour, label="end")
    ax.set_xlim(-0.1, s + 0.1)
    ax.set_ylim(-0.1, s + 0.1)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.legend(fontsize=style.SMALL, loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=2)
    params = "" if e.controller != "wheels" else f"(r={e.params[0]:.0f}, l={e.params[1]:.0f})"
    ax.set_title(f"experience {i}: {e.controller}{params}", fontsize=style.TEXT)
    velocity_panels(fig, samples, es.dt)
    return fig


PEN_RECT = (0.07, 0.22, 0.32, 0.66)  # where a run picture (9.6 x 5.4 in) draws its pen; velocity_panels the rest


def velocity_panels(fig: plt.Figure, samples: np.ndarray, dt: float = DT) -> plt.Figure:
    """Add the right half of a run picture to ``fig``: wheel speeds, translational velocity and
    rotational velocity against time, one unit per axes, on one time axis (notebook 01's panel,
    notebook 02's experiences)."""
    t = np.arange(len(samples)) * dt
    rows = (
        ("wheel speeds (mm/s)", (1, 2), ("right", "left"), (0.55, 0.66, 0.32, 0.24)),
        ("translational (mm/s)", (3,), ("translational",), (0.55, 0.39, 0.32, 0.24)),
        ("rotational (deg/s)", (4,), ("rotational",), (0.55, 0.12, 0.32, 0.24)),
    )
    first = None
    for k, (label, cols, names, rect) in enumerate(rows):
        a = fig.add_axes(rect, sharex=first)
        first = first or a
        for c, n, col in zip(cols, names, style.SERIES if len(cols) > 1 else ("#333333",)):
            a.plot(t, samples[:, c], color=col, lw=1, label=n)
        a.axhline(0, color="#cccccc", lw=0.6, zorder=0)
        a.set_ylabel(label.replace(" (", "\n("), fontsize=style.SMALL)
        if len(cols) > 1:
            a.legend(fontsize=style.SMALL, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0)
        if k < len(rows) - 1:
            a.tick_params(labelbottom=False)
    a.set_xlabel("time (s)")
    return fig


def all_paths(es: ExperienceSet, ax: plt.Axes | None = None) -> plt.Figure:
    """Every experience's path in the pen, coloured by controller (true poses, for plots only)."""
    alone = ax is None
    fig, ax = axes_or_new(ax, (7.2, 5.4))
    s = float(es.meta.get("pen", {}).get("size", PenSpec().size))
    ax.plot([0, s, s, 0, 0], [0, 0, s, s, 0], color="black", lw=2)
    seen = set()
    for i in range(es.n):
        e = es.experience(i)
        name = e.controller
        ax.plot(e.pose[:, 0], e.pose[:, 1], color=style.CONTROLLER_COLOURS[name], lw=0.9, alpha=0.8,
                label=None if name in seen else name)  # fmt: skip
        seen.add(name)
    ax.set_xlim(-0.1, s + 0.1)
    ax.set_ylim(-0.1, s + 0.1)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.legend(fontsize=style.SMALL, loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0,
              title="controller", title_fontsize=style.SMALL)  # fmt: skip
    ax.set_title(f"Where the robot went in all {es.n} experiences", fontsize=style.TEXT)
    if alone:
        fig.tight_layout()
    return fig


def parameters(es: ExperienceSet, ax: plt.Axes | None = None) -> plt.Figure:
    """The wheels commands the robot drew, (l, r) as in Figure 1, marked by the name a person
    would give each command (the ground truth the method never sees), in that name's colour."""
    from .naming import name_command

    alone = ax is None
    fig, ax = axes_or_new(ax, (7.6, 5.4))
    w = es.indices("wheels")
    names = np.array([name_command(r, l) for r, l in es.params[w]])
    for j, motion in enumerate(MOTIONS):
        mine = names == motion
        if np.any(mine):
            ax.scatter(es.params[w][mine, 1], es.params[w][mine, 0], s=34, color=style.motion_colour(motion),
                       edgecolor="black", linewidth=0.4, marker=style.MARKERS[j],
                       label=f"{motion} ({mine.sum()})")  # fmt: skip
    lo, hi = es.meta.get("param_range", PARAM_RANGE)
    ax.plot([lo, hi], [lo, hi], ls=":", color="#777777", lw=1)
    ax.axhline(0, color="#dddddd", lw=0.8, zorder=0)
    ax.axvline(0, color="#dddddd", lw=0.8, zorder=0)
    ax.set_aspect("equal")
    ax.set_xlabel("left wheel speed l (mm/s)")
    ax.set_ylabel("right wheel speed r (mm/s)")
    ax.set_title(f"The {len(w)} wheels commands,\nnamed by what they should do", fontsize=style.TEXT)
    ax.legend(fontsize=style.SMALL, loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0,
              title="motion (runs)", title_fontsize=style.SMALL)  # fmt: skip
    if alone:
        fig.tight_layout()
    return fig


def planned_paths(tasks, results: dict, n: int = 4) -> plt.Figure:
    """The first ``n`` tasks: the pen, the goal disc and each action set's path (plan notebook,
    ``plan`` command). A path ends with a square where its trial ended; the legend sits below
    each pen, clear of the start and the goal."""
    from .planning import GOAL_RADIUS

    n = min(n, len(tasks))
    sets = max(1, len(results))
    # A fixed layout in inches: square pens, two to a row, room above each for its title lines
    # and below them all for the legend.
    cols, rows = min(n, 2), math.ceil(n / 2)
    side, gap, left, bottom, title = 3.6, 0.35, 0.75, 1.45, 0.3 + 0.2 * (1 + sets)
    width = left + cols * side + (cols - 1) * gap + 0.2
    height = bottom + rows * (side + title) + (rows - 1) * 0.45
    fig, grid = plt.subplots(rows, cols, figsize=(width, height), dpi=style.DPI, squeeze=False, sharex=True,
                             sharey=True)  # fmt: skip
    fig.subplots_adjust(left=left / width, right=1 - 0.2 / width, bottom=bottom / height, top=1 - title / height,
                        wspace=gap / side, hspace=(title + 0.45) / side)  # fmt: skip
    for ax in grid.flat[n:]:
        ax.axis("off")
    axes = grid.reshape(1, -1)[:, :n]
    colours = {"learned": "#0072B2", "handcoded": "#009E73", "random": "#D55E00"}
    for k, ax in enumerate(axes[0]):
        task = tasks[k]
        sim = Simulator(seed=task.seed)
        draw_pen(ax, sim, robot=False)
        ax.add_patch(Circle(task.goal, GOAL_RADIUS, facecolor=style.YELLOW, edgecolor="black", alpha=0.8, zorder=1,
                            label="goal"))  # fmt: skip
        ax.plot(*task.start[:2], "o", color="black", ms=7, zorder=4, label="start")
        lines = [f"task {k}"]
        for name, trials in results.items():
            t = trials[k]
            ax.plot(t.path[:, 0], t.path[:, 1], color=colours.get(name, "#777777"), lw=1.8, zorder=3, label=name)
            ax.plot(*t.path[-1, :2], "s", color=colours.get(name, "#777777"), ms=6, zorder=4)
            lines.append(f"{name}: {'reached' if t.success else 'missed'} ({t.time:.0f} s)")
        ax.set_title("\n".join(lines), fontsize=style.TEXT)
        if k:
            ax.set_ylabel("")
    # One legend for every pen, below them: it hides no start, goal or path.
    handles, labels = axes[0, 0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=min(len(labels), 3), fontsize=style.SMALL,
               title="the end of a path: a square", title_fontsize=style.SMALL)  # fmt: skip
    return fig


DRIVEN = style.OTHER_COLOURS[1]  # a driven path of several actions: a colour no motion uses


def operator_style(name: str, k: int = 0, centroid: int | None = None) -> dict:
    """``color``, ``marker`` and ``label`` of lattice operator ``k``, named ``name`` (an
    action's name, ``forward-left (C3)``, or its PDDL name, ``forward-left-c3``): the colour of
    the motion name it starts with and the marker of its ``centroid`` (default: the one its name
    gives, else ``k``), as in every figure; an operator that names no motion (a hand-coded
    ``turn-left``) takes the ``k``-th of ``style.OTHER_COLOURS`` other than ``DRIVEN``."""
    key = re.sub(r"[^a-z0-9]+", "-", name.lower()).strip("-")  # symbols.pddl_name's form
    motion = next((m for m in sorted(MOTIONS, key=len, reverse=True) if key == m or key.startswith(m + "-")), None)
    if centroid is None or centroid < 0:
        found = re.search(r"-c(\d+)$", key)
        centroid = int(found.group(1)) if found else None
    others = [c for c in style.OTHER_COLOURS if c != DRIVEN]
    colour = style.motion_colour(motion) if motion else others[k % len(others)]
    label = f"step: {motion or name}" + ("" if centroid is None else f" (C{centroid})")
    return {"color": colour, "marker": style.centroid_marker(k if centroid is None else centroid), "label": label}


def practice_outcomes(practice, action: str, sonar: int = 3, ax: plt.Axes | None = None) -> plt.Figure:
    """Notebook 11: ``action``'s practice runs (``practice.Practice``) against one sonar's
    range at the start (default 3, the front one), moving runs in the action's motion colour
    and blocked ones in grey with a cross, jittered vertically so that runs at one range stay
    apart. A precondition is a threshold on such a picture (``preconditions``)."""
    fig, ax = axes_or_new(ax, (7.0, 3.0))
    a = practice.action_index(action)
    mine = practice.action == a
    jitter = np.random.default_rng(0).uniform(-0.2, 0.2, practice.n)  # only where the points sit
    for blocked, colour, marker, label in ((False, style.motion_colour(action), "o", "moves"),
                                           (True, style.UNNAMED, "x", "blocked")):  # fmt: skip
        sel = mine & (practice.blocked == blocked)
        ax.plot(practice.context[sel, sonar], jitter[sel] + blocked, marker, color=colour, ms=5, alpha=0.7,
                linestyle="none", label=f"{label} ({int(sel.sum())} runs)")  # fmt: skip
    ax.set_yticks([0, 1], ["moves", "blocked"])
    ax.set_ylim(-0.5, 1.5)
    names = sonar_names()
    ax.set_xlabel(f"{names[sonar] if sonar < len(names) else f'sonar {sonar}'} range at the start (m)",
                  fontsize=style.TEXT)  # fmt: skip
    ax.set_xscale("log")
    ax.tick_params(labelsize=style.SMALL)
    ax.set_title(f"{action}'s practice runs", fontsize=style.TITLE)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=style.SMALL, frameon=False)
    fig.tight_layout()
    return fig


def lattice_plan(lattice, problem, steps, ax: plt.Axes | None = None, trial=None, sim: Simulator | None = None,
                 models=None) -> plt.Figure:  # fmt: skip
    """Notebook 11: the lattice's cell centres, the goal cells, the cells where a learned
    precondition refuses some move (if ``problem`` has preconditions), the planned lattice path
    (``symbols.Solution.steps``: each step a segment in its action's motion colour, ending in
    its centroid's marker) and, if given, the driven path of ``trial`` (a ``symbols.Trial``).
    ``models`` (the problem's ``planning.ActionModel`` list) give each step its centroid.
    Without ``ax`` it draws ``sim``'s pen in a figure of its own; the legend sits right of the
    pen, clear of the data."""
    alone = ax is None
    fig, ax = axes_or_new(ax, (7.4, 5.0))
    if sim is not None:
        draw_pen(ax, sim, robot=False)
    xs = np.array([lattice.centre(i, j) for i in range(lattice.n) for j in range(lattice.n)])
    ax.plot(*xs.T, ".", color=style.NOT_SELECTED, ms=4, zorder=1, label="cell centres")
    if problem.clear is not None:
        # per cell, the share of (action, heading) moves the learned preconditions refuse
        refused, moves = np.zeros((lattice.n, lattice.n)), np.zeros((lattice.n, lattice.n))
        for a in range(len(problem.names)):
            for p in lattice.all_poses():
                if problem.successors(a, p) is not None:
                    moves[p[0], p[1]] += 1
                    refused[p[0], p[1]] += p not in problem.clear[a]
        share = np.divide(refused, moves, out=np.zeros_like(refused), where=moves > 0)
        ii, jj = np.nonzero(share > 0)
        if len(ii):
            pts = np.array([lattice.centre(i, j) for i, j in zip(ii, jj)])
            ax.scatter(pts[:, 0], pts[:, 1], s=20 + 100 * share[ii, jj], marker="x", color="#555555", linewidth=1.2,
                       zorder=2, label="a precondition refuses\nmoves here (size: share)")  # fmt: skip
    goal = np.array([lattice.centre(p[0], p[1]) for p in problem.goal])
    ax.plot(*goal.T, "s", color=style.YELLOW, mec="black", ms=8, zorder=2, label="goal cells")
    start = lattice.centre(*problem.start[:2])
    ax.plot(*start, "o", color="black", ms=7, zorder=5, label="start")
    shown: set[int] = set()
    for a, frm, to in steps or ():
        look = operator_style(problem.names[a], a, None if models is None else models[a].centroid)
        (x0, y0), (x1, y1) = lattice.centre(*frm[:2]), lattice.centre(*to[:2])
        ax.plot([x0, x1], [y0, y1], "-", color=look["color"], lw=2.2, zorder=3)
        ax.plot(x1, y1, look["marker"], color=look["color"], mec="black", mew=0.5, ms=8, zorder=4,
                label=None if a in shown else look["label"])  # fmt: skip
        shown.add(a)
    if trial is not None:
        ax.plot(trial.path[:, 0], trial.path[:, 1], color=DRIVEN, lw=1.4, zorder=4, label="driven path")
    planned = "no plan" if steps is None else f"a plan of {len(steps)} steps"
    title = planned
    if trial is not None:
        done = "reached" if trial.success else "missed"
        title += f"; driven: {done} ({trial.time:.0f} s, {trial.bumps} bumps)"
    ax.set_title(title, fontsize=style.TEXT)
    ax.legend(fontsize=style.SMALL, loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0)
    if alone:
        fig.tight_layout()
    return fig


def animate_path(
    sim: Simulator, path: np.ndarray, every: int = 50, title: str = "", goal: tuple[float, float] | None = None
) -> animation.FuncAnimation:
    """Replay a driven ``path`` ((n, 3) poses every 10 ms) in ``sim``'s pen, one frame per
    ``every`` ticks and the last pose, each time stamped as in ``animate_run`` (the discs are
    drawn where they started; ``goal``, if given, as its disc)."""
    from .planning import GOAL_RADIUS

    ticks = list(range(0, len(path), every))
    if ticks[-1] != len(path) - 1:
        ticks.append(len(path) - 1)  # the last frame shows where the drive ended
    frames = path[ticks]
    fig, ax = plt.subplots(figsize=(4.8, 4.8), dpi=style.DPI)
    draw_pen(ax, sim, robot=False)
    if goal is not None:
        ax.add_patch(Circle(goal, GOAL_RADIUS, facecolor=style.YELLOW, edgecolor="black", alpha=0.8, zorder=1))
    robot = draw_robot(ax, frames[0], sim, color=DRIVEN)
    (line,) = ax.plot([], [], color=DRIVEN, lw=1.5)
    ax.set_title(title, fontsize=style.TEXT)
    clock = ax.text(0.03, 0.97, "t = 0.0 s", transform=ax.transAxes, ha="left", va="top", fontsize=style.TEXT,
                    bbox={"facecolor": "white", "edgecolor": "none", "alpha": 0.8})  # fmt: skip
    fig.tight_layout()
    plt.close(fig)

    def update(k: int):
        robot.set_xy(_robot_outline(frames[k], sim))
        line.set_data(frames[: k + 1, 0], frames[: k + 1, 1])
        clock.set_text(f"t = {ticks[k] * DT:.1f} s")
        return [robot, line, clock]

    return animation.FuncAnimation(fig, update, frames=len(frames), interval=every * DT * 1000, blit=False)
