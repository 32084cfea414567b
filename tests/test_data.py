"""The shipped experience set is exactly what `simulate --seed 0` makes."""

import json
from pathlib import Path

import numpy as np

from discrete_actions.experiences import SCHEMA, collect, load

DATA = Path(__file__).resolve().parents[1] / "data" / "experiences.npz"


def test_shipped_data_regenerates():
    shipped = load(DATA)
    fresh = collect(seed=0)
    assert shipped.seed == 0
    assert list(shipped.controller) == list(fresh.controller)
    assert np.array_equal(shipped.params, fresh.params, equal_nan=True)
    assert np.array_equal(shipped.offsets, fresh.offsets)
    # Bit-identical on the machine that made it; a tight tolerance across machines.
    np.testing.assert_allclose(shipped.samples, fresh.samples, rtol=0, atol=1e-6)
    np.testing.assert_allclose(shipped.sonar, fresh.sonar.astype(np.float32), rtol=0, atol=1e-4)
    np.testing.assert_allclose(shipped.pose, fresh.pose.astype(np.float32), rtol=0, atol=1e-4)


def test_shipped_data_is_the_papers_design():
    es = load(DATA)
    assert es.counts() == {"wheels": 96, "null": 12, "open_space": 12}
    with np.load(DATA, allow_pickle=False) as z:
        assert str(z["schema"]) == SCHEMA
        meta = json.loads(str(z["meta"]))
    assert meta["param_range"] == [-100.0, 200.0]
    assert set(meta) >= {"units", "package_version", "pymunk_version"}
