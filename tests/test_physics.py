"""The simulated robot obeys physics: walls stop it, objects move, turns go the right way."""

import math

import numpy as np
import pytest

from discrete_actions.checks import DiscreteActionsError
from discrete_actions.robot import RobotSpec, SimState, Simulator
from discrete_actions.world import PenSpec

STEADY = RobotSpec(drive_wander=0.0, drive_wander_abs=0.0)  # exact kinematics, for checking them


def empty_pen_sim(seed: int = 0, robot: RobotSpec = STEADY) -> Simulator:
    return Simulator(seed=seed, pen=PenSpec(n_light=0, n_heavy=0), robot=robot)


def face(sim: Simulator, angle: float) -> None:
    sim.body.angle = angle
    sim.body.velocity = (0, 0)
    sim.body.angular_velocity = 0


def test_wall_stops_the_robot_while_its_command_does_not():
    sim = empty_pen_sim()  # head-on: the steady drive keeps it square to the wall
    face(sim, 0.0)  # facing +x, 2.25 m from the wall (minus half the body)
    command = 200.0
    v, contact = [], None
    for t in range(2000):
        sim.step(command, command)
        v.append(sim.sensors[3])
        if contact is None and sim.pose[0] > sim.pen.size - sim.robot.length / 2 - 0.03:
            contact = t
    assert contact is not None, "the robot never reached the wall"
    after = np.array(v[contact + 50 :])  # half a second after contact
    assert np.abs(after).mean() < 0.1 * command
    assert np.mean(v[50:contact]) > 0.9 * command  # it was moving before the wall


def test_robot_pushes_a_light_object():
    sim = Simulator(seed=0, pen=PenSpec(n_light=1, n_heavy=0))
    obj = sim.objects[0]
    start = np.array(obj.position)
    # Put the object straight ahead of the robot.
    x, y, _ = sim.pose
    obj.position = (x + 0.6, y)
    start = np.array(obj.position)
    face(sim, 0.0)
    for _ in range(400):
        sim.step(150, 150)
    assert np.array(obj.position)[0] - start[0] > 0.2


def test_heavy_object_stops_the_robot():
    sim = Simulator(seed=0, pen=PenSpec(n_light=0, n_heavy=1))
    obj = sim.objects[0]
    x, y, _ = sim.pose
    obj.position = (x + 0.6, y)
    obj.angle = 0.0
    start = np.array(obj.position)
    face(sim, 0.0)
    for _ in range(400):
        sim.step(150, 150)
    assert np.linalg.norm(np.array(obj.position) - start) < 0.05
    assert abs(sim.sensors[3]) < 15


@pytest.mark.parametrize("r, l, sign", [(150, 50, +1), (50, 150, -1), (100, -100, +1)])
def test_r_greater_than_l_turns_left(r, l, sign):
    sim = empty_pen_sim()
    th0 = sim.pose[2]
    for _ in range(100):
        sim.step(r, l)
    rot = sim.sensors[4]
    assert np.sign(rot) == sign
    assert np.sign(sim.pose[2] - th0) == sign
    # Rotational velocity matches (r - l) / b in deg/s within noise.
    assert rot == pytest.approx(math.degrees((r - l) / 330.0), abs=3.0)


def test_odometry_heading_is_dead_reckoned_and_drifts():
    sim = empty_pen_sim()
    th0 = sim.pose[2]
    for _ in range(300):
        sim.step(120, -120)
    true_turn = math.degrees(sim.pose[2] - th0)
    measured = sim.sensors[0]
    wrapped = (true_turn + 180) % 360 - 180
    assert measured == pytest.approx(wrapped, abs=20)  # close, but from odometry
    assert measured != pytest.approx(wrapped, abs=1e-6)


def test_sonar_reads_distance_to_the_wall():
    sim = empty_pen_sim()
    face(sim, 0.0)
    sim.step(0, 0)
    for _ in range(5):  # let the ring fire every transducer
        sim.step(0, 0)
    front = sim.sonar[3]
    expected = sim.pen.size - sim.pose[0] - sim.robot.length / 2
    assert front == pytest.approx(expected, abs=0.06)
    assert sim.sonar.shape == (7,)


@pytest.mark.parametrize("r, l", [(401, 0), (0, -400.5), (float("nan"), 0)])
def test_step_rejects_wheel_speeds_out_of_range(r, l):
    sim = empty_pen_sim()
    with pytest.raises(DiscreteActionsError, match=r"\[-400, 400\]"):
        sim.step(r, l)


def test_same_seed_same_run():
    a, b = Simulator(seed=3), Simulator(seed=3)
    for _ in range(200):
        a.step(100, 40)
        b.step(100, 40)
    assert np.array_equal(a.sensors, b.sensors) and np.array_equal(a.pose, b.pose)
    c = Simulator(seed=4)
    assert not np.array_equal(a.pose, c.pose)


def test_the_c_bindings_do_what_the_public_api_does():
    """Simulator._bind reads and drives the robot through pymunk's C bindings (it is faster):
    a run through pymunk's public API must be the same, bit for bit."""
    fast, public = Simulator(seed=5), Simulator(seed=5)
    public._bind_public()  # noqa: SLF001 -- the public-API path is what the C path is held to
    rng = np.random.default_rng(0)
    touched = 0
    for r, l in rng.uniform(-300, 300, (20, 2)):  # noqa: E741 -- through the pen, into objects and walls
        for _ in range(150):
            fast.step(r, l)
            public.step(r, l)
            assert fast.contact == public.contact
            touched += fast.contact
        assert fast.state() == public.state()
    assert 0 < touched < 3000  # it bumped into things, and not all the time
    assert fast.sonar.min() < RobotSpec().sonar_max_range  # the rays hit things
    for _ in range(200):  # the ray itself, from random points in random directions
        x, y = rng.uniform(0.1, 4.9, 2)
        a = rng.uniform(-math.pi, math.pi)
        start, end = (x, y), (x + 4 * math.cos(a), y + 4 * math.sin(a))
        assert fast._ray(start, end) == public._ray(start, end)  # noqa: SLF001 -- both paths' ray, compared


def test_drive_wanders_around_the_command():
    sim = empty_pen_sim(robot=RobotSpec())
    v = []
    for _ in range(600):
        sim.step(150, 150)
        v.append(sim.sensors[3])
    v = np.array(v[100:])
    assert abs(v.mean() - 150) < 25  # on average what was asked
    assert 3 < v.std() < 40  # but not steady
    # Correlated over time: neighbouring ticks agree far more than white noise would.
    d = v - v.mean()
    assert np.corrcoef(d[:-10], d[10:])[0, 1] > 0.3


def test_a_robot_told_to_stand_still_stands_still():
    sim = Simulator(seed=1, pen=PenSpec(n_light=0, n_heavy=0))  # default, wandering drive
    start = sim.pose
    for _ in range(1500):
        sim.step(0.0, 0.0)
    assert np.hypot(*(sim.pose[:2] - start[:2])) < 0.005
    assert abs(sim.pose[2] - start[2]) < 0.01


def test_equality_follows_the_state_not_the_seed():
    """Two simulators are == only if they are one object; state() says whether they are alike."""
    a, b = Simulator(seed=3), Simulator(seed=3)
    assert a != b and a == a
    assert isinstance(a.state(), SimState) and a.state() == b.state()
    for _ in range(300):  # 3 s of driving, different commands: same seed, different poses
        a.step(150, 150)
        b.step(150, 50)
    assert a.state() != b.state()
    assert a.state().pose != b.state().pose
    c = Simulator(seed=3)
    for _ in range(300):
        c.step(150, 150)
    assert c.state() == a.state()  # the same commands from the same seed: the same state
    with pytest.raises(AttributeError):
        a.state().time = 0.0  # type: ignore[misc]  -- frozen: a snapshot, not a handle


def test_readings_are_the_public_properties():
    sim = Simulator(seed=2)
    for _ in range(50):
        sim.step(120, 60)
        sensors, sonar, pose = sim.readings()
        assert np.array_equal(sensors, sim.sensors)
        assert np.array_equal(sonar, sim.sonar)
        assert np.array_equal(pose, sim.pose)
    state = sim.state()
    assert state.sensors == sensors and state.sonar == sonar and state.pose == pose
    assert state.time == pytest.approx(0.5) and len(state.objects) == len(sim.objects)


def test_every_sonar_fire_has_its_own_noise():
    """Each fire draws its own noise: none repeats over 5000 fires (2500 ticks, two blocks of
    noise), in particular not fire i + 1024, as when 1024 values served 2048 fires."""
    sim = empty_pen_sim()
    rmax = sim.robot.sonar_max_range
    sim._ray = lambda start, end: 0.5  # noqa: SLF001 -- every ray hits at half range: the readings are noise
    fired = []
    for _ in range(2500):
        first = sim.state().next_sonar
        sim.step(0.0, 0.0)
        sonar = sim.sonar
        fired += [sonar[(first + s) % 7] for s in range(sim.robot.sonars_per_tick)]
    noise = np.array(fired) - 0.5 * rmax
    assert noise.shape == (5000,)
    assert len(np.unique(noise)) == 5000
    assert not np.any(noise[:-1024] == noise[1024:])
    assert np.std(noise) == pytest.approx(sim.robot.sonar_noise, rel=0.1)
    assert abs(np.corrcoef(noise[:-1], noise[1:])[0, 1]) < 0.1  # independent draws


def test_contact_follows_the_body_touching_a_wall():
    sim = empty_pen_sim()
    sim.place(4.0, 2.5, 0.0)  # facing the east wall, 0.73 m from it
    gap = []  # the body's distance to the wall (its inner face, less the rounded corners)
    touching = []
    for t in range(900):
        r = 200.0 if t < 600 else -200.0  # drive into the wall, push, back off
        sim.step(r, r)
        gap.append(sim.pen.size - 0.02 - sim.pose[0] - sim.robot.length / 2 - 0.005)
        touching.append(sim.contact)
    gap, touching = np.array(gap), np.array(touching)
    assert not touching[:100].any() and not touching[-100:].any()
    assert touching[450:600].all()  # pushing against the wall
    assert np.all(gap[touching] < 0.005) and np.all(gap[~touching] > -0.005)
    assert sim.state().contact == sim.contact


def test_contact_with_objects():
    sim = Simulator(seed=0, pen=PenSpec(n_light=0, n_heavy=1), robot=STEADY)
    box = sim.objects[0]
    x, y, _ = sim.pose
    box.position, box.angle = (x + 0.6, y), 0.0
    face(sim, 0.0)
    touching = []
    for _ in range(400):
        sim.step(150, 150)
        touching.append(sim.contact)
    assert not touching[0] and all(touching[-100:])  # reached the box and stays against it


def test_place_fires_the_ring_at_the_new_pose():
    sim = empty_pen_sim()
    sim.place(4.0, 2.5, 0.0)  # no step: the readings are already the new pose's
    front = sim.pen.size - 0.02 - 4.0 - sim.robot.length / 2
    assert sim.sonar[3] == pytest.approx(front, abs=0.05)
    sim.place(1.0, 2.5, math.pi)  # facing the west wall
    assert sim.sonar[3] == pytest.approx(1.0 - 0.02 - sim.robot.length / 2, abs=0.05)
