"""The MuJoCo model of an arm, built with ``mujoco.MjSpec`` from the reduced Pinocchio model.

Building from the Pinocchio model (itself parsed from the URDF) rather than feeding the URDF
to MuJoCo's importer keeps one source for the kinematics: the two agree on the end-effector
position by construction, locked joints are already folded into the link inertias, and
the COLLADA meshes MuJoCo cannot read never come in. Links are drawn as capsules between
joint origins; they have no mass (inertias come from the URDF) and no contacts (the tracking
simulation does not need self-collision).

A series-elastic joint (a spec joint with ``spring``) is two degrees of freedom: the link's
hinge, and a motor body of its own (the rotor, inertia ``armature``, with the gearbox's
damping and friction) joined to it by a torsional spring, a fixed tendon ``q_link -
q_motor`` with the spring's stiffness and damping. The servo and the torque feed-forward act
on the motor; the link moves only through the spring. Motor bodies hang from the world on
their own (the reduced flexible-joint model of Spong, 1987: the rotor's gyroscopic coupling
to the link is left out), after the chain, so ``qpos[:n]`` are the link angles and
``qpos[n:]`` the motor angles. Actuators: n servos (named as the joints), then, when any
joint is elastic, n torque feed-forward motors (``<joint>_feed_forward``) on the same joints
as the servos.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import mujoco
import numpy as np
import pinocchio as pin

if TYPE_CHECKING:
    from gesto.robots.robot import Robot

LINK_RADIUS = 0.03  # [m], drawing only
SITE_NAME = "end_effector"


def _quat_wxyz(rotation: np.ndarray) -> list[float]:
    x, y, z, w = pin.Quaternion(rotation).coeffs()
    return [w, x, y, z]


def _joint_axis(model: pin.Model, data: pin.Data, index: int) -> np.ndarray:
    # The angular part of a revolute joint's motion subspace is its axis in the joint frame.
    axis = np.asarray(data.joints[index].S).reshape(6, -1)[3:, 0]
    return axis / np.linalg.norm(axis)


def build_mujoco_model(robot: Robot) -> mujoco.MjModel:
    model = robot.model
    data = model.createData()
    pin.forwardKinematics(model, data, pin.neutral(model))

    spec = mujoco.MjSpec()
    spec.modelname = robot.name
    spec.compiler.inertiafromgeom = mujoco.mjtInertiaFromGeom.mjINERTIAFROMGEOM_FALSE
    spec.compiler.autolimits = True
    spec.compiler.degree = False  # joint ranges in radians, as everywhere in gesto
    spec.option.timestep = robot.spec.timestep
    spec.option.gravity = [0.0, 0.0, -9.81]
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    # No geom collides (contype 0): skip collision detection altogether (the same physics).
    spec.option.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONTACT
    # No island discovery: it splits the constraint problem by kinematic tree (Baxter's
    # chain, and each motor on its own), but at an arm's size solving it whole costs less
    # than the bookkeeping (bench/physics_islands.py: 0.92-0.93x on Baxter, 0.97-0.99x on
    # the others; positions agree to 5e-8).
    spec.option.disableflags |= mujoco.mjtDisableBit.mjDSBL_ISLAND

    bodies = {0: spec.worldbody}
    for index in range(1, model.njoints):
        joint_spec = robot.spec.joints[index - 1]
        placement = model.jointPlacements[index]
        parent = bodies[model.parents[index]]
        body = parent.add_body(
            name=f"{joint_spec.name}_link",
            pos=placement.translation.tolist(),
            quat=_quat_wxyz(placement.rotation),
        )
        inertia = model.inertias[index]
        body.explicitinertial = True
        body.mass = max(float(inertia.mass), 1e-6)
        body.ipos = inertia.lever.tolist()
        i = inertia.inertia
        body.fullinertia = [i[0, 0], i[1, 1], i[2, 2], i[0, 1], i[0, 2], i[1, 2]]
        # Both robots' controllers compensate gravity; routed through the actuators so that
        # servo effort plus compensation together respect the joint's effort limit.
        body.gravcomp = 1.0
        rigid = joint_spec.spring is None
        body.add_joint(
            name=joint_spec.name,
            type=mujoco.mjtJoint.mjJNT_HINGE,
            axis=_joint_axis(model, data, index).tolist(),
            range=[joint_spec.lower, joint_spec.upper],
            # An elastic joint's rotor inertia, damping and friction sit on its motor.
            damping=joint_spec.damping if rigid else 0.0,
            armature=joint_spec.armature if rigid else 0.0,
            frictionloss=joint_spec.friction if rigid else 0.0,
            actgravcomp=True,
            actfrclimited=True,
            actfrcrange=[-joint_spec.effort, joint_spec.effort],
        )
        bodies[index] = body
        if model.parents[index] != 0:
            _add_link_geom(parent, placement.translation)

    frame = model.frames[robot.frame_id]
    hand_body = bodies[frame.parentJoint]
    hand_body.add_site(
        name=SITE_NAME,
        pos=frame.placement.translation.tolist(),
        quat=_quat_wxyz(frame.placement.rotation),
        size=[0.02, 0.02, 0.02],
    )
    _add_link_geom(hand_body, frame.placement.translation)

    elastic = [j for j in robot.spec.joints if j.spring is not None]
    for joint_spec in elastic:
        _add_motor(spec, joint_spec)

    for joint_spec in robot.spec.joints:
        actuator = spec.add_actuator(
            name=joint_spec.name,
            target=driven(joint_spec),
            trntype=mujoco.mjtTrn.mjTRN_JOINT,
        )
        actuator.set_to_position(kp=joint_spec.kp, kv=joint_spec.kv)
        actuator.forcelimited = True
        actuator.forcerange = [-joint_spec.effort, joint_spec.effort]
        # The set-point carries a velocity feed-forward (see robots.simulation), so it may
        # leave the joint range for a moment; the joint's own range still binds the motion.
        actuator.ctrllimited = False

    if elastic:
        for joint_spec in robot.spec.joints:
            actuator = spec.add_actuator(name=f"{joint_spec.name}_feed_forward",
                                         target=driven(joint_spec),
                                         trntype=mujoco.mjtTrn.mjTRN_JOINT)
            actuator.set_to_motor()
            actuator.ctrllimited = False

    # Sensors, in this order, are what the simulation records (robots.simulation relies on it):
    # the hand, each joint's actuator torque at the link (gravity compensation; servo too on
    # a rigid joint), then at the motor of each elastic joint (servo and feed-forward).
    spec.add_sensor(name="hand", type=mujoco.mjtSensor.mjSENS_FRAMEPOS,
                    objtype=mujoco.mjtObj.mjOBJ_SITE, objname=SITE_NAME)
    for joint_spec in robot.spec.joints:
        spec.add_sensor(name=f"{joint_spec.name}_torque",
                        type=mujoco.mjtSensor.mjSENS_JOINTACTFRC,
                        objtype=mujoco.mjtObj.mjOBJ_JOINT, objname=joint_spec.name)
    for joint_spec in elastic:
        spec.add_sensor(name=f"{joint_spec.name}_motor_torque",
                        type=mujoco.mjtSensor.mjSENS_JOINTACTFRC,
                        objtype=mujoco.mjtObj.mjOBJ_JOINT, objname=motor_name(joint_spec))
    return spec.compile()


def motor_name(joint_spec) -> str:
    return f"{joint_spec.name}_motor"


def driven(joint_spec) -> str:
    """The joint a servo acts on: the motor of an elastic joint, else the joint itself."""
    return joint_spec.name if joint_spec.spring is None else motor_name(joint_spec)


def _add_motor(spec: mujoco.MjSpec, joint_spec) -> None:
    body = spec.worldbody.add_body(name=f"{motor_name(joint_spec)}_rotor")
    body.explicitinertial = True
    body.mass = 1e-6  # the rotor's inertia is the joint's armature; a body needs some mass
    body.fullinertia = [1e-9, 1e-9, 1e-9, 0.0, 0.0, 0.0]
    body.add_joint(
        name=motor_name(joint_spec),
        type=mujoco.mjtJoint.mjJNT_HINGE,
        axis=[0.0, 0.0, 1.0],
        damping=joint_spec.damping,
        armature=joint_spec.armature,
        frictionloss=joint_spec.friction,
        actfrclimited=True,
        actfrcrange=[-joint_spec.effort, joint_spec.effort],
    )
    spring = spec.add_tendon(name=f"{joint_spec.name}_spring", stiffness=joint_spec.spring,
                             damping=joint_spec.spring_damping, springlength=[0.0, 0.0])
    spring.wrap_joint(joint_spec.name, 1.0)
    spring.wrap_joint(motor_name(joint_spec), -1.0)


def _add_link_geom(body, to: np.ndarray) -> None:
    to = np.asarray(to, dtype=float)
    if np.linalg.norm(to) < 1e-4:
        return
    body.add_geom(
        type=mujoco.mjtGeom.mjGEOM_CAPSULE,
        fromto=[0.0, 0.0, 0.0, *to.tolist()],
        size=[LINK_RADIUS, 0, 0],
        contype=0,
        conaffinity=0,
        mass=0.0,
        rgba=[0.6, 0.6, 0.65, 1.0],
    )
