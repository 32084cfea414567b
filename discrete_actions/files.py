"""Files: atomic writes, and where the package's own notebooks and data are.

An interrupted or failed write never leaves a half-written or empty file at the target: it is
either the old file (or absent) or the complete new one.

The notebooks and the shipped experience set live in the repository's ``notebooks/`` and
``data/``; a wheel carries them as ``discrete_actions._notebooks`` and ``discrete_actions._data``
(pyproject.toml). ``package_dir`` finds them either way.
"""

from __future__ import annotations

import contextlib
import importlib.resources
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import BinaryIO

from .checks import DiscreteActionsError


@contextlib.contextmanager
def atomic_write(path: str | os.PathLike) -> Iterator[BinaryIO]:
    """Open a temporary file for writing bytes; on success it replaces ``path``."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes it private; our files are not
        with os.fdopen(fd, "wb") as f:
            yield f
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        # Whatever stopped us (an error, Ctrl-C), never leave the temporary file behind.
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def write_text(path: str | os.PathLike, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically."""
    with atomic_write(path) as f:
        f.write(text.encode("utf-8"))
    return Path(path)


def package_dir(name: str) -> Path:
    """The folder of the package's ``notebooks`` or ``data``: inside an installed wheel, or in
    the source checkout this module belongs to (an editable install)."""
    if name not in ("notebooks", "data"):
        raise DiscreteActionsError(f"name must be 'notebooks' or 'data', got {name!r}")
    try:
        return Path(str(importlib.resources.files(f"discrete_actions._{name}")))
    except ModuleNotFoundError:
        return Path(__file__).resolve().parents[1] / name
