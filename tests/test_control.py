"""The smooth discreteness control (discrete_actions/control.py): tests that can fail."""

from dataclasses import fields

import numpy as np
import pytest

from discrete_actions import control, naming
from discrete_actions.checks import DiscreteActionsError
from discrete_actions.experiences import ExperienceSet, load_shipped
from discrete_actions.pipeline import Config, Pipeline


@pytest.fixture(scope="module")
def es():
    return control.smooth_set(seed=0)


def test_same_seed_same_set_other_seed_other_set(es):
    again = control.smooth_set(seed=0)
    for f in fields(ExperienceSet):
        a, b = getattr(es, f.name), getattr(again, f.name)
        if isinstance(a, np.ndarray):
            np.testing.assert_array_equal(a, b)
        else:
            assert a == b
    other = control.smooth_set(seed=1)
    assert not np.array_equal(other.params, es.params, equal_nan=True)


def test_it_is_an_experience_set_with_the_papers_shape(es):
    assert isinstance(es, ExperienceSet)
    assert es.counts() == {"wheels": 96, "null": 12, "open_space": 12}
    assert np.all((es.durations >= 10.0) & (es.durations <= 20.0 + es.dt))
    wheels = es.params[es.indices("wheels")]
    assert np.all((wheels >= -100.0) & (wheels <= 200.0))
    assert np.all(np.isnan(es.params[es.controller != "wheels"]))
    assert es.meta["kind"] == control.KIND and es.meta["param_range"] == [-100.0, 200.0]
    np.testing.assert_array_equal(es.sonar, control.ControlSpec().sonar_range)  # nothing in reach
    if getattr(es, "contact", None) is not None:  # schema 2: a contact record, never touched here
        assert not es.contact.any()


def test_odometry_channels_follow_from_the_wheels_as_on_the_robot(es):
    s = es.samples
    np.testing.assert_allclose(s[:, 3], (s[:, 1] + s[:, 2]) / 2)
    np.testing.assert_allclose(s[:, 4], np.degrees((s[:, 1] - s[:, 2]) / 330.0))
    assert np.all((s[:, 0] >= -180.0) & (s[:, 0] < 180.0))
    # heading is dead-reckoned: its unwrapped increments are rotational velocity times dt
    dh = np.diff(np.degrees(np.unwrap(np.radians(s[:, 0]))))
    np.testing.assert_allclose(dh, s[1:, 4] * es.dt, atol=1e-9)


def test_the_true_pose_is_a_unicycle_driven_by_the_true_wheels(es):
    # The robot turns the way the command says (r > l turns left) and moves at its speed.
    for i in es.indices("wheels")[:10]:
        r, l = es.params[i]
        a, b = es.offsets[i] + 100, es.offsets[i + 1]
        turn = np.unwrap(es.pose[a:b, 2])
        rate = (turn[-1] - turn[0]) / ((b - a - 1) * es.dt)  # rad/s
        r_ss, l_ss = control.steady_wheels(r, l)
        assert rate == pytest.approx((r_ss - l_ss) / 330.0, abs=0.05 + 0.1 * abs(r_ss - l_ss) / 330.0)
        step = np.hypot(*np.diff(es.pose[a:b, :2], axis=0).T).sum() / ((b - a - 1) * es.dt)  # m/s
        assert step == pytest.approx(abs(r_ss + l_ss) / 2000.0, abs=0.02 + 0.15 * abs(r_ss + l_ss) / 2000.0)


def test_the_plan_is_collects_up_to_its_first_intervention():
    real = load_shipped()  # recorded by experiences.collect(seed=real.seed)
    ctrl = control.smooth_set(seed=real.seed)
    np.testing.assert_array_equal(ctrl.controller, real.controller)
    upto = (real.meta["interventions"] or [real.n - 1])[0] + 1
    np.testing.assert_array_equal(ctrl.params[:upto], real.params[:upto])
    np.testing.assert_array_equal(ctrl.lengths[:upto], real.lengths[:upto])


def test_the_steady_map_is_smooth_and_monotone():
    g = np.linspace(-400.0, 400.0, 161)  # 5 mm/s steps over the whole command range
    R, L = np.meshgrid(g, g, indexing="ij")
    r_ss, l_ss = control.steady_wheels(R, L)
    for out in (r_ss, l_ss):
        for axis in (0, 1):
            slope = np.diff(out, axis=axis) / 5.0
            assert np.all(np.abs(slope) <= 1.05)  # Lipschitz: no jump anywhere
            # and its second difference is tiny: no kink either (the robot has one at 0)
            assert np.abs(np.diff(out, 2, axis=axis)).max() < 0.01 * 5.0
    assert np.all(np.diff(r_ss, axis=0) > 0) and np.all(np.diff(l_ss, axis=1) > 0)  # more command, more speed


def test_run_means_follow_the_smooth_map_up_to_noise(es):
    means = control.run_means(es)
    p = es.params[es.indices("wheels")]
    r_ss, l_ss = control.steady_wheels(p[:, 0], p[:, 1])
    scale = control.ControlSpec().wheel_scale
    resid = means[:, :2] - np.column_stack([r_ss * scale[0], l_ss * scale[1]])
    # A 10-20 s mean of the wander (1 s correlation time) scatters by a few mm/s.
    assert np.abs(resid).max() < 30.0
    assert resid.std() < 8.0


def test_neighbouring_commands_give_close_channel_means(es):
    jumps = control.neighbour_jumps(es, radius=20.0)
    assert len(jumps) > 20  # enough pairs to say something
    assert jumps[:, :3].max() < 40.0  # mm/s: 20 mm/s of command difference plus noise
    assert jumps[:, 3].max() < 10.0  # deg/s


def test_the_simulator_is_not_smooth_by_the_same_measure(es):
    # The check can fail: on the robot's data some neighbouring commands end in a wall or a box,
    # so its largest jump between neighbouring commands is well above the control's.
    real = control.neighbour_jumps(load_shipped(), radius=20.0)[:, :3].max()
    smooth = control.neighbour_jumps(es, radius=20.0)[:, :3].max()
    assert real > 1.5 * smooth


def test_null_runs_sit_still_up_to_noise(es):
    for i in es.indices("null"):
        a, b = es.offsets[i] + 100, es.offsets[i + 1]
        assert np.abs(es.samples[a:b, 1:4].mean(axis=0)).max() < 15.0


def test_the_pipeline_runs_on_it(es):
    res = Pipeline(es).run(Config(M=600, k=6, randomizations=500))
    assert res.centroids_physical.shape == (6, 50, 5)
    assert all(name in naming.MOTIONS for name in res.outcome_labels)
    for a in res.actions:
        assert a.controller == "wheels" and len(a.cells) >= 1 and a.label in naming.MOTIONS


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"seed": -1}, "seed must be in"),
        ({"n_wheels": -1}, "n_wheels must be in"),
        ({"n_wheels": 0, "n_null": 0, "n_open_space": 0}, "empty"),
        ({"param_range": (200.0, -100.0)}, "param_range must be"),
        ({"param_range": (-500.0, 100.0)}, "param_range must be in"),
        ({"duration_range": (5.0, 10.0)}, "duration_range must be in"),
        ({"spec": "smooth"}, "spec must be a ControlSpec"),
    ],
)
def test_bad_arguments_name_the_parameter(kwargs, message):
    with pytest.raises(DiscreteActionsError, match=message):
        control.smooth_set(**kwargs)


def test_bad_spec_names_the_field():
    with pytest.raises(DiscreteActionsError, match="lag_time must be in"):
        control.ControlSpec(lag_time=0.0)
    with pytest.raises(DiscreteActionsError, match="gain_curvature must be in"):
        control.ControlSpec(gain_curvature=0.9)
