"""The course outside the repository: the notebooks copied for a class.

``python -m discrete_actions course DIR`` copies the notebooks (the teacher's edition, with
solutions and the teacher's guide) to DIR; ``--student`` writes them without the cells tagged
``solution``. The notebooks need nothing else beside them: they load the shipped experience
set through the installed package (``experiences.load_shipped``), and a panel's saved
settings go to ``settings.json`` in DIR.
"""

from __future__ import annotations

import os
from pathlib import Path

import nbformat

from .checks import DiscreteActionsError
from .files import package_dir, write_text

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


def copy_course(dest: str | os.PathLike, student: bool = False, force: bool = False) -> list[Path]:
    """Copy the notebooks to ``dest`` (created if needed); returns the files written.

    Existing notebooks in ``dest`` are kept unless ``force``: a student's work is never
    overwritten by accident.
    """
    dest = Path(dest)
    if dest.exists() and not dest.is_dir():
        raise DiscreteActionsError(f"DIR {str(dest)!r} exists and is not a folder")
    sources = notebooks()
    clash = [p.name for p in sources if (dest / p.name).exists()]
    if clash and not force:
        raise DiscreteActionsError(
            f"DIR {str(dest)!r} already holds {', '.join(clash[:3])}{' ...' if len(clash) > 3 else ''}; "
            "pass --force to overwrite them"
        )
    dest.mkdir(parents=True, exist_ok=True)
    written = []
    for src in sources:
        nb = nbformat.read(src, as_version=4)
        if student:
            nb = student_edition(nb)
        written.append(write_text(dest / src.name, nbformat.writes(nb) + "\n"))
    guide = package_dir("notebooks") / "README.md"
    if not student and guide.exists():
        written.append(write_text(dest / "TEACHERS_GUIDE.md", guide.read_text(encoding="utf-8")))
    return written
