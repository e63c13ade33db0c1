"""Choosing a robot's start configuration: the one whose hand position, taken as the shared
centre of the three planes, lets the arm draw all three straight lines most comfortably.

Random configurations within the limits are tried; each keeps its hand orientation and must
reach, by IK along the path, both ways along the frontal, sagittal and oblique directions.
Survivors are scored by the worst, over the three paths, of the smaller of (i) the distance
from the nearest joint limit as a fraction of that joint's range and (ii) the manipulability
sqrt(det(J_v J_v^T)) relative to its best value along the path.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gesto.planning.cartesian import CartesianPath
from gesto.planning.errors import UnreachablePath
from gesto.planning.ik import (
    ORIENTATION_TOLERANCE,
    POSITION_TOLERANCE,
    IKOptions,
    joint_path,
    solve_pose,
)
from gesto.robots import Robot
from gesto.robots.spec import PLANE_NAMES


@dataclass(frozen=True)
class Candidate:
    configuration: np.ndarray  # [rad], shape (n,)
    center: np.ndarray  # hand position [m], shape (3,)
    limit_margin: float  # worst distance to a joint limit, fraction of the joint's range
    manipulability: float  # worst sqrt(det(J_v J_v^T)) along the three paths [m^3]
    score: float


def _line(robot: Robot, q: np.ndarray, direction: np.ndarray, length: float) -> CartesianPath:
    pose = robot.pose(q)
    start = pose[:3, 3] - 0.5 * length * direction
    return CartesianPath(start, direction, length, pose[:3, :3])


def evaluate(robot: Robot, q: np.ndarray, grid_step: float = 0.02) -> Candidate | None:
    """Score ``q`` as a start configuration, or None when a plane's line is unreachable."""
    q = np.asarray(q, dtype=float)
    lower = np.asarray(robot.limits.position_lower)
    span = np.asarray(robot.limits.position_upper) - lower
    margin, manip = np.inf, np.inf
    if not _ends_reachable(robot, q):
        return None
    for name in PLANE_NAMES:
        plane = robot.spec.planes[name]
        path = _line(robot, q, plane.direction, plane.length)
        try:
            jpath = _solve_from(robot, path, q, grid_step)
        except UnreachablePath:
            return None
        qs = jpath.configurations
        frac = np.minimum(qs - lower, lower + span - qs) / span
        margin = min(margin, float(frac.min()))
        m = np.array([np.sqrt(max(np.linalg.det(jac[:3] @ jac[:3].T), 0.0))
                      for jac in (robot.pose_and_jacobian(x)[1] for x in qs)])
        manip = min(manip, float(m.min()))
    center = robot.pose(q)[:3, 3].copy()
    return Candidate(q, center, margin, manip, score=margin * manip)


def _ends_reachable(robot: Robot, q: np.ndarray) -> bool:
    """A cheap first filter: each line's two ends, solved straight from ``q``."""
    options = IKOptions(max_iterations=30)
    for name in PLANE_NAMES:
        plane = robot.spec.planes[name]
        path = _line(robot, q, plane.direction, plane.length)
        for s in (0.0, path.length):
            _, pos_err, rot_err = solve_pose(robot, path.pose(s), q, q, options)
            if pos_err > POSITION_TOLERANCE or rot_err > ORIENTATION_TOLERANCE:
                return False
    return True


def _solve_from(robot: Robot, path: CartesianPath, q: np.ndarray, grid_step: float):
    """IK along ``path`` with ``q`` as the rest posture (a candidate is its own start)."""
    shadow = _WithStart(robot, q)
    return joint_path(shadow, path, IKOptions(grid_step=grid_step))


class _WithStart:
    """``robot`` seen with another start configuration, for scoring candidates."""

    def __init__(self, robot: Robot, start: np.ndarray):
        self._robot = robot
        self.start_configuration = start

    def __getattr__(self, name):
        return getattr(self._robot, name)


def search_start(robot: Robot, samples: int = 2000, seed: int = 0,
                 progress=None) -> list[Candidate]:
    """Try ``samples`` random configurations; return the reachable ones, best first."""
    rng = np.random.default_rng(seed)
    lower = np.asarray(robot.limits.position_lower)
    upper = np.asarray(robot.limits.position_upper)
    found = []
    for _ in range(samples):
        q = rng.uniform(lower, upper)
        candidate = evaluate(robot, q)
        if candidate is not None:
            found.append(candidate)
        if progress is not None:
            progress(1)
    return sorted(found, key=lambda c: -c.score)


def refine(robot: Robot, candidate: Candidate, trials: int = 200, scale: float = 0.1,
           seed: int = 0, progress=None) -> Candidate:
    """Random local search around ``candidate``: keep a perturbation when it scores higher."""
    rng = np.random.default_rng(seed)
    lower = np.asarray(robot.limits.position_lower)
    upper = np.asarray(robot.limits.position_upper)
    best = candidate
    for _ in range(trials):
        q = np.clip(best.configuration + rng.normal(0.0, scale, size=lower.size), lower, upper)
        trial = evaluate(robot, q)
        if trial is not None and trial.score > best.score:
            best = trial
        if progress is not None:
            progress(1)
    return best


@dataclass(frozen=True)
class PlaneReach:
    """How far one plane's line reaches from the spec's start configuration, the hand's
    orientation held: ``reachable`` [m] is the longest line centred like the spec's that the
    IK draws (to ``REACH_TOLERANCE``), ``ok`` whether the spec's ``length`` is within it."""

    name: str
    length: float  # [m], the spec's
    reachable: float  # [m]
    ok: bool
    reason: str  # why the spec's length fails ("" when ok)


REACH_TOLERANCE = 0.01  # [m], the binary search's resolution
REACH_LIMIT = 2.0  # [m], the longest line tried


def plane_reach(robot: Robot, name: str) -> PlaneReach:
    """Binary search, by IK along the line (``planning.ik.joint_path``, as a plane goal without
    a start is planned), of the longest reachable line of plane ``name``."""
    from gesto.planning.cartesian import cartesian_path

    def reachable(length: float) -> str:
        try:
            joint_path(robot, cartesian_path(robot, name, length))
        except UnreachablePath as error:
            return str(error)
        return ""

    length = float(robot.plane(name).length)
    reason = reachable(length)
    lo, hi = (length, REACH_LIMIT) if not reason else (0.0, length)
    if not reason and not reachable(REACH_LIMIT):
        lo = hi = REACH_LIMIT
    while hi - lo > REACH_TOLERANCE:
        mid = 0.5 * (lo + hi)
        if mid < 1e-3 or reachable(mid):
            hi = mid
        else:
            lo = mid
    return PlaneReach(name, length, round(lo, 3), not reason, reason)
