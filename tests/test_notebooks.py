"""The notebooks as product: structure, committed outputs, tags (issue 5).

nbval (``make test``) re-runs every notebook and compares its outputs; these tests check what
nbval cannot: that the course is complete and in order, that outputs were committed from one
clean run, and that only widget cells are excused from the comparison.
"""

import re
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


# -- the teaching frame and the exercises (issue 18) ------------------------------------------------
# A question opens its line: **2.1**, **Exercise 5.1** or a heading ## Exercise 10.1.
EXERCISE = re.compile(r"^(?:\*\*(?:Exercise )?(\d+\.\d+)\*\*|#+ Exercise (\d+\.\d+)\b)", re.M)
ANSWER_TAG = "answer"


def exercises_of(nb):
    """[(exercise id, index of its question cell, the cells up to the next question or heading)]."""
    found = []
    for i, c in enumerate(nb.cells):
        solution = "solution" in c.metadata.get("tags", [])
        if c.cell_type == "markdown" and not solution:
            found += [(m.group(1) or m.group(2), i) for m in EXERCISE.finditer(c.source)][:1]
    out = []
    for ex, i in found:
        end = i + 1
        while end < len(nb.cells):
            c = nb.cells[end]
            tags = c.metadata.get("tags", [])
            if c.cell_type == "markdown" and "solution" not in tags and ANSWER_TAG not in tags:
                break
            end += 1
        out.append((ex, i, nb.cells[i + 1 : end]))
    return out


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_each_notebook_opens_with_its_teaching_frame(path):
    """Objectives, prerequisites, time in class (minutes), the paper's sections, the glossary."""
    first = load(path).cells[0].source
    assert "**Learning objectives.**" in first and first.count("\n> - ") >= 2
    assert "**Prerequisites:**" in first
    assert re.search(r"\*\*Time in class:\*\* \d+ minutes", first)
    assert re.search(r"\*Paper: (section|sections) \d|\*Paper: King|\*Beyond the paper", first)
    assert "](glossary.md)" in first
    assert (path.parent / "glossary.md").exists()


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_every_exercise_has_a_place_for_its_answer_and_a_worked_answer(path):
    """A numeric or programming exercise has a self-check cell (with ... for the answer); an open
    question has an answer cell; each has a solution, and an open one a model answer with a
    checklist (for the teacher's edition)."""
    nb = load(path)
    found = exercises_of(nb)
    assert found, "no numbered exercise"
    ids = [ex for ex, _, _ in found]
    assert len(ids) == len(set(ids)) and all(ex.split(".")[0] == str(int(path.name[:2])) for ex in ids), ids
    for ex, _, cells in found:
        checks = [c for c in cells if c.cell_type == "code" and "exercises." in c.source
                  and "solution" not in c.metadata.get("tags", []) and "..." in c.source]  # fmt: skip
        answers = [c for c in cells if ANSWER_TAG in c.metadata.get("tags", [])]
        solutions = [c for c in cells if "solution" in c.metadata.get("tags", [])]
        assert checks or answers, f"exercise {ex} has no cell for the answer"
        assert solutions, f"exercise {ex} has no solution for the teacher's edition"
        if answers:
            assert any(c.cell_type == "markdown" and "**Checklist.**" in c.source for c in solutions), ex
        for c in answers:
            assert c.cell_type == "markdown" and c.source.startswith("**Your answer")
