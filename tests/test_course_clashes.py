"""`course` against every clash (issue 16): each target is checked before anything is written,
and --force replaces only the files the package wrote (its manifest in DIR), never others."""

import json

import nbformat
import pytest

from discrete_actions import cli, course, files
from discrete_actions.checks import DiscreteActionsError

NOTEBOOKS = [p.name for p in course.notebooks()]


def listing(d):
    return sorted(p.name for p in d.iterdir() if not p.name.endswith(".lock"))


def has_solutions(path) -> bool:
    nb = nbformat.read(path, as_version=4)
    return any(course.SOLUTION_TAG in c.metadata.get("tags", []) for c in nb.cells)


def test_a_teachers_guide_already_there_is_a_clash_and_never_replaced(tmp_path):
    (tmp_path / course.GUIDE).write_text("my own guide")
    with pytest.raises(DiscreteActionsError, match=r"already holds TEACHERS_GUIDE.md; pass --force"):
        course.copy_course(tmp_path)
    with pytest.raises(DiscreteActionsError, match=r"TEACHERS_GUIDE.md, which discrete-actions did not write"):
        course.copy_course(tmp_path, force=True)
    assert listing(tmp_path) == [course.GUIDE] and (tmp_path / course.GUIDE).read_text() == "my own guide"


def test_a_folder_where_a_notebook_must_go_fails_before_anything_is_written(tmp_path):
    (tmp_path / NOTEBOOKS[-1]).mkdir()
    for force in (False, True):
        with pytest.raises(DiscreteActionsError, match=f"holds a folder named {NOTEBOOKS[-1]} where a file must go"):
            course.copy_course(tmp_path, force=force)
        assert listing(tmp_path) == [NOTEBOOKS[-1]]
    (tmp_path / NOTEBOOKS[-1]).rmdir()
    (tmp_path / course.MANIFEST).mkdir()
    with pytest.raises(DiscreteActionsError, match="folder named .discrete-actions-course.json"):
        course.copy_course(tmp_path, force=True)


def test_force_replaces_the_packages_files_and_keeps_the_users(tmp_path):
    course.copy_course(tmp_path)
    (tmp_path / NOTEBOOKS[0]).write_text("a student's edits")  # the package's file, edited
    (tmp_path / "my_notes.md").write_text("mine")  # not the package's
    with pytest.raises(DiscreteActionsError, match=f"already holds {NOTEBOOKS[0]}"):
        course.copy_course(tmp_path)
    assert (tmp_path / NOTEBOOKS[0]).read_text() == "a student's edits"
    course.copy_course(tmp_path, force=True)
    assert (tmp_path / NOTEBOOKS[0]).read_text() != "a student's edits"
    assert (tmp_path / "my_notes.md").read_text() == "mine"
    assert files.is_complete(tmp_path, course.MANIFEST)


def test_student_force_over_a_teachers_copy_leaves_no_guide_and_no_solutions(tmp_path):
    course.copy_course(tmp_path)
    assert (tmp_path / course.GUIDE).exists() and has_solutions(tmp_path / NOTEBOOKS[1])
    # Without --force: the notebooks clash, and the guide would have to go.
    (tmp_path / NOTEBOOKS[1]).unlink()
    with pytest.raises(DiscreteActionsError, match="TEACHERS_GUIDE.md from an earlier copy would be removed"):
        course.copy_course(tmp_path, student=True)
    written = course.copy_course(tmp_path, student=True, force=True)
    assert sorted(p.name for p in written) == sorted(course.course_names())
    assert not (tmp_path / course.GUIDE).exists()
    assert not any(has_solutions(tmp_path / n) for n in NOTEBOOKS)
    doc = json.loads((tmp_path / course.MANIFEST).read_text())
    assert doc["edition"] == "student" and set(doc["files"]) == course.course_names()
    assert listing(tmp_path) == sorted([*course.course_names(), course.MANIFEST])


def test_a_copy_without_a_manifest_is_not_the_packages(tmp_path):
    """A folder another tool (or an older version) filled: --force does not take it over."""
    course.copy_course(tmp_path)
    (tmp_path / course.MANIFEST).unlink()
    with pytest.raises(DiscreteActionsError, match="did not write"):
        course.copy_course(tmp_path, force=True)


def test_bad_dirs(tmp_path):
    (tmp_path / "file").write_text("x")
    for bad, fragment in (("", "DIR must be a path"), (tmp_path / "file", "exists and is not a folder"),
                          (tmp_path / "file" / "c", "cannot be created")):  # fmt: skip
        with pytest.raises(DiscreteActionsError, match=fragment):
            course.copy_course(bad)


def test_cli_course_clash_is_one_line(tmp_path, capsys):
    (tmp_path / course.GUIDE).write_text("mine")
    assert cli.main(["course", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "TEACHERS_GUIDE.md" in err and "--force" in err
    assert listing(tmp_path) == [course.GUIDE]
