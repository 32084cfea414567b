"""Widget panels for the notebooks (ipywidgets 8).

The panels only wire sliders to library functions; what they compute is testable without a
browser. Sliders use ``continuous_update=False`` because each change runs a simulation.
"""

from __future__ import annotations

import ipywidgets as widgets
import matplotlib.pyplot as plt

from . import plots
from .controllers import Wheels
from .experiences import run_experience
from .robot import Simulator


def slider(description: str, value: float, lo: float, hi: float, step: float = 1.0) -> widgets.FloatSlider:
    """A float slider with the package's defaults (no continuous update, readable label)."""
    return widgets.FloatSlider(
        value=value, min=lo, max=hi, step=step, description=description,
        continuous_update=False, style={"description_width": "initial"},
        layout=widgets.Layout(width="420px"),
    )  # fmt: skip


def robot_run(r: float, l: float, seconds: float = 10.0, seed: int = 0):
    """Run wheels(r, l) for ``seconds`` (10-20) from the start of pen ``seed``: (sim, samples, pose)."""
    sim = Simulator(seed=seed)
    samples, _, pose = run_experience(sim, Wheels(r, l), seconds)
    return sim, samples, pose


def robot_panel(seed: int = 0) -> widgets.VBox:
    """Pick r and l (mm/s, the paper's range [-100, 200] widened to the motors' [-400, 400])
    and see the 10 s trajectory and the five sensor traces."""
    r = slider("right wheel r (mm/s)", 150.0, -400.0, 400.0, 10.0)
    l = slider("left wheel l (mm/s)", 50.0, -400.0, 400.0, 10.0)

    def show(r: float, l: float) -> None:
        sim, samples, pose = robot_run(r, l, seed=seed)
        fig = plt.figure(figsize=(11, 4.2))
        ax = fig.add_axes((0.02, 0.1, 0.32, 0.8))
        plots.trajectories(sim, [pose], [f"r={r:g}, l={l:g}"], ax=ax)
        t = [i * 0.01 for i in range(len(samples))]
        for k, (name, rect) in enumerate(
            [
                ("right/left wheel (mm/s)", (0.42, 0.55, 0.55, 0.37)),
                ("translational (mm/s), rotational (deg/s)", (0.42, 0.1, 0.55, 0.37)),
            ]
        ):
            a = fig.add_axes(rect)
            cols = (1, 2) if k == 0 else (3, 4)
            names = ("right", "left") if k == 0 else ("translational", "rotational")
            for c, n, colour in zip(cols, names, ("#0072B2", "#D55E00")):
                a.plot(t, samples[:, c], color=colour, lw=1, label=n)
            a.set_title(name, fontsize=9)
            a.legend(fontsize=7, loc="upper right")
        a.set_xlabel("time (s)")
        plt.show()

    out = widgets.interactive_output(show, {"r": r, "l": l})
    return widgets.VBox([widgets.HBox([r, l]), out])
