"""TOPP-RA (the ``toppra`` package) on the shared grid: the fastest traversal of the path, and
with it the envelope sdot_max(s) every feasible rest-to-rest parametrization stays under.

TOPP-RA's forward pass takes, node after node, the largest b that can still be brought to rest
by the end; on a fine grid that greedy profile is pointwise the highest any feasible
parametrization reaches, so it is both the time-optimal answer and the envelope that shows
where the limits bite.

With one more constraint, b_i <= bd_i (never faster than the desired motion at the same point
of the path, ``SpeedCap``), the same greedy pass gives the pointwise-largest feasible b under
the desired one: the ``closest`` answer without its jerk term (see ``closest.py``). Both cost
time linear in the grid's size, with nothing built per size.
"""

from __future__ import annotations

import functools
import itertools
import logging
from dataclasses import dataclass

import numpy as np
import toppra
import toppra.algorithm
import toppra.constraint
from toppra.interpolator import AbstractGeometricPath

from planning.errors import RetimingFailed
from planning.ik import JointPath
from planning.retiming.grid import PathGrid

REST_CAP = 1e-14  # a cap below this fraction of the largest is rest (the profile's rest is 0)

# toppra logs every solve at INFO; a planning request is not news.
logging.getLogger("toppra").setLevel(logging.WARNING)


@dataclass(frozen=True)
class Envelope:
    """The time-optimal path speed sdot_max [m/s] on the grid nodes ``s`` [m], shape (N,)."""

    s: np.ndarray
    sdot_max: np.ndarray
    duration: float  # [s]: the time-optimal duration on this grid

    def at(self, s) -> np.ndarray:
        """sdot_max at arc lengths ``s`` [m]; b = sdot^2 is linear in s between nodes."""
        return np.sqrt(np.interp(s, self.s, self.sdot_max**2))


class _GridPath(AbstractGeometricPath):
    """The joint path (or a stretch of it) with its values on the grid already computed:
    toppra's constraints ask for q'(s) and q''(s) on the grid again, and the spline
    evaluations cost more than the rest of the setup."""

    def __init__(self, path: JointPath, grid: PathGrid):
        self._path = path
        self._grid = grid

    def __call__(self, path_positions, order: int = 0):
        s = np.asarray(path_positions)
        if order in (1, 2) and s.shape == self._grid.s.shape and np.array_equal(s, self._grid.s):
            return np.array(self._grid.dq if order == 1 else self._grid.ddq)
        return self._path(path_positions, order)

    @property
    def dof(self) -> int:
        return self._path.dof

    @property
    def path_interval(self) -> np.ndarray:
        # The grid's own ends: a stretch of the path between two pauses is a path of its own.
        return np.array([self._grid.s[0], self._grid.s[-1]], dtype=float)


@functools.lru_cache(maxsize=32)
def _constraints(velocity: tuple[float, ...], acceleration: tuple[float, ...]):
    # The constraint objects depend only on the limits; building them formats their repr.
    v = np.array(velocity)
    a = np.array(acceleration)
    return (
        toppra.constraint.JointVelocityConstraint(np.column_stack([-v, v])),
        toppra.constraint.JointAccelerationConstraint(
            np.column_stack([-a, a]),
            discretization_scheme=toppra.constraint.DiscretizationType.Interpolation,
        ),
    )


class SpeedCap(toppra.constraint.LinearConstraint):
    """b_i = sdot(s_i)^2 <= cap_i [m^2/s^2] at the grid nodes, as a toppra constraint (a bound
    on its x = sdot^2); the grid must be the one the instance is solved on."""

    def __init__(self, cap: np.ndarray):
        super().__init__()
        self.cap = np.asarray(cap, dtype=float)
        self._format_string = "    Path speed cap on the grid\n"

    def get_dof(self) -> int:
        return -1  # any path

    def compute_constraint_params(self, path, gridpoints, *args, **kwargs):
        if np.shape(gridpoints) != self.cap.shape:
            raise ValueError("SpeedCap: the cap is given on another grid")
        xbound = np.column_stack([np.zeros_like(self.cap), self.cap])
        return None, None, None, None, None, None, xbound


def toppra_instance(path: JointPath, grid: PathGrid, velocity: np.ndarray,
                    acceleration: np.ndarray, cap: np.ndarray | None = None
                    ) -> toppra.algorithm.TOPPRA:
    """toppra's TOPPRA on ``grid`` under joint velocity [rad/s] and acceleration [rad/s^2]
    limits, shape (n,) each, and b <= ``cap`` [m^2/s^2] on the nodes when given, with the
    seidel solver (its exact 2-D LP)."""
    constraints = list(_constraints(tuple(map(float, velocity)),
                                    tuple(map(float, acceleration))))
    if cap is not None:
        constraints.append(SpeedCap(cap))
    return toppra.algorithm.TOPPRA(constraints, _GridPath(path, grid),
                                   gridpoints=np.array(grid.s), solver_wrapper="seidel")


def time_optimal(path: JointPath, grid: PathGrid, velocity: np.ndarray,
                 acceleration: np.ndarray, cap: np.ndarray | None = None) -> np.ndarray:
    """Time-optimal b = sdot^2 [m^2/s^2] on the grid nodes, from rest to rest, shape (N,),
    under b <= ``cap`` on the nodes when given.

    Where the cap is zero inside the path (the desired motion pauses there) the motion stops:
    each stretch between two such nodes is solved on its own, from rest to rest (toppra's
    seidel solver cannot compute a controllable set that is a single point).

    Raises ``RetimingFailed`` when toppra finds no parametrization (the path cannot be
    followed within the limits, e.g. through a singularity).
    """
    if cap is None:
        return _time_optimal(path, grid, velocity, acceleration, None)
    cap = np.asarray(cap, dtype=float)
    rest = np.flatnonzero(cap <= REST_CAP * max(float(cap.max()), 1e-300))
    stops = np.unique(np.concatenate([[0, grid.size - 1], rest]))
    b = np.zeros(grid.size)
    for first, last in itertools.pairwise(stops):
        if last - first < 2:  # rest on both sides of one interval: ``parametrize`` says so
            continue
        part = slice(first, last + 1)
        piece = PathGrid(s=grid.s[part], dq=grid.dq[part], ddq=grid.ddq[part])
        b[part] = _time_optimal(path, piece, velocity, acceleration, cap[part])
    return b


def _time_optimal(path: JointPath, grid: PathGrid, velocity: np.ndarray,
                  acceleration: np.ndarray, cap: np.ndarray | None) -> np.ndarray:
    instance = toppra_instance(path, grid, velocity, acceleration, cap)
    _, sd, _ = instance.compute_parameterization(0.0, 0.0)
    if sd is None or not np.all(np.isfinite(sd)):
        code = instance.problem_data.return_code
        raise RetimingFailed(f"TOPP-RA found no parametrization of the path within the joint "
                             f"limits ({code})")
    return np.maximum(np.asarray(sd, dtype=float), 0.0) ** 2


def envelope_from(grid: PathGrid, b: np.ndarray, duration: float) -> Envelope:
    sdot = np.sqrt(np.maximum(b, 0.0))
    sdot.setflags(write=False)
    return Envelope(s=grid.s, sdot_max=sdot, duration=float(duration))
