"""The ``closest`` QP: its data, and HPIPM's answer against a plain dense QP with every row."""

from __future__ import annotations

import numpy as np
import pytest

from gesto.planning.retiming import build_closest, solve_closest
from gesto.planning.retiming.constraints import AccelerationLimit, VelocityLimit
from gesto.planning.retiming.grid import build_grid
from gesto.planning.retiming.parametrization import parametrize
from gesto.planning.retiming.time_optimal import time_optimal
from tests.planning.planning_cases import lognormal, minimum_jerk


def _problem(case, profile, weight):
    grid, wanted = build_grid(case.joints, case.desired(profile))
    limits = case.robot.limits
    problem = build_closest(grid, wanted.b, VelocityLimit(limits.velocity).bounds(grid),
                            AccelerationLimit(limits.acceleration).rows(grid), weight)
    return grid, wanted, problem, time_optimal(case.joints, grid, limits.velocity,
                                               limits.acceleration)


def _dense_reference(problem):
    """The same QP in b alone, every row given, solved by CasADi's qpOASES from cold."""
    import casadi

    n = problem.size
    ds = problem.step
    hessian = np.diag(2 * problem.tracking)
    gradient = -2 * problem.tracking * problem.desired
    inv = 0.5 / ds
    d = np.zeros((n - 2, n))
    k = np.arange(n - 2)
    d[k, k], d[k, k + 1], d[k, k + 2] = inv[:-1], -inv[:-1] - inv[1:], inv[1:]
    hessian += 2 * d.T @ np.diag(problem.jerk) @ d
    gradient += -2 * d.T @ (problem.jerk * problem.desired_jump)
    scale = 1 / np.abs(hessian).max()
    rows = problem.rows_lower.shape[1]
    a = np.zeros(((n - 1) * rows, n))
    interval = np.repeat(np.arange(n - 1), rows)
    a[np.arange(a.shape[0]), interval] = problem.rows_lower.ravel()
    a[np.arange(a.shape[0]), interval + 1] = problem.rows_upper.ravel()
    solver = casadi.conic("reference", "qpoases", {"h": casadi.DM(hessian).sparsity(),
                                                   "a": casadi.DM(a).sparsity()},
                          {"printLevel": "none"})
    out = solver(h=hessian * scale, g=gradient * scale, a=a, lba=-1, uba=1, lbx=problem.lower,
                 ubx=problem.upper)
    return np.array(out["x"]).ravel()


@pytest.mark.parametrize("weight", [0.0, 0.05])
def test_hpipm_matches_a_dense_qp_with_every_row(baxter_frontal, weight):
    grid, _, problem, envelope = _problem(baxter_frontal, lognormal(1.1), weight)
    solution = solve_closest(problem, envelope)
    reference = _dense_reference(problem)
    assert problem.violation(solution.b) <= 1e-6
    assert solution.objective == pytest.approx(problem.objective(reference), rel=1e-5, abs=1e-12)
    assert np.abs(solution.b - reference).max() <= 1e-4 * reference.max()
    # Time is what matters downstream, and it is sensitive to b near rest.
    assert parametrize(grid.s, solution.b).duration == \
        pytest.approx(parametrize(grid.s, reference).duration, rel=1e-3)


def test_the_problem_data(baxter_frontal):
    grid, wanted, problem, _ = _problem(baxter_frontal, minimum_jerk(1.0), 0.1)
    n = grid.size
    assert problem.size == n
    assert problem.upper[0] == problem.upper[-1] == 0.0  # rest to rest
    assert np.all(problem.upper <= wanted.b)  # never faster than the person
    assert problem.tracking.shape == (n,) and np.all(problem.tracking > 0)
    assert problem.jerk.shape == (n - 2,) and np.all(problem.jerk > 0)
    assert problem.rows_lower.shape == (n - 1, 2 * baxter_frontal.robot.dof)
    assert problem.objective(wanted.b) == 0.0
    assert problem.objective(0.9 * wanted.b) > 0.0
    # Rows are joint accelerations over their limits.
    rows = AccelerationLimit(baxter_frontal.robot.limits.acceleration).rows(grid)
    assert np.allclose(problem.usage(wanted.b), rows.usage(wanted.b).reshape(n - 1, -1))


def test_solves_are_reported(baxter_frontal):
    _, _, problem, envelope = _problem(baxter_frontal, lognormal(0.9), 0.0)
    solution = solve_closest(problem, envelope)
    assert solution.rounds == 1 and solution.iterations > 0
    assert solution.solver == "hpipm"
    _, _, smooth, envelope = _problem(baxter_frontal, lognormal(0.9), 0.1)
    assert solve_closest(smooth, envelope).rounds == 2  # without J first, for the floor


def test_same_problem_same_answer(baxter_frontal):
    """A cached solver keeps no state: solving twice, or after another problem, is identical."""
    _, _, problem, envelope = _problem(baxter_frontal, lognormal(1.0), 0.0)
    _, _, other, other_envelope = _problem(baxter_frontal, lognormal(1.0, sigma=0.6), 0.0)
    first = solve_closest(problem, envelope).b
    solve_closest(other, other_envelope)
    assert np.array_equal(solve_closest(problem, envelope).b, first)
