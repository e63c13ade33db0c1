"""Where a request says the hand goes, from where the arm is: the start configuration and the
Cartesian path of one of three goals (a plane's line, a target point, waypoints).

Everything here is checked before any heavy computation: joint names and limits of the start,
the points, the path's length, and each point against a conservative outer bound of the arm's
reach, so an impossible request is refused in microseconds with the reason, not after an IK
march.
"""

from __future__ import annotations

import functools
from collections.abc import Mapping

import numpy as np
import pinocchio as pin

from gesto.planning.cartesian import (
    CartesianPath,
    cartesian_path,
    check_orientation,
    check_point,
    line_to,
    plane_from,
    through,
)
from gesto.planning.errors import InvalidArgument, InvalidStart, UnplannableGoal
from gesto.robots import Robot

REACH_SAMPLES = 4000  # random configurations whose hand positions bound the reach
REACH_MARGIN = 1.05  # sampling finds a little less than the true farthest reach


def check_start(robot: Robot, start) -> np.ndarray:
    """``start`` ({joint name: rad}, covering every joint) as a configuration (n,), or
    ``InvalidArgument`` naming the unknown or missing joint, or the joint, its value and its
    limits."""
    if not isinstance(start, Mapping):
        raise InvalidArgument(f"start must be an object {{joint name: rad}} covering "
                              f"{', '.join(robot.joint_names)}; got {type(start).__name__}")
    unknown = [name for name in start if name not in robot.joint_names]
    if unknown:
        raise InvalidStart(f"start: {robot.name} has no joint {unknown[0]!r}; its joints: "
                              f"{', '.join(robot.joint_names)}")
    missing = [name for name in robot.joint_names if name not in start]
    if missing:
        raise InvalidStart(f"start: joint {missing[0]} is missing; start must give every "
                              f"joint of {robot.name} ({', '.join(robot.joint_names)})")
    q = np.empty(robot.dof)
    lower, upper = robot.limits.position_lower, robot.limits.position_upper
    for i, name in enumerate(robot.joint_names):
        value = start[name]
        if isinstance(value, bool) or not isinstance(value, int | float | np.floating) \
                or not np.isfinite(value):
            raise InvalidArgument(f"start: joint {name} must be a finite number of radians, got "
                                  f"{value!r}")
        if not lower[i] <= value <= upper[i]:
            raise InvalidStart(f"start: joint {name} = {value!r} rad lies outside its limits "
                                  f"[{lower[i]:.4f}, {upper[i]:.4f}] rad")
        q[i] = float(value)
    return q


@functools.lru_cache(maxsize=16)
def _reach(robot: Robot) -> tuple[np.ndarray, float]:
    rng = np.random.default_rng(0)
    lower = np.asarray(robot.limits.position_lower)
    upper = np.asarray(robot.limits.position_upper)
    # The arm's base is its first joint: the hand moves on spheres around it.
    data = robot.model.createData()
    pin.forwardKinematics(robot.model, data, np.asarray(robot.start_configuration))
    center = np.array(data.oMi[1].translation)
    hands = np.array([robot.pose(lower + (upper - lower) * rng.random(robot.dof))[:3, 3]
                      for _ in range(REACH_SAMPLES)])
    return center, float(np.linalg.norm(hands - center, axis=1).max() * REACH_MARGIN)


def reach(robot: Robot) -> tuple[np.ndarray, float]:
    """A sphere (centre [m], radius [m]) outside which the hand cannot go, whatever the
    orientation: the farthest of ``REACH_SAMPLES`` random configurations from the arm's first
    joint, plus ``REACH_MARGIN``. An estimate; inside it a point may still be unreachable."""
    return _reach(robot)


def check_within_reach(robot: Robot, point: np.ndarray, name: str) -> None:
    center, radius = reach(robot)
    distance = float(np.linalg.norm(point - center))
    if distance > radius:
        raise UnplannableGoal(
            f"{name} [{', '.join(f'{v:.3f}' for v in point)}] m is {distance:.2f} m from "
            f"{robot.name}'s first joint, beyond the arm's reach (about {radius:.2f} m)")


def goal_path(robot: Robot, plane: str | None = None, length: float | None = None,
              start=None, target=None, waypoints=None, orientation: str = "hold"
              ) -> tuple[CartesianPath, np.ndarray | None]:
    """The Cartesian path of the one goal given (``plane``, ``target`` or ``waypoints``) from
    the hand at ``start``, and the start configuration (None: a plane's line centred on the
    hand at the spec's start configuration, the paper's case, IK'd from its centre)."""
    given = [name for name, value in (("plane", plane), ("target", target),
                                      ("waypoints", waypoints)) if value is not None]
    if len(given) != 1:
        raise InvalidArgument("give exactly one goal: plane, target or waypoints"
                              + (f" (got {', '.join(given)})" if given else ""))
    check_orientation(orientation)
    if length is not None and plane is None:
        raise InvalidArgument("length applies to a plane's line only")
    q = None if start is None else check_start(robot, start)
    if plane is not None:
        if q is None:
            path = cartesian_path(robot, plane, length)
            if orientation == "free":
                path = CartesianPath(path.start, path.direction, path.length, None, plane)
            return path, None
        path = plane_from(robot, plane, q, length, orientation)
        check_within_reach(robot, path.end, f"the end of the {plane} line")
        return path, q
    if q is None:
        q = np.array(robot.start_configuration, dtype=float)
    if target is not None:
        point = check_point(target, "target")
        check_within_reach(robot, point, "target")
        return line_to(robot, q, point, orientation), q
    path = through(robot, q, waypoints, orientation)
    for i, point in enumerate(np.asarray(path.points)[1:]):
        check_within_reach(robot, point, f"waypoints[{i}]")
    return path, q


@functools.lru_cache(maxsize=16)
def _reach_box(robot: Robot) -> tuple[np.ndarray, np.ndarray]:
    from gesto.planning.errors import UnreachablePath
    from gesto.planning.ik import joint_path

    q = np.array(robot.start_configuration, dtype=float)
    hand = robot.pose(q)[:3, 3]
    center, radius = reach(robot)
    lower, upper = hand.copy(), hand.copy()
    for axis in range(3):
        for sign in (-1.0, 1.0):
            direction = np.zeros(3)
            direction[axis] = sign
            # As far as the sphere allows along this direction, then as far as the IK gets.
            offset = hand - center
            b = float(offset @ direction)
            far = -b + np.sqrt(max(b * b - float(offset @ offset) + radius**2, 0.0))
            if far < 2e-3:
                continue
            try:
                joint_path(robot, line_to(robot, q, hand + far * direction), start=q)
                extent = far
            except UnreachablePath as error:
                extent = max(error.s - 0.01, 0.0)  # the last grid point reached
            if sign < 0:
                lower[axis] = hand[axis] - extent
            else:
                upper[axis] = hand[axis] + extent
    return lower, upper


def reach_box(robot: Robot) -> tuple[np.ndarray, np.ndarray]:
    """An estimate of where the hand goes from the spec's start configuration with its
    orientation held: the box spanned by the farthest points reached along straight lines from
    the hand in the six axis directions. Not every point of the box need be reachable."""
    return _reach_box(robot)
