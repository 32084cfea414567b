"""collect, the file format and its checks, and atomic writes."""

import dataclasses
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
    with pytest.raises(DiscreteActionsError, match="has schema 'discrete-actions/experiences/999'.*reads"):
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
    assert ex._wedged(ctrl, pose)  # noqa: SLF001 -- the rule itself is under test  # pushed for 10 s and went nowhere
    assert not ex._wedged(Null(), pose)  # noqa: SLF001 -- as above  # standing still is what null is for
    x, y, th = sim.free_pose(np.random.default_rng(0))
    sim.place(x, y, th)
    assert sim.is_free()
    _, _, pose = ex.run_experience(sim, Wheels(150, 60), 10)
    assert not ex._wedged(Wheels(150, 60), pose)  # noqa: SLF001 -- as above


def test_interventions_are_recorded(small):
    assert isinstance(small.meta["interventions"], list)
    for i in small.meta["interventions"]:  # after an intervention the next run starts elsewhere
        assert np.hypot(*(small.pose[small.offsets[i + 1]] - small.pose[small.offsets[i + 1] - 1])[:2]) > 0.01


def test_place_checks_its_input():
    with pytest.raises(DiscreteActionsError, match="x must be in"):
        Simulator(0).place(9.0, 1.0, 0.0)


# -- schema 2: the world's truth per tick, each run's context ---------------------------------
def test_collect_records_the_truth_fields(small):
    total = small.offsets[-1]
    assert small.schema == ex.SCHEMA
    assert small.contact.shape == (total,) and small.contact.dtype == bool
    assert small.command.shape == (total, 2)
    owner = small.owner
    for i in small.indices("wheels"):  # a wheels run is commanded its parameters, every tick
        assert np.all(small.command[owner == i] == small.params[i])
    for i in small.indices("null"):
        assert np.all(small.command[owner == i] == 0.0)
    varied = [np.ptp(small.command[owner == i], axis=0).max() for i in small.indices("open_space")]
    assert max(varied) > 10  # open_space steers: its commands change within a run
    assert np.all(small.pen_seed == small.pen_seed[0])  # collect keeps one pen
    # A run continues from where the last one ended: its start is that run's last row.
    carried_on = np.setdiff1d(np.arange(small.n - 1), small.meta["interventions"])
    last = small.offsets[1:][carried_on] - 1
    assert np.array_equal(small.start_pose[carried_on + 1], small.pose[last])
    assert np.array_equal(small.start_sonar[carried_on + 1], small.sonar[last])
    e = small.experience(3)
    assert np.array_equal(e.contact, small.contact[owner == 3]) and e.pen_seed == small.pen_seed[3]
    assert np.array_equal(e.start_pose, small.start_pose[3]) and e.command.shape == (len(e.samples), 2)


def test_record_a_short_run_against_a_wall():
    steady = RobotSpec(drive_wander=0.0, drive_wander_abs=0.0)
    sim = Simulator(seed=0, pen=PenSpec(n_light=0, n_heavy=0), robot=steady)
    sim.place(4.5, 2.5, 0.0)  # 0.23 m from the east wall, facing it
    rec = ex.record(sim, Wheels(200, 200), 3.0)  # shorter than an experience: a practice run
    assert rec.samples.shape == (300, 5) and rec.contact.shape == (300,) and rec.command.shape == (300, 2)
    assert not rec.contact[:20].any() and rec.contact[-100:].all()
    assert np.array_equal(rec.start_pose, [4.5, 2.5, 0.0]) and rec.pen_seed == 0
    assert rec.start_sonar[3] == pytest.approx(0.23, abs=0.05)  # the front sonar saw the wall
    with pytest.raises(DiscreteActionsError, match=r"duration must be in \[0.01, 3600"):
        ex.record(sim, Wheels(100, 100), 0.0)
    with pytest.raises(DiscreteActionsError, match="controller must be"):
        ex.record(sim, "wheels", 1.0)  # type: ignore[arg-type]


def test_save_load_schema_2_roundtrip(small, tmp_path):
    back = ex.load(ex.save(small, tmp_path / "e.npz"))
    assert back.schema == ex.SCHEMA
    assert np.array_equal(back.contact, small.contact)
    np.testing.assert_allclose(back.command, small.command, rtol=0, atol=1e-4)  # float32 on disk
    np.testing.assert_allclose(back.start_pose, small.start_pose, rtol=0, atol=1e-5)
    np.testing.assert_allclose(back.start_sonar, small.start_sonar, rtol=0, atol=1e-5)
    assert np.array_equal(back.pen_seed, small.pen_seed) and back.pen_seed.dtype == np.int64
    with np.load(tmp_path / "e.npz", allow_pickle=False) as z:
        assert z["contact"].dtype == bool and z["command"].dtype == np.float32


def v1_file(es, path):
    """A schema-1 file as version 0.x wrote it: the v1 keys only."""
    arrays = {
        "schema": np.array(ex.SCHEMA_V1), "channels": np.array(es.channels), "dt": np.array(es.dt),
        "controller": es.controller.astype("<U10"), "params": es.params, "offsets": es.offsets,
        "samples": es.samples, "sonar": es.sonar.astype(np.float32), "pose": es.pose.astype(np.float32),
        "seed": np.array(es.seed, dtype=np.int64), "meta": np.array(json.dumps(es.meta)),
    }  # fmt: skip
    assert set(arrays) == set(ex.KEYS_V1)
    np.savez_compressed(path, **arrays)
    return path


def test_load_reads_schema_1_files_with_the_truth_unknown(small, tmp_path):
    old = ex.load(v1_file(small, tmp_path / "v1.npz"))
    assert old.schema == ex.SCHEMA_V1
    for key in ex.TRUTH_KEYS:
        assert getattr(old, key) is None, key
    assert old.experience(0).contact is None and old.experience(0).pen_seed is None
    assert np.array_equal(old.samples, small.samples) and list(old.controller) == list(small.controller)
    assert np.array_equal(old.intervention, small.intervention)
    # Saved again, it stays schema 1: what it does not know is not invented.
    again = ex.save(old, tmp_path / "again.npz")
    with np.load(again, allow_pickle=False) as z:
        assert str(z["schema"]) == ex.SCHEMA_V1 and "contact" not in z.files


def test_load_schema_2_needs_its_keys_and_types(small, tmp_path):
    path = ex.save(small, tmp_path / "e.npz")
    with np.load(path, allow_pickle=False) as z:
        d = {k: z[k] for k in z.files}
    np.savez(tmp_path / "no_contact.npz", **{k: v for k, v in d.items() if k != "contact"})
    with pytest.raises(DiscreteActionsError, match="lacks the keys contact"):
        ex.load(tmp_path / "no_contact.npz")
    np.savez(tmp_path / "int_contact.npz", **(d | {"contact": d["contact"].astype(np.uint8)}))
    with pytest.raises(DiscreteActionsError, match="contact must be bool"):
        ex.load(tmp_path / "int_contact.npz")
    np.savez(tmp_path / "short.npz", **(d | {"command": d["command"][:-1]}))
    with pytest.raises(DiscreteActionsError, match=r"inconsistent: .*command must have shape"):
        ex.load(tmp_path / "short.npz")


def test_save_refuses_a_set_with_only_some_truth_fields(small, tmp_path):
    partial = dataclasses.replace(small, command=None, pen_seed=None)
    assert partial.schema is None
    lacking = "with contact, start_pose, start_sonar but without command, pen_seed"
    with pytest.raises(DiscreteActionsError, match=lacking):
        ex.save(partial, tmp_path / "e.npz")
    assert not (tmp_path / "e.npz").exists()


def test_truth_fields_are_checked(small):
    with pytest.raises(DiscreteActionsError, match="contact must be a"):
        dataclasses.replace(small, contact=small.contact[:-1])
    with pytest.raises(DiscreteActionsError, match=r"command must be finite wheel speeds in \[-400, 400\]"):
        dataclasses.replace(small, command=small.command * 0 + 500.0)
    with pytest.raises(DiscreteActionsError, match="pen_seed must be"):
        dataclasses.replace(small, pen_seed=small.pen_seed - 10**12)
    with pytest.raises(DiscreteActionsError, match="same length"):
        ex.ExperienceSet.from_recordings([], ["wheels"], np.zeros((1, 2)))


def test_intervention_flags_follow_meta(small):
    flags = dataclasses.replace(small, meta=small.meta | {"interventions": [1, 4]}).intervention
    assert flags.dtype == bool and np.flatnonzero(flags).tolist() == [1, 4]
