"""Every control acts (issue #18): moving any control of any panel changes what it shows.

Each panel of ``widgets`` (found by introspection, so a new one needs a line here) and notebook
10's ``StudyPanel`` is built on a small planted data set; each of its controls is moved to a
neighbouring value, and the panel's output (the pixels of every figure it draws, its message
and any printed text) must differ from what it showed before. The save and load buttons of the
method panels are pressed too: save says so, load brings the saved value back.
"""

from __future__ import annotations

import hashlib
import inspect
import io

import ipywidgets
import matplotlib

matplotlib.use("Agg")
import matplotlib.image as mpimg  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import pytest  # noqa: E402

from discrete_actions import planning, settings, study_panel, widgets  # noqa: E402
from discrete_actions.pipeline import Pipeline  # noqa: E402
from tests.planted import planted_set  # noqa: E402
from tests.test_figure_text import pddl_inputs  # noqa: E402
from tests.test_method import CHEAP  # noqa: E402

START = CHEAP.replace(L=20, k=4)  # values the panels' controls offer


@pytest.fixture(scope="module")
def pipe():
    return Pipeline(planted_set(seed=1))


@pytest.fixture(scope="module")
def task():
    return planning.tasks(1, seed=3)[0]


def _makers(pipe, task, path):
    sets = {"handcoded": planning.handcoded_models(), "random": []}
    return {
        "robot_panel": lambda: widgets.robot_panel(),
        "experience_panel": lambda: widgets.experience_panel(pipe.es),
        "dtw_panel": lambda: widgets.dtw_panel(pipe.es, 0, 1, L=20),
        "alphabet_panel": lambda: widgets.alphabet_panel(pipe, settings_path=path),
        "outcomes_panel": lambda: widgets.outcomes_panel(pipe, settings_path=path),
        "figure1_panel": lambda: widgets.figure1_panel(pipe, settings_path=path),
        "actions_panel": lambda: widgets.actions_panel(pipe, settings_path=path),
        "null_panel": lambda: widgets.null_panel(pipe, shuffles=2, settings_path=path),
        "plan_panel": lambda: widgets.plan_panel(sets, task, time_limit=8),
        "pddl_panel": lambda: _pddl_panel(),
        "StudyPanel": lambda: study_panel.StudyPanel(),
    }


def _pddl_panel():
    """Notebook 11's panel on two tasks and two small action sets, each drive 3 s."""
    p = pddl_inputs()
    return widgets.pddl_panel(p.sets, p.preconditions, p.tasks, time_limit=p.time_limit)


class Screen:
    """What a student sees of a panel: each figure's pixels, the message, printed text."""

    def __init__(self, monkeypatch, capsys):
        self.images: list[str] = []
        self.capsys = capsys
        monkeypatch.setattr(widgets, "_show", self.show)

    def show(self, fig, out=None) -> None:
        buf = io.BytesIO()
        fig.savefig(buf, format="png", dpi=fig.dpi)
        plt.close(fig)
        buf.seek(0)
        pixels = mpimg.imread(buf, format="png")
        self.images.append(hashlib.sha1(pixels.tobytes()).hexdigest())

    def take(self, panel) -> tuple:
        """The output since the last ``take``: (figure hashes, message, printed text)."""
        shown, self.images = tuple(self.images), []
        return shown, panel.message.value, self.capsys.readouterr().out


def _moved(w: ipywidgets.ValueWidget):
    """A value next to ``w``'s that the control offers."""
    if isinstance(w, (ipywidgets.FloatSlider, ipywidgets.IntSlider)):
        return w.value + w.step if w.value + w.step <= w.max else w.value - w.step
    options = [o[1] if isinstance(o, tuple) else o for o in w.options]
    return options[(options.index(w.value) + 1) % len(options)]


def _controls(panel) -> list:
    """Every control a student can change inside ``panel`` (not its message or progress bar)."""
    stack, found = [panel], []
    while stack:
        w = stack.pop()
        if isinstance(w, ipywidgets.ValueWidget) and not isinstance(w, (ipywidgets.HTML, ipywidgets.IntProgress)):
            found.append(w)
        stack.extend(getattr(w, "children", ()))
    return found


def test_every_panel_is_here():
    made = {n for n, _ in inspect.getmembers(widgets, inspect.isfunction) if n.endswith("_panel")}
    assert made | {"StudyPanel"} == set(_makers(None, None, None))


def silent_controls(panel, screen: Screen) -> list[str]:
    """Move each control of ``panel`` in turn; the ones after which nothing a student sees
    changed (no figure pixel, no message, no printed text), or that gave an error."""
    before = screen.take(panel)
    assert before[0], "the panel drew no figure"
    assert "#B00020" not in before[1], before[1]
    assert sorted(map(id, _controls(panel))) == sorted(map(id, panel.controls.values())), "a control not in .controls"
    silent = []
    for field, w in panel.controls.items():
        old = w.value
        w.value = _moved(w)
        after = screen.take(panel)
        if "#B00020" in after[1]:
            silent.append(f"{field} {old!r} -> {w.value!r} gave an error: {after[1]}")
        elif after == before:
            silent.append(f"moving {field} from {old!r} to {w.value!r} changed nothing a student sees")
        before = after
    return silent


@pytest.mark.parametrize("name", sorted(_makers(None, None, None)))
def test_every_control_changes_the_output(name, pipe, task, tmp_path, monkeypatch, capsys):
    path = tmp_path / "s.json"
    settings.save(START, path)
    screen = Screen(monkeypatch, capsys)
    panel = _makers(pipe, task, path)[name]()
    assert silent_controls(panel, screen) == []


def test_a_control_that_does_nothing_is_caught(monkeypatch, capsys):
    """The check itself: a panel whose second control never reaches its picture is reported."""
    screen = Screen(monkeypatch, capsys)

    def draw(v: dict) -> str:
        fig, ax = plt.subplots()
        ax.plot([0, 1], [0, v["slope"]])
        screen.show(fig)  # what widgets._show is while the screen watches
        return f"slope {v['slope']}"

    controls = {"slope": widgets.int_slider("slope", 1, 0, 5), "ignored": widgets.int_slider("ignored", 1, 0, 5)}
    found = silent_controls(widgets.Panel(controls, draw), screen)
    assert len(found) == 1 and found[0].startswith("moving ignored from 1 to 2")


@pytest.mark.parametrize("name", ["alphabet_panel", "actions_panel"])
def test_save_and_load_buttons_act(name, pipe, task, tmp_path, monkeypatch, capsys):
    path = tmp_path / "s.json"
    settings.save(START, path)
    Screen(monkeypatch, capsys)
    panel = _makers(pipe, task, path)[name]()
    buttons = {b.description: b for b in _controls_and_buttons(panel)}
    field, w = next(iter(panel.controls.items()))
    saved = w.value
    buttons["save settings"].click()
    assert "saved to" in panel.message.value
    w.value = _moved(w)
    assert w.value != saved
    buttons["load settings"].click()
    assert w.value == saved and "loaded" in panel.message.value


def _controls_and_buttons(panel) -> list:
    stack, found = [panel], []
    while stack:
        w = stack.pop()
        if isinstance(w, ipywidgets.Button):
            found.append(w)
        stack.extend(getattr(w, "children", ()))
    return found


def test_pddl_panel_redraws_its_plan_for_every_control(monkeypatch, capsys):
    """The pddl panel's message holds wall-clock timings, so it changes on any redraw: its
    picture (the plan, the refused cells, the driven path) must change for each control too."""
    screen = Screen(monkeypatch, capsys)
    panel = _pddl_panel()
    before = screen.take(panel)[0]
    for field, w in panel.controls.items():
        old = w.value
        w.value = _moved(w)
        after = screen.take(panel)[0]
        assert after and after != before, f"moving {field} from {old!r} to {w.value!r} left the plan picture as it was"
        before = after
