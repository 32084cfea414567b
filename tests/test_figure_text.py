"""Every public picture is legible from the back of a room (issue #18, "Figures for a room").

Each public function of ``figures``, ``plots`` and ``study_panel`` and each panel of
``widgets`` is found by introspection and drawn on a small planted data set; a function that
has no recipe here fails the test, so a new picture cannot slip past. Every figure it draws
must have: a resolution of at least ``style.DPI``; a width of at most ``style.MAX_WIDTH``
(so that JupyterLab shows it at its own size); no text under ``style.MIN_FONT`` points
(measured in pixels at the figure's own dpi, which is what a saved or shown PNG has); every
text, legend and axes inside the figure (nothing clipped); each legend clear of every axes'
data area; no pale (yellow) line on white.
"""

from __future__ import annotations

import colorsys
import inspect
from types import SimpleNamespace

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.backends.backend_agg import FigureCanvasAgg  # noqa: E402
from matplotlib.colors import to_rgb  # noqa: E402
from matplotlib.legend import Legend  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.text import Text  # noqa: E402

from discrete_actions import figures, planning, plots, study, study_panel, style, symbols, widgets  # noqa: E402
from discrete_actions import preconditions as pc  # noqa: E402
from discrete_actions.naming import name_command  # noqa: E402
from discrete_actions.pipeline import Pipeline  # noqa: E402
from discrete_actions.robot import RobotSpec, Simulator  # noqa: E402
from tests.planted import planted_set  # noqa: E402
from tests.test_method import CHEAP  # noqa: E402

TOL = 1.0  # pixels: an extent may touch the figure's edge


# -- the checks ------------------------------------------------------------------------------
def _texts(fig: plt.Figure) -> list[Text]:
    """The texts ``fig`` draws: an axis makes tick labels for ticks outside its view too, and
    draws only those inside its view interval."""
    ticks, drawn = set(), set()
    for ax in fig.axes:
        for axis in (ax.xaxis, ax.yaxis):
            lo, hi = sorted(axis.get_view_interval())
            eps = 1e-9 * max(1.0, abs(hi - lo))
            for tick in axis.get_major_ticks() + axis.get_minor_ticks():
                ticks.update((tick.label1, tick.label2))
                # an axes drawn with axis("off") draws no tick at all
                if ax.axison and lo - eps <= tick.get_loc() <= hi + eps:
                    drawn.update((tick.label1, tick.label2))
    return [
        t
        for t in fig.findobj(Text)
        if t.get_visible() and t.get_text().strip() and t.figure is not None and (t not in ticks or t in drawn)
    ]


def _contrast_on_white(colour) -> float:
    """WCAG contrast ratio of ``colour`` against white."""

    def lin(c: float) -> float:
        return c / 12.92 if c <= 0.03928 else ((c + 0.055) / 1.055) ** 2.4

    r, g, b = (lin(c) for c in to_rgb(colour))
    return 1.05 / (0.2126 * r + 0.7152 * g + 0.0722 * b + 0.05)


def problems(fig: plt.Figure) -> list[str]:
    """What keeps ``fig`` from being legible on a projector (empty if nothing)."""
    found = []
    if fig.dpi < style.DPI:
        found.append(f"dpi {fig.dpi:g} < {style.DPI}")
    width = fig.get_size_inches()[0]
    if width > style.MAX_WIDTH + 1e-9:  # a notebook would shrink it, and its text with it
        found.append(f"{width:.2f} in wide > {style.MAX_WIDTH} in")
    if not hasattr(fig.canvas, "get_renderer"):  # a closed figure (an animation's)
        FigureCanvasAgg(fig)
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    box = fig.bbox
    floor_px = style.MIN_FONT * fig.dpi / 72

    def inside(ext) -> bool:
        return ext.x0 >= box.x0 - TOL and ext.y0 >= box.y0 - TOL and ext.x1 <= box.x1 + TOL and ext.y1 <= box.y1 + TOL

    for t in _texts(fig):
        px = t.get_fontsize() * fig.dpi / 72
        if px < floor_px - 1e-6:
            found.append(f"text {t.get_text()[:30]!r}: {px:.1f} px < {floor_px:.1f} px ({style.MIN_FONT:g} pt)")
        if not inside(t.get_window_extent(renderer)):
            found.append(f"text {t.get_text()[:30]!r} is clipped")
    frames = [ax.bbox for ax in fig.axes if ax.get_visible() and ax.axison]
    for leg in fig.findobj(Legend):
        ext = leg.get_window_extent(renderer)
        if not inside(ext):
            found.append("a legend is clipped")
        for frame in frames:
            if ext.overlaps(frame):
                found.append(f"legend {[t.get_text() for t in leg.get_texts()][:2]} covers an axes' data area")
    for ax in fig.axes:
        if ax.get_visible() and ax.axison and not inside(ax.get_tightbbox(renderer)):
            found.append(f"axes {ax.get_title()[:30]!r} (labels, ticks) is clipped")
    for line in fig.findobj(Line2D):
        if not line.get_visible() or line.get_linestyle() in ("None", "none", "") or len(line.get_xdata()) < 2:
            continue
        colour = line.get_color()
        _, light, sat = colorsys.rgb_to_hls(*to_rgb(colour))
        if sat > 0.3 and _contrast_on_white(colour) < 1.6:
            found.append(f"line of colour {colour} is too pale on white")
    return sorted(set(found))


# -- what to draw ----------------------------------------------------------------------------
@pytest.fixture(scope="module")
def world():
    es = planted_set(seed=1)
    pipe = Pipeline(es)
    result = pipe.run(CHEAP)
    assert result.actions, "the planted set must give actions, or figure2 draws only its empty note"
    task = planning.tasks(1, seed=3)[0]
    sim = Simulator(seed=task.seed)
    sim.place(*task.start)
    trial = planning.run_trial(sim, "handcoded", planning.handcoded_models(), task.goal, time_limit=20)
    rows = [
        SimpleNamespace(
            shuffle=0, method=m, data_seed=s, actions=a, names=a - 1, experience_purity=0.8, recall=0.5
        )  # fmt: skip
        for m in ("paper", "all-centroids")
        for s, a in ((0, 3), (1, 4), (2, 5))
    ]
    return SimpleNamespace(es=es, pipe=pipe, result=result, task=task, trial=trial, sweep_rows=rows,
                           pddl=pddl_inputs())  # fmt: skip


def pddl_inputs(time_limit: float = 3.0) -> SimpleNamespace:
    """Notebook 11's inputs, small: two action sets (one named like learned actions, with
    centroids, one hand-coded), a precondition per action that refuses ``forward`` moves with
    the front sonar under 0.6 m, two box tasks, and task 0 planned and driven for
    ``time_limit`` s (fractions of a second)."""
    wheelbase = RobotSpec().wheelbase

    def model(r: float, l: float, c: int) -> planning.ActionModel:  # noqa: E741
        v, w = (r + l) / 2, np.degrees((r - l) / 1000.0 / wheelbase)
        return planning.ActionModel(f"{name_command(r, l)} (C{c})", (r, l), (v, float(w)), (0.0, 0.0), c)

    sets = {"learned": [model(150, 150, 0), model(120, -120, 1), model(60, 160, 2)],
            "handcoded": planning.handcoded_models()}  # fmt: skip

    def rules(models):
        refuse = pc.Precondition(models[0].name, (3, -2, -2), (0.6, 0.0, 0.0), (1, -1, -1), (2, -1, -1), (1, 1, 0))
        return [refuse] + [pc.Precondition.always(m.name) for m in models[1:]]

    pres = {name: rules(models) for name, models in sets.items()}
    tasks = planning.box_tasks(2, seed=1)
    task, models = tasks[0], sets["learned"]
    sim = Simulator(seed=task.seed)
    lattice = symbols.lattice_for(models, sim.pen.size)
    smap = planning.SonarMap(task.seed)
    problem = symbols.make_problem(models, lattice, task.start, task.goal, preconditions=pres["learned"],
                                   sonar_map=smap)  # fmt: skip
    sim.place(*task.start)
    trial = symbols.run_trial(sim, models, lattice, task.goal, time_limit=time_limit, preconditions=pres["learned"],
                              sonar_map=smap)  # fmt: skip
    return SimpleNamespace(sets=sets, preconditions=pres, tasks=tasks, lattice=lattice, problem=problem,
                           steps=symbols.solve(problem).steps, trial=trial, time_limit=time_limit)  # fmt: skip


def planted_practice():
    from test_preconditions import planted  # practice runs with a planted front-sonar rule

    return planted(n=80)


def _sample(es):
    e = es.experience(0)
    return e.samples


RECIPES = {
    figures.figure1: lambda w: figures.figure1(w.result, w.es),
    figures.figure2: lambda w: figures.figure2(w.result),
    figures.figure1_side_by_side: lambda w: figures.figure1_side_by_side(
        [w.result, w.pipe.run(CHEAP.replace(method="paper"))], w.es
    ),
    figures.pipeline_diagram: lambda w: figures.pipeline_diagram(),
    figures.dtw_alignment: lambda w: figures.dtw_alignment(
        w.result.alphabet.centroids[0], w.result.alphabet.centroids[1], band=3
    ),
    figures.centroids: lambda w: figures.centroids(w.result),
    figures.token_strip: lambda w: figures.token_strip(w.result, w.es, int(w.result.wheels[0])),
    figures.outcome_shares: lambda w: figures.outcome_shares(w.result, w.es),
    figures.null_distribution: lambda w: figures.null_distribution(w.result, w.result.actions[0].centroid),
    figures.null_distributions: lambda w: figures.null_distributions(
        {"real": w.result, "again": w.result}, w.result.actions[0].centroid
    ),
    figures.inertia: lambda w: figures.inertia([2, 3, 4], [30.0, 20.0, 15.0]),
    figures.null_counts: lambda w: figures.null_counts(
        {"none": np.array([0, 1, 2, 1]), "holm": np.array([0, 0, 1, 0])}, {"none": 3, "holm": 2}
    ),
    figures.sweep_distributions: lambda w: figures.sweep_distributions(w.sweep_rows),
    figures.selection_counts: lambda w: figures.selection_counts(w.result),
    plots.pen: lambda w: plots.pen(Simulator(seed=0), title="the pen"),
    plots.trajectories: lambda w: plots.trajectories(
        Simulator(seed=0), [w.trial.path, w.trial.path[::-1]], ["forward-left run", "another run with a long name"]
    ),
    plots.traces: lambda w: plots.traces(_sample(w.es), "a run", sonar=w.es.sonar[: len(_sample(w.es))]),
    plots.animate_run: lambda w: _animation_frame(plots.animate_run(Simulator(seed=0), 200, 120, seconds=1.0)),
    plots.experience: lambda w: plots.experience(w.es, 0),
    plots.all_paths: lambda w: plots.all_paths(w.es),
    plots.parameters: lambda w: plots.parameters(w.es),
    plots.planned_paths: lambda w: plots.planned_paths([w.task, w.task], {"handcoded": [w.trial, w.trial]}, n=2),
    plots.practice_outcomes: lambda w: plots.practice_outcomes(planted_practice(), "forward"),
    plots.lattice_plan: lambda w: plots.lattice_plan(
        w.pddl.lattice,
        w.pddl.problem,
        w.pddl.steps,
        trial=w.pddl.trial,
        sim=Simulator(seed=w.pddl.tasks[0].seed),
        models=w.pddl.sets["learned"],
    ),
    plots.animate_path: lambda w: _animation_frame(
        plots.animate_path(
            Simulator(seed=w.pddl.tasks[0].seed),
            w.pddl.trial.path,
            every=50,
            title="the plan, driven",
            goal=w.pddl.tasks[0].goal,
        )
    ),
    study_panel.figure: lambda w: study_panel.figure(study.read(study_panel.committed_results())).figure,
}
# Public functions that draw no figure of their own (building blocks, data, panels' parts).
NOT_FIGURES = {
    figures.centroid_style: "a colour and marker (style.centroid_style)",
    plots.axes_or_new: "gives a figure for the others to draw in",
    plots.draw_pen: "draws into a given axes (plots.pen is the picture)",
    plots.draw_robot: "draws into a given axes",
    plots.velocity_panels: "adds axes to a given figure (plots.experience is the picture)",
    plots.sonar_names: "text",
    plots.operator_style: "a colour, marker and label (style's, for a lattice operator)",
    study_panel.committed_results: "a path",
    study_panel.values: "numbers",
    study_panel.summary: "text",
    study_panel.StudyPanel: "a panel: drawn in test_panels_are_legible",
}


def _animation_frame(anim):
    # FuncAnimation keeps its frame function and figure private; one frame needs both.
    anim._func(0)  # noqa: SLF001
    anim._func(3)  # noqa: SLF001 -- a later frame: the path and the time stamp have moved
    return anim._fig  # noqa: SLF001


def _public(module) -> set:
    return {
        f
        for name, f in inspect.getmembers(module, inspect.isfunction)
        if not name.startswith("_") and f.__module__ == module.__name__
    }


def test_every_public_picture_has_a_recipe():
    public = _public(figures) | _public(plots) | _public(study_panel)
    missing = sorted(f.__qualname__ for f in public - set(RECIPES) - set(NOT_FIGURES))
    assert not missing, f"add a recipe (or a reason in NOT_FIGURES) for {missing}"


@pytest.mark.parametrize("draw", list(RECIPES), ids=lambda f: f"{f.__module__.split('.')[-1]}.{f.__name__}")
def test_each_picture_is_legible(world, draw):
    fig = RECIPES[draw](world)
    try:
        assert problems(fig) == []
    finally:
        plt.close("all")


def test_figure2_says_when_p_is_at_its_floor(world):
    fig = figures.figure2(world.result)
    text = " ".join(t.get_text() for t in _texts(fig))
    plt.close(fig)
    floor = 1 / (world.result.config.randomizations + 1)
    at_floor = [a for a in world.result.actions if np.isclose(a.p_value, floor)]
    assert at_floor, "the planted set's clearest action sits at the floor"
    assert "floor" in text and f"{floor:.2g}" in text


def test_one_colour_per_motion_name_everywhere(world):
    """Two pictures that show the same motion name draw it in the same colour."""
    res = world.result
    name = res.outcome_labels[res.actions[0].centroid]
    colour = np.array(to_rgb(style.motion_colour(name)))
    fig = figures.figure1(res, world.es)
    faces = [c.get_facecolor()[0][:3] for c in fig.axes[0].collections if len(c.get_offsets())]
    plt.close(fig)
    assert any(np.allclose(f, colour) for f in faces)
    fig = figures.centroids(res)
    lines = [to_rgb(line.get_color()) for ax in fig.axes for line in ax.get_lines()]
    plt.close(fig)
    assert any(np.allclose(c, colour) for c in lines)
    assert len(set(style.MOTION_COLOURS.values())) == len(style.MOTION_COLOURS)


def test_panels_are_legible(world, tmp_path, monkeypatch):
    """Every panel's pictures (``widgets._show`` is where a panel draws) pass the same checks."""
    drawn: list = []
    monkeypatch.setattr(widgets, "_show", lambda fig, out=None: drawn.append((problems(fig), fig)))
    path = tmp_path / "s.json"
    from discrete_actions import settings

    settings.save(CHEAP, path)
    es, pipe = world.es, world.pipe
    panels = {
        "robot": lambda: widgets.robot_panel(),
        "experience": lambda: widgets.experience_panel(es),
        "dtw": lambda: widgets.dtw_panel(es, 0, 1, L=20),
        "alphabet": lambda: widgets.alphabet_panel(pipe, settings_path=path),
        "outcomes": lambda: widgets.outcomes_panel(pipe, settings_path=path),
        "figure1": lambda: widgets.figure1_panel(pipe, settings_path=path),
        "actions": lambda: widgets.actions_panel(pipe, settings_path=path),
        "null": lambda: widgets.null_panel(pipe, shuffles=2, settings_path=path),
        "plan": lambda: widgets.plan_panel({"handcoded": planning.handcoded_models()}, world.task, time_limit=10),
        "pddl": lambda: widgets.pddl_panel(
            world.pddl.sets, world.pddl.preconditions, world.pddl.tasks, time_limit=world.pddl.time_limit
        ),
        "study": lambda: study_panel.StudyPanel(),
    }
    made = {n for n, f in inspect.getmembers(widgets, inspect.isfunction) if n.endswith("_panel")}
    assert {f"{n}_panel" for n in panels} - {"study_panel"} == made, "a new panel needs a line here"
    bad = {}
    for name, make in panels.items():
        drawn.clear()
        make()
        assert drawn, f"the {name} panel drew nothing"
        found = sorted({p for probs, _ in drawn for p in probs})
        if found:
            bad[name] = found
        plt.close("all")
    assert bad == {}
