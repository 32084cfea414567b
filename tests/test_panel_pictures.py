"""Every panel leaves a PNG of what it shows beside its widget view (issue 19).

A saved notebook carries no widget state, so a static view (GitHub, nbviewer, the course book)
can only show an image: the panel's mime bundle holds its pictures stacked as one PNG. The
notebook here runs in a real kernel through tools/execute_notebooks.py, as `make notebooks`
runs the course.
"""

from __future__ import annotations

import base64
import importlib.util
import io
from pathlib import Path

import matplotlib.pyplot as plt
import nbformat
from nbformat.v4 import new_code_cell, new_notebook
from PIL import Image

from discrete_actions import widgets

ROOT = Path(__file__).resolve().parents[1]
WIDGET_VIEW = "application/vnd.jupyter.widget-view+json"


def _png(width: int, height: int, colour: str) -> bytes:
    buf = io.BytesIO()
    Image.new("RGB", (width, height), colour).save(buf, format="PNG")
    return buf.getvalue()


def test_stack_pictures_puts_them_one_below_the_other():
    one, two = _png(40, 10, "red"), _png(25, 30, "blue")
    assert widgets.stack_pictures([one]) == one
    both = Image.open(io.BytesIO(widgets.stack_pictures([one, two])))
    assert both.size == (40, 40)
    assert both.getpixel((5, 5)) == (255, 0, 0)
    assert both.getpixel((5, 20)) == (0, 0, 255)
    assert both.getpixel((35, 20)) == (255, 255, 255)  # the narrower picture's margin


def test_outside_ipython_a_panel_is_only_its_widget():
    panel = widgets.robot_panel()
    plt.close("all")
    assert panel.pictures == ()
    assert "image/png" not in panel._repr_mimebundle_()


def test_a_panel_saved_by_a_kernel_leaves_its_picture_and_no_widget_state(tmp_path):
    spec = importlib.util.spec_from_file_location("execute_notebooks", ROOT / "tools" / "execute_notebooks.py")
    assert spec and spec.loader
    tool = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(tool)
    nb = new_notebook(
        cells=[
            new_code_cell("from discrete_actions import widgets, study_panel\nwidgets.robot_panel()"),
            new_code_cell("study_panel.StudyPanel()"),
        ]
    )
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    path = tmp_path / "panels.ipynb"
    nbformat.write(nb, path)
    tool.execute(path)
    saved = nbformat.read(path, as_version=4)
    assert "widgets" not in saved.metadata
    sizes = []
    for cell in saved.cells:
        (out,) = [o for o in cell.outputs if o.output_type == "execute_result"]
        assert {WIDGET_VIEW, "image/png", "text/plain"} <= set(out.data), cell.source
        image = Image.open(io.BytesIO(base64.b64decode(out.data["image/png"])))
        sizes.append(image.size)
        # a figure, not a blank: the picture has many colours
        assert len(image.convert("RGB").getcolors(maxcolors=1_000_000) or ()) > 20
    assert all(w > 300 and h > 150 for w, h in sizes), sizes


def test_every_saved_panel_carries_its_picture():
    """In the committed notebooks a widget view never comes alone: a static view needs its PNG
    (``make notebooks`` writes it; the test above)."""
    alone = []
    for path in sorted((ROOT / "notebooks").glob("*.ipynb")):
        for i, cell in enumerate(nbformat.read(path, as_version=4).cells):
            for out in cell.get("outputs", []):
                if WIDGET_VIEW in out.get("data", {}) and "image/png" not in out["data"]:
                    alone.append(f"{path.name} cell {i}")
    assert not alone, f"widget views without a picture (re-run `make notebooks`): {alone}"
