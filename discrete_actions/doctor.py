"""An installation self-check: ``python -m discrete_actions doctor``.

Reports the versions that matter, whether JupyterLab can render the widget panels (the
ipywidgets front end is installed where this JupyterLab looks for extensions, and its major
version matches ipywidgets'), whether the shipped data and notebooks are found, and where
numba caches the compiled DTW engine (and whether that folder is writable, so that a new
kernel does not compile it again).
"""

from __future__ import annotations

import json
import os
import platform
import sys
import tempfile
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path

PACKAGES = (
    "discrete-actions", "numpy", "scipy", "numba", "pymunk", "matplotlib", "tslearn",
    "ipywidgets", "jupyterlab", "jupyterlab_widgets", "ipykernel", "nbformat",
)  # fmt: skip
WIDGETS_EXTENSION = "@jupyter-widgets/jupyterlab-manager"
TRACKER = "@jupyterlab/notebook-extension:tracker"


@dataclass(frozen=True)
class Check:
    name: str
    ok: bool
    detail: str

    def line(self) -> str:
        return f"[{'ok' if self.ok else '!!'}] {self.name}: {self.detail}"


def _version(name: str) -> str | None:
    try:
        return metadata.version(name)
    except metadata.PackageNotFoundError:
        return None


def versions() -> list[Check]:
    out = [Check("python", True, f"{platform.python_version()} ({platform.platform()})")]
    for name in PACKAGES:
        v = _version(name)
        out.append(Check(name, v is not None, v or "not installed"))
    return out


def widgets_in_lab() -> Check:
    """Whether JupyterLab finds the ipywidgets front end, in a version that fits ipywidgets."""
    from jupyter_core.paths import jupyter_path

    ipyw = _version("ipywidgets")
    lab = _version("jupyterlab")
    if ipyw is None or lab is None:
        return Check("widgets in JupyterLab", False, "ipywidgets or jupyterlab is not installed")
    for folder in jupyter_path("labextensions"):
        pkg = Path(folder) / WIDGETS_EXTENSION / "package.json"
        if pkg.exists():
            ext = json.loads(pkg.read_text(encoding="utf-8")).get("version", "?")
            # ipywidgets 8 pairs with jupyterlab-manager 5 (jupyterlab_widgets 3).
            fits = ext.split(".")[0] == "5" and ipyw.split(".")[0] == "8" and int(lab.split(".")[0]) >= 4
            detail = f"{WIDGETS_EXTENSION} {ext} in {folder}; ipywidgets {ipyw}, JupyterLab {lab}"
            if fits:
                return Check("widgets in JupyterLab", True, detail + ": panels will render")
            return Check("widgets in JupyterLab", False, detail + ": versions do not fit (need ipywidgets 8, "
                         "jupyterlab_widgets 3, JupyterLab 4); pip install -U ipywidgets jupyterlab")  # fmt: skip
    return Check("widgets in JupyterLab", False, f"{WIDGETS_EXTENSION} not found in {jupyter_path('labextensions')}; "
                 "pip install jupyterlab_widgets")  # fmt: skip


def lab_overrides_path(prefix: str | os.PathLike = sys.prefix) -> Path:
    """JupyterLab's settings overrides for the environment at ``prefix``."""
    return Path(prefix) / "share" / "jupyter" / "lab" / "settings" / "overrides.json"


def write_lab_settings(prefix: str | os.PathLike = sys.prefix) -> Path:
    """Set JupyterLab's notebook windowing mode to ``defer`` in this environment's overrides
    (kept: every other override). In the "full" mode an off-screen panel can vanish."""
    from .checks import DiscreteActionsError
    from .files import write_text

    path = lab_overrides_path(prefix)
    try:
        doc = json.loads(path.read_text(encoding="utf-8")) if path.exists() else {}
    except (OSError, UnicodeDecodeError, ValueError, RecursionError) as e:
        raise DiscreteActionsError(f"--lab-settings: cannot read JupyterLab's overrides {str(path)!r} ({e})") from None
    if not isinstance(doc, dict) or not isinstance(doc.get(TRACKER, {}), dict):
        raise DiscreteActionsError(
            f"--lab-settings: JupyterLab's overrides {str(path)!r} are not a JSON object of settings; "
            "fix or remove the file first"
        )
    doc.setdefault(TRACKER, {})["windowingMode"] = "defer"
    path.parent.mkdir(parents=True, exist_ok=True)
    return write_text(path, json.dumps(doc, indent=2) + "\n")


def windowing() -> Check:
    path = lab_overrides_path()
    mode = None
    if path.exists():
        try:
            mode = json.loads(path.read_text(encoding="utf-8")).get(TRACKER, {}).get("windowingMode")
        except (OSError, json.JSONDecodeError):
            mode = None
    if mode == "full":
        return Check("JupyterLab windowing", False, f"'full' in {path}: off-screen panels can vanish; "
                     "python -m discrete_actions doctor --lab-settings sets 'defer'")  # fmt: skip
    return Check("JupyterLab windowing", True, f"{mode or 'the default'} ({path})")


def numba_cache() -> Check:
    """Where numba keeps the compiled DTW engine, whether it is warm, and whether it is writable."""
    import numpy as np

    from . import dtw

    seconds = dtw.warm_up()  # compiles every kernel, or loads it from the cache
    x = dtw.cdist(np.array([[[0.0], [1.0]]]), np.array([[[0.0], [2.0]]]))
    if abs(float(x[0, 0]) - 1.0) > 1e-12:
        return Check("numba cache", False, f"the DTW engine computed {x[0, 0]} for a distance of 1")
    cache = getattr(dtw._cdist, "_cache", None)  # noqa: SLF001 -- the numba kernel itself: its cache, to report
    folder = Path(getattr(cache, "_cache_path", "") or tempfile.gettempdir())
    writable = folder.is_dir() and os.access(folder, os.W_OK)
    entries = len(list(folder.glob("dtw.*.nbi"))) if folder.is_dir() else 0
    detail = f"{folder} ({entries} compiled functions cached; the engine answered in {seconds:.1f} s)"
    if not writable:
        return Check("numba cache", False, detail + ": not writable, so every new kernel compiles again; "
                     "set NUMBA_CACHE_DIR to a writable folder")  # fmt: skip
    return Check("numba cache", True, detail)


def shipped_files() -> list[Check]:
    from .course import notebooks
    from .experiences import load_shipped, shipped_path

    out = []
    try:
        es = load_shipped()
        out.append(Check("shipped data", True, f"{shipped_path()}: {es.n} experiences"))
    except Exception as e:  # the doctor reports, it does not stop
        out.append(Check("shipped data", False, str(e)))
    try:
        found = notebooks()
        out.append(Check("notebooks", True, f"{len(found)} in {found[0].parent}"))
    except Exception as e:
        out.append(Check("notebooks", False, str(e)))
    return out


def run() -> list[Check]:
    return [*versions(), widgets_in_lab(), windowing(), numba_cache(), *shipped_files()]
