"""Planning from where the arm is to where the hand must go: a target, waypoints, or a plane's
line starting at the hand. Every guarantee is checked on the sampled trajectory itself, with
the robot's own forward kinematics at every control tick."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from gesto import planning, robots
from gesto.planning import cartesian_path, joint_path
from gesto.planning.cartesian import CurvePath
from gesto.planning.errors import InvalidArgument, UnreachablePath
from gesto.planning.goals import reach
from gesto.planning.ik import rotation_error
from gesto.planning.metrics import pearson
from gesto.planning.retiming import TRAJECTORY_TOLERANCE

ROBOTS = tuple(robots.list_robots())


def bell(duration: float = 2.0, dt: float = 1 / 44) -> SimpleNamespace:
    t = np.linspace(0.0, 1.0, round(duration / dt) + 1)
    return SimpleNamespace(dt=dt, speed=np.sin(np.pi * t) ** 2, style="careful")


def as_start(robot, q) -> dict:
    return {name: float(v) for name, v in zip(robot.joint_names, q, strict=True)}


def hands(robot, trajectory) -> np.ndarray:
    """The 4x4 hand pose at every tick, by FK (which also refuses a configuration out of the
    joint limits)."""
    return np.array([robot.fk(q) for q in trajectory.positions])


def check_guarantees(robot, result, q0, line=None, points=None):
    """The trajectory starts at q0, ends at rest, keeps the hand within 1 mm of the path and
    (orientation held) 1 degree of its start orientation, and respects every limit."""
    trajectory = result.trajectory
    np.testing.assert_allclose(trajectory.positions[0], q0, rtol=0, atol=1e-9)
    assert np.abs(trajectory.velocities[[0, -1]]).max() < 1e-9
    poses = hands(robot, trajectory)
    if line is not None:
        a, b = line
        axis = (b - a) / np.linalg.norm(b - a)
        rel = poses[:, :3, 3] - a
        assert np.linalg.norm(rel - np.outer(rel @ axis, axis), axis=1).max() <= 1e-3
        assert np.linalg.norm(poses[-1, :3, 3] - b) <= 1e-3
    if points is not None:
        for point in points:
            assert np.linalg.norm(poses[:, :3, 3] - point, axis=1).min() <= 1e-3, point
    if result.orientation == "hold":
        turn = max(np.linalg.norm(rotation_error(poses[0, :3, :3], p[:3, :3])) for p in poses)
        assert np.rad2deg(turn) <= 1.0
    for joint in zip(result.distortion.peak_velocity_fraction,
                     result.distortion.peak_acceleration_fraction, strict=True):
        assert max(joint) <= 1.0 + TRAJECTORY_TOLERANCE


def nearby_target(robot, q0, rng, spread=0.3):
    """A hand position reachable by construction with the start's orientation held: FK of
    the start moved in the null space of the orientation Jacobian (to first order)."""
    jw = robot.jacobian(q0)[3:]
    move = (np.eye(robot.dof) - np.linalg.pinv(jw) @ jw) @ rng.uniform(-spread, spread,
                                                                       robot.dof)
    lower = np.asarray(robot.limits.position_lower)
    upper = np.asarray(robot.limits.position_upper)
    return robot.fk(np.clip(q0 + move, lower, upper))[:3, 3]


def random_start(robot, rng):
    lower = np.asarray(robot.limits.position_lower)
    upper = np.asarray(robot.limits.position_upper)
    margin = 0.1 * (upper - lower)
    return lower + margin + (upper - lower - 2 * margin) * rng.random(robot.dof)


@pytest.mark.parametrize("name", ROBOTS)
def test_a_target_from_the_spec_start(name):
    robot = robots.get_robot(name)
    q0 = np.asarray(robot.start_configuration)
    hand = robot.fk(q0)[:3, 3]
    target = hand + np.array([0.0, 0.12, 0.08])
    result = planning.plan(robot, None, bell(), target=target)
    assert result.plane == "target" and result.length == pytest.approx(np.linalg.norm(
        target - hand))
    check_guarantees(robot, result, q0, line=(hand, target))
    assert 0 < result.largest_joint_step <= 0.25 and result.step_joint in robot.joint_names


@pytest.mark.parametrize("name", ROBOTS)
def test_waypoints_are_passed_and_the_speed_is_the_profile(name):
    robot = robots.get_robot(name)
    q0 = np.asarray(robot.start_configuration)
    hand = robot.fk(q0)[:3, 3]
    points = list(hand + np.array([[0.06, 0.05, 0.0], [0.1, 0.12, 0.04], [0.04, 0.18, 0.08]]))
    result = planning.plan(robot, None, bell(3.0), waypoints=points, validate=False)
    check_guarantees(robot, result, q0, points=points)
    assert result.plane == "waypoints"
    # The slow profile is within the limits: the hand's speed along the curve is the profile.
    speed = np.linalg.norm(np.gradient(hands(robot, result.trajectory)[:, :3, 3],
                                       1.0 / result.trajectory.control_rate, axis=0), axis=1)
    desired = result.desired.speed_at(result.trajectory.time)
    assert pearson(desired, speed) >= 0.99


def test_the_curve_is_smooth_and_arc_length_parametrized():
    points = np.array([[0.0, 0.0, 0.0], [0.1, 0.05, 0.0], [0.2, 0.0, 0.05], [0.3, 0.1, 0.0]])
    curve = CurvePath(points, None)
    s = np.linspace(0.0, curve.length, 4001)
    p, d1, d2 = curve(s), curve(s, 1), curve(s, 2)
    np.testing.assert_allclose(np.linalg.norm(d1, axis=1), 1.0, atol=1e-12)
    np.testing.assert_allclose(np.gradient(p, s, axis=0)[2:-2], d1[2:-2], atol=1e-4)
    np.testing.assert_allclose(np.gradient(d1, s, axis=0)[2:-2], d2[2:-2],
                               atol=1e-3 * np.abs(d2).max())
    steps = np.linalg.norm(np.diff(p, axis=0), axis=1)
    np.testing.assert_allclose(steps, curve.length / 4000, rtol=1e-6)  # uniform in s
    np.testing.assert_allclose(curve(0.0), points[0], atol=1e-12)
    np.testing.assert_allclose(curve(curve.length), points[-1], atol=1e-9)
    # Curvature is continuous through the interior points (C2), zero at the ends (natural).
    knots = [np.argmin(np.linalg.norm(p - q, axis=1)) for q in points[1:-1]]
    for k in knots:
        assert np.linalg.norm(d2[k + 1] - d2[k - 1]) < 0.01 * np.abs(d2).max()
    assert np.linalg.norm(d2[0]) < 1e-6 and np.linalg.norm(d2[-1]) < 1e-6


@pytest.mark.parametrize("name", ROBOTS)
def test_a_plane_from_a_given_start_starts_at_the_hand(name):
    robot = robots.get_robot(name)
    rng = np.random.default_rng(3)
    q0 = np.asarray(robot.start_configuration) + rng.uniform(-0.05, 0.05, robot.dof)
    hand = robot.fk(q0)[:3, 3]
    line = cartesian_path(robot, "sagittal", 0.15)
    result = planning.plan(robot, "sagittal", bell(), length=0.15, start=as_start(robot, q0))
    check_guarantees(robot, result, q0, line=(hand, hand + 0.15 * line.direction))


def test_without_a_start_the_papers_lines_are_unchanged():
    robot = robots.get_robot("baxter")
    result = planning.plan(robot, "oblique", bell())
    old = joint_path(robot, cartesian_path(robot, "oblique"))
    expected = planning.retime(old, result.desired).trajectory
    np.testing.assert_array_equal(result.trajectory.positions, expected.positions)


def test_free_orientation_reports_the_tilt():
    robot = robots.get_robot("icub")
    q0 = np.asarray(robot.start_configuration)
    target = robot.fk(q0)[:3, 3] + [0.0, 0.15, 0.1]
    held = planning.plan(robot, None, bell(), target=target)
    free = planning.plan(robot, None, bell(), target=target, orientation="free")
    assert held.tilt < 0.1 and free.tilt > 1.0 and free.orientation == "free"
    check_guarantees(robot, free, q0, line=(robot.fk(q0)[:3, 3], target))


@pytest.mark.parametrize("change, words", [
    ({"start": {"right_s0": 0.0}}, "start: joint right_s1 is missing"),
    ({"start": {"r2d2": 0.0}}, "start: baxter has no joint 'r2d2'"),
    ({"start": "home"}, "start must be an object"),
    ({"start": "nan"}, "start must be an object"),
    ({"target": [0.1, 0.2]}, "target must be three finite numbers"),
    ({"target": [0.1, float("nan"), 0.2]}, "target must be three finite numbers"),
    ({"target": [5.0, 0.0, 0.0]}, "beyond the arm's reach"),
    ({"waypoints": [[0.5, 0.0, 0.2]]}, "waypoints must be a list of two or more points"),
    ({"orientation": "upright"}, "orientation must be 'hold' or 'free'"),
    ({"plane": "frontal", "target": [0.5, 0.0, 0.2]}, "give exactly one goal"),
    ({"plane": None}, "give exactly one goal"),
])
def test_bad_goals_are_refused_with_the_reason(change, words):
    arguments = {"plane": None, "target": None, "waypoints": None, **change}
    if all(arguments[k] is None for k in ("plane", "target", "waypoints")) and \
            "plane" not in change:
        arguments["target"] = [0.6, -0.3, 0.1]
    plane = arguments.pop("plane")
    with pytest.raises(InvalidArgument, match=words.replace("(", r"\(").replace("[", r"\[")):
        planning.plan("baxter", plane, bell(), **arguments)


def test_out_of_limits_start_and_too_short_paths():
    robot = robots.get_robot("baxter")
    q0 = np.asarray(robot.start_configuration).copy()
    q0[1] = 3.0
    with pytest.raises(InvalidArgument, match=r"start: joint right_s1 = 3.0 rad lies outside "
                                              r"its limits \[-2.1470, 1.0470\] rad"):
        planning.plan(robot, None, bell(), start=as_start(robot, q0), target=[0.6, -0.3, 0.1])
    hand = robot.fk(robot.start_configuration)[:3, 3]
    with pytest.raises(InvalidArgument, match="under 1 mm there is no movement"):
        planning.plan(robot, None, bell(), target=hand + np.array([0.0002, 0.0, 0.0]))
    with pytest.raises(InvalidArgument, match=r"waypoints\[1\] is 0.000 mm from waypoints\[0\]"):
        planning.plan(robot, None, bell(), waypoints=[hand + 0.1, hand + 0.1])


def test_a_plane_line_out_of_reach_is_refused_before_any_ik():
    robot = robots.get_robot("icub")
    start = as_start(robot, robot.start_configuration)
    with pytest.raises(InvalidArgument, match=r"the end of the frontal line .* beyond the "
                                              r"arm's reach"):
        planning.plan(robot, "frontal", bell(), length=2.0, start=start)


def test_reach_bounds_every_sampled_hand():
    robot = robots.get_robot("icub")
    center, radius = reach(robot)
    rng = np.random.default_rng(42)
    for _ in range(200):
        q = random_start(robot, rng)
        assert np.linalg.norm(robot.fk(q)[:3, 3] - center) <= radius


@settings(max_examples=20, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow])
@given(name=st.sampled_from(ROBOTS), seed=st.integers(0, 2**31 - 1))
def test_random_start_and_reachable_target(name, seed):
    """A plan from anywhere to a reachable target holds every guarantee, or the 422 says where
    and why; nothing else."""
    robot = robots.get_robot(name)
    rng = np.random.default_rng(seed)
    q0 = random_start(robot, rng)
    target = nearby_target(robot, q0, rng)
    hand = robot.fk(q0)[:3, 3]
    if np.linalg.norm(target - hand) < 2e-3:
        return
    try:
        result = planning.plan(robot, None, bell(), start=as_start(robot, q0), target=target)
    except UnreachablePath as error:
        assert 0.0 <= error.fraction <= 1.0 and len(error.point) == 3 and error.reason
        return
    check_guarantees(robot, result, q0, line=(hand, target))


def test_at_least_95_percent_of_reachable_targets_are_planned():
    planned = failed = 0
    for name in ROBOTS:
        robot = robots.get_robot(name)
        rng = np.random.default_rng(11)
        for _ in range(30):
            q0 = random_start(robot, rng)
            target = nearby_target(robot, q0, rng)
            try:
                planning.plan(robot, None, bell(), start=as_start(robot, q0), target=target)
                planned += 1
            except UnreachablePath:
                failed += 1
    assert planned / (planned + failed) >= 0.95, (planned, failed)
