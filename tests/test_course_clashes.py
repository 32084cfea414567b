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
    for force in (False, True):  # never "pass --force" for a file --force would refuse (issue 16)
        with pytest.raises(DiscreteActionsError, match=r"TEACHERS_GUIDE.md, which discrete-actions did not write"):
            course.copy_course(tmp_path, force=force)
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
    (tmp_path / "my_notes.md").write_text("mine")  # not the package's
    with pytest.raises(DiscreteActionsError, match=f"already holds {NOTEBOOKS[0]}.*, written by discrete-actions"):
        course.copy_course(tmp_path)
    (tmp_path / NOTEBOOKS[0]).unlink()  # a notebook deleted: --force restores it
    course.copy_course(tmp_path, force=True)
    assert (tmp_path / "my_notes.md").read_text() == "mine"
    assert files.is_complete(tmp_path, course.MANIFEST)


def test_force_never_replaces_a_students_edits_or_a_link(tmp_path):
    """Finding 3 (hostile reader): a file whose sha256 no longer matches the manifest is the
    student's, and a symbolic link among the targets is the user's: --force refuses both."""
    course.copy_course(tmp_path / "c")
    edited = tmp_path / "c" / NOTEBOOKS[0]
    edited.write_text('{"edited": true}')
    with pytest.raises(DiscreteActionsError, match=f"holds {NOTEBOOKS[0]}, changed since discrete-actions wrote it"):
        course.copy_course(tmp_path / "c", force=True)
    assert edited.read_text() == '{"edited": true}'
    precious = tmp_path / "precious.txt"
    precious.write_text("keep")
    (tmp_path / "d").mkdir()
    (tmp_path / "d" / "glossary.md").symlink_to(precious)
    for force in (False, True):
        with pytest.raises(DiscreteActionsError, match="glossary.md is a symbolic link"):
            course.copy_course(tmp_path / "d", force=force)
    assert (tmp_path / "d" / "glossary.md").is_symlink() and precious.read_text() == "keep"


def test_an_interrupted_course_removes_the_folder_it_made(tmp_path, monkeypatch):
    """Finding 10: a DIR the command created is removed if the copy fails before the set is in place."""
    monkeypatch.setenv(files.FAULT_ENV, "set-staged:raise")
    with pytest.raises(OSError, match="fault injected"):
        course.copy_course(tmp_path / "new" / "deeper")
    assert list(tmp_path.iterdir()) == []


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
    assert err.count("\n") == 1 and "TEACHERS_GUIDE.md" in err and "move it away" in err and "--force" not in err
    assert listing(tmp_path) == [course.GUIDE]
