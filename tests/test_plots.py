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
