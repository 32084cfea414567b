"""collect, the file format and its checks, and atomic writes."""

import json
import zipfile

import numpy as np
import pytest

from discrete_actions import experiences as ex
from discrete_actions.checks import DiscreteActionsError
from discrete_actions.controllers import Null, OpenSpace, Wheels, make_controller
from discrete_actions.robot import RobotSpec, Simulator
from discrete_actions.world import PenSpec


@pytest.fixture(scope="module")
def small():
    return ex.collect(seed=5, n_wheels=6, n_null=2, n_open_space=2)


def test_collect_counts_ranges_and_durations(small):
    assert small.counts() == {"wheels": 6, "null": 2, "open_space": 2}
    w = small.indices("wheels")
    assert np.all((small.params[w] >= -100) & (small.params[w] <= 200))
    assert np.all(np.isnan(small.params[small.controller != "wheels"]))
    assert np.all((small.durations >= 10) & (small.durations <= 20 + 1e-9))
    assert small.samples.shape == (small.offsets[-1], 5)
    assert small.sonar.shape == (small.offsets[-1], 7)
    # Controllers come in a random order, not grouped.
    assert list(small.controller) != sorted(small.controller)


def test_collect_is_deterministic(small):
    again = ex.collect(seed=5, n_wheels=6, n_null=2, n_open_space=2)
    for key in ("params", "offsets", "samples", "sonar", "pose"):
        assert np.array_equal(getattr(small, key), getattr(again, key), equal_nan=True)
    other = ex.collect(seed=6, n_wheels=6, n_null=2, n_open_space=2)
    assert not np.array_equal(small.params, other.params, equal_nan=True)


def test_robot_continues_from_where_the_last_run_left_it(small):
    carried_on = np.setdiff1d(np.arange(small.n - 1), small.meta["interventions"])
    ends = small.pose[small.offsets[1:][carried_on] - 1, :2]
    starts = small.pose[small.offsets[1:][carried_on], :2]
    assert np.abs(ends - starts).max() < 0.01


def test_experience_records_and_sample_owners(small):
    owner = small.owner
    assert owner.shape == (small.offsets[-1],) and owner.dtype == np.int64
    assert np.array_equal(np.bincount(owner, minlength=small.n), small.lengths)
    for i in (0, 4, small.n - 1):
        e = small.experience(i)
        assert isinstance(e, ex.Experience) and e.index == i
        assert e.controller == small.controller[i] and isinstance(e.controller, str)
        rows = owner == i
        assert np.array_equal(e.samples, small.samples[rows]) and np.array_equal(e.pose, small.pose[rows])
        assert np.array_equal(e.sonar, small.sonar[rows])
        assert np.array_equal(e.params, small.params[i], equal_nan=True)
    with pytest.raises(AttributeError):
        e.index = 0  # type: ignore[misc]
    with pytest.raises(DiscreteActionsError, match="i must be in"):
        small.experience(small.n)


def test_null_runs_stay_still(small):
    for i in small.indices("null"):
        v = small.experience(i).samples[100:, 3]
        assert np.abs(v).mean() < 10


def test_save_load_roundtrip_and_numpy_only_format(small, tmp_path):
    path = ex.save(small, tmp_path / "e.npz")
    back = ex.load(path)
    assert np.array_equal(back.samples, small.samples)
    assert np.allclose(back.sonar, small.sonar, atol=1e-6)
    assert list(back.controller) == list(small.controller)
    # Readable with numpy alone, no pickle.
    with np.load(path, allow_pickle=False) as z:
        assert set(z.files) == set(ex.KEYS)
        assert str(z["schema"]) == ex.SCHEMA
        assert list(z["channels"]) == list(ex.CHANNELS)
        meta = json.loads(str(z["meta"]))
        assert meta["param_range"] == [-100.0, 200.0]
        i = 3
        seg = z["samples"][z["offsets"][i] : z["offsets"][i + 1]]
        assert np.array_equal(seg, small.experience(i).samples)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"n_wheels": -1}, "n_wheels"),
        ({"n_null": -3}, "n_null"),
        ({"n_wheels": 0, "n_null": 0, "n_open_space": 0}, "empty"),
        ({"seed": -1}, "seed"),
        ({"param_range": (-500, 200)}, "param_range"),
        ({"duration_range": (5, 20)}, "duration_range"),
        ({"duration_range": (18, 12)}, "duration_range"),
    ],
)
def test_collect_rejects_bad_input(kwargs, match):
    with pytest.raises(DiscreteActionsError, match=match):
        ex.collect(**kwargs)


def test_controllers_check_their_input():
    with pytest.raises(DiscreteActionsError, match=r"r must be in \[-400, 400\]"):
        Wheels(450, 0)
    with pytest.raises(DiscreteActionsError, match="l must be"):
        Wheels(0, -401)
    with pytest.raises(DiscreteActionsError, match="controller must be one of"):
        make_controller("teleport")
    assert isinstance(make_controller("null"), Null)
    assert isinstance(make_controller("open_space"), OpenSpace)


@pytest.mark.parametrize("duration", [9.99, 20.5, float("nan")])
def test_run_experience_rejects_bad_duration(duration):
    with pytest.raises(DiscreteActionsError, match="duration"):
        ex.run_experience(Simulator(0), Wheels(100, 100), duration)


def test_open_space_turns_toward_the_longest_reading():
    os_ = OpenSpace()
    left_open = np.array([0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 4.0])  # +90 deg is left
    r, l = os_.command(left_open)
    assert r > l and r + l == pytest.approx(0, abs=0.1)  # turn in place, to the left
    ahead_open = np.array([0.5, 1.0, 3.0, 4.0, 3.0, 1.0, 0.5])
    r, l = os_.command(ahead_open)
    assert r == pytest.approx(l) and r > 100
    blocked = np.array([0.5, 1.0, 0.2, 4.0, 0.2, 1.0, 0.5])
    assert sum(os_.command(blocked)) == pytest.approx(0)


# -- loading bad files ------------------------------------------------------------------------
def test_load_missing_file(tmp_path):
    with pytest.raises(DiscreteActionsError, match="does not exist"):
        ex.load(tmp_path / "nope.npz")


def test_load_truncated_file(small, tmp_path):
    path = ex.save(small, tmp_path / "e.npz")
    data = path.read_bytes()
    bad = tmp_path / "cut.npz"
    bad.write_bytes(data[: len(data) // 2])
    with pytest.raises(DiscreteActionsError, match="cut.npz.*(truncated|corrupt|readable)"):
        ex.load(bad)


def test_load_non_npz_file(tmp_path):
    bad = tmp_path / "notes.npz"
    bad.write_text("this is not an archive\n")
    with pytest.raises(DiscreteActionsError, match="notes.npz"):
        ex.load(bad)
    plain = tmp_path / "array.npy"
    np.save(plain, np.zeros(3))
    with pytest.raises(DiscreteActionsError, match="not an .npz"):
        ex.load(plain)


def test_load_wrong_schema_and_missing_keys(small, tmp_path):
    path = ex.save(small, tmp_path / "e.npz")
    with np.load(path, allow_pickle=False) as z:
        d = {k: z[k] for k in z.files}
    d["schema"] = np.array("discrete-actions/experiences/999")
    np.savez(tmp_path / "schema.npz", **d)
    with pytest.raises(DiscreteActionsError, match="schema"):
        ex.load(tmp_path / "schema.npz")
    d["schema"] = np.array(ex.SCHEMA)
    del d["offsets"]
    np.savez(tmp_path / "keys.npz", **d)
    with pytest.raises(DiscreteActionsError, match="lacks the keys offsets"):
        ex.load(tmp_path / "keys.npz")


def test_load_rejects_inconsistent_contents(small, tmp_path):
    path = ex.save(small, tmp_path / "e.npz")
    with np.load(path, allow_pickle=False) as z:
        d = {k: z[k] for k in z.files}
    d["controller"] = d["controller"].copy()
    d["controller"][0] = "teleport"
    np.savez(tmp_path / "ctrl.npz", **d)
    with pytest.raises(DiscreteActionsError, match="unknown controller 'teleport'"):
        ex.load(tmp_path / "ctrl.npz")


# -- atomic writes ----------------------------------------------------------------------------
def test_interrupted_save_leaves_no_file(small, tmp_path, monkeypatch):
    """Ctrl-C while the third array is being written: no target, no temporary file."""
    target = tmp_path / "e.npz"
    real_open = zipfile.ZipFile.open
    count = {"n": 0}

    def interrupt_third_array(self, name, mode="r", **kw):
        if mode == "w":
            count["n"] += 1
            if count["n"] == 3:
                raise KeyboardInterrupt
        return real_open(self, name, mode, **kw)

    monkeypatch.setattr(zipfile.ZipFile, "open", interrupt_third_array)
    with pytest.raises(KeyboardInterrupt):
        ex.save(small, target)
    assert count["n"] == 3
    assert not target.exists()
    assert list(tmp_path.iterdir()) == []


def test_failed_save_keeps_the_old_file(small, tmp_path, monkeypatch):
    target = ex.save(small, tmp_path / "e.npz")
    before = target.read_bytes()

    def boom(*a, **k):
        raise OSError("disk full")

    monkeypatch.setattr(np, "savez_compressed", boom)
    with pytest.raises(OSError, match="disk full"):
        ex.save(small, target)
    assert target.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["e.npz"]


def test_save_checks_its_path(small, tmp_path):
    with pytest.raises(DiscreteActionsError, match="must end in .npz"):
        ex.save(small, tmp_path / "e.csv")
    with pytest.raises(DiscreteActionsError, match="does not exist"):
        ex.save(small, tmp_path / "no" / "e.npz")


def test_a_wedged_robot_is_freed_like_the_papers_operator_did():
    steady = RobotSpec(drive_wander=0.0, drive_wander_abs=0.0)  # square against the wall: truly stuck
    sim = Simulator(seed=0, pen=PenSpec(n_light=0, n_heavy=0), robot=steady)
    sim.place(sim.pen.size - sim.robot.length / 2 - 0.01, 2.5, 0.0)  # nose against the east wall
    ctrl = Wheels(150, 150)
    _, _, pose = ex.run_experience(sim, ctrl, 10)
    assert ex._wedged(ctrl, pose)  # pushed for 10 s and went nowhere
    assert not ex._wedged(Null(), pose)  # standing still is what null is for
    x, y, th = sim.free_pose(np.random.default_rng(0))
    sim.place(x, y, th)
    assert sim.is_free()
    _, _, pose = ex.run_experience(sim, Wheels(150, 60), 10)
    assert not ex._wedged(Wheels(150, 60), pose)


def test_interventions_are_recorded(small):
    assert isinstance(small.meta["interventions"], list)
    for i in small.meta["interventions"]:  # after an intervention the next run starts elsewhere
        assert np.hypot(*(small.pose[small.offsets[i + 1]] - small.pose[small.offsets[i + 1] - 1])[:2]) > 0.01


def test_place_checks_its_input():
    with pytest.raises(DiscreteActionsError, match="x must be in"):
        Simulator(0).place(9.0, 1.0, 0.0)
