"""One fact, one home: each number or list below is written in one module and imported elsewhere.

A restated literal drifts: change the home and the copy silently disagrees. The test greps the
package and the notebooks' code cells for each fact's literal and holds it to its home. The
simulator's own files (robot.py, experiences.py, world.py, controllers.py) hold the homes of the
robot's facts and are checked by their own tests, so they are not scanned here. Markdown cells
are not scanned either: a lesson may quote a number (b = 0.33 m) for the reader to compute with.
"""

from __future__ import annotations

import re
from fnmatch import fnmatch
from pathlib import Path

import nbformat
import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "discrete_actions"
SIMULATOR = {"robot.py", "experiences.py", "world.py", "controllers.py"}
NOTEBOOKS = (("*.ipynb", ""),)  # allowed lines: every line of every notebook

# (the fact, a regex for its literal, the module that is its home, lines allowed elsewhere: an
# equal number that is another fact, as (file, text on the line)).
FACTS = [
    ("the wheels parameter range (paper 3.1)", r"-100(\.0)?,\s*200(\.0)?\b", "experiences.py", ()),
    (
        "the wheelbase, 0.33 m",
        r"(?<![\w.])(0\.33|330)(?![\w.])",
        "robot.py",
        (
            ("planning.py", "margin: float = 0.33"),  # the robot's half diagonal, rounded up
        ),
    ),
    # Lists of names: in the package only (a notebook's loop may spell out what it loops over).
    ("the controllers' names", r"\(\s*\"wheels\",\s*\"null\",\s*\"open_space\"\s*\)", "controllers.py", NOTEBOOKS),
    ("the centroid tests", r"\(\s*\"randomization\",\s*\"gtest\"\s*\)", "config.py", NOTEBOOKS),
    ("the multiple-comparison corrections", r"\(\s*\"none\",\s*\"holm\",\s*\"bh\"\s*\)", "config.py", NOTEBOOKS),
    ("the DTW engines", r"\(\s*\"numba\",\s*\"tslearn\"\s*\)", "config.py", NOTEBOOKS),
    ("the randomization tie tolerance", r"TIE_TOL\s*=", "checks.py", ()),
    ("the significance-level check", r"check_float\([^)\n]*alpha", "checks.py", ()),
    (
        "the still-speed threshold, 40 mm/s",
        r"(?<![\w.])40\.0(?![\w.])",
        "naming.py",
        (("control.py", "open_space_swing"),),
    ),  # the control's speed swing, another fact  # fmt: skip
    ("the pen size, 5 m", r"\"size\",\s*5(\.0)?\b|\bsize: float = 5(\.0)?\b", "world.py", ()),
    # Planning geometry: the goal disc, the step, the time limit, the reachable goal centres.
    (
        "the goal radius, 0.3 m",
        r"(radius|goal_radius\")\W[^\n=:]*[=:]\s*0\.3\b|Circle\([^)\n]*\b0\.3\b",
        "planning.py",
        (),
    ),  # fmt: skip
    (
        "the planning step, 1 s",
        r"\bstep: float = 1\.0\b|\"step\":\s*1\.0\b",
        "planning.py",
        (("widgets.py", "def slider("),),
    ),  # a slider's step  # fmt: skip
    ("the trial time limit, 60 s", r"time_limit\W[^\n=:]*[=:]\s*60(\.0)?\b|default=60(\.0)?\b", "planning.py", ()),
    ("the reachable goal centres", r"0\.7,\s*4\.3", "planning.py", ()),
]

# Config's defaults: the reproduce command builds its options from Config itself.
CONFIG_OPTIONS = (
    r"add_argument\(\s*\"--(L|M|k|band|engine|grid|alpha|experience-alpha|correction|test|screen|randomizations)\""
)


def sources() -> list[tuple[str, str]]:
    """(name, text) of every scanned file: the package's modules and the notebooks' code."""
    out = [(p.name, p.read_text(encoding="utf-8")) for p in sorted(PACKAGE.glob("*.py")) if p.name not in SIMULATOR]
    for nb_path in sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.ipynb")):
        nb = nbformat.read(nb_path, as_version=4)
        code = "\n".join(c.source for c in nb.cells if c.cell_type == "code")
        out.append((nb_path.name, code))
    return out


def strays(pattern: str, home: str, allowed: tuple[tuple[str, str], ...], files: list[tuple[str, str]]) -> list[str]:
    found = []
    for name, text in files:
        if name == home:
            continue
        for line in text.splitlines():
            if re.search(pattern, line) and not any(fnmatch(name, f) and snippet in line for f, snippet in allowed):
                found.append(f"{name}: {line.strip()}")
    return found


@pytest.mark.parametrize("fact, pattern, home, allowed", FACTS, ids=[f[0] for f in FACTS])
def test_each_fact_has_one_home(fact, pattern, home, allowed):
    found = strays(pattern, home, allowed, sources())
    assert not found, f"{fact} is restated outside {home}; import it from there:\n" + "\n".join(found)


@pytest.mark.parametrize("fact, pattern, home, allowed", FACTS, ids=[f[0] for f in FACTS])
def test_each_pattern_finds_its_fact(fact, pattern, home, allowed):
    # The regexes must see what they police: each one, on a restatement of its fact.
    samples = {
        "the wheels parameter range (paper 3.1)": "lo, hi = meta.get('param_range', [-100.0, 200.0])",
        "the wheelbase, 0.33 m": "def name_outcome(v, w, wheelbase: float = 0.33) -> str:",
        "the controllers' names": 'names = ("wheels", "null", "open_space")',
        "the centroid tests": 'options = ("randomization", "gtest")',
        "the multiple-comparison corrections": 'options = ("none", "holm", "bh")',
        "the DTW engines": 'ENGINES = ("numba", "tslearn")',
        "the randomization tie tolerance": "TIE_TOL = 1e-12",
        "the significance-level check": 'alpha = check_float("alpha", alpha, 0.0, 1.0, open_lo=True)',
        "the still-speed threshold, 40 mm/s": "if max(abs(r), abs(l)) <= 40.0:",
        "the pen size, 5 m": 's = float(es.meta.get("pen", {}).get("size", 5.0))',
        "the goal radius, 0.3 m": "def tasks(n: int, seed: int = 0, radius: float = 0.3) -> list:",
        "the planning step, 1 s": "    step: float = 1.0,",
        "the trial time limit, 60 s": "def plan_panel(action_sets, task, time_limit: float = 60.0):",
        "the reachable goal centres": "lo, hi = 0.7, 4.3",
    }
    assert strays(pattern, home, allowed, [("elsewhere.py", samples[fact])])


def test_reproduce_options_come_from_config():
    cli = (PACKAGE / "cli.py").read_text(encoding="utf-8")
    assert not re.search(CONFIG_OPTIONS, cli), "a reproduce option restates its Config default in cli.py"
    assert re.search(CONFIG_OPTIONS, 'rep.add_argument("--k", type=int, default=8)')
