"""The command line: simulate works, bad input is one line and a non-zero exit."""

import subprocess
import sys

import numpy as np
import pytest

from discrete_actions.cli import main
from discrete_actions.experiences import load


def run(*args):
    return subprocess.run(
        [sys.executable, "-m", "discrete_actions", *args], capture_output=True, text=True, timeout=300
    )


def test_simulate_writes_a_loadable_file(tmp_path):
    out = tmp_path / "e.npz"
    res = run(
        "simulate", "--seed", "2", "--wheels", "3", "--null", "1", "--open-space", "1", "--out", str(out)
    )
    assert res.returncode == 0, res.stderr
    es = load(out)
    assert es.counts() == {"wheels": 3, "null": 1, "open_space": 1}
    assert es.seed == 2
    assert "5 experiences" in res.stdout


@pytest.mark.parametrize(
    "args, needle",
    [
        (["simulate", "--wheels", "-2", "--out", "x.npz"], "--wheels"),
        (["simulate", "--seed", "abc", "--out", "x.npz"], "--seed"),
        (["simulate", "--wheels", "0", "--null", "0", "--open-space", "0", "--out", "x.npz"], "empty"),
        (["simulate", "--out", "x.csv"], "--out"),
        (["simulate", "--out", "missing_dir/x.npz"], "does not exist"),
        (["summary", "--data", "missing.npz"], "does not exist"),
    ],
)
def test_bad_input_is_one_clear_line(args, needle, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    res = subprocess.run(
        [sys.executable, "-m", "discrete_actions", *args], capture_output=True, text=True, cwd=tmp_path
    )
    assert res.returncode != 0
    assert "Traceback" not in res.stderr
    assert needle in res.stderr
    assert not list(tmp_path.glob("*.npz")) and not list(tmp_path.glob(".*tmp"))


def test_truncated_data_file_is_reported(tmp_path, capsys):
    bad = tmp_path / "cut.npz"
    bad.write_bytes(b"PK\x03\x04 not really")
    assert main(["summary", "--data", str(bad)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "cut.npz" in err


def test_summary_of_the_shipped_data(capsys):
    assert main(["summary", "--data", "data/experiences.npz"]) == 0
    out = capsys.readouterr().out
    assert "120 experiences" in out and "| wheels | 96 |" in out
    assert np.isfinite(load("data/experiences.npz").samples).all()
