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


# Float rounding differs between CPUs (numpy's SIMD maths, the physics engine's build), and
# the pen carries its state from run to run: a difference of 1e-12 in one run can tip a later
# collision, after which the runs part ways (measured on an AMD EPYC against the machine that
# made the file: the first 46 runs equal to 1e-6, 32 of 120 differ later). So the test holds the
# early runs to a tight tolerance, the design of every run exactly, and the whole set to its
# statistics: a change to the simulator or the plan fails it at run 0, a CPU's rounding does not.
EARLY = 20  # runs compared sample by sample


def test_shipped_data_regenerates(shipped):
    fresh = collect(seed=0)
    assert shipped.seed == 0
    assert list(shipped.controller) == list(fresh.controller)
    assert np.array_equal(shipped.params, fresh.params, equal_nan=True)
    assert np.array_equal(shipped.offsets, fresh.offsets)
    assert np.array_equal(shipped.pen_seed, fresh.pen_seed)
    assert shipped.meta["interventions"] == fresh.meta["interventions"]
    end = shipped.offsets[EARLY]
    np.testing.assert_allclose(shipped.samples[:end], fresh.samples[:end], rtol=0, atol=1e-6)
    np.testing.assert_allclose(shipped.sonar[:end], fresh.sonar[:end].astype(np.float32), rtol=0, atol=1e-4)
    np.testing.assert_allclose(shipped.pose[:end], fresh.pose[:end].astype(np.float32), rtol=0, atol=1e-4)
    assert np.array_equal(shipped.contact[:end], fresh.contact[:end])
    np.testing.assert_allclose(shipped.command[:end], fresh.command[:end].astype(np.float32), rtol=0, atol=1e-4)
    np.testing.assert_allclose(shipped.start_pose[:EARLY], fresh.start_pose[:EARLY].astype(np.float32), atol=1e-4)
    np.testing.assert_allclose(shipped.start_sonar[:EARLY], fresh.start_sonar[:EARLY].astype(np.float32), atol=1e-4)
    # Every controller's channels: means within a twentieth of a standard deviation (measured
    # across machines: at most 0.003), contact in nearly the same ticks.
    for name in ("wheels", "null", "open_space"):
        runs = np.flatnonzero(shipped.controller == name)
        a, b = (np.concatenate([s.samples[s.offsets[i] : s.offsets[i + 1]] for i in runs]) for s in (shipped, fresh))
        assert np.all(np.abs(a.mean(0) - b.mean(0)) <= 0.05 * a.std(0) + 1e-9), name
    assert np.mean(shipped.contact != fresh.contact) < 0.05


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
