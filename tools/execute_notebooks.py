"""Re-execute notebooks in place, in order, and strip widget state before they are committed.

    python tools/execute_notebooks.py notebooks/*.ipynb

Used by `make notebooks`. A notebook is product: its committed outputs are what the library
prints now. ``metadata.widgets`` (widget state, which changes every run) is removed.

The kernel talks to this process over IPC sockets in a private temporary folder, not TCP
ports: on a busy machine (a Dask cluster, other kernels) a one-call ``execute()`` over TCP sat
idle forever in 3 of 5 tries, and over IPC it never did.
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

import nbformat
from jupyter_client.manager import KernelManager
from nbclient import NotebookClient


def execute(path: Path) -> float:
    nb = nbformat.read(path, as_version=4)
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="nbexec-") as sockets:
        km = KernelManager(kernel_name="python3", transport="ipc", ip=str(Path(sockets) / "kernel"))
        client = NotebookClient(
            nb, km=km, timeout=300, kernel_name="python3", resources={"metadata": {"path": str(path.parent)}}
        )
        try:
            client.execute()
        finally:  # a kernel manager we made is ours to stop (nbclient stops only its own)
            if km.has_kernel:
                km.shutdown_kernel(now=True)
    elapsed = time.perf_counter() - t0
    nb.metadata.pop("widgets", None)
    for cell in nb.cells:
        cell.metadata.pop("execution", None)
    nbformat.write(nb, path)
    return elapsed


def main(paths: list[str]) -> int:
    for p in sorted(paths):
        print(f"{p}: {execute(Path(p)):.1f} s", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
