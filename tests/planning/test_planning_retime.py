"""Stage 4, retiming: every mode on every robot and plane, for both styles."""

from __future__ import annotations

import re

import numpy as np
import pytest
import toppra
import toppra.algorithm
import toppra.constraint

from gesto.planning import RetimeStatus, plan, retime
from gesto.planning.errors import InfeasibleProfile
from gesto.planning.retiming import build_closest, modes, solve_closest
from gesto.planning.retiming.constraints import AccelerationLimit, VelocityLimit
from gesto.planning.retiming.grid import build_grid
from gesto.planning.retiming.parametrization import parametrize
from gesto.planning.retiming.time_optimal import time_optimal
from gesto.planning.retiming.usage import dense_usage
from gesto.styles import STYLES
from tests.planning.planning_cases import check_jerk_slowdown, lognormal, minimum_jerk

LIMIT_TOLERANCE = 0.01  # the 1%
LINE_TOLERANCE = 1e-3  # [m]
ORIENTATION_TOLERANCE = np.deg2rad(1.0)


def assert_within_limits(trajectory, robot):
    """Positions differentiated numerically stay within the velocity and acceleration limits."""
    dt = 1.0 / trajectory.control_rate
    q = trajectory.positions
    velocity = np.diff(q, axis=0) / dt
    acceleration = np.diff(q, 2, axis=0) / dt**2
    v_use = np.abs(velocity) / robot.limits.velocity
    a_use = np.abs(acceleration) / robot.limits.acceleration
    assert v_use.max() <= 1 + LIMIT_TOLERANCE, f"velocity at {v_use.max():.4f} of its limit"
    assert a_use.max() <= 1 + LIMIT_TOLERANCE, f"acceleration at {a_use.max():.4f} of its limit"
    assert np.all(q >= robot.limits.position_lower - 1e-6)
    assert np.all(q <= robot.limits.position_upper + 1e-6)
    # The reported derivatives agree with the positions they come with.
    assert np.allclose(0.5 * (velocity[1:] + velocity[:-1]), trajectory.velocities[1:-1],
                       atol=0.02 * robot.limits.velocity.max())


def assert_on_the_line(trajectory, path, robot):
    """The hand stays on the straight segment within 1 mm, its orientation within 1 degree."""
    offset = trajectory.hand_positions - path.start
    along = offset @ path.direction
    across = np.linalg.norm(offset - along[:, None] * path.direction, axis=1)
    assert across.max() <= LINE_TOLERANCE, f"{across.max() * 1000:.3f} mm off the line"
    assert along.min() >= -LINE_TOLERANCE and along.max() <= path.length + LINE_TOLERANCE
    for q in trajectory.positions[:: max(1, trajectory.time.size // 60)]:
        rotation = robot.fk(q)[:3, :3]
        cos = (np.trace(path.rotation @ rotation.T) - 1.0) / 2.0
        assert np.arccos(np.clip(cos, -1.0, 1.0)) <= ORIENTATION_TOLERANCE


def assert_covers_the_path(trajectory, length):
    assert trajectory.path_position[0] == 0.0
    assert trajectory.path_position[-1] == pytest.approx(length, abs=1e-12)
    travelled = np.trapezoid(trajectory.path_velocity, trajectory.time)
    assert travelled == pytest.approx(length, rel=2e-3)
    assert trajectory.path_velocity[0] == 0.0 and trajectory.path_velocity[-1] == 0.0


@pytest.mark.parametrize("style", STYLES)
@pytest.mark.parametrize("mode", ["closest", "time_optimal", "scaled"])
def test_planning_succeeds_within_limits_on_the_line(case, style, mode):
    result = plan(case.robot, case.plane, case.profile(style), mode=mode)
    trajectory = result.trajectory
    assert trajectory.joint_names == case.robot.joint_names
    assert np.allclose(np.diff(trajectory.time), 0.01)
    assert_within_limits(trajectory, case.robot)
    assert_on_the_line(trajectory, case.path, case.robot)
    assert_covers_the_path(trajectory, case.path.length)
    assert result.duration >= result.envelope.duration * (1 - 1e-9)


def test_exact_mode_plays_a_feasible_profile_as_is(case):
    desired = case.desired(case.feasible_profile())
    result = retime(case.joints, desired, "exact", control_rate=250.0)
    assert result.status is RetimeStatus.UNCHANGED
    assert result.duration == pytest.approx(desired.duration, rel=1e-12)
    assert_within_limits(result.trajectory, case.robot)
    assert_on_the_line(result.trajectory, case.path, case.robot)


def test_closest_returns_a_feasible_profile_unchanged(case):
    desired = case.desired(case.feasible_profile())
    result = retime(case.joints, desired, "closest")
    t = result.trajectory.time
    assert result.status is RetimeStatus.UNCHANGED
    assert result.duration == pytest.approx(desired.duration, rel=1e-9)
    error = np.abs(result.trajectory.path_velocity - desired.speed_at(t)).max()
    assert error <= 1e-6 * desired.speed.max()
    # Positions along the path too: the desired speed is linear between samples, so s(t) is
    # the exact integral of that.
    k = np.clip(np.searchsorted(desired.time, t, side="right") - 1, 0, desired.time.size - 2)
    tau = np.minimum(t - desired.time[k], desired.dt)
    slope = (desired.speed[k + 1] - desired.speed[k]) / desired.dt
    wanted_s = desired.arc_length[k] + desired.speed[k] * tau + 0.5 * slope * tau**2
    assert np.abs(result.trajectory.path_position - wanted_s).max() <= 1e-6 * desired.length


def test_the_qp_itself_returns_a_feasible_profile_unchanged(baxter_frontal):
    """Not only the shortcut (retime returns a feasible profile as is, exactly): the QP's
    minimum is the desired profile, which HPIPM, an interior-point method, reaches to within
    its tolerance."""
    case = baxter_frontal
    grid, wanted = build_grid(case.joints, case.desired(case.feasible_profile()))
    limits = case.robot.limits
    velocity, acceleration = VelocityLimit(limits.velocity), AccelerationLimit(limits.acceleration)
    fastest = time_optimal(case.joints, grid, limits.velocity, limits.acceleration)
    for weight in (0.0, 0.1):
        problem = build_closest(grid, wanted.b, velocity.bounds(grid), acceleration.rows(grid),
                                weight)
        assert problem.objective(wanted.b) == 0.0
        solution = solve_closest(problem, fastest)
        assert np.abs(solution.b - wanted.b).max() <= 1e-5 * wanted.b.max()
        assert parametrize(grid.s, solution.b).duration == \
            pytest.approx(parametrize(grid.s, wanted.b).duration, rel=1e-5)


@pytest.mark.parametrize("weight", [0.0, 0.1])
def test_closest_cuts_an_infeasible_profile_and_is_never_faster(case, weight):
    desired = case.desired(case.profile("not_careful"))
    result = retime(case.joints, desired, "closest", jerk_weight=weight)
    fastest = retime(case.joints, desired, "time_optimal")
    assert result.status is RetimeStatus.LIMITED
    assert result.duration >= 0.98 * fastest.duration
    # Capped by the desired profile at the same point of the path.
    assert np.all(result.parametrization.b <= result.desired.b * (1 + 1e-6) + 1e-12)
    assert result.bindings, "an infeasible profile must run at some limit"
    if result.jerk_scale > 1.0:  # then slowed to the jerk limits, exactly
        check_jerk_slowdown(case, result)
    assert_within_limits(result.trajectory, case.robot)


def test_closest_without_jerk_is_toppra_under_the_desired_speed(case):
    """With jerk_weight 0 the QP's answer is the largest feasible profile under the desired
    one: TOPP-RA with the extra bound sdot(s) <= v_d(s) must find the same."""
    desired = case.desired(case.profile("not_careful"))
    result = retime(case.joints, desired, "closest", jerk_weight=0.0)
    grid = result.grid
    cap = result.desired.b

    class DesiredSpeedCap(toppra.constraint.LinearConstraint):
        def __init__(self):
            super().__init__()
            self.identical = False
            self.dof = case.joints.dof

        def compute_constraint_params(self, path, gridpoints, *args, **kwargs):
            assert np.array_equal(gridpoints, grid.s)
            return None, None, None, None, None, None, np.column_stack([np.zeros_like(cap),
                                                                        cap])

    b = _toppra(case, grid, extra=[DesiredSpeedCap()], factors=result.node_factors)
    # On robots with jerk limits, before the uniform slow-down for jerk (jerk.py).
    unslowed = result.parametrization.b * result.jerk_scale**2
    assert np.abs(unslowed - b).max() <= 1e-9 * cap.max()
    _check_factors(result)


def _check_factors(result):
    """The solves hold the nodes to 0.999 of the limits (modes.FIRST_FACTOR), and a few nodes
    a hair lower: the two ends of an interval where the motion would still pass a limit
    between them (by at most 0.3% on the Baxter and iCub lines, 0.6% on the Panda's 0.62 m
    oblique one)."""
    k = result.node_factors
    assert k.shape == result.grid.s.shape
    assert LIMIT_FACTOR_RANGE[0] <= k.min() and k.max() == modes.FIRST_FACTOR
    assert np.mean(k < modes.FIRST_FACTOR) <= 0.2, "tightened only around an overshoot"


LIMIT_FACTOR_RANGE = (0.993, 0.999)


class _PerNodeAcceleration(toppra.constraint.LinearConstraint):
    """Joint acceleration limits times ``factors[i]`` at node i, in toppra's canonical form
    with a per-node F and g (not identical; toppra has no varying acceleration limit), at
    both ends of every interval as toppra's own constraint does."""

    def __init__(self, acceleration, factors):
        super().__init__()
        self.identical = False
        self.dof, self.limit = acceleration.size, np.asarray(factors)[:, None] * acceleration

    def compute_constraint_params(self, path, gridpoints, *args, **kwargs):
        dq, ddq = path(gridpoints, 1), path(gridpoints, 2)
        F = np.tile(np.vstack([np.eye(self.dof), -np.eye(self.dof)]), (len(gridpoints), 1, 1))
        return toppra.constraint.canlinear_colloc_to_interpolate(
            dq, ddq, np.zeros_like(dq), F, np.hstack([self.limit, self.limit]), None, None,
            gridpoints, identical=False)


def _constraints(case, grid, factors):
    """toppra's joint limits, times ``factors[i]`` at node i when given: a set-up independent
    of the code's, which scales q' and q'' at the nodes instead."""
    limits = case.robot.limits
    v, a = np.asarray(limits.velocity), np.asarray(limits.acceleration)
    if factors is None:
        return [toppra.constraint.JointVelocityConstraint(np.column_stack([-v, v])),
                toppra.constraint.JointAccelerationConstraint(np.column_stack([-a, a]))]
    s, k = np.array(grid.s), np.asarray(factors)
    return [toppra.constraint.JointVelocityConstraintVarying(
                lambda at: np.interp(at, s, k) * np.column_stack([-v, v])),
            _PerNodeAcceleration(a, k)]


def _toppra(case, grid, extra=(), factors=None):
    """An independent TOPP-RA set-up on the same grid, with the limits times ``factors`` (one
    per node) when given."""
    instance = toppra.algorithm.TOPPRA([*_constraints(case, grid, factors), *extra], case.joints,
                                       gridpoints=np.array(grid.s), solver_wrapper="seidel")
    _, sd, _ = instance.compute_parameterization(0.0, 0.0)
    return sd**2


@pytest.mark.parametrize("style", STYLES)
def test_time_optimal_matches_a_direct_toppra_computation(case, style):
    result = retime(case.joints, case.desired(case.profile(style)), "time_optimal")
    # The limits are tightened by 0.1% (modes.FIRST_FACTOR), and a hair more only around
    # where the fastest motion on the nodes would still pass a limit between them.
    _check_factors(result)
    b = _toppra(case, result.grid, factors=result.node_factors)
    assert result.status is RetimeStatus.TIME_OPTIMAL
    js = result.jerk_scale  # robots with jerk limits: then slowed uniformly for jerk
    assert np.abs(result.parametrization.b * js**2 - b).max() <= 1e-9 * b.max()
    # toppra's own constant-acceleration trajectory takes the same time.
    instance = toppra.algorithm.TOPPRA(
        _constraints(case, result.grid, result.node_factors), case.joints,
        gridpoints=np.array(result.grid.s), solver_wrapper="seidel",
        parametrizer="ParametrizeConstAccel")
    trajectory = instance.compute_trajectory(0.0, 0.0)
    assert result.duration == pytest.approx(js * trajectory.duration, rel=1e-6)
    # The envelope is computed at FIRST_FACTOR, the answer a hair lower at a few nodes.
    k = result.limit_factor
    assert result.envelope.duration == pytest.approx(result.duration / js, rel=1 - k + 1e-3)
    assert result.envelope.duration <= result.duration


def test_scaled_slows_the_profile_uniformly_to_the_limits(case):
    desired = case.desired(case.profile("not_careful"))
    result = retime(case.joints, desired, "scaled")
    assert result.status is RetimeStatus.LIMITED and result.time_scale > 1.0
    js = result.jerk_scale  # robots with jerk limits: then slowed further for jerk
    k = result.time_scale * js
    assert result.duration == pytest.approx(k * desired.duration, rel=1e-9)
    t = result.trajectory.time
    assert np.allclose(result.trajectory.path_velocity, desired.speed_at(t / k) / k,
                       atol=1e-9 * desired.speed.max())
    # The smallest factor: some joint limit is reached exactly, on a node or between nodes.
    limits = case.robot.limits
    use = dense_usage(case.joints, result.grid, result.parametrization.b * js**2, limits.velocity,
                      limits.acceleration)
    assert use.worst == pytest.approx(1.0, abs=1e-5) and use.worst <= 1.0


def test_scaled_leaves_a_feasible_profile_alone(baxter_frontal):
    case = baxter_frontal
    desired = case.desired(case.feasible_profile())
    result = retime(case.joints, desired, "scaled")
    assert result.status is RetimeStatus.UNCHANGED and result.time_scale == 1.0
    assert result.duration == pytest.approx(desired.duration, rel=1e-12)


MESSAGE = re.compile(
    r"the profile needs joint (?P<joint>\S+) (?P<quantity>velocity|acceleration) "
    r"(?P<required>[\d.]+) (?P<unit>rad/s|rad/s\^2) at t = (?P<time>[\d.]+) s, above its "
    r"limit (?P<limit>[\d.]+) (rad/s|rad/s\^2)$"
)


def test_exact_on_an_infeasible_profile_names_joint_time_and_limit(case):
    desired = case.desired(case.profile("not_careful"))
    with pytest.raises(InfeasibleProfile) as raised:
        retime(case.joints, desired, "exact")
    error = raised.value
    match = MESSAGE.match(str(error))
    assert match, str(error)
    assert match["joint"] == error.joint and error.joint in case.robot.joint_names
    j = case.robot.joint_names.index(error.joint)
    limits = case.robot.limits
    limit = limits.velocity[j] if error.quantity == "velocity" else limits.acceleration[j]
    assert error.limit == limit
    assert error.required > error.limit
    assert 0.0 <= error.time <= desired.duration
    assert match["unit"] == ("rad/s" if error.quantity == "velocity" else "rad/s^2")


def test_exact_names_the_worst_breach(baxter_frontal):
    """Of all breaches the error names the largest required value over limit."""
    case = baxter_frontal
    desired = case.desired(case.profile("not_careful"))
    with pytest.raises(InfeasibleProfile) as raised:
        retime(case.joints, desired, "exact")
    slowed = case.desired(lognormal(desired.duration * 1.05))
    with pytest.raises(InfeasibleProfile) as milder:
        retime(case.joints, slowed, "exact")
    worst = raised.value.required / raised.value.limit
    assert milder.value.required / milder.value.limit < worst


def test_a_leading_rest_is_kept(baxter_frontal):
    """A profile that waits before moving keeps its wait in closest mode."""
    case = baxter_frontal
    base = case.feasible_profile()
    wait = 5
    profile = type(base)(dt=base.dt, speed=np.concatenate([np.zeros(wait), base.speed]))
    desired = case.desired(profile)
    result = retime(case.joints, desired, "closest")
    assert result.status is RetimeStatus.UNCHANGED
    assert result.duration == pytest.approx(desired.duration, rel=1e-12)
    t = result.trajectory.time
    assert np.all(result.trajectory.path_velocity[t < wait * base.dt - 1e-9] == 0.0)
    assert np.abs(result.trajectory.path_velocity - desired.speed_at(t)).max() \
        <= 1e-6 * desired.speed.max()


def test_a_profile_that_does_not_start_at_rest_is_brought_to_rest(baxter_frontal):
    """A ramp from rest at 2 peak / duration is added before the first sample; the plan is
    the ramped profile, unchanged where it is feasible, and the warning says so."""
    case = baxter_frontal
    base = case.feasible_profile()
    speed = base.speed.copy()
    speed[0] = 0.05 * speed.max()
    profile = type(base)(dt=base.dt, speed=speed)
    result = plan(case.robot, case.plane, profile)
    duration = base.dt * (speed.size - 1)
    assert result.desired.ramps == (pytest.approx(0.05 * duration / 2), 0.0)
    assert result.desired.duration == pytest.approx(duration * 1.025)
    assert result.trajectory.path_velocity[0] == 0.0
    assert result.status is RetimeStatus.UNCHANGED
    assert any("brought to rest" in note for note in result.warnings)
    assert_within_limits(result.trajectory, case.robot)


def test_control_rate_sets_the_tick(baxter_frontal):
    case = baxter_frontal
    desired = case.desired(minimum_jerk(2.0))
    for rate in (10.0, 1000.0):
        trajectory = retime(case.joints, desired, "time_optimal", control_rate=rate).trajectory
        assert trajectory.control_rate == rate
        assert np.allclose(np.diff(trajectory.time), 1.0 / rate)


@pytest.mark.parametrize("mode", ["closest", "time_optimal", "scaled", "exact"])
def test_no_mode_depends_on_the_control_rate(baxter_frontal, mode):
    """A profile far from rest at both ends is ramped to rest before any mode sees it, so the
    plan (its duration, its scale factor) is the same at every control rate."""
    case = baxter_frontal
    base = case.feasible_profile()
    speed = base.speed + 0.3 * base.speed.max()  # far from rest at both ends
    desired = case.desired(type(base)(dt=base.dt, speed=speed))
    plans = [retime(case.joints, desired, mode, control_rate=rate) for rate in (10, 100, 1000)]
    assert len({p.duration for p in plans}) == 1
    assert len({p.time_scale for p in plans}) == 1
    for result in plans:
        assert result.trajectory.path_velocity[[0, -1]].tolist() == [0.0, 0.0]
    for result in plans[1:]:  # 10 Hz is too coarse for the finite-difference comparison
        assert_within_limits(result.trajectory, case.robot)


def _bindings_joint_by_joint(usage, node_time, joint_names):
    """The spans as the first implementation found them, one joint and quantity at a time:
    the reference for the vectorized ``bindings``."""
    from gesto.planning.retiming.usage import BINDING, Binding

    acc_nodes = np.zeros((node_time.size, usage.acceleration.shape[2]), dtype=bool)
    hot = usage.acceleration >= BINDING
    acc_nodes[:-1] |= hot[:, 0]
    acc_nodes[1:] |= hot[:, 1]
    found = []
    for quantity, at_limit in (("velocity", usage.velocity >= BINDING),
                               ("acceleration", acc_nodes)):
        for j, name in enumerate(joint_names):
            edges = np.diff(np.concatenate([[0], at_limit[:, j].astype(np.int8), [0]]))
            for start, stop in zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1),
                                   strict=True):
                found.append(Binding(name, quantity, float(node_time[start]),
                                     float(node_time[stop - 1])))
    return tuple(sorted(found, key=lambda x: (x.start, x.joint, x.quantity)))


@pytest.mark.parametrize("seed", range(12))
def test_the_vectorized_bindings_equal_the_joint_by_joint_ones(seed):
    from gesto.planning.retiming.usage import BINDING, LimitUsage, bindings

    rng = np.random.default_rng(seed)
    nodes, joints = int(rng.integers(2, 40)), int(rng.integers(1, 8))
    # Runs of usage at and under the limit, and the first and last nodes at it sometimes.
    velocity = np.where(rng.random((nodes, joints)) < 0.3, BINDING, 0.5)
    acceleration = np.where(rng.random((nodes - 1, 2, joints)) < 0.2, 1.0, 0.2)
    usage = LimitUsage(velocity=velocity, acceleration=acceleration)
    node_time = np.cumsum(rng.random(nodes))
    names = [f"j{i}" for i in range(joints)]
    expected = _bindings_joint_by_joint(usage, node_time, names)
    assert bindings(usage, node_time, names) == expected
    assert seed > 0 or expected  # the generator does make spans
