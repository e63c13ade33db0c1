"""A robot arm: its spec, a reduced Pinocchio model of the arm chain, FK and Jacobians.

Every joint outside the arm chain is locked at the spec's ``locked`` value (0 if unlisted), so
the model has exactly ``len(joint_names)`` degrees of freedom, in the spec's order.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass
from types import MappingProxyType
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin

from gesto.robots.arrays import frozen
from gesto.robots.errors import InvalidConfiguration, InvalidSpec, UnknownPlane
from gesto.robots.spec import PLANE_NAMES, RobotSpec
from gesto.robots.urdf import urdf_path

if TYPE_CHECKING:
    import mujoco

# Configurations this close outside a limit are accepted: IK and integration land on the
# boundary with round-off.
LIMIT_TOLERANCE = 1e-6  # [rad]


@dataclass(frozen=True)
class JointLimits:
    """Per-joint limits, one entry per arm joint, in the order of ``Robot.joint_names``."""

    position_lower: np.ndarray  # [rad], shape (n,)
    position_upper: np.ndarray  # [rad], shape (n,)
    velocity: np.ndarray  # [rad/s], shape (n,)
    acceleration: np.ndarray  # [rad/s^2], shape (n,)
    effort: np.ndarray  # [N m], shape (n,)
    # [rad/s^3], shape (n,), inf for a joint without one; None when the spec gives none at all
    jerk: np.ndarray | None = None


@dataclass(frozen=True)
class Plane:
    """A straight movement of length ``length`` [m] along ``direction``, centred on ``center``."""

    name: str
    direction: np.ndarray  # unit vector in the base frame, shape (3,)
    center: np.ndarray  # [m], shape (3,)
    length: float  # [m]

    @property
    def start(self) -> np.ndarray:
        return self.center - 0.5 * self.length * self.direction

    @property
    def end(self) -> np.ndarray:
        return self.center + 0.5 * self.length * self.direction


class Robot:
    """One arm, built from its spec. Use ``robots.get_robot(name)``: it builds each robot once."""

    def __init__(self, spec: RobotSpec):
        self.spec = spec
        self.name = spec.name
        self.joint_names: tuple[str, ...] = spec.joint_names
        self.model = _reduced_model(spec)
        self.frame_id = self.model.getFrameId(spec.end_effector_frame)
        self._local = threading.local()
        joints = spec.joints
        self.limits = JointLimits(
            position_lower=frozen([j.lower for j in joints]),
            position_upper=frozen([j.upper for j in joints]),
            velocity=frozen([j.velocity for j in joints]),
            acceleration=frozen([j.acceleration for j in joints]),
            effort=frozen([j.effort for j in joints]),
            jerk=frozen([np.inf if j.jerk is None else j.jerk for j in joints])
            if any(j.jerk is not None for j in joints) else None,
        )
        self._lower_tolerated = self.limits.position_lower - LIMIT_TOLERANCE
        self._upper_tolerated = self.limits.position_upper + LIMIT_TOLERANCE
        self.start_configuration = frozen([j.start for j in joints])
        hand = self.fk(self.start_configuration)[:3, 3]
        self.planes = MappingProxyType({
            name: Plane(
                name=name,
                direction=p.direction,
                center=p.center if p.center is not None else frozen(hand),
                length=p.length,
            )
            for name, p in spec.planes.items()
        })
        self._mujoco_model: mujoco.MjModel | None = None

    @property
    def base_frame(self) -> str:
        """The URDF's root link: the frame paths and poses are expressed in."""
        return self.model.frames[1].name

    @property
    def dof(self) -> int:
        return len(self.joint_names)

    def __repr__(self) -> str:
        return f"Robot({self.name!r}, {self.dof} joints)"

    def plane(self, name: str) -> Plane:
        """The plane called ``name``; raises ``UnknownPlane`` listing the known ones."""
        try:
            return self.planes[name]
        except (KeyError, TypeError):
            raise UnknownPlane(self.name, name, list(PLANE_NAMES)) from None

    @property
    def _data(self) -> pin.Data:
        # Pinocchio's Data is scratch space: one per thread keeps concurrent requests apart.
        data = getattr(self._local, "data", None)
        if data is None:
            data = self._local.data = self.model.createData()
        return data

    def check_configuration(self, q) -> np.ndarray:
        """``q`` as a float array of shape (n,); raises ``InvalidConfiguration`` naming the
        joint and the value when it has the wrong length, is not finite or is out of limits."""
        q = np.asarray(q, dtype=float)
        if q.shape != (self.dof,):
            raise InvalidConfiguration(
                f"{self.name}: a configuration has {self.dof} joint values "
                f"({', '.join(self.joint_names)}), got shape {q.shape}"
            )
        # One comparison each way is the hot path (fk runs in ~2 us); NaN fails both.
        if not ((q >= self._lower_tolerated).all() and (q <= self._upper_tolerated).all()):
            lower, upper = self.limits.position_lower, self.limits.position_upper
            bad = ~np.isfinite(q) | (q < lower - LIMIT_TOLERANCE) | (q > upper + LIMIT_TOLERANCE)
            i = int(np.argmax(bad))
            raise InvalidConfiguration(
                f"{self.name}: joint {self.joint_names[i]} = {float(q[i])!r} rad lies outside its "
                f"limits [{lower[i]:.4f}, {upper[i]:.4f}] rad"
            )
        return q

    def fk(self, q) -> np.ndarray:
        """End-effector pose in the base frame, a 4x4 homogeneous matrix [m]."""
        q = self.check_configuration(q)
        return self.pose(q)

    def jacobian(self, q) -> np.ndarray:
        """End-effector Jacobian, shape (6, n): rows are linear [m/rad] then angular [1]
        velocity of the end-effector frame's origin, both expressed in the base frame."""
        q = self.check_configuration(q)
        return self.pose_and_jacobian(q)[1]

    def pose(self, q: np.ndarray) -> np.ndarray:
        """``fk`` without the configuration check, for solvers that enforce limits themselves."""
        data = self._data
        pin.forwardKinematics(self.model, data, q)
        return pin.updateFramePlacement(self.model, data, self.frame_id).homogeneous

    def hand_positions(self, configurations: np.ndarray) -> np.ndarray:
        """The hand's position [m] at each row of ``configurations`` (m, n), without the
        configuration check: (m, 3), equal to ``pose(q)[:3, 3]`` row by row, written in place
        (three times faster than stacking the poses; a trajectory has hundreds of rows)."""
        forward, update = pin.forwardKinematics, pin.updateFramePlacement
        model, data, frame = self.model, self._data, self.frame_id
        out = np.empty((len(configurations), 3))
        for i, q in enumerate(configurations):
            forward(model, data, q)
            out[i] = update(model, data, frame).translation
        return out

    def joint_origins(self, q: np.ndarray) -> np.ndarray:
        """Where each joint's frame and then the hand are at ``q`` [m], in the base frame,
        shape (n_joints + 1, 3): the arm's stick figure (the playground draws it)."""
        q = self.check_configuration(q)
        data = self._data
        pin.forwardKinematics(self.model, data, q)
        hand = pin.updateFramePlacement(self.model, data, self.frame_id).translation
        return np.array([data.oMi[i].translation for i in range(1, self.model.njoints)]
                        + [hand])

    def pose_and_jacobian(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Pose (4x4) and Jacobian (6xn, base-frame aligned) without the configuration check."""
        data = self._data
        jac = pin.computeFrameJacobian(
            self.model, data, q, self.frame_id, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        )
        pin.updateFramePlacement(self.model, data, self.frame_id)
        return data.oMf[self.frame_id].homogeneous, jac

    def gravity_torques(self, q: np.ndarray) -> np.ndarray:
        """Joint torques that hold ``q`` still against gravity [N m], shape (n,)."""
        return pin.computeGeneralizedGravity(self.model, self._data, np.asarray(q, float)).copy()

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """Joint-space inertia matrix [kg m^2], shape (n, n)."""
        m = pin.crba(self.model, self._data, np.asarray(q, float))
        return np.triu(m) + np.triu(m, 1).T

    def mujoco_model(self) -> mujoco.MjModel:
        """The MuJoCo model of this arm, built once and shared (treat it as read-only)."""
        if self._mujoco_model is None:
            from gesto.robots.mujoco_model import build_mujoco_model

            self._mujoco_model = build_mujoco_model(self)
        return self._mujoco_model


def _reduced_model(spec: RobotSpec) -> pin.Model:
    full = pin.buildModelFromUrdf(str(urdf_path(spec.urdf)))
    full_names = list(full.names)
    for i, joint in enumerate(spec.joints):
        if joint.name not in full_names:
            raise InvalidSpec(spec.file, f"joints[{i}].name",
                              f"the URDF has no joint {joint.name!r}")
        if full.joints[full.getJointId(joint.name)].nq != 1:
            raise InvalidSpec(spec.file, f"joints[{i}].name",
                              f"joint {joint.name!r} is not a one-axis joint")
    for name in spec.locked:
        if name not in full_names:
            raise InvalidSpec(spec.file, f"locked.{name}", f"the URDF has no joint {name!r}")
    if not full.existFrame(spec.end_effector_frame):
        raise InvalidSpec(spec.file, "end_effector_frame",
                          f"the URDF has no frame {spec.end_effector_frame!r}")

    q_locked = pin.neutral(full)
    for name, value in spec.locked.items():
        q_locked[full.joints[full.getJointId(name)].idx_q] = value
    keep = set(spec.joint_names)
    lock_ids = [full.getJointId(n) for n in full_names[1:] if n not in keep]
    reduced = pin.buildReducedModel(full, lock_ids, q_locked)
    # Order the reduced model's joints as the spec lists them; a chain keeps URDF order, and
    # a spec that lists a chain out of order would make q ambiguous.
    order = [n for n in list(reduced.names)[1:]]
    if order != list(spec.joint_names):
        raise InvalidSpec(spec.file, "joints",
                          f"list the arm chain from base to hand, in URDF order: {order}")
    return reduced
