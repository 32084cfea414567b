"""The shipped experience set is exactly what `simulate --seed 0` makes, in schema 2."""

import json
from pathlib import Path

import numpy as np
import pytest

from discrete_actions.experiences import SCHEMA, collect, load

DATA = Path(__file__).resolve().parents[1] / "data" / "experiences.npz"


@pytest.fixture(scope="module")
def shipped():
    return load(DATA)


def test_shipped_data_regenerates(shipped):
    fresh = collect(seed=0)
    assert shipped.seed == 0
    assert list(shipped.controller) == list(fresh.controller)
    assert np.array_equal(shipped.params, fresh.params, equal_nan=True)
    assert np.array_equal(shipped.offsets, fresh.offsets)
    # Bit-identical on the machine that made it; a tight tolerance across machines.
    np.testing.assert_allclose(shipped.samples, fresh.samples, rtol=0, atol=1e-6)
    np.testing.assert_allclose(shipped.sonar, fresh.sonar.astype(np.float32), rtol=0, atol=1e-4)
    np.testing.assert_allclose(shipped.pose, fresh.pose.astype(np.float32), rtol=0, atol=1e-4)
    # The truth fields of schema 2.
    assert np.array_equal(shipped.contact, fresh.contact)
    np.testing.assert_allclose(shipped.command, fresh.command.astype(np.float32), rtol=0, atol=1e-4)
    np.testing.assert_allclose(shipped.start_pose, fresh.start_pose.astype(np.float32), rtol=0, atol=1e-4)
    np.testing.assert_allclose(shipped.start_sonar, fresh.start_sonar.astype(np.float32), rtol=0, atol=1e-4)
    assert np.array_equal(shipped.pen_seed, fresh.pen_seed)
    assert shipped.meta["interventions"] == fresh.meta["interventions"]


def test_shipped_data_is_the_papers_design(shipped):
    assert shipped.counts() == {"wheels": 96, "null": 12, "open_space": 12}
    with np.load(DATA, allow_pickle=False) as z:
        assert str(z["schema"]) == SCHEMA
        meta = json.loads(str(z["meta"]))
    assert meta["param_range"] == [-100.0, 200.0]
    assert set(meta) >= {"units", "package_version", "pymunk_version"}


def test_shipped_contacts_are_plausible(shipped):
    """Contact is the world's truth: the robot touches things some of the time, not always,
    and a run that touches something throughout is rare."""
    share = shipped.contact.mean()
    assert 0.01 < share < 0.5
    per_run = np.bincount(shipped.owner, weights=shipped.contact, minlength=shipped.n) / shipped.lengths
    assert np.sum(per_run > 0.99) < shipped.n / 4
    assert DATA.stat().st_size < 11e6  # the file is committed: it stays small
