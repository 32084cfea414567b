"""The notebooks as product: structure, committed outputs, tags (issue 5).

nbval (``make test``) re-runs every notebook and compares its outputs; these tests check what
nbval cannot: that the course is complete and in order, that outputs were committed from one
clean run, and that only widget cells are excused from the comparison.
"""

from pathlib import Path

import nbformat
import pytest

NOTEBOOKS = sorted((Path(__file__).resolve().parents[1] / "notebooks").glob("*.ipynb"))
WIDGET = "application/vnd.jupyter.widget-view+json"


def load(path):
    return nbformat.read(path, as_version=4)


def test_the_course_is_complete_and_numbered():
    assert [p.name[:2] for p in NOTEBOOKS] == [f"{i:02d}" for i in range(12)]


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_committed_from_one_clean_run_in_order(path):
    nb = load(path)
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert [c.execution_count for c in code] == list(range(1, len(code) + 1))
    assert "widgets" not in nb.metadata  # widget state is stripped before committing
    for c in code:
        assert not any(o.output_type == "error" for o in c.outputs), c.source[:60]
        assert "execution" not in c.metadata


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_only_widget_cells_skip_the_output_comparison(path):
    for c in load(path).cells:
        if c.cell_type != "code":
            continue
        shows_widget = any(WIDGET in o.get("data", {}) for o in c.outputs)
        ignored = "nbval-ignore-output" in c.metadata.get("tags", [])
        assert shows_widget == ignored, c.source[:60]
        assert "nbval-skip" not in c.metadata.get("tags", [])


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_each_notebook_teaches_the_same_way(path):
    nb = load(path)
    first = nb.cells[0].source
    assert first.startswith("# ") and ("Paper:" in first or "Beyond the paper" in first)
    text = "\n".join(c.source for c in nb.cells if c.cell_type == "markdown")
    assert "## Exercises" in text or "## Exercise" in text
    assert "## What to take away" in nb.cells[-1].source
    solutions = [c for c in nb.cells if "solution" in c.metadata.get("tags", [])]
    assert solutions, "worked solutions, tagged so a student edition can strip them"
    for c in solutions:
        if c.cell_type == "code":
            assert c.metadata.get("jupyter", {}).get("source_hidden") is True  # collapsed in JupyterLab
        else:
            assert c.source.startswith("<details>")  # collapsed on a repository page too
    checks = [
        c
        for c in nb.cells
        if c.cell_type == "code" and "exercises." in c.source and "solution" not in c.metadata.get("tags", [])
    ]
    assert checks, "a self-check cell"
    for c in checks:  # committed unanswered: the student's answer goes there
        assert "..." in c.source
