"""The course outside the repository: `course`, the student edition, `doctor`, the wheel."""

import re
import subprocess
import sys
import zipfile
from pathlib import Path

import nbformat
import pytest

from discrete_actions import cli, course
from discrete_actions.checks import DiscreteActionsError

ROOT = Path(__file__).resolve().parents[1]


def test_student_edition_has_no_solutions_and_keeps_the_rest(tmp_path):
    written = course.copy_course(tmp_path / "class", student=True)
    names = sorted(p.name for p in written)
    assert names == sorted(course.course_names()) and "TEACHERS_GUIDE.md" not in names
    for src in course.notebooks():
        original = course.localise_notebook(nbformat.read(src, as_version=4), course.course_names())
        copy = nbformat.read(tmp_path / "class" / src.name, as_version=4)
        kept = [c for c in original.cells if "solution" not in c.metadata.get("tags", [])]
        assert [c.source for c in copy.cells] == [c.source for c in kept]
        assert len(kept) < len(original.cells)  # every notebook had solutions to strip
        code = [c for c in copy.cells if c.cell_type == "code"]
        assert [c.execution_count for c in code] == list(range(1, len(code) + 1))


def test_teacher_edition_is_the_notebooks_and_the_guide(tmp_path):
    written = course.copy_course(tmp_path)
    assert (tmp_path / "TEACHERS_GUIDE.md") in written
    for src in course.notebooks():
        original = nbformat.read(src, as_version=4)
        copy = nbformat.read(tmp_path / src.name, as_version=4)
        assert copy == course.localise_notebook(original, course.course_names())
        assert [c.metadata for c in copy.cells] == [c.metadata for c in original.cells]  # only links change
    guide = (tmp_path / "TEACHERS_GUIDE.md").read_text()
    for heading in ("## Lesson by lesson", "## The capstone", "### Rubric"):
        assert heading in guide
    for src in course.notebooks():  # every notebook's objectives and time are in the guide
        assert f"| {src.name[:2]} " in guide


def links(text):
    return re.findall(r"\]\(([^)\s]+)\)", text)


@pytest.mark.parametrize("student", [False, True], ids=["teacher", "student"])
def test_everything_a_copy_cites_is_in_the_copy(tmp_path, student):
    """No dangling reference: each relative link of each notebook and page names a file of the
    copy, and no notebook points at the repository's docs/ or data/ folders."""
    course.copy_course(tmp_path, student=student)
    present = {p.name for p in tmp_path.iterdir()}
    assert {"glossary.md", "method.md", "data.md", "study.md"} <= present
    texts = {p.name: p.read_text() for p in tmp_path.glob("*.md")}
    for name in course.course_names():
        if name.endswith(".ipynb"):
            nb = nbformat.read(tmp_path / name, as_version=4)
            texts[name] = "\n".join(c.source for c in nb.cells if c.cell_type == "markdown")
            assert "docs/" not in texts[name] and "data/README" not in texts[name], name
    for name, text in texts.items():
        for target in links(text):
            if re.match(r"^[a-z]+:|^#", target):
                continue
            assert target.partition("#")[0] in present, f"{name} links to {target}, which the copy lacks"
    assert "](glossary.md)" in texts["00_overview.ipynb"] and "](method.md)" in texts["00_overview.ipynb"]


def test_the_student_edition_presumes_no_solutions_and_has_a_place_for_every_answer(tmp_path):
    from tests.test_notebooks import ANSWER_TAG, exercises_of

    course.copy_course(tmp_path, student=True)
    for src in course.notebooks():
        nb = nbformat.read(tmp_path / src.name, as_version=4)
        text = "\n".join(c.source for c in nb.cells if c.cell_type == "markdown").lower()
        for phrase in ("click to reveal", "teacher's edition", "the solution below", "see the solution"):
            assert phrase not in text, (src.name, phrase)
        for ex, _, cells in exercises_of(nb):
            places = [c for c in cells if ANSWER_TAG in c.metadata.get("tags", [])
                      or (c.cell_type == "code" and "..." in c.source and "exercises." in c.source)]  # fmt: skip
            assert places, f"{src.name}: exercise {ex} has no cell for the answer"


def test_the_student_edition_drops_only_the_outputs_that_answer_a_prediction(tmp_path):
    """A cell tagged ``reveal`` answers an exercise the student predicts first: the student
    edition keeps its code and drops its saved output; every other output stays."""
    course.copy_course(tmp_path, student=True)
    revealed = 0
    for src in course.notebooks():
        original = [c for c in nbformat.read(src, as_version=4).cells if "solution" not in c.metadata.get("tags", [])]
        copy = nbformat.read(tmp_path / src.name, as_version=4).cells
        for before, after in zip(original, copy, strict=True):
            if before.cell_type != "code":
                continue
            assert after.source == before.source
            if course.REVEAL_TAG in before.metadata.get("tags", []):
                assert before.outputs and after.outputs == [], (src.name, before.source[:60])
                assert "nbval-ignore-output" in after.metadata["tags"]
                revealed += 1
            else:
                assert len(after.outputs) == len(before.outputs), (src.name, before.source[:60])
    assert revealed >= 5  # 05 (5.1, 5.2), 07 (7.1), 10 (10.1, 10.2)


def test_course_never_overwrites_by_accident(tmp_path):
    course.copy_course(tmp_path)
    with pytest.raises(DiscreteActionsError, match="--force"):  # the package's own copy: --force replaces it
        course.copy_course(tmp_path)
    course.copy_course(tmp_path, force=True)
    (tmp_path / "00_overview.ipynb").write_text("my work")
    for force in (False, True):  # a student's edits: never replaced, --force or not (issue 16)
        with pytest.raises(DiscreteActionsError, match="00_overview.ipynb, changed since discrete-actions wrote it"):
            course.copy_course(tmp_path, force=force)
    assert (tmp_path / "00_overview.ipynb").read_text() == "my work"
    (tmp_path / "file").write_text("x")
    with pytest.raises(DiscreteActionsError, match="not a folder"):
        course.copy_course(tmp_path / "file")


def test_a_copied_notebook_runs_as_in_the_repository(tmp_path):
    """The student edition of notebook 06, run under nbval in a folder outside the repository,
    prints what the committed notebook printed (nbval compares every output it kept).

    nbval, not nbclient: nbclient's own widget handling can block on a cell that builds a
    panel (nbclient#312; seen here in three of four runs on a fresh clone)."""
    course.copy_course(tmp_path, student=True)
    path = tmp_path / "06_distinctive_experiences.ipynb"
    run = subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "--nbval", str(path),
         "--nbval-sanitize-with", str(ROOT / "notebooks" / "sanitize.cfg"), "--nbval-cell-timeout=600",
         f"--rootdir={tmp_path}"],
        cwd=tmp_path, capture_output=True, text=True, timeout=1200,
    )  # fmt: skip
    assert run.returncode == 0, run.stdout[-3000:]
    assert " passed" in run.stdout


def test_cli_course_and_doctor(tmp_path, capsys):
    assert cli.main(["course", str(tmp_path / "c"), "--student"]) == 0
    assert "student edition" in capsys.readouterr().out
    assert cli.main(["course", str(tmp_path / "c")]) == 2
    assert "--force" in capsys.readouterr().err
    code = cli.main(["doctor"])
    out = capsys.readouterr().out
    assert "[ok] numba cache" in out and "[ok] shipped data" in out and "widgets in JupyterLab" in out
    assert code == (0 if "all good" in out else 1)


def test_the_wheel_carries_the_notebooks_and_the_data(tmp_path):
    """A pip install from the wheel gets what `course` and `load_shipped` need."""
    subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--quiet", "--no-deps", "-w", str(tmp_path), str(ROOT)],
        check=True, capture_output=True,
    )  # fmt: skip
    (wheel,) = tmp_path.glob("discrete_actions-*.whl")
    names = set(zipfile.ZipFile(wheel).namelist())
    for nb in course.notebooks():
        assert f"discrete_actions/_notebooks/{nb.name}" in names
    assert "discrete_actions/_notebooks/README.md" in names
    for name, (folder, file, _) in course.PAGES.items():  # the course's pages, for `course` after a pip install
        assert f"discrete_actions/_{folder}/{file}" in names, name
    for folder, path in course.PICTURES:
        assert f"discrete_actions/_{folder}/{path}" in names
    assert "discrete_actions/_data/experiences.npz" in names and "discrete_actions/_data/README.md" in names


def test_lab_settings_keep_other_overrides(tmp_path):
    import json

    from discrete_actions import doctor

    path = doctor.lab_overrides_path(tmp_path)
    path.parent.mkdir(parents=True)
    path.write_text(json.dumps({"@jupyterlab/apputils-extension:themes": {"theme": "JupyterLab Dark"}}))
    doctor.write_lab_settings(tmp_path)
    doc = json.loads(path.read_text())
    assert doc[doctor.TRACKER]["windowingMode"] == "defer"
    assert doc["@jupyterlab/apputils-extension:themes"]["theme"] == "JupyterLab Dark"
