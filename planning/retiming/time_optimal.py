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
import math
from dataclasses import dataclass

import numpy as np
import toppra
import toppra.algorithm
import toppra.constraint
from toppra.algorithm.algorithm import ParameterizationReturnCode
from toppra.constants import MAX_TRIES, SMALL, TINY
from toppra.interpolator import AbstractGeometricPath
from toppra.solverwrapper.cy_seidel_solverwrapper import seidelWrapper

from gesto.planning.errors import RetimingFailed
from gesto.planning.ik import JointPath
from gesto.planning.retiming.grid import PathGrid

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
    # The constraint objects depend only on the limits, and building one formats its repr
    # (0.6 ms on iCub): every solve of a retiming uses the same limits (a tightened node is
    # held lower on the grid, ``PathGrid.held``), so they are built once per robot.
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


def _constraint_list(velocity: np.ndarray, acceleration: np.ndarray,
                     cap: np.ndarray | None) -> list:
    constraints = list(_constraints(tuple(map(float, velocity)),
                                    tuple(map(float, acceleration))))
    if cap is not None:
        constraints.append(SpeedCap(cap))
    return constraints


def toppra_instance(path: JointPath, grid: PathGrid, velocity: np.ndarray,
                    acceleration: np.ndarray, cap: np.ndarray | None = None
                    ) -> toppra.algorithm.TOPPRA:
    """toppra's TOPPRA on ``grid`` under joint velocity [rad/s] and acceleration [rad/s^2]
    limits, shape (n,) each, and b <= ``cap`` [m^2/s^2] on the nodes when given, with the
    seidel solver (its exact 2-D LP)."""
    return toppra.algorithm.TOPPRA(_constraint_list(velocity, acceleration, cap),
                                   _GridPath(path, grid), gridpoints=np.array(grid.s),
                                   solver_wrapper="seidel")


def seidel_solver(path: JointPath, grid: PathGrid, velocity: np.ndarray,
                  acceleration: np.ndarray, cap: np.ndarray | None = None) -> seidelWrapper:
    """The solver wrapper ``toppra_instance`` builds, without TOPPRA's solver discovery: what
    ``parametrize_from_rest`` drives."""
    return seidelWrapper(_constraint_list(velocity, acceleration, cap), _GridPath(path, grid),
                         np.array(grid.s), solve_lp1d=True)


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
    sd, code = parametrize_from_rest(seidel_solver(path, grid, velocity, acceleration, cap))
    if sd is None or not np.all(np.isfinite(sd)):
        raise RetimingFailed(f"TOPP-RA found no parametrization of the path within the joint "
                             f"limits ({code})")
    return np.maximum(sd, 0.0) ** 2


def parametrize_from_rest(solver) -> tuple[np.ndarray | None, ParameterizationReturnCode]:
    """``TOPPRA(...).compute_parameterization(0, 0)``'s sdot on the nodes and return code, on
    toppra's own seidel ``solver`` wrapper: the same solver calls with the same arguments in
    the same order, but one, without the per-node Python around them (array allocations, NaN
    checks on arrays, debug logging), which is three quarters of toppra's time on these
    grids. The same answer as toppra's, to the bit on every robot's lines with and without a
    cap (a test checks), and in general to round-off (below).

    Backward, the controllable sets K_i = [lo_i, hi_i] of b = sdot^2 from rest at the end;
    forward, from rest, the largest path acceleration that keeps the next b controllable,
    with toppra's margins (``TINY``, 0.9999) and its retries when a step is infeasible.

    The call left out is the backward LP for lo_i, which is 0 for the constraints this
    module builds: joint velocity and acceleration limits and a cap b <= cap with cap >= 0
    all admit rest (b = 0, no path acceleration, nothing used), so by induction from
    K_N = {0} every K_i contains 0 and its lowest point is 0. toppra's LP returns that 0 up
    to round-off (at most 2.3e-16 above it on every robot's lines and random target paths);
    skipping it saves a third of the backward pass, 12% of a ``closest`` retiming.
    """
    solve = solver.solve_stagewise_optim
    n = solver.get_no_stages()
    nan = math.nan
    upper = np.zeros(n + 1)  # hi_i; every lo_i is 0 (see above)
    g_upper = np.zeros(solver.get_no_vars())
    g_upper[0], g_upper[1] = 1e-9, -1.0
    solver.setup_solver()
    above = 0.0  # K_N: rest at the end
    for i in range(n - 1, -1, -1):
        above = solve(i, None, g_upper, nan, nan, 0.0, above)[1]
        if math.isnan(above):
            return None, ParameterizationReturnCode.FailUncontrollable
        upper[i] = above
    solver.close_solver()
    if upper[0] + SMALL < 0.0:  # rest at the start is not controllable
        return None, ParameterizationReturnCode.FailUncontrollable

    deltas = solver.get_deltas()
    b = np.zeros(n + 1)
    gradient = np.zeros(solver.get_no_vars())
    gradient[1] = -1.0
    solver.setup_solver()
    i, tries, x = 0, 0, 0.0
    while i < n:
        gradient[0] = -2.0 * deltas[i]
        u = solve(i, None, gradient, x, x, 0.0, upper[i + 1])[0]
        if math.isnan(u):  # just infeasible by round-off: toppra retries a hair slower
            if tries < MAX_TRIES:
                x = max(x - TINY, 0.999 * x)
                b[i] = x
                tries += 1
                continue
            b[i + 1:] = nan
            break
        tries = 0
        following = x + 2.0 * deltas[i] * u
        following = max(following - TINY, 0.9999 * following)
        x = min(upper[i + 1], max(0.0, following))
        b[i + 1] = x
        i += 1
    solver.close_solver()
    sd = np.sqrt(b)
    return sd, (ParameterizationReturnCode.ErrUnknown if np.isnan(sd).any()
                else ParameterizationReturnCode.Ok)


def envelope_from(grid: PathGrid, b: np.ndarray, duration: float) -> Envelope:
    sdot = np.sqrt(np.maximum(b, 0.0))
    sdot.setflags(write=False)
    return Envelope(s=grid.s, sdot_max=sdot, duration=float(duration))
