"""Stage 3: inverse kinematics along a Cartesian path, giving a smooth joint path q(s).

Each grid point is solved by damped least squares on the 6-D pose error (the 3-D position
error when the path leaves the orientation free), warm-started from its neighbour so the arm
stays on one IK branch. Joints that would cross a limit are clamped and
taken out of the step (a small active set), and the redundant degrees of freedom are pulled
towards the start configuration in the Jacobian's null space. The solutions are joined by a
cubic spline in arc length (toppra's ``SplineInterpolator``), which gives q'(s) and q''(s).

A hand-written solver, because the chosen dependencies ship none for a fixed-orientation
path with joint limits. pink or mink would do it on a QP, at the cost of two more packages
and four to five times the time: the same nodes, warm starts, tolerance, posture pull and
limits take mink 2.34 U and pink 3.12 U against this solver's 0.64 U
(``bench/ik_libraries.py``, medians over Baxter and iCub x 3 planes).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from scipy.linalg.lapack import dposv as _lapack_posv
from scipy.linalg.lapack import dpotrs as _lapack_potrs
from toppra import SplineInterpolator
from toppra.interpolator import AbstractGeometricPath

from gesto.planning.cartesian import CartesianPath
from gesto.planning.errors import InvalidArgument, UnreachablePath
from gesto.robots import Robot

POSITION_TOLERANCE = 1e-3  # [m]: the promise on every point of the path
ORIENTATION_TOLERANCE = np.deg2rad(1.0)  # [rad]
SOLVE_POSITION = 1e-5  # [m]: what each node is solved to, a hundredth of the promise
SOLVE_ORIENTATION = 1e-4  # [rad]
GRID_STEP = 0.01  # [m]: the paper's 1 cm spacing between Cartesian points
MAX_ITERATIONS = 100
DAMPING = 1e-4  # Levenberg-Marquardt damping, keeps steps bounded near singularities
NULLSPACE_GAIN = 0.2  # fraction of the distance to the rest posture closed per iteration
# The damped pseudo-inverse's null-space projector leaks O(damping) into the task, so the pull
# towards the rest posture acts only in the first iterations, then plain Newton steps polish.
NULLSPACE_ITERATIONS = 1
MAX_STEP = 0.2  # [rad] per iteration: keeps Newton steps inside the linear region
_DAMPING_EYE = {6: DAMPING * np.eye(6), 3: DAMPING * np.eye(3)}
MAX_JOINT_STEP = 0.25  # [rad] between neighbouring grid points (1 cm apart): more is a jump
# IK nodes keep this far inside the joint limits: the cubic spline through nodes at a limit
# overshoots it between them (by 3e-4 rad measured on Baxter's right_s1).
LIMIT_MARGIN = 2e-3  # [rad]


@dataclass(frozen=True)
class IKOptions:
    grid_step: float = GRID_STEP
    max_iterations: int = MAX_ITERATIONS
    nullspace_gain: float = NULLSPACE_GAIN


def rotation_error(target: np.ndarray, current: np.ndarray) -> np.ndarray:
    """The rotation vector taking ``current`` to ``target``, in the base frame [rad], (3,)."""
    # Plain floats: on a 3x3 matrix, numpy's per-element indexing costs more than the maths.
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = (target @ current.T).ravel().tolist()
    x, y, z = 0.5 * (r21 - r12), 0.5 * (r02 - r20), 0.5 * (r10 - r01)
    sin_angle = math.sqrt(x * x + y * y + z * z)
    if sin_angle < 1e-12:
        return np.array([x, y, z])  # identity, or a half turn no warm-started solve ever meets
    angle = math.atan2(sin_angle, 0.5 * (r00 + r11 + r22 - 1.0))
    k = angle / sin_angle
    return np.array([x * k, y * k, z * k])


def pose_error(robot: Robot, q: np.ndarray, target: np.ndarray) -> tuple[float, float]:
    """Position [m] and orientation [rad] distance from the hand at ``q`` to ``target``."""
    pose = robot.pose(q)
    return (float(np.linalg.norm(target[:3, 3] - pose[:3, 3])),
            float(np.linalg.norm(rotation_error(target[:3, :3], pose[:3, :3]))))


def solve_pose(robot: Robot, target: np.ndarray, q0: np.ndarray, rest: np.ndarray,
               options: IKOptions = IKOptions()) -> tuple[np.ndarray, float, float]:
    """Configuration reaching the 4x4 ``target`` from ``q0``, within joint limits.

    Returns ``(q, position_error [m], orientation_error [rad])``; the caller decides whether
    the remaining error is acceptable.
    """
    lower = np.asarray(robot.limits.position_lower)
    upper = np.asarray(robot.limits.position_upper)
    return _solve_pose(robot, target[:3, 3], target[:3, :3], np.asarray(q0, dtype=float),
                       np.asarray(rest, dtype=float), lower, upper, options.max_iterations,
                       options.nullspace_gain)


def _solve_pose(robot, target_position, target_rotation, q0, rest, lower, upper,
                max_iterations, nullspace_gain, hold: bool = True):
    """``solve_pose`` on unpacked arguments: the loop runs ~3 times per grid point, so every
    numpy call it saves counts (the pose error in plain floats, a 6x6 LAPACK solve instead of
    ``np.linalg.solve``, no final re-evaluation when the last check converged)."""
    q = np.minimum(np.maximum(q0, lower), upper)
    tol_position = SOLVE_POSITION**2
    tol_orientation = SOLVE_ORIENTATION**2
    position2 = orientation2 = math.inf
    evaluated = False
    if not hold:  # position only: any rotation is on target
        target_rotation = np.eye(3)
        tol_orientation = math.inf
    goal = (*np.asarray(target_position, dtype=float).tolist(),
            *np.asarray(target_rotation, dtype=float).ravel().tolist())
    # ``robot.pose_and_jacobian`` inlined: the same two Pinocchio calls, without two Python
    # calls and a thread-local lookup per iteration.
    model, data, frame = robot.model, robot._data, robot.frame_id
    frame_jacobian, update = pin.computeFrameJacobian, pin.updateFramePlacement
    aligned = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    for iteration in range(max_iterations):
        jac = frame_jacobian(model, data, q, frame, aligned)
        pose = update(model, data, frame).homogeneous
        position2, orientation2, error = _pose_errors(pose, goal)
        evaluated = True
        if position2 < tol_position and orientation2 < tol_orientation:
            break
        gain = nullspace_gain if iteration < NULLSPACE_ITERATIONS else 0.0
        if not hold:
            jac, error = jac[:3], error[:3]
        step, inside = _limited_step(jac, np.array(error), gain * (rest - q) if gain else None,
                                     q, lower, upper)
        largest = float(np.abs(step).max())
        if largest > MAX_STEP:
            step *= MAX_STEP / largest
            inside = None
        # ``inside``: q + step, already computed and within the limits (clipping is a no-op).
        q = inside if inside is not None else np.minimum(np.maximum(q + step, lower), upper)
        evaluated = False
    if not evaluated:  # the last step was not checked: measure where it landed
        position_error, orientation_error = pose_error(
            robot, q, _pose_matrix(target_position, target_rotation))
        return q, position_error, orientation_error if hold else 0.0
    return q, math.sqrt(position2), math.sqrt(orientation2) if hold else 0.0


def _pose_errors(pose: np.ndarray, goal: tuple) -> tuple[float, float, tuple]:
    """``rotation_error`` and the position error of the 4x4 ``pose`` against ``goal`` (target
    position then row-major rotation, 12 floats), in plain floats: squared position error
    [m^2], squared orientation error [rad^2] and the 6-vector (position, rotation vector)."""
    c00, c01, c02, px, c10, c11, c12, py, c20, c21, c22, pz = pose.ravel().tolist()[:12]
    gx, gy, gz, t00, t01, t02, t10, t11, t12, t20, t21, t22 = goal
    ex, ey, ez = gx - px, gy - py, gz - pz
    # r = target @ current^T, only the entries the rotation vector needs
    r00 = t00 * c00 + t01 * c01 + t02 * c02
    r11 = t10 * c10 + t11 * c11 + t12 * c12
    r22 = t20 * c20 + t21 * c21 + t22 * c22
    r01 = t00 * c10 + t01 * c11 + t02 * c12
    r02 = t00 * c20 + t01 * c21 + t02 * c22
    r10 = t10 * c00 + t11 * c01 + t12 * c02
    r12 = t10 * c20 + t11 * c21 + t12 * c22
    r20 = t20 * c00 + t21 * c01 + t22 * c02
    r21 = t20 * c10 + t21 * c11 + t22 * c12
    x, y, z = 0.5 * (r21 - r12), 0.5 * (r02 - r20), 0.5 * (r10 - r01)
    sin_angle = math.sqrt(x * x + y * y + z * z)
    if sin_angle >= 1e-12:  # else identity, or a half turn no warm-started solve ever meets
        k = math.atan2(sin_angle, 0.5 * (r00 + r11 + r22 - 1.0)) / sin_angle
        x, y, z = x * k, y * k, z * k
    return ex * ex + ey * ey + ez * ez, x * x + y * y + z * z, (ex, ey, ez, x, y, z)


def _pose_matrix(position, rotation) -> np.ndarray:
    pose = np.eye(4)
    pose[:3, :3] = rotation
    pose[:3, 3] = position
    return pose


def _limited_step(jac, error, toward_rest, q, lower, upper
                  ) -> tuple[np.ndarray, np.ndarray | None]:
    """A damped least-squares step with a null-space pull, clamping joints at their limits,
    and ``q + step`` when no joint needed it (else None).

    A joint whose step would cross its limit is fixed at the limit and the remaining task is
    re-solved with the others, at most once per joint.
    """
    step = _dls_step(jac, error, toward_rest)
    trial = q + step
    if float(((upper - trial) * (trial - lower)).min()) >= 0.0:
        return step, trial  # the usual case, away from the limits (both factors >= 0)
    if toward_rest is None:
        toward_rest = np.zeros(q.size)
    free = np.ones(q.size, dtype=bool)
    for _ in range(q.size):
        over = free & ((trial > upper) | (trial < lower))
        if not over.any():
            break
        step[over] = np.clip(trial[over], lower[over], upper[over]) - q[over]
        free &= ~over
        if not free.any():
            break
        residual = error - jac[:, ~free] @ step[~free]
        step[free] = _dls_step(jac[:, free], residual, toward_rest[free])
        trial = q + step
    return step, None


def _dls_step(jac, error, secondary) -> np.ndarray:
    """J+ (error - J secondary) + secondary, with J+ = J^T (J J^T + damping I)^-1
    (``secondary`` None: no null-space motion).

    Solved as one 6x6 symmetric positive definite system for a single right-hand side
    (LAPACK's dposv, a Cholesky solve), not by forming J+.
    """
    normal = jac @ jac.T
    normal += _DAMPING_EYE[jac.shape[0]]  # the task: 6-D pose or 3-D position
    rhs = error if secondary is None else error - jac @ secondary
    # dposv overwrites nothing it is not given and returns the Cholesky factor, x and status.
    factor, x, info = _lapack_posv(normal, rhs)
    if info != 0:  # not positive definite: cannot happen with damping > 0, but be safe
        return jac.T @ np.linalg.solve(normal, rhs) + (0.0 if secondary is None else secondary)
    if secondary is None:
        return jac.T @ x
    # The damping leaks DAMPING (J J^T + DAMPING)^-1 J secondary of the null-space motion into
    # the task, 1e-5 to 2e-5 m on the paper's lines: one refinement with the same factor
    # squares that leak away, so the step lands on the path and the node converges after one
    # more evaluation instead of two.
    x += _lapack_potrs(factor, DAMPING * x)[0]
    return jac.T @ x + secondary


class JointPath(AbstractGeometricPath):
    """A joint path q(s) over the arc length s of a Cartesian path.

    ``__call__(s, order)``: q [rad] (order 0), q'(s) [rad/m] (1), q''(s) [rad/m^2] (2); shape
    (n,) for a scalar s, (len(s), n) for an array. ``nodes`` and ``configurations`` are the IK
    solutions the spline interpolates; ``largest_step`` the largest change of one joint between
    neighbouring nodes [rad] and ``step_joint`` that joint; ``tilt`` the largest angle of the
    hand from its orientation at the path's start [deg] (0 within tolerance when it is held).
    """

    def __init__(self, robot: Robot, cartesian: CartesianPath, nodes: np.ndarray,
                 configurations: np.ndarray, spline: SplineInterpolator | None = None):
        self.robot = robot
        self.robot_name = robot.name
        self.joint_names = robot.joint_names
        self.cartesian = cartesian
        self.nodes = nodes
        self.configurations = configurations
        # ``spline``: the one the IK already built through these nodes, if it did.
        self._spline = spline or SplineInterpolator(nodes, configurations)
        steps = np.abs(np.diff(configurations, axis=0))
        joint = int(np.argmax(steps.max(axis=0)))
        self.largest_step = float(steps[:, joint].max())
        self.step_joint = robot.joint_names[joint]

    @functools.cached_property
    def tilt(self) -> float:
        first = self.robot.pose(self.configurations[0])
        goal = (*first[:3, 3].tolist(), *first[:3, :3].ravel().tolist())
        turned = max(_pose_errors(self.robot.pose(q), goal)[1] for q in self.configurations)
        return float(np.rad2deg(math.sqrt(turned)))

    def __call__(self, path_positions, order: int = 0) -> np.ndarray:
        return self._spline(path_positions, order)

    @property
    def dof(self) -> int:
        return self.configurations.shape[1]

    @property
    def path_interval(self) -> np.ndarray:
        return np.array([self.nodes[0], self.nodes[-1]])

    @property
    def waypoints(self):
        return self.nodes, self.configurations


def joint_path(robot: Robot, path: CartesianPath, options: IKOptions = IKOptions(),
               start: np.ndarray | None = None) -> JointPath:
    """IK along ``path`` on a grid of about ``options.grid_step`` [m].

    Without ``start``, the solve starts at the grid point nearest the hand at the spec's start
    configuration, warm-started there, and marches outwards both ways, so the arm keeps the
    start configuration's branch (the paper's lines, centred on that hand). With ``start`` (a
    configuration whose hand is at the path's first point), the first node is ``start``
    itself and the solve marches forward from it, pulled towards it in the null space, so the
    same request gives the same arm motion.

    Raises ``UnreachablePath`` with the arc length, its fraction of the path, the point, the
    remaining error and why (position, orientation or a joint at its limit) of the first point
    missed by more than 1 mm or 1 degree, or of a configuration jump between neighbouring
    nodes larger than ``MAX_JOINT_STEP``.
    """
    if not np.isfinite(options.grid_step) or options.grid_step <= 0:
        raise InvalidArgument(f"grid_step must be a positive number of metres, got "
                              f"{options.grid_step!r}")
    count = max(int(np.ceil(path.length / options.grid_step)), 4) + 1
    nodes = np.linspace(0.0, path.length, count)
    if start is None:
        rest = np.asarray(robot.start_configuration)
        hand = robot.pose(rest)[:3, 3]
        s_hand = float(np.clip(np.dot(hand - path.start, path.direction), 0.0, path.length))
        first = int(np.argmin(np.abs(nodes - s_hand)))
    else:
        rest = np.asarray(start, dtype=float)
        first = 0

    hold = path.rotation is not None
    rotation = np.asarray(path.rotation) if hold else np.eye(3)
    targets = path(nodes)  # hand positions, (count, 3); the orientation is the path's own
    march = _March(robot, path, rotation, hold, options)
    try:
        nodes, solutions, spline = march.run(nodes, targets, first, rest,
                                             fixed_start=start is not None)
    except UnreachablePath as error:
        if start is None or not error.reason.startswith("joint "):  # a limit, or a jump
            raise
        # The posture the start prefers runs into a limit or a jump: pulled towards the middle
        # of the joints' ranges instead (a fixed fallback, so the answer stays deterministic).
        middle = 0.5 * (np.asarray(robot.limits.position_lower)
                        + np.asarray(robot.limits.position_upper))
        try:
            nodes, solutions, spline = march.run(nodes, targets, first, rest, pull=middle,
                                                 fixed_start=True)
        except UnreachablePath:
            raise error from None
    solutions.setflags(write=False)
    nodes.setflags(write=False)
    result = JointPath(robot, path, nodes, solutions, spline)
    _check_between_nodes(robot, result)
    return result


REFINE_ROUNDS = 4  # halvings of an interval whose midpoint misses the path
# A midpoint misses when it is off by more than half the tolerance (squared, as the pose error
# comes).
MIDPOINT_POSITION2 = (0.5 * POSITION_TOLERANCE) ** 2
MIDPOINT_ORIENTATION2 = (0.5 * ORIENTATION_TOLERANCE) ** 2
INNER = np.linspace(0.0, 1.0, 10)[1:-1]  # where the limits are checked between IK nodes


class _March:
    """The IK march along one path: solve every node from its neighbour, then halve the
    intervals whose spline midpoint leaves the path by more than half the tolerance."""

    def __init__(self, robot: Robot, path: CartesianPath, rotation: np.ndarray, hold: bool,
                 options: IKOptions):
        self.robot, self.path, self.rotation, self.hold = robot, path, rotation, hold
        self.options = options
        # Inside the limits by the margin (a given start, node 0, is kept as it is).
        self.lower = np.asarray(robot.limits.position_lower) + LIMIT_MARGIN
        self.upper = np.asarray(robot.limits.position_upper) - LIMIT_MARGIN

    def run(self, nodes: np.ndarray, targets: np.ndarray, first: int, rest: np.ndarray,
            pull: np.ndarray | None = None, fixed_start: bool = False
            ) -> tuple[np.ndarray, np.ndarray, SplineInterpolator]:
        """The nodes, their solutions and the spline through them."""
        robot, path = self.robot, self.path
        pull = rest if pull is None else pull
        count = nodes.size
        solutions = np.empty((count, robot.dof))
        order = [first, *range(first + 1, count), *range(first - 1, -1, -1)]
        for index in order:
            if index == first and fixed_start:
                solutions[index] = rest  # the hand at the start is the path's first point
                continue
            # Warm start: extrapolate the last two solutions along the march.
            if index == first:
                guess = rest
            elif index > first:
                guess = solutions[index - 1]
                if index - 2 >= first:
                    guess = 2 * guess - solutions[index - 2]
            else:
                guess = solutions[index + 1]
                if index + 2 <= first:
                    guess = 2 * guess - solutions[index + 2]
            solutions[index] = self.solve(float(nodes[index]), targets[index], guess, pull)
        nodes, solutions, spline = self.refine(nodes, solutions, pull)
        # A continuous joint path's steps halve with its intervals; one that does not is a jump.
        steps = np.abs(np.diff(solutions, axis=0))
        if steps.size and steps.max() > MAX_JOINT_STEP:
            i, j = np.unravel_index(int(np.argmax(steps)), steps.shape)
            raise UnreachablePath(
                robot.name, float(nodes[i + 1]), 0.0, 0.0,
                fraction=float(nodes[i + 1] / path.length), point=path(nodes[i + 1]),
                reason=f"joint {robot.joint_names[j]} would jump {steps[i, j]:.3f} rad between "
                       f"s = {nodes[i]:.4f} and {nodes[i + 1]:.4f} m (more than "
                       f"{MAX_JOINT_STEP:g} rad after halving the interval "
                       f"{REFINE_ROUNDS} times): the arm would have to change its posture")
        return nodes, solutions, spline

    def solve(self, s: float, target: np.ndarray, guess: np.ndarray, pull: np.ndarray):
        q, pos_err, rot_err = _solve_pose(self.robot, target, self.rotation, guess, pull,
                                          self.lower, self.upper, self.options.max_iterations,
                                          self.options.nullspace_gain, self.hold)
        if pos_err > POSITION_TOLERANCE or rot_err > ORIENTATION_TOLERANCE:
            raise UnreachablePath(self.robot.name, s, pos_err, np.rad2deg(rot_err),
                                  fraction=s / self.path.length, point=target,
                                  reason=_why(self.robot, q, pos_err, self.lower, self.upper,
                                              self.hold))
        return q

    def refine(self, nodes: np.ndarray, solutions: np.ndarray, pull: np.ndarray):
        """Halve every interval whose spline midpoint misses the path by more than half the
        tolerance (position or, when held, orientation), or where a joint steps by more than
        ``MAX_JOINT_STEP``, up to ``REFINE_ROUNDS`` times. Returns the nodes, their solutions
        and the spline through them."""
        robot = self.robot
        for _ in range(REFINE_ROUNDS):
            middle = 0.5 * (nodes[:-1] + nodes[1:])
            spline = SplineInterpolator(nodes, solutions)
            targets = self.path(middle)
            steep = np.abs(np.diff(solutions, axis=0)).max(axis=1) > MAX_JOINT_STEP
            bad = []
            rotation = self.rotation.ravel().tolist()
            # ``robot.pose`` inlined, as in ``_solve_pose``.
            model, data, frame = robot.model, robot._data, robot.frame_id
            forward, update = pin.forwardKinematics, pin.updateFramePlacement
            for i, q in enumerate(spline(middle)):
                if steep[i]:
                    bad.append(i)
                    continue
                forward(model, data, q)
                position2, orientation2, _ = _pose_errors(
                    update(model, data, frame).homogeneous, (*targets[i].tolist(), *rotation))
                if position2 > MIDPOINT_POSITION2 or (self.hold
                                                      and orientation2 > MIDPOINT_ORIENTATION2):
                    bad.append(i)
            if not bad:
                return nodes, solutions, spline
            added = [self.solve(float(middle[i]), targets[i],
                                0.5 * (solutions[i] + solutions[i + 1]), pull) for i in bad]
            at = [i + 1 for i in bad]
            nodes = np.insert(nodes, at, middle[bad])
            solutions = np.insert(solutions, at, np.array(added), axis=0)
        return nodes, solutions, SplineInterpolator(nodes, solutions)


def _check_between_nodes(robot: Robot, path: JointPath) -> None:
    """The spline stays within the joint limits between the IK nodes too (checked at eight
    interior points of every interval), or ``UnreachablePath`` names the joint and where."""
    nodes = np.asarray(path.nodes)
    inner = (nodes[:-1, None] + np.diff(nodes)[:, None] * INNER).ravel()
    q = path(inner)
    lower = np.asarray(robot.limits.position_lower)
    upper = np.asarray(robot.limits.position_upper)
    over = np.maximum(lower - q, q - upper)
    if over.max() > 0.0:
        i, j = np.unravel_index(int(np.argmax(over)), over.shape)
        s = float(inner[i])
        raise UnreachablePath(
            robot.name, s, 0.0, 0.0, fraction=s / float(nodes[-1]), point=path.cartesian(s),
            reason=f"joint limit: the joint path would take {robot.joint_names[j]} "
                   f"{over[i, j]:.2e} rad past its limit between IK nodes")


def _why(robot: Robot, q: np.ndarray, position_error: float, lower: np.ndarray,
         upper: np.ndarray, hold: bool) -> str:
    """Why a point was missed: a joint stopped at its limit, the position, or the orientation."""
    at_limit = [name for name, v, lo, hi in zip(robot.joint_names, q, lower, upper, strict=True)
                if v <= lo + 1e-6 or v >= hi - 1e-6]
    if at_limit:
        return f"joint limit: {', '.join(at_limit)} stopped at the limit"
    if position_error > POSITION_TOLERANCE:
        held = " with the hand's orientation held" if hold else ""
        return f"position: the point is out of the arm's reach{held}"
    return "orientation: the hand cannot keep its orientation there"
