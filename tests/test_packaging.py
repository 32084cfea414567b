"""environment.yml (conda, Binder) and pyproject.toml (pip) list the same packages."""

import re
from pathlib import Path

import tomllib

ROOT = Path(__file__).resolve().parents[1]
# conda-forge names that differ from PyPI's
CONDA_TO_PYPI = {"playwright-python": "playwright"}


def _name(spec: str) -> tuple[str, str]:
    m = re.match(r"\s*([A-Za-z0-9_.\-]+)\s*(.*)", spec)
    return m.group(1).lower().replace("_", "-"), m.group(2).replace(" ", "")


def test_environment_and_pyproject_agree():
    py = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    extras = py["optional-dependencies"]
    pip_specs = dict(_name(s) for s in py["dependencies"] + extras["test"] + extras["sweep"])
    conda_specs = {}
    python = None
    text = (ROOT / "environment.yml").read_text()
    for line in text.split("dependencies:", 1)[1].splitlines():
        # conda packages, and the pip section's packages from PyPI
        m = re.match(r"  (?:    )?- ([A-Za-z][^#:]*?)\s*(#.*)?$", line)
        if m:
            name, bound = _name(m.group(1))
            if name == "python":
                python = bound
            elif name != "pip":
                conda_specs[CONDA_TO_PYPI.get(name, name)] = bound
    assert conda_specs == pip_specs
    assert all(b.startswith(">=") for b in pip_specs.values()), "lower bounds, not pins"
    # Binder matches its base environment to an exact X.Y only; it must be one pip allows.
    m = re.fullmatch(r"=(3)\.(\d+)", python or "")
    assert m, f"environment.yml: python must be pinned as python=3.Y, got {python!r}"
    low = re.fullmatch(r">=3\.(\d+)", py["requires-python"])
    assert low and int(m.group(2)) >= int(low.group(1))


def test_required_layout_exists():
    for name in [
        "notebooks",
        "discrete_actions",
        "data",
        "tests",
        "environment.yml",
        "README.md",
        "pyproject.toml",
        "Makefile",
        ".ci/run",
        "LICENSE",
        "CITATION.cff",
        "data/README.md",
    ]:
        assert (ROOT / name).exists(), name


def test_make_test_installs_the_sweep_extra():
    """`make test` runs the Dask tests of the sweep, so it installs the extra that has dask."""
    make = (ROOT / "Makefile").read_text()
    assert re.search(r'pip install .*-e "\.\[test,sweep\]"', make), "the Makefile must install .[test,sweep]"
    sweep = {_name(s)[0] for s in tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
             ["optional-dependencies"]["sweep"]}  # fmt: skip
    assert {"dask", "distributed"} <= sweep
