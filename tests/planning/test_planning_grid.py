"""The shared s-grid, the limits as constraints on b = sdot^2, and the exact mapping to time."""

from __future__ import annotations

import numpy as np
import pytest

from gesto.planning.errors import RetimingFailed
from gesto.planning.retiming.constraints import AccelerationLimit, VelocityLimit
from gesto.planning.retiming.grid import build_grid
from gesto.planning.retiming.parametrization import parametrize
from tests.planning.planning_cases import Profile, minimum_jerk


def test_grid_holds_the_desired_samples_and_the_ik_nodes(baxter_frontal):
    case = baxter_frontal
    desired = case.desired(minimum_jerk(2.0))
    grid, wanted = build_grid(case.joints, desired)
    assert np.all(np.diff(grid.s) > 0)
    assert grid.s[0] == 0.0 and grid.s[-1] == case.path.length
    for s in (*desired.arc_length, *case.joints.nodes):
        assert np.min(np.abs(grid.s - s)) <= 1e-9
    assert np.array_equal(grid.s[wanted.sample], desired.arc_length)
    assert np.allclose(wanted.b[wanted.sample], desired.speed**2)
    # Off the samples b is linear in s (constant path acceleration between samples).
    assert np.allclose(wanted.b, np.interp(grid.s, desired.arc_length, desired.speed**2))
    assert np.allclose(grid.dq, case.joints(grid.s, 1))
    assert np.allclose(grid.ddq, case.joints(grid.s, 2))


def test_the_desired_motion_is_exact_on_the_grid(baxter_frontal):
    """Timing b on the grid reproduces the desired sample times to round-off."""
    case = baxter_frontal
    desired = case.desired(minimum_jerk(1.7))
    grid, wanted = build_grid(case.joints, desired)
    timing = parametrize(grid.s, wanted.b, wanted.dwell)
    assert np.allclose(timing.arrival[wanted.sample], desired.time, rtol=0, atol=1e-12)
    t = np.linspace(0, desired.duration, 777)
    assert np.allclose(timing.velocity(t), desired.speed_at(t), atol=1e-12)


def test_rest_stretches_become_dwell(baxter_frontal):
    case = baxter_frontal
    base = minimum_jerk(2.0)
    speed = np.concatenate([np.zeros(4), base.speed, np.zeros(3)])
    desired = case.desired(Profile(dt=base.dt, speed=speed))
    grid, wanted = build_grid(case.joints, desired)
    assert wanted.dwell[0] == pytest.approx(4 * base.dt)
    assert wanted.dwell[-1] == pytest.approx(3 * base.dt)
    assert np.all(wanted.dwell[1:-1] == 0.0)
    timing = parametrize(grid.s, wanted.b, wanted.dwell)
    assert timing.duration == pytest.approx(desired.duration, rel=1e-12)
    assert timing.position(2 * base.dt) == 0.0
    assert timing.position(desired.duration - base.dt) == case.path.length


def test_parametrization_is_consistent():
    """s(t), sdot(t), sddot(t) are each other's derivatives; constant acceleration timing."""
    s = np.array([0.0, 0.1, 0.25, 0.4])
    b = np.array([0.0, 0.3, 0.5, 0.0])
    timing = parametrize(s, b)
    a = (b[1:] - b[:-1]) / (2 * np.diff(s))
    assert np.allclose(timing.acceleration, a)
    tau = 2 * np.diff(s) / (np.sqrt(b[:-1]) + np.sqrt(b[1:]))
    assert timing.duration == pytest.approx(tau.sum())
    t = np.linspace(0, timing.duration, 20001)
    position, velocity = timing.position(t), timing.velocity(t)
    assert position[0] == 0.0 and position[-1] == pytest.approx(0.4)
    assert np.allclose(np.gradient(position, t), velocity, atol=2e-3)
    # Away from the nodes, where sddot jumps from one constant to the next:
    away = np.min(np.abs(t[:, None] - timing.arrival[None, :]), axis=1) > 3 * (t[1] - t[0])
    assert np.allclose(np.gradient(velocity, t)[away], timing.acceleration_at(t)[away])
    assert np.allclose(timing.velocity(timing.arrival), np.sqrt(b))


def test_a_stretch_at_zero_speed_cannot_be_timed():
    s = np.array([0.0, 0.1, 0.2, 0.3, 0.4, 0.5])
    b = np.array([0.0, 0.2, 0.0, 0.0, 0.1, 0.0])
    with pytest.raises(RetimingFailed, match=r"zero on both sides of s = 0\.2000 \.\. 0\.3000"):
        parametrize(s, b)


def test_velocity_bound_and_acceleration_rows_agree_with_the_chain_rule(baxter_frontal):
    case = baxter_frontal
    desired = case.desired(minimum_jerk(1.5))
    grid, wanted = build_grid(case.joints, desired)
    limits = case.robot.limits
    bound = VelocityLimit(limits.velocity).bounds(grid)
    # At the bound, the tightest joint is exactly at its velocity limit.
    speed = np.abs(grid.dq) * np.sqrt(bound)[:, None] / limits.velocity
    assert np.allclose(speed.max(axis=1), 1.0)
    rows = AccelerationLimit(limits.acceleration).rows(grid)
    qdd = rows.values(wanted.b)  # (N - 1, 2, n)
    a = (wanted.b[1:] - wanted.b[:-1]) / (2 * grid.step)
    start = grid.dq[:-1] * a[:, None] + grid.ddq[:-1] * wanted.b[:-1, None]
    end = grid.dq[1:] * a[:, None] + grid.ddq[1:] * wanted.b[1:, None]
    assert np.allclose(qdd[:, 0], start) and np.allclose(qdd[:, 1], end)
