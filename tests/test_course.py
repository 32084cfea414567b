"""The course outside the repository: `course`, the student edition, `doctor`, the wheel."""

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
    assert names == sorted(p.name for p in course.notebooks()) and "TEACHERS_GUIDE.md" not in names
    for src in course.notebooks():
        original = nbformat.read(src, as_version=4)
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
        assert nbformat.read(tmp_path / src.name, as_version=4) == nbformat.read(src, as_version=4)


def test_course_never_overwrites_by_accident(tmp_path):
    course.copy_course(tmp_path)
    (tmp_path / "00_overview.ipynb").write_text("my work")
    with pytest.raises(DiscreteActionsError, match="--force"):
        course.copy_course(tmp_path)
    assert (tmp_path / "00_overview.ipynb").read_text() == "my work"
    course.copy_course(tmp_path, force=True)
    assert (tmp_path / "00_overview.ipynb").read_text() != "my work"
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
