"""What Binder would build from this repository.

Binder builds with repo2docker. Without Docker, ``repo2docker --no-build --debug`` still writes the
Dockerfile it would build, from the same files Binder reads, so the recipe is checked here even
though the image itself is never built (no Docker engine, and no conda channel, on these machines).
"""

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _repo2docker() -> list[str]:
    exe = shutil.which("repo2docker", path=str(Path(sys.executable).parent)) or shutil.which("repo2docker")
    if exe is None:
        pytest.fail("repo2docker is not installed (it is in the test extras: pip install -e '.[test]')")
    return [exe]


@pytest.fixture(scope="module")
def dockerfile(tmp_path_factory) -> str:
    # Only the files git tracks, as Binder sees them (no .venv, no results, no settings.json).
    src = tmp_path_factory.mktemp("binder") / "repo"
    files = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, capture_output=True, check=True).stdout
    for name in filter(None, files.decode().split("\0")):
        target = src / name
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(ROOT / name, target)
    # Binder's user: uid 1000, jovyan (the default is whoever runs the test, root in CI).
    run = subprocess.run(
        [*_repo2docker(), "--no-build", "--debug", "--user-id", "1000", "--user-name", "jovyan", str(src)],
        capture_output=True, text=True, timeout=120, env={**os.environ, "PYTHONUNBUFFERED": "1"},
    )  # fmt: skip
    assert run.returncode == 0, run.stderr[-2000:]
    return run.stdout + run.stderr


def test_binder_builds_our_conda_environment_on_our_python(dockerfile):
    # Picked the conda build pack, with the base environment for the Python we pin.
    pin = re.search(r"^\s+- python=(\d+\.\d+)\s*$", (ROOT / "environment.yml").read_text(), re.M)
    assert pin, "environment.yml pins no python=X.Y"
    assert f"Building conda environment for python={pin.group(1)}" in dockerfile
    assert "Python version unspecified" not in dockerfile


def test_binder_installs_the_package_from_the_repository_then_runs_postbuild(dockerfile):
    lines = dockerfile.splitlines()

    def first(pattern: str) -> int:
        hits = [i for i, line in enumerate(lines) if re.search(pattern, line)]
        assert hits, f"no line matching {pattern!r} in the Dockerfile"
        return hits[0]

    copy = first(r"^COPY --chown=1000:1000 src/ \$\{REPO_DIR\}/")
    env = first(r"env update -p \$\{NB_PYTHON_PREFIX\} --file \"environment.yml\"")
    post = first(r"^RUN \./postBuild")
    # environment.yml's `-e .` needs the repository in place: repo2docker installs the environment
    # after copying the repository only when it sees that local requirement.
    assert copy < env < post
    workdir = [line.strip() for line in lines[:env] if line.startswith("WORKDIR ")]
    assert workdir and workdir[-1] == "WORKDIR ${REPO_DIR}"  # where `-e .` resolves
