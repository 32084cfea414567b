"""environment.yml (conda, Binder) and pyproject.toml (pip) list the same packages."""

import re
from pathlib import Path

import tomllib

ROOT = Path(__file__).resolve().parents[1]


def _name(spec: str) -> tuple[str, str]:
    m = re.match(r"\s*([A-Za-z0-9_.\-]+)\s*(.*)", spec)
    return m.group(1).lower().replace("_", "-"), m.group(2).replace(" ", "")


def test_environment_and_pyproject_agree():
    py = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    pip_specs = dict(_name(s) for s in py["dependencies"] + py["optional-dependencies"]["test"])
    conda_specs = {}
    text = (ROOT / "environment.yml").read_text()
    for line in text.split("dependencies:", 1)[1].splitlines():
        m = re.match(r"  - ([A-Za-z][^#:]*)$", line)
        if m:
            name, bound = _name(m.group(1))
            if name not in {"python", "pip"}:
                conda_specs[name] = bound
    assert conda_specs == pip_specs
    assert all(b.startswith(">=") for b in pip_specs.values()), "lower bounds, not pins"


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
