"""The course outside the repository: the notebooks copied for a class.

``python -m discrete_actions course DIR`` copies the notebooks (the teacher's edition, with
solutions and the teacher's guide) to DIR; ``--student`` writes them without the cells tagged
``solution``. Every target is checked before anything is written, and ``--force`` replaces
only the files the package wrote there (listed in DIR's ``.discrete-actions-course.json``).
The notebooks need nothing else beside them: they load the shipped experience
set through the installed package (``experiences.load_shipped``), and a panel's saved
settings go to ``settings.json`` in DIR.
"""

from __future__ import annotations

import os
from pathlib import Path

import nbformat

from .checks import DiscreteActionsError
from .files import check_out_dir, package_dir, read_manifest, write_set

SOLUTION_TAG = "solution"


def notebooks() -> list[Path]:
    """The course's notebooks, in order."""
    found = sorted(package_dir("notebooks").glob("[0-9][0-9]_*.ipynb"))
    if not found:
        raise DiscreteActionsError(f"no notebooks found in {package_dir('notebooks')}: is the package installed whole?")
    return found


def student_edition(nb: nbformat.NotebookNode) -> nbformat.NotebookNode:
    """``nb`` without its solution cells. Outputs stay (a student sees what a run gives), and
    the code cells are renumbered 1, 2, ... as if the edition had been run in order."""
    nb = nbformat.from_dict(nb)
    nb.cells = [c for c in nb.cells if SOLUTION_TAG not in c.get("metadata", {}).get("tags", [])]
    count = 0
    for c in nb.cells:
        if c.cell_type == "code":
            count += 1
            c.execution_count = count
            for o in c.outputs:
                if "execution_count" in o:
                    o.execution_count = count
    return nb


MANIFEST = ".discrete-actions-course.json"  # the files the package wrote in DIR (files.write_set)
GUIDE = "TEACHERS_GUIDE.md"


def _names(names: list[str]) -> str:
    return ", ".join(names[:3]) + (f" and {len(names) - 3} more" if len(names) > 3 else "")


def copy_course(dest: str | os.PathLike, student: bool = False, force: bool = False) -> list[Path]:
    """Copy the notebooks (and, for the teacher's edition, the teacher's guide) to ``dest``
    (created if needed); returns the files written.

    Every target is checked before anything is written. Without ``force`` a file already there
    is an error (a student's work is never overwritten by accident), and so is a file the
    package wrote before that the new edition lacks (the teacher's guide under ``--student``).
    With ``force`` the package replaces only files it wrote, as its manifest in ``dest``
    (``.discrete-actions-course.json``) lists them, and removes those the new edition lacks (so
    ``--student --force`` over a teacher's copy leaves no guide and no solutions); a file it did
    not write is never replaced. A folder where a file must go is an error either way. The set
    is written by ``files.write_set``: all new files first, the manifest last.
    """
    dest = check_out_dir(dest, "DIR")
    edition = "student" if student else "teacher"
    contents: dict[str, bytes] = {}
    for src in notebooks():
        nb = nbformat.read(src, as_version=4)
        if student:
            nb = student_edition(nb)
        contents[src.name] = (nbformat.writes(nb) + "\n").encode("utf-8")
    guide = package_dir("notebooks") / "README.md"
    if not student and guide.exists():
        contents[GUIDE] = guide.read_bytes()
    where = f"DIR {str(dest)!r}"
    folders = [n for n in [*contents, MANIFEST] if (dest / n).is_dir()]
    if folders:
        raise DiscreteActionsError(f"{where} holds a folder named {_names(folders)} where a file must go; move it away")
    ours = set((read_manifest(dest, MANIFEST) or {}).get("files", {}))
    present = [n for n in contents if os.path.lexists(dest / n)]
    stale = sorted(n for n in ours - set(contents) if os.path.lexists(dest / n))
    if not force and (present or stale):
        extra = f" ({_names(stale)} from an earlier copy would be removed)" if stale else ""
        raise DiscreteActionsError(
            f"{where} already holds {_names(present + stale)}{extra}; pass --force to replace them"
        )
    foreign = [n for n in present if n not in ours]
    if foreign:
        raise DiscreteActionsError(
            f"{where} holds {_names(foreign)}, which discrete-actions did not write (its manifest {MANIFEST} "
            "does not list them); --force replaces only the package's own files: move them away first"
        )
    written = write_set(dest, contents, manifest_name=MANIFEST, info={"edition": edition})
    return [p for p in written if p.name != MANIFEST]
