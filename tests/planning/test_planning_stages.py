"""Stages 1 to 3 on their own: the Cartesian path, the paper's rescaling, IK along the path."""

from __future__ import annotations

import numpy as np
import pytest

from gesto.planning import cartesian_path, joint_path, rescale
from gesto.planning.ik import (
    ORIENTATION_TOLERANCE,
    POSITION_TOLERANCE,
    SOLVE_ORIENTATION,
    SOLVE_POSITION,
    pose_error,
    rotation_error,
    solve_pose,
)
from tests.planning.planning_cases import minimum_jerk


def test_the_cartesian_path(case):
    robot, path = case.robot, case.path
    plane = robot.plane(case.plane)
    assert path.length == plane.length
    assert np.allclose(path(0.0), plane.center - 0.5 * plane.length * plane.direction)
    assert np.allclose(path(path.length), plane.center + 0.5 * plane.length * plane.direction)
    s = np.linspace(0, path.length, 7)
    assert np.allclose(path(s, 1), plane.direction)
    assert np.allclose(path(s, 2), 0.0)
    assert np.allclose(path.rotation, robot.fk(robot.start_configuration)[:3, :3])
    assert np.allclose(np.linalg.norm(np.diff(path(s), axis=0), axis=1), np.diff(s))


def test_rescale_keeps_the_duration_and_covers_the_length():
    profile = minimum_jerk(1.3, peak=0.4)
    desired = rescale(profile, 0.6)
    assert desired.duration == pytest.approx(1.3)
    assert desired.arc_length[-1] == 0.6
    assert np.trapezoid(desired.speed, desired.time) == pytest.approx(0.6)
    assert np.allclose(desired.speed / desired.speed.max(), profile.speed / profile.speed.max())
    assert np.all(np.diff(desired.arc_length) >= 0)


def test_ik_nodes_are_solved_within_limits(case):
    robot, joints = case.robot, case.joints
    assert np.all(joints.configurations >= robot.limits.position_lower - 1e-9)
    assert np.all(joints.configurations <= robot.limits.position_upper + 1e-9)
    for s, q in zip(joints.nodes, joints.configurations, strict=True):
        position, orientation = pose_error(robot, q, case.path.pose(s))
        assert position <= SOLVE_POSITION and orientation <= SOLVE_ORIENTATION
    assert np.max(np.diff(joints.nodes)) <= 0.01 + 1e-12  # the paper's 1 cm


def test_the_joint_spline_stays_on_the_line_between_nodes(case):
    robot, joints, path = case.robot, case.joints, case.path
    s = np.linspace(0.0, path.length, 1201)
    q = joints(s)
    worst_position = worst_orientation = 0.0
    for si, qi in zip(s, q, strict=True):
        position, orientation = pose_error(robot, qi, path.pose(si))
        worst_position = max(worst_position, position)
        worst_orientation = max(worst_orientation, orientation)
    assert worst_position <= POSITION_TOLERANCE
    assert worst_orientation <= ORIENTATION_TOLERANCE


def test_the_spline_derivatives(baxter_frontal):
    joints = baxter_frontal.joints
    s = np.linspace(0.05, 0.55, 11) + 0.005  # between nodes, where q''' is constant
    h = 1e-5
    assert np.allclose(joints(s, 1), (joints(s + h) - joints(s - h)) / (2 * h), atol=1e-5)
    assert np.allclose(joints(s, 2), (joints(s + h, 1) - joints(s - h, 1)) / (2 * h), atol=1e-3)


def test_ik_stays_on_one_branch(case):
    """Warm-started from its neighbour, no node jumps to another arm configuration."""
    steps = np.abs(np.diff(case.joints.configurations, axis=0)).max()
    assert steps < 0.15, f"a joint moves {steps:.3f} rad between 1 cm nodes"


def test_redundancy_is_resolved_towards_the_start_configuration(baxter_frontal):
    """Near the plane's centre (the hand at the start configuration) the arm is close to it."""
    case = baxter_frontal
    joints = case.joints
    middle = int(np.argmin(np.abs(joints.nodes - 0.5 * case.path.length)))
    rest = case.robot.start_configuration
    assert np.abs(joints.configurations[middle] - rest).max() < 0.05


def test_solve_pose_reaches_a_nearby_target(baxter_frontal):
    robot = baxter_frontal.robot
    rest = robot.start_configuration
    target = robot.fk(rest)
    target[:3, 3] += [0.02, -0.01, 0.015]
    q, position, orientation = solve_pose(robot, target, rest, rest)
    assert position <= SOLVE_POSITION and orientation <= SOLVE_ORIENTATION
    assert pose_error(robot, q, target)[0] == pytest.approx(position, abs=1e-12)


def test_rotation_error():
    angle = 0.3
    c, s = np.cos(angle), np.sin(angle)
    about_z = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])
    assert np.allclose(rotation_error(about_z, np.eye(3)), [0, 0, angle])
    assert np.allclose(rotation_error(np.eye(3), about_z), [0, 0, -angle])
    assert np.allclose(rotation_error(np.eye(3), np.eye(3)), 0.0)


def test_joint_path_is_deterministic(baxter_frontal):
    case = baxter_frontal
    again = joint_path(case.robot, cartesian_path(case.robot, case.plane))
    assert np.array_equal(again.configurations, case.joints.configurations)
