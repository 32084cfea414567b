"""plots' building blocks: a one-panel picture drawn into a given axes returns its Figure."""

import matplotlib.pyplot as plt

from discrete_actions import plots
from discrete_actions.robot import Simulator


def test_a_panel_in_a_subfigure_returns_the_figure():
    """An axes in a SubFigure: the picture returns the Figure (what callers show or save), not
    the SubFigure, as every public plotting function promises."""
    fig = plt.figure()
    left, _ = fig.subfigures(1, 2)
    assert plots.pen(Simulator(seed=0), ax=left.subplots()) is fig
    plt.close(fig)


def test_a_lattice_plan_draws_each_step_in_its_motion_colour_and_centroid_marker():
    """Notebook 11: a plan step is drawn in its action's motion colour ending in its centroid's
    marker (as in every figure); the cells a precondition refuses are marked only when the
    problem has preconditions."""
    import numpy as np
    from matplotlib.colors import to_rgb

    from discrete_actions import style, symbols
    from tests.test_figure_text import pddl_inputs

    p = pddl_inputs(time_limit=1.0)
    models = p.sets["learned"]
    fig = plots.lattice_plan(p.lattice, p.problem, p.steps, models=models)
    drawn = {(to_rgb(line.get_color()), line.get_marker()) for line in fig.axes[0].get_lines()}
    for a, _, _ in p.steps:
        motion = models[a].name.split(" ")[0]
        assert (to_rgb(style.motion_colour(motion)), style.centroid_marker(models[a].centroid)) in drawn
    refused = [c for c in fig.axes[0].collections if "refuses" in str(c.get_label())]
    assert len(refused) == 1 and len(refused[0].get_offsets()) > 0
    plt.close(fig)
    free = symbols.make_problem(models, p.lattice, p.tasks[0].start, p.tasks[0].goal)
    fig = plots.lattice_plan(p.lattice, free, symbols.solve(free).steps, models=models)
    assert not [c for c in fig.axes[0].collections if "refuses" in str(c.get_label())]
    assert np.isclose(fig.dpi, style.DPI)
    plt.close(fig)


def test_operator_style_names_the_motion_and_the_centroid():
    from discrete_actions import style

    look = plots.operator_style("hard-right-c2", 0)
    assert look == {"color": style.motion_colour("hard-right"), "marker": style.centroid_marker(2),
                    "label": "step: hard-right (C2)"}  # fmt: skip
    hand = plots.operator_style("turn-left", 2)
    assert hand["color"] not in style.MOTION_COLOURS.values() and hand["color"] != plots.DRIVEN
