"""The capstone's options work without editing the library (issue 18): a new parameter
distribution from the command line (`simulate --param-range`), which the method's grid follows."""

import numpy as np
import pytest

from discrete_actions.cli import main
from discrete_actions.experiences import load
from discrete_actions.pipeline import Config, Pipeline


def test_simulate_param_range_draws_from_it_and_the_grid_follows(tmp_path, capsys):
    out = tmp_path / "e.npz"
    args = ["simulate", "--seed", "4", "--wheels", "5", "--null", "1", "--open-space", "0"]
    assert main([*args, "--param-range=-50,300", "--out", str(out)]) == 0
    es = load(out)
    wheels = es.params[es.controller == "wheels"]
    assert wheels.min() >= -50 and wheels.max() <= 300
    assert list(es.meta["param_range"]) == [-50.0, 300.0]
    grid = Pipeline(es).grid(Config())
    assert (grid.lo, grid.hi) == (-50.0, 300.0)
    # the default is the paper's range, as before
    default = tmp_path / "d.npz"
    assert main([*args, "--out", str(default)]) == 0
    assert list(load(default).meta["param_range"]) == [-100.0, 200.0]
    assert not np.array_equal(load(default).params, es.params)


@pytest.mark.parametrize(
    "value, needle",
    [
        ("0,400,1", "LOW,HIGH"),
        ("fast,slow", "LOW,HIGH"),
        ("200,100", "LOW must be below HIGH"),
        ("100,100", "LOW must be below HIGH"),
        ("0,500", "[-400, 400]"),
        ("nan,100", "[-400, 400]"),
    ],
)
def test_simulate_param_range_bad_input_is_one_line_naming_the_option(tmp_path, capsys, value, needle):
    out = tmp_path / "e.npz"
    assert main(["simulate", f"--param-range={value}", "--out", str(out)]) == 2  # bad input
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert "--param-range" in err and needle in err and repr(value) in err
    assert not out.exists()
