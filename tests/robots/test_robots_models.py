"""The two shipped robots: Pinocchio and MuJoCo agree, Jacobians match FK, planes make sense."""

import mujoco
import numpy as np
import pytest

from gesto import robots
from gesto.robots.mujoco_model import SITE_NAME

NAMES = robots.list_robots()


def test_four_robots_ship():
    assert NAMES == ["baxter", "icub", "panda", "ur5e"]


@pytest.mark.parametrize("name", NAMES)
def test_arm_chains(name):
    robot = robots.get_robot(name)
    expected = {
        "baxter": ["right_s0", "right_s1", "right_e0", "right_e1", "right_w0", "right_w1",
                   "right_w2"],
        "icub": ["torso_pitch", "torso_roll", "torso_yaw", "r_shoulder_pitch", "r_shoulder_roll",
                 "r_shoulder_yaw", "r_elbow", "r_wrist_prosup", "r_wrist_pitch", "r_wrist_yaw"],
        "panda": [f"panda_joint{i}" for i in range(1, 8)],
        "ur5e": ["shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint",
                 "wrist_2_joint", "wrist_3_joint"],
    }[name]
    assert list(robot.joint_names) == expected
    limits = robot.limits
    for array in (limits.position_lower, limits.position_upper, limits.velocity,
                  limits.acceleration, limits.effort):
        assert array.shape == (len(expected),)
        assert not array.flags.writeable
    assert np.all(limits.position_lower < limits.position_upper)
    assert np.all(limits.velocity > 0) and np.all(limits.acceleration > 0)
    # The iCub URDF's 5e4 rad/s placeholders must not survive into the spec.
    assert np.all(limits.velocity < 10.0)
    assert robot.model.nq == len(expected)
    # Jerk limits where the vendor publishes them (Franka), for every joint or none.
    if name == "panda":
        assert np.all(np.isfinite(limits.jerk)) and np.all(limits.jerk > 0)
    else:
        assert limits.jerk is None


@pytest.mark.parametrize("name", NAMES)
def test_pinocchio_and_mujoco_agree_on_the_hand(name):
    robot = robots.get_robot(name)
    model = robot.mujoco_model()
    data = mujoco.MjData(model)
    rng = np.random.default_rng(0)
    # Link angles come first; an elastic joint adds a motor angle and a feed-forward motor.
    elastic = sum(j.spring is not None for j in robot.spec.joints)
    assert model.nq == robot.dof + elastic
    assert model.nu == robot.dof + (robot.dof if elastic else 0)
    for _ in range(100):
        q = rng.uniform(robot.limits.position_lower, robot.limits.position_upper)
        data.qpos[:robot.dof] = q
        mujoco.mj_kinematics(model, data)
        pose = robot.fk(q)
        np.testing.assert_allclose(data.site(SITE_NAME).xpos, pose[:3, 3], atol=1e-6)
        np.testing.assert_allclose(data.site(SITE_NAME).xmat.reshape(3, 3), pose[:3, :3],
                                   atol=1e-6)


@pytest.mark.parametrize("name", NAMES)
def test_mujoco_model_has_gravity_actuators_and_is_cached(name):
    robot = robots.get_robot(name)
    model = robot.mujoco_model()
    assert model is robot.mujoco_model()
    np.testing.assert_allclose(model.opt.gravity, [0, 0, -9.81])
    assert model.opt.timestep <= 1 / 500
    for i, joint in enumerate(robot.spec.joints):
        assert model.actuator(i).name == joint.name
        assert model.actuator_gainprm[i, 0] == pytest.approx(joint.kp)
        assert model.actuator_forcerange[i, 1] == pytest.approx(joint.effort)
        # On an elastic joint the rotor's armature, damping and friction sit on the motor.
        dof = model.jnt_dofadr[model.actuator_trnid[i, 0]]
        assert model.dof_damping[dof] == pytest.approx(joint.damping)
        assert model.dof_armature[dof] == pytest.approx(joint.armature)
    # Inertias come from the URDF: the arm's moving mass is that of the Pinocchio model.
    pin_mass = sum(robot.model.inertias[i].mass for i in range(1, robot.model.njoints))
    assert model.body_mass[1:].sum() == pytest.approx(pin_mass, rel=1e-6)


@pytest.mark.parametrize("name", NAMES)
def test_hand_positions_equal_the_poses_row_by_row(name):
    robot = robots.get_robot(name)
    rng = np.random.default_rng(4)
    lower, upper = robot.limits.position_lower, robot.limits.position_upper
    q = lower + (upper - lower) * rng.random((25, robot.dof))
    q.setflags(write=False)  # trajectories are frozen
    expected = np.array([robot.pose(row)[:3, 3] for row in q])
    np.testing.assert_array_equal(robot.hand_positions(q), expected)
    assert robot.hand_positions(q[:0]).shape == (0, 3)


@pytest.mark.parametrize("name", NAMES)
def test_jacobian_matches_finite_differences_of_fk(name):
    robot = robots.get_robot(name)
    rng = np.random.default_rng(1)
    lower, upper = robot.limits.position_lower, robot.limits.position_upper
    eps = 1e-6
    for _ in range(10):
        q = rng.uniform(lower + 0.01, upper - 0.01)
        jac = robot.jacobian(q)
        assert jac.shape == (6, robot.dof)
        pose = robot.fk(q)
        for k in range(robot.dof):
            dq = np.zeros(robot.dof)
            dq[k] = eps
            plus = robot.fk(q + dq)
            np.testing.assert_allclose((plus[:3, 3] - pose[:3, 3]) / eps, jac[:3, k], atol=1e-5)
            # Angular column: the rotation vector of R(q+dq) R(q)^T over eps.
            delta = plus[:3, :3] @ pose[:3, :3].T
            omega = 0.5 * np.array([delta[2, 1] - delta[1, 2], delta[0, 2] - delta[2, 0],
                                    delta[1, 0] - delta[0, 1]]) / eps
            np.testing.assert_allclose(omega, jac[3:, k], atol=1e-5)


@pytest.mark.parametrize("name", NAMES)
def test_planes(name):
    robot = robots.get_robot(name)
    assert set(robot.planes) == {"frontal", "sagittal", "oblique"}
    hand = robot.fk(robot.start_configuration)[:3, 3]
    for plane in robot.planes.values():
        assert np.linalg.norm(plane.direction) == pytest.approx(1.0)
        assert abs(plane.direction[2]) < 1e-9  # horizontal movements
        np.testing.assert_allclose(plane.center, hand, atol=1e-9)  # the shared default
        np.testing.assert_allclose(plane.end - plane.start, plane.length * plane.direction)
    frontal, sagittal, oblique = (robot.planes[n].direction for n in
                                  ("frontal", "sagittal", "oblique"))
    assert abs(frontal @ sagittal) < 1e-9
    # Oblique is halfway: 45 degrees from both.
    assert abs(oblique @ frontal) == pytest.approx(np.sqrt(0.5))
    assert abs(oblique @ sagittal) == pytest.approx(np.sqrt(0.5))
    # The paper's lines on Baxter and iCub; what `gesto reach` found for the others.
    expected = {"baxter": (0.6, 0.6), "icub": (0.2, 0.4), "panda": (0.35, 0.65),
                "ur5e": (0.3, 0.55)}[name]
    for plane in robot.planes.values():
        assert expected[0] <= plane.length <= expected[1]


@pytest.mark.parametrize("name", NAMES)
def test_both_ends_of_every_plane_are_within_reach(name):
    from gesto.planning.ik import ORIENTATION_TOLERANCE, POSITION_TOLERANCE, solve_pose

    robot = robots.get_robot(name)
    rotation = robot.fk(robot.start_configuration)[:3, :3]
    for plane in robot.planes.values():
        for point in (plane.start, plane.end):
            target = np.eye(4)
            target[:3, :3] = rotation
            target[:3, 3] = point
            q, pos_err, rot_err = solve_pose(robot, target, robot.start_configuration,
                                             robot.start_configuration)
            assert pos_err < POSITION_TOLERANCE and rot_err < ORIENTATION_TOLERANCE
            robot.check_configuration(q)
