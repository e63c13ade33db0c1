"""Stage 4: ``retime(joint_path, desired, mode)``, a joint trajectory within the limits.

Every mode works on the same grid (``grid.py``) with the same constraints (``constraints.py``)
and the same mapping to time (``parametrization.py``), then samples the result at the
control rate with ``sample_trajectory``:

- ``closest`` (default): the CasADi QP nearest the desired profile (``closest.py``);
- ``time_optimal``: TOPP-RA, the fastest the arm can go (``time_optimal.py``);
- ``scaled``: the desired profile slowed uniformly by the smallest factor that fits;
- ``exact``: the desired profile as is, or ``InfeasibleProfile``.

Every mode also reports the TOPP-RA envelope sdot_max(s), the most any feasible motion can
reach at each point of the path: where the planned speed touches it, the limits bite.

Limits hold between the grid's nodes too, at every instant: ``usage.dense_usage`` finds the
exact largest use over every interval. ``closest`` and ``time_optimal`` solve against
limits tightened by 0.1% (``FIRST_FACTOR``). Where that is not enough, the two nodes of each
interval the motion still overshoots are held lower, by the square of its overshoot, and no
other node (``Retiming.node_factors``). Tightening every node alike slowed the whole motion
for one sharp bend of the joint path (where the IK runs a joint into its limit): on random
iCub target paths its motions took 13% longer in total. A motion still over a limit after
``TIGHTENING_ROUNDS`` solves (3 of 2160 retimings of random target paths,
``bench/limits_bench.py``) is slowed, outside its rests, by the time factor its measured use
gives (``Retiming.stretch``), which brings it within every limit in one step: acceleration
use scales with b and velocity use with its square root. ``scaled`` takes its factor from the
dense use, and ``exact`` rejects a profile that passes a limit anywhere. The desired motion
starts and ends at rest (``profile.rescale`` brings it there), so no mode depends on the
control rate except through the sampling itself.
"""

from __future__ import annotations

import enum
import math
import time
from dataclasses import dataclass, field
from types import MappingProxyType

import numpy as np

from gesto import cancellation
from gesto.planning.errors import InvalidArgument, RetimingFailed
from gesto.planning.ik import JointPath
from gesto.planning.profile import DesiredMotion
from gesto.planning.retiming.closest import (
    JERK_WEIGHT,
    MAX_JERK_WEIGHT,
    build_closest,
    solve_closest,
)
from gesto.planning.retiming.constraints import AccelerationLimit, VelocityLimit
from gesto.planning.retiming.exact import check_exact
from gesto.planning.retiming.grid import DesiredOnGrid, PathGrid, build_grid
from gesto.planning.retiming.jerk import within_jerk
from gesto.planning.retiming.parametrization import PathParametrization, parametrize
from gesto.planning.retiming.scaled import time_scale
from gesto.planning.retiming.time_optimal import Envelope, envelope_from, time_optimal
from gesto.planning.retiming.usage import (
    Binding,
    InteriorPoints,
    bindings,
    dense_usage,
    interior_points,
    limit_usage,
)
from gesto.planning.trajectory import JointTrajectory, check_control_rate, sample_trajectory
from gesto.robots.arrays import frozen as _frozen

# The modes solved on the grid (the objects below), and every mode ``planning.plan`` takes:
# ``legible`` is a search over ``closest`` retimings of the profile slowed down
# (``retiming.legible``).
GRID_MODES = ("closest", "time_optimal", "scaled", "exact")
MODES = (*GRID_MODES, "legible")
LIMIT_TOLERANCE = 1e-6  # relative: limit use up to 1 + this counts as within the limits
# What a response promises at its control ticks (``distortion.limit_tolerance``), with room for
# the jerk slow-down's own sampling: measured worst 0.999999 over 2160 retimings of random
# target paths since the check between nodes is exact (``bench/limits_bench.py``; it was 1.037
# when the check sampled three interior points).
TRAJECTORY_TOLERANCE = 1e-4
FEASIBLE = 1.0 + LIMIT_TOLERANCE
TIGHTENING_ROUNDS = 4  # solves against tightened limits before giving up
# The solves start from limits this much tightened: the overshoot between nodes measured on the
# shipped paths is 2e-4 to 4e-4, so one solve usually holds, instead of a solve and a re-solve.
FIRST_FACTOR = 0.999


class RetimeStatus(enum.Enum):
    """What the retiming did to the desired profile."""

    UNCHANGED = "unchanged"  # the planned motion is the desired one
    LIMITED = "limited"  # changed to fit the limits (or to start and end at rest)
    TIME_OPTIMAL = "time_optimal"  # the fastest motion, whatever was desired


@dataclass(frozen=True)
class Retiming:
    """The result of ``retime``.

    ``parametrization`` is s(t) on the grid (nodes, b = sdot^2, node times); ``envelope`` the
    TOPP-RA sdot_max(s); ``time_scale`` the slow-down factor of ``scaled`` (1 otherwise);
    ``grid`` and ``desired`` the grid and the desired motion on it; ``bindings`` where a joint
    runs at a limit; ``node_factors`` the fraction of the limits the solve held each node to,
    (N,) (1 without a solve; ``FIRST_FACTOR``, or less around an interval where the motion
    would pass a limit between nodes), and ``limit_factor`` the smallest; ``stretch`` the uniform
    slow-down [time factor] of the last tightened solve that brought it within the limits when
    the tightening did not (1: none needed); ``timings`` seconds spent per step (grid,
    envelope, solve, sampling).
    """

    mode: str
    status: RetimeStatus
    trajectory: JointTrajectory
    parametrization: PathParametrization
    envelope: Envelope
    grid: PathGrid
    desired: DesiredOnGrid
    time_scale: float
    bindings: tuple[Binding, ...]
    qp_rounds: int
    node_factors: np.ndarray | None = None
    stretch: float = 1.0
    # Robots with jerk limits (``jerk.py``): the uniform slow-down that brought the jerk
    # within them (1: none needed), and the jerk's peak over its limit per joint.
    jerk_scale: float = 1.0
    jerk_usage: np.ndarray | None = None
    timings: MappingProxyType = field(default_factory=lambda: MappingProxyType({}))

    @property
    def duration(self) -> float:
        return self.parametrization.duration

    @property
    def limit_factor(self) -> float:
        """The smallest fraction of the limits the solve held a node to (1 when none)."""
        return 1.0 if self.node_factors is None else float(self.node_factors.min())


def check_mode(mode, modes: tuple[str, ...] = MODES) -> str:
    if not isinstance(mode, str) or mode not in modes:
        raise InvalidArgument(f"mode must be one of {', '.join(modes)}; got {mode!r}")
    return mode


@dataclass(frozen=True)
class Problem:
    """What a mode solves: the joint path on its grid, the desired motion there and its use of
    the limits (checked between nodes, ``wanted_use``), the limits, TOPP-RA's fastest b on the
    grid (held to ``FIRST_FACTOR`` of the limits) and the points the checks share."""

    path: JointPath
    grid: PathGrid
    wanted: DesiredOnGrid
    wanted_use: object  # usage.DenseUsage
    fastest: np.ndarray
    inner: InteriorPoints
    v_max: np.ndarray
    a_max: np.ndarray


@dataclass(frozen=True)
class Solution:
    """A mode's answer on the grid: b = sdot^2 at the nodes, the time held at each (None: no
    rests), what the mode did, and how (``Retiming``'s fields of the same names)."""

    b: np.ndarray
    dwell: np.ndarray | None
    status: RetimeStatus
    scale: float = 1.0
    rounds: int = 0
    factors: np.ndarray | None = None
    stretch: float = 1.0


class Exact:
    """The desired motion as it is, or ``InfeasibleProfile`` naming where it passes a limit."""

    name = "exact"

    def solve(self, p: Problem) -> Solution:
        check_exact(p.wanted_use, parametrize(p.grid.s, p.wanted.b, p.wanted.dwell), p.grid,
                    p.path.joint_names, p.v_max, p.a_max, FEASIBLE)
        return Solution(p.wanted.b, p.wanted.dwell, RetimeStatus.UNCHANGED)


class Scaled:
    """The desired motion slowed uniformly by the smallest factor that fits (``scaled.py``)."""

    name = "scaled"

    def solve(self, p: Problem) -> Solution:
        scale = time_scale(p.wanted_use)
        scale = 1.0 if scale <= FEASIBLE else scale * (1.0 + LIMIT_TOLERANCE)
        status = RetimeStatus.UNCHANGED if scale == 1.0 else RetimeStatus.LIMITED
        return Solution(p.wanted.b / scale**2, p.wanted.dwell * scale, status, scale=scale)


class TimeOptimal:
    """TOPP-RA: the fastest the arm can go, whatever the profile (``time_optimal.py``)."""

    name = "time_optimal"

    def solve(self, p: Problem) -> Solution:
        v_held, a_held = FIRST_FACTOR * p.v_max, FIRST_FACTOR * p.a_max

        def solve(k: np.ndarray) -> tuple[np.ndarray, int]:
            if not np.any(k < FIRST_FACTOR):
                return p.fastest, 0  # the grid itself until a node is tightened
            return time_optimal(p.path, p.grid.held(k / FIRST_FACTOR), v_held, a_held), 0

        b, rounds, factors, stretch = _within_limits(solve, p)
        return Solution(b, None, RetimeStatus.TIME_OPTIMAL, rounds=rounds, factors=factors,
                        stretch=stretch)


class Closest:
    """The feasible motion nearest the desired one (``closest.py``): the desired motion itself
    when it fits; else, without a jerk term, TOPP-RA capped by the desired b (the pointwise
    largest feasible b under it), with one, the CasADi QP."""

    name = "closest"

    def __init__(self, jerk_weight: float = JERK_WEIGHT) -> None:
        self.jerk_weight = check_jerk_weight(jerk_weight)

    def solve(self, p: Problem) -> Solution:
        if p.wanted_use.worst <= FEASIBLE:  # feasible: closest's answer (its objective is 0)
            return Solution(p.wanted.b, p.wanted.dwell, RetimeStatus.UNCHANGED)
        v_held, a_held = FIRST_FACTOR * p.v_max, FIRST_FACTOR * p.a_max

        def solve(k: np.ndarray) -> tuple[np.ndarray, int]:
            held = p.grid.held(k / FIRST_FACTOR)  # the grid itself until a node is tightened
            if self.jerk_weight == 0.0:
                return time_optimal(p.path, held, v_held, a_held, cap=p.wanted.b), 0
            problem = build_closest(p.grid, p.wanted.b, VelocityLimit(v_held).bounds(held),
                                    AccelerationLimit(a_held).rows(held), self.jerk_weight)
            solution = solve_closest(problem, p.fastest)
            return solution.b, solution.rounds

        b, rounds, factors, stretch = _within_limits(solve, p)
        return Solution(b, p.wanted.dwell, RetimeStatus.LIMITED, rounds=rounds,
                        factors=factors, stretch=stretch)


def grid_mode(mode: str, jerk_weight: float = JERK_WEIGHT):
    """The mode object named ``mode`` (one of ``GRID_MODES``); ``jerk_weight`` is closest's."""
    weight = check_jerk_weight(jerk_weight)
    name = check_mode(mode, GRID_MODES)
    return Closest(weight) if name == "closest" else {
        "time_optimal": TimeOptimal, "scaled": Scaled, "exact": Exact}[name]()


def check_jerk_weight(weight) -> float:
    if isinstance(weight, bool) or not isinstance(weight, int | float | np.floating) \
            or not math.isfinite(weight) or not 0 <= weight <= MAX_JERK_WEIGHT:
        raise InvalidArgument(f"jerk_weight must be a number between 0 and "
                              f"{MAX_JERK_WEIGHT:g}, got {weight!r}")
    return float(weight)


def retime(path: JointPath, desired: DesiredMotion, mode="closest",
           control_rate: float = 100.0, jerk_weight: float = JERK_WEIGHT) -> Retiming:
    """Time-parametrize ``path`` after ``desired`` within the robot's joint limits, in
    ``mode``: a mode object (``Closest``, ``TimeOptimal``, ``Scaled``, ``Exact``: ``solve`` on
    a ``Problem``) or one's name (``GRID_MODES``).

    ``desired`` must cover the path's length and start and end at rest (``rescale(profile,
    path.cartesian.length)`` makes it so).
    ``control_rate`` [Hz] is the trajectory's sampling rate (10 to 1000); ``jerk_weight``
    weighs ``closest``'s penalty on jerk that differs from the desired profile's.

    Raises ``InvalidArgument`` for a bad mode, rate, weight or length, ``InfeasibleProfile``
    in ``exact`` mode when the profile breaks a limit, and ``RetimingFailed`` when no
    parametrization exists.
    """
    strategy = grid_mode(mode, jerk_weight) if isinstance(mode, str) else mode
    rate = check_control_rate(control_rate)
    timings: dict[str, float] = {}
    clock = time.perf_counter()

    grid, wanted = build_grid(path, desired)
    limits = path.robot.limits
    v_max = np.asarray(limits.velocity, dtype=float)
    a_max = np.asarray(limits.acceleration, dtype=float)
    clock = _lap(timings, "grid", clock)

    fastest = time_optimal(path, grid, FIRST_FACTOR * v_max, FIRST_FACTOR * a_max)
    envelope = envelope_from(grid, fastest, parametrize(grid.s, fastest).duration)
    clock = _lap(timings, "envelope", clock)

    inner = interior_points(path, grid)  # every limit check of this retiming shares them
    wanted_use = dense_usage(path, grid, wanted.b, v_max, a_max, inner)
    solution = strategy.solve(Problem(path, grid, wanted, wanted_use, fastest, inner, v_max,
                                      a_max))
    b, dwell, status, scale = solution.b, solution.dwell, solution.status, solution.scale
    rounds, stretch = solution.rounds, solution.stretch
    factors = np.ones(grid.size) if solution.factors is None else solution.factors
    parametrization = parametrize(grid.s, b, dwell)
    jerk_scale, jerk_use = 1.0, None
    if limits.jerk is not None:
        # Checked on the robot's own controller ticks, where it checks (jerk.py).
        parametrization, jerk_scale, jerk_use = within_jerk(
            path, grid.s, b, dwell, np.asarray(limits.jerk), path.robot.spec.controller.rate,
            exact=strategy.name == "exact", control_rate=rate)
        if jerk_scale > 1.0 and status is RetimeStatus.UNCHANGED:
            status = RetimeStatus.LIMITED
    clock = _lap(timings, "solve", clock)

    trajectory = sample_trajectory(path, parametrization.duration, parametrization.position,
                                   parametrization.velocity, parametrization.acceleration_at,
                                   rate)
    clock = _lap(timings, "trajectory_sampling", clock)
    # Where a joint runs at a limit, against the limits the solve was held to (before any
    # slow-down for jerk, which leaves every joint below them).
    # (A stretch by c slows velocities by c and accelerations by c^2.)
    held = grid.held(factors)
    usage = limit_usage(held, parametrization.b * jerk_scale**2,
                        VelocityLimit(v_max / stretch),
                        AccelerationLimit(a_max / stretch**2).rows(held))
    found = bindings(usage, parametrization.departure, path.joint_names)
    return Retiming(mode=strategy.name, status=status, trajectory=trajectory,
                    parametrization=parametrization, envelope=envelope, grid=grid,
                    desired=wanted, time_scale=scale, bindings=found, qp_rounds=rounds,
                    node_factors=_frozen(factors), stretch=stretch, jerk_scale=jerk_scale,
                    jerk_usage=jerk_use,
                    timings=MappingProxyType(timings))


def _within_limits(solve, p: Problem) -> tuple[np.ndarray, int, np.ndarray, float]:
    """``solve(k)`` (b on the grid within k_i times the limits at node i, and its QP rounds)
    for the first k from ``FIRST_FACTOR`` down whose answer stays within the limits between
    nodes as well: each round tightens the two nodes of every interval the last answer
    overshot, by the square of that interval's overshoot, and no other node. Returns b, the QP
    rounds, k (N,) and the stretch: when ``TIGHTENING_ROUNDS`` solves still overshoot, the last
    answer slowed uniformly (b divided by the stretch squared) until it fits."""
    path, grid, v_max, a_max, inner = p.path, p.grid, p.v_max, p.a_max, p.inner
    k, rounds = np.full(grid.size, FIRST_FACTOR), 0
    for _ in range(TIGHTENING_ROUNDS):
        cancellation.check()
        b, qp = solve(k)
        rounds += qp
        use = dense_usage(path, grid, b, v_max, a_max, inner)
        if use.worst <= FEASIBLE:
            return b, rounds, k, 1.0
        # Only the two nodes of each interval still over a limit are tightened, by the square
        # of its overshoot u: with its nodes held u times lower, the interval's use falls by
        # less than u, as its untightened neighbours still pull it along (chosen on random
        # target paths of seed 1, against u and against a wider neighbourhood: as short
        # motions, and fewer left for the stretch below). The rest keeps its limits.
        over = np.where(use.intervals > FEASIBLE, use.intervals**2 * (1.0 + 1e-6), 1.0)
        solved = k
        k = k / np.maximum(np.concatenate([over, [1.0]]), np.concatenate([[1.0], over]))
    # Acceleration use is linear in b and velocity use goes with its square root, so dividing
    # b by the larger of the two overshoots (velocity's squared) brings both to 1 or under.
    squared = max(float(use.acceleration.max()), float(use.velocity.max()) ** 2)
    stretched = b / squared
    worst = dense_usage(path, grid, stretched, v_max, a_max, inner).worst
    if not math.isfinite(squared) or worst > FEASIBLE:  # a non-finite use: no slow-down helps
        raise RetimingFailed(f"the retimed motion still uses {use.worst:.6f} of a joint limit "
                             f"between grid nodes after {TIGHTENING_ROUNDS} tightened solves")
    return stretched, rounds, solved, math.sqrt(squared)


def _lap(timings: dict[str, float], name: str, since: float) -> float:
    now = time.perf_counter()
    timings[name] = now - since
    return now
