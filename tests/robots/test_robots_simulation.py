"""The MuJoCo tracking simulation: holding still, determinism, bounded perturbations, speed."""

from types import SimpleNamespace

import numpy as np
import pytest

from gesto import robots
from gesto.robots import simulation
from gesto.robots.controllers import controller_references
from gesto.robots.simulation import (
    DEFAULT_BOUNDS,
    SETTLE_TIME,
    Perturbation,
    simulate,
    simulate_repetitions,
)


def still(robot, duration=2.0, rate=100.0):
    time = np.arange(int(duration * rate) + 1) / rate
    q = np.tile(robot.start_configuration, (time.size, 1))
    return SimpleNamespace(joint_names=robot.joint_names, time=time, positions=q,
                           velocities=np.zeros_like(q))


def sweep(robot, duration=3.0, rate=100.0, amplitude=0.3):
    """A slow minimum-jerk joint motion of every joint, within limits."""
    time = np.arange(int(duration * rate) + 1) / rate
    tau = time / duration
    shape = 10 * tau**3 - 15 * tau**4 + 6 * tau**5
    dshape = (30 * tau**2 - 60 * tau**3 + 30 * tau**4) / duration
    lower, upper = robot.limits.position_lower, robot.limits.position_upper
    q0 = np.array(robot.start_configuration)
    room = np.minimum(upper - q0, amplitude)
    q = q0 + np.outer(shape, room * 0.5)
    qd = np.outer(dshape, room * 0.5)
    assert np.all(q <= upper) and np.all(q >= lower)
    return SimpleNamespace(joint_names=robot.joint_names, time=time, positions=q, velocities=qd)


@pytest.mark.parametrize("name", robots.list_robots())
def test_holding_still_under_gravity_stays_within_a_millimetre(name):
    robot = robots.get_robot(name)
    execution = simulate(robot, still(robot, 2.0))
    drift = np.linalg.norm(execution.hand_positions - execution.hand_positions[0], axis=1)
    assert drift.max() < 1e-3
    assert execution.time[-1] == pytest.approx(2.0 + SETTLE_TIME)
    np.testing.assert_allclose(execution.hand_positions[0],
                               robot.fk(robot.start_configuration)[:3, 3], atol=1e-9)
    # Gravity is held by the actuators: the torques are not zero and stay within effort.
    assert np.abs(execution.joint_torques).max() > 0.1
    assert np.all(np.abs(execution.joint_torques) <= robot.limits.effort + 1e-6)


@pytest.mark.parametrize("name", robots.list_robots())
def test_slow_joint_motion_is_followed_closely_by_the_servos(name):
    robot = robots.get_robot(name)
    trajectory = sweep(robot)
    execution = simulate(robot, trajectory)
    # The servos follow their controller's set-points; iCub's minimum-jerk filter lags the
    # plan on purpose, so compare with what the controller model commands.
    references = controller_references(robot, trajectory.time, trajectory.positions,
                                       trajectory.velocities, None, float(execution.time[-1]))
    commanded = np.array([np.interp(execution.time, references.ticks, references.positions[:, j])
                          for j in range(robot.dof)]).T
    # Baxter's links follow their motors through the springs (a lag of a few 10 ms at most
    # on this slow sweep); iCub's stiffer servos follow closer.
    assert np.abs(execution.joint_positions - commanded).max() < 0.02  # [rad]


def test_icub_minimum_jerk_controller_reaches_ninety_percent_of_a_step_in_its_trajectory_time():
    from gesto.robots.controllers.icub import execution_time, minimum_jerk_loop

    period = 0.01
    for trajectory_time in (0.3, 1.0):
        ticks = np.arange(0, 4 * trajectory_time, period)
        time = np.array([0.0, period / 2])
        step = np.array([[0.0], [1.0]])  # the target jumps to 1 at once
        q, _ = minimum_jerk_loop(time, step, ticks, trajectory_time, period)
        t90 = ticks[np.argmax(q[:, 0] >= 0.9)]
        assert t90 == pytest.approx(trajectory_time, abs=2 * period)
        assert q[-1, 0] == pytest.approx(1.0, abs=1e-3)
        assert q[:, 0].max() < 1.01  # a minimum-jerk-like response does not overshoot
    # The controller raises a trajectory time under 10 periods (the paper's 1/22 s) to 0.1 s.
    assert execution_time(1 / 22, period) == pytest.approx(0.1)
    assert execution_time(0.5, period) == 0.5


def test_rsdk_bezier_interpolation_passes_through_the_points_with_continuous_curvature():
    from gesto.robots.controllers.rsdk import (
        bezier_coefficients,
        de_boor_control_points,
        interpolate,
    )

    rng = np.random.default_rng(0)
    time = np.concatenate([[0.0], np.cumsum(rng.uniform(0.01, 0.05, 20))])
    q, qd, qdd = rng.normal(size=(3, time.size, 2))
    ticks = np.concatenate([time, [time[-1] + 0.1]])
    pos, vel, _ = interpolate(time, q, qd, qdd, ticks)
    np.testing.assert_allclose(pos[:-1], q, atol=1e-12)  # through every point
    np.testing.assert_allclose(vel[:-2], qd[:-1], atol=1e-12)
    np.testing.assert_allclose(vel[-2:], 0.0, atol=1e-12)  # last velocity forced to rest
    np.testing.assert_allclose(pos[-1], q[-1])  # held after the end
    # C2 in the segment parameter: first and second derivatives agree at inner points.
    points = np.hstack([q, qd, qdd])
    b = bezier_coefficients(points, de_boor_control_points(points))
    d1_end, d1_start = 3 * (b[:-1, 3] - b[:-1, 2]), 3 * (b[1:, 1] - b[1:, 0])
    d2_end = 6 * (b[:-1, 3] - 2 * b[:-1, 2] + b[:-1, 1])
    d2_start = 6 * (b[1:, 2] - 2 * b[1:, 1] + b[1:, 0])
    np.testing.assert_allclose(d1_end, d1_start, atol=1e-9)
    np.testing.assert_allclose(d2_end, d2_start, atol=1e-9)


def test_baxter_joints_are_series_elastic_in_mujoco():
    import mujoco

    robot = robots.get_robot("baxter")
    model = robot.mujoco_model()
    n = robot.dof
    assert model.nv == 2 * n and model.ntendon == n and model.nu == 2 * n
    for i, joint in enumerate(robot.spec.joints):
        assert model.tendon_stiffness[i] == pytest.approx(joint.spring)
        # The servo drives the motor, not the link.
        assert model.joint(model.actuator_trnid[i, 0]).name == f"{joint.name}_motor"
    # A torque on a motor reaches its link only through the spring: one step later the link
    # has not moved, the motor has.
    data = mujoco.MjData(model)
    data.qpos[:n] = robot.start_configuration
    data.qpos[n:] = robot.start_configuration
    data.ctrl[:n] = robot.start_configuration
    data.ctrl[n + 3] = 5.0  # feed-forward torque on right_e1's motor
    mujoco.mj_step(model, data)
    assert abs(data.qvel[n + 3]) > 10 * abs(data.qvel[3])


@pytest.mark.parametrize("name", robots.list_robots())
def test_same_seed_same_execution_and_bounded_spread(name):
    robot = robots.get_robot(name)
    trajectory = sweep(robot)
    a = simulate(robot, trajectory, seed=3, perturbation=True)
    b = simulate(robot, trajectory, seed=3, perturbation=True)
    c = simulate(robot, trajectory, seed=4, perturbation=True)
    np.testing.assert_array_equal(a.hand_positions, b.hand_positions)
    np.testing.assert_array_equal(a.joint_torques, b.joint_torques)
    assert not np.array_equal(a.hand_positions, c.hand_positions)
    nominal = simulate(robot, trajectory)
    for execution in (a, c):
        p = execution.perturbation
        assert np.all(np.abs(p.gain_scale - 1) <= DEFAULT_BOUNDS["gain"])
        assert np.all(np.abs(p.friction_scale - 1) <= DEFAULT_BOUNDS["friction"])
        assert np.all(np.abs(p.start_offset) <= DEFAULT_BOUNDS["start_offset"])
        # Different, but a repetition of the same movement: within a few centimetres.
        spread = np.linalg.norm(execution.hand_positions - nominal.hand_positions, axis=1)
        assert 1e-5 < spread.max() < 0.03


def _same_executions(first, second):
    assert len(first) == len(second)
    for a, b in zip(first, second, strict=True):
        np.testing.assert_array_equal(a.hand_positions, b.hand_positions)
        np.testing.assert_array_equal(a.joint_positions, b.joint_positions)
        np.testing.assert_array_equal(a.joint_torques, b.joint_torques)
        assert a.perturbation.seed == b.perturbation.seed


@pytest.mark.parametrize("name", robots.list_robots())
def test_repetitions_in_threads_are_the_repetitions_one_after_the_other(name, monkeypatch):
    """Several repetitions run in MuJoCo's roll-out threads, each on its own MjData: the same
    executions to the bit as on one thread, in the order of their seeds."""
    robot = robots.get_robot(name)
    trajectory = sweep(robot, duration=1.0)
    monkeypatch.setattr(simulation, "PHYSICS_THREADS", 3)
    threaded = simulate_repetitions(robot, trajectory, 5, seed=11)
    monkeypatch.setattr(simulation, "PHYSICS_THREADS", 1)
    alone = simulate_repetitions(robot, trajectory, 5, seed=11)
    _same_executions(threaded, alone)
    assert [e.perturbation.seed for e in threaded] == list(range(11, 16))
    # Each repetition is its own: not one execution copied five times.
    assert not np.array_equal(threaded[0].hand_positions, threaded[1].hand_positions)


@pytest.mark.parametrize("name", ["baxter", "panda"])
def test_a_repetition_is_the_same_whatever_group_it_rolls_out_in(name, monkeypatch):
    """Repetitions roll out in groups of as many as there are threads, with a cancellation
    check between groups; each is rolled out whole (a roll-out call restarts the constraint
    solver's warm start), so a repetition's execution is its own, to the bit, alone or beside
    others. Baxter: series-elastic, motor and link states; the Panda: 1 ms steps."""
    robot = robots.get_robot(name)
    trajectory = sweep(robot, duration=2.5)  # longer than 2000 steps at either time step
    monkeypatch.setattr(simulation, "PHYSICS_THREADS", 2)
    grouped = simulate_repetitions(robot, trajectory, 3, seed=3)  # groups of 2, then 1
    alone = [simulate(robot, trajectory, seed=3 + i, perturbation=True) for i in range(3)]
    _same_executions(grouped, alone)


def test_a_cancelled_computation_stops_before_its_roll_out():
    from gesto import cancellation

    robot = robots.get_robot("ur5e")
    token = cancellation.CancelToken()
    token.cancel()
    with cancellation.cancellable(token), pytest.raises(cancellation.Cancelled):
        simulate_repetitions(robot, sweep(robot, duration=1.0), 2, seed=3)


def test_perturbation_needs_a_seed_and_the_right_joints():
    robot = robots.get_robot("baxter")
    with pytest.raises(robots.RobotError, match="needs a seed"):
        simulate(robot, still(robot), perturbation=True)
    other = still(robots.get_robot("icub"))
    with pytest.raises(robots.InvalidConfiguration, match="not baxter's"):
        simulate(robot, other)


def test_nominal_perturbation_changes_nothing():
    robot = robots.get_robot("baxter")
    trajectory = sweep(robot)
    a = simulate(robot, trajectory)
    b = simulate(robot, trajectory, perturbation=Perturbation.none(robot.dof))
    np.testing.assert_array_equal(a.hand_positions, b.hand_positions)


def test_icub_controller_as_filters_is_its_loop():
    """The minimum-jerk controller runs as two IIR filters; tick by tick, as iKin's iterate
    runs it, it gives the same set-points and velocities."""
    from gesto.robots.controllers.icub import minimum_jerk_loop

    rng = np.random.default_rng(0)
    for _ in range(20):
        k = int(rng.integers(3, 60))
        time = np.sort(rng.uniform(0.0, 3.0, k))
        time[0] = 0.0
        points = np.cumsum(rng.normal(0.0, 0.05, (k, 10)), axis=0) + rng.normal(0.0, 1.0, 10)
        ticks = np.arange(351) * 0.01
        for fast, slow in zip(minimum_jerk_loop(time, points, ticks, 0.1, 0.01),
                              _loop(time, points, ticks, 0.1, 0.01), strict=True):
            np.testing.assert_allclose(fast, slow, rtol=0.0, atol=1e-11)


def _loop(time: np.ndarray, positions: np.ndarray, ticks: np.ndarray,
          trajectory_time: float, period: float):
    """``minimum_jerk_loop`` tick by tick, as ``MultiRefMinJerkCtrl::iterate`` runs it."""
    from gesto.robots.controllers.icub import filter_coefficients

    num, den = filter_coefficients(trajectory_time, period)
    latest = np.clip(np.searchsorted(time, ticks, side="right") - 1, 0, time.size - 1)
    targets = positions[latest]
    q = positions[0].copy()
    e1 = e2 = np.zeros_like(q)  # the filter's past inputs and outputs, from rest
    y1 = y2 = np.zeros_like(q)
    q_out = np.empty_like(targets)
    qd_out = np.empty_like(targets)
    for k in range(ticks.size):
        e = targets[k] - q
        qdot = num[0] * e + num[1] * e1 + num[2] * e2 - den[1] * y1 - den[2] * y2
        q = q + (qdot + y1) * (period / 2.0)
        e2, e1 = e1, e
        y2, y1 = y1, qdot
        q_out[k] = q
        qd_out[k] = qdot
    return q_out, qd_out
