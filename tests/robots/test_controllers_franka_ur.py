"""The Panda's and the UR5e's controller models (robots/controllers/franka.py, ur.py), checked
against independent recomputations: scipy's Hermite polynomials for the trajectory
controllers' segments, finite differences at 1 ms for libfranka's rate limits, the exact
continuous-time servoj model for its discrete one. Numpy and scipy only, no MuJoCo."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.interpolate import BPoly
from scipy.linalg import expm

from gesto.robots.controllers import franka, ur

DT = franka.K_DELTA_T


def _points(rng, k=6, n=3):
    time = np.concatenate([[0.0], np.cumsum(rng.uniform(0.1, 0.5, k - 1))])
    return (time, rng.normal(size=(k, n)), rng.normal(size=(k, n)),
            rng.normal(size=(k, n)) * 5.0)


def _finite_differences(q, q0):
    """Velocity, acceleration, jerk of a 1 ms command stream from rest at q0."""
    v = np.diff(q, axis=0, prepend=q0[None, :]) / DT
    a = np.diff(v, axis=0, prepend=0.0 * q0[None, :]) / DT
    j = np.diff(a, axis=0, prepend=0.0 * q0[None, :]) / DT
    return v, a, j


def _gentle(duration=2.0, k=21, n=7, amplitude=0.3):
    """A minimum-jerk move, far inside the Panda's limits, as trajectory points."""
    time = np.linspace(0.0, duration, k)
    s = time / duration
    scale = np.linspace(0.5, 1.0, n)[None, :] * amplitude
    q = (10 * s**3 - 15 * s**4 + 6 * s**5)[:, None] * scale
    qd = ((30 * s**2 - 60 * s**3 + 30 * s**4) / duration)[:, None] * scale
    qdd = ((60 * s - 180 * s**2 + 120 * s**3) / duration**2)[:, None] * scale
    return time, q, qd, qdd


# --- the joint trajectory controllers' segments ---------------------------------------------

def test_quintic_segments_are_the_hermite_quintics_through_the_points():
    time, q, qd, qdd = _points(np.random.default_rng(0))
    ticks = np.linspace(time[0], time[-1], 997)
    p, v, a = franka.sample_splines(time, q, qd, qdd, ticks)
    for j in range(q.shape[1]):  # the quintic with given p, v, a at both ends is unique
        spline = BPoly.from_derivatives(time, np.stack([q[:, j], qd[:, j], qdd[:, j]], 1))
        assert np.allclose(p[:, j], spline(ticks), atol=1e-9, rtol=0)
        assert np.allclose(v[:, j], spline(ticks, 1), atol=1e-8, rtol=0)
        assert np.allclose(a[:, j], spline(ticks, 2), atol=1e-7, rtol=0)
    at_knots = franka.sample_splines(time, q, qd, qdd, time)
    for got, want in zip(at_knots, (q, qd, qdd), strict=True):
        assert np.allclose(got, want, atol=1e-9, rtol=0)
    # C2 across the interior knots: the two segments meet in position, velocity and
    # acceleration (what changes over 2 eps is the next derivative's doing)
    eps = 1e-8
    left = franka.sample_splines(time, q, qd, qdd, time[1:-1] - eps)
    right = franka.sample_splines(time, q, qd, qdd, time[1:-1] + eps)
    _, v, a = franka.sample_splines(time, q, qd, qdd, ticks)
    jerk = np.abs(np.diff(a, axis=0) / np.diff(ticks)[:, None]).max()
    for (lo, hi), rate in zip(zip(left, right, strict=True),
                                  (np.abs(v).max(), np.abs(a).max(), jerk), strict=True):
        assert np.abs(lo - hi).max() < 4 * eps * rate + 1e-9


def test_cubic_and_linear_segments_and_the_held_end():
    time, q, qd, _ = _points(np.random.default_rng(1))
    ticks = np.linspace(time[0], time[-1] + 0.3, 501)
    inside = ticks <= time[-1]
    p, v, _ = franka.sample_splines(time, q, qd, None, ticks)
    for j in range(q.shape[1]):
        spline = BPoly.from_derivatives(time, np.stack([q[:, j], qd[:, j]], 1))
        assert np.allclose(p[inside, j], spline(ticks[inside]), atol=1e-9, rtol=0)
        assert np.allclose(v[inside, j], spline(ticks[inside], 1), atol=1e-8, rtol=0)
    assert np.allclose(p[~inside], q[-1]) and not v[~inside].any()  # held, at rest
    p, _, _ = franka.sample_splines(time, q, None, None, ticks)
    for j in range(q.shape[1]):
        assert np.allclose(p[:, j], np.interp(ticks, time, q[:, j]), atol=1e-12, rtol=0)


# --- libfranka's rate limiter -----------------------------------------------------------------

def test_the_margins_give_libfrankas_panda_constants():
    eps, lost, dt = 1e-3, 3.0, 1e-3  # rate_limiting.h of libfranka 0.9.2
    jerk = np.array([7500.0, 3750.0, 5000.0, 6250.0, 7500.0, 10000.0, 10000.0]) - eps
    acceleration = np.array([15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0]) - eps
    velocity = np.array([2.1750] * 4 + [2.6100] * 3) - eps - lost * dt * acceleration
    got = franka.libfranka_limits(franka.PANDA_VELOCITY, franka.PANDA_ACCELERATION,
                                  franka.PANDA_JERK)
    for g, want in zip(got, (velocity, acceleration, jerk), strict=True):
        assert np.array_equal(g, want)


@pytest.mark.parametrize("cutoff", [None, franka.FRANKA_ROS_CUTOFF_FREQUENCY])
def test_a_step_is_limited_within_velocity_acceleration_and_jerk(cutoff):
    limits = franka.libfranka_limits(franka.PANDA_VELOCITY, franka.PANDA_ACCELERATION,
                                     franka.PANDA_JERK)
    command = np.zeros((1200, 7))
    command[5:] = np.linspace(0.3, 1.0, 7)  # a step at the sixth tick
    q, v = franka.limit_rate(command, *limits, cutoff_frequency=cutoff)
    fd_v, fd_a, fd_j = _finite_differences(q, command[0])
    for fd, limit in zip((fd_v, fd_a, fd_j), limits, strict=True):
        assert (np.abs(fd) <= limit * (1 + 1e-9) + 1e-9).all()
    assert np.abs(fd_v[-1000:]).max() > 0.9 * limits[0].min()  # it does move, at full speed
    assert np.allclose(v, fd_v, atol=1e-9, rtol=0)  # the velocity returned is dq_d
    stepped = franka.limit_rate(command, *limits, cutoff_frequency=cutoff, free_runs=False)
    assert np.abs(stepped[0] - q).max() < 1e-12


def test_the_stepped_loop_is_limit_rate_step_ticked():
    limits = franka.libfranka_limits(franka.PANDA_VELOCITY, franka.PANDA_ACCELERATION,
                                     franka.PANDA_JERK)
    command = np.zeros((300, 7))
    command[3:] = 0.2
    q, v, a = command[0].copy(), np.zeros(7), np.zeros(7)
    expected = []
    for target in command:
        q, v_new = franka.limit_rate_step(*limits, target, q, v, a)
        v, a = v_new, (v_new - v) / DT
        expected.append(q)
    got, _ = franka.limit_rate(command, *limits, free_runs=False)
    assert np.abs(got - np.array(expected)).max() < 1e-12


def test_a_gentle_trajectory_passes_unchanged():
    time, q, qd, qdd = _gentle()
    ticks = np.arange(2500) * DT  # past the end: the last point held
    got, velocity = franka.joint_position_references(
        time, q, qd, qdd, ticks, *franka.libfranka_limits(
            franka.PANDA_VELOCITY, franka.PANDA_ACCELERATION, franka.PANDA_JERK))
    sampled, _, _ = franka.sample_splines(time, q, qd, qdd, ticks)
    limits = franka.libfranka_limits(franka.PANDA_VELOCITY, franka.PANDA_ACCELERATION,
                                     franka.PANDA_JERK)
    for fd, limit in zip(_finite_differences(sampled, q[0]), limits, strict=True):
        assert (np.abs(fd) < 0.5 * limit).all()  # gentle indeed
    assert np.abs(got - sampled).max() < 1e-9
    assert np.allclose(got[-1], q[-1], atol=1e-12)
    assert np.abs(velocity - np.diff(sampled, axis=0, prepend=q[:1]) / DT).max() < 1e-6
    alone, _ = franka.limit_rate(sampled, *limits)
    assert np.abs(alone - sampled).max() < 1e-9


def test_the_lowpass_filter_blends_with_the_last_command():
    gain = franka.lowpass_gain(100.0)
    assert gain == pytest.approx(1e-3 / (1e-3 + 1.0 / (2.0 * np.pi * 100.0)))
    command = np.full((3, 1), 1e-9)  # a step small enough for the rate limiter to pass
    command[0] = 0.0
    q, _ = franka.limit_rate(command, 2.0, 10.0, 5000.0, cutoff_frequency=100.0)
    assert q[1, 0] == pytest.approx(gain * 1e-9, rel=1e-9)
    assert q[2, 0] == pytest.approx(gain * 1e-9 + (1 - gain) * q[1, 0], rel=1e-9)
    unfiltered, _ = franka.limit_rate(command, 2.0, 10.0, 5000.0, cutoff_frequency=1000.0)
    assert np.array_equal(unfiltered, command)  # at kMaxCutoffFrequency: no filter


def test_the_controller_starts_from_the_held_first_point():
    time, q, qd, qdd = _gentle()
    qd[0] = 0.5  # ROS 1 drops a first point at time zero and leaves the hold state
    qdd[0] = 3.0
    ticks = np.arange(100) * DT
    got, _ = franka.joint_position_references(
        time, q, qd, qdd, ticks, *franka.libfranka_limits(
            franka.PANDA_VELOCITY, franka.PANDA_ACCELERATION, franka.PANDA_JERK))
    qd[0] = 0.0
    qdd[0] = 0.0
    held, _, _ = franka.sample_splines(time, q, qd, qdd, ticks)
    assert np.abs(got - held).max() < 1e-9
    with pytest.raises(ValueError, match="1 kHz"):
        franka.joint_position_references(time, q, qd, qdd, np.arange(10) * 2e-3,
                                         *franka.libfranka_limits(franka.PANDA_VELOCITY,
                                                                  franka.PANDA_ACCELERATION,
                                                                  franka.PANDA_JERK))


# --- servoj -----------------------------------------------------------------------------------

RAMP = 0.2  # [rad/s]


def _ramp_then_hold(lookahead, gain, period=0.002, duration=3.0, n=6):
    """A ramp of RAMP rad/s for 1 s, then held: the ticks, servoj's set-points and their
    velocities."""
    time = np.array([0.0, 1.0])
    q = np.array([[0.0], [RAMP]]) * np.ones((1, n))
    qd = np.full((2, n), RAMP)
    qdd = np.zeros((2, n))
    ticks = np.arange(round(duration / period) + 1) * period
    q_s, qd_s = ur.servoj_references(time, q, qd, qdd, ticks, lookahead, gain)
    return ticks, q_s, qd_s


def _continuous_ramp_then_hold(lookahead, gain, duration, samples):
    """q(t) of qdd = gain (u - q - lookahead qd) from rest for u = RAMP min(t, 1), exact at
    ``samples`` times evenly spread over [0, duration] (t = 1 s among them): the state (q, qd,
    u, du/dt) evolves linearly, by the matrix exponential."""
    times = np.linspace(0.0, duration, samples)
    a = np.zeros((4, 4))
    a[0, 1] = 1.0
    a[1] = [-gain, -gain * lookahead, gain, 0.0]
    a[2, 3] = 1.0
    step = expm(a * (times[1] - times[0]))
    x = np.array([0.0, 0.0, 0.0, RAMP])
    q = np.empty(samples)
    for i, t in enumerate(times):
        if t >= 1.0 - 1e-12:
            x[3] = 0.0  # the target holds from t = 1 s
        q[i] = x[0]
        x = step @ x
    return times, q


def test_servoj_model_is_its_step_recursion():
    period = 0.002
    phi, gamma = ur.servoj_step(0.03, 2000.0, period)
    a = np.array([[0.0, 1.0], [-2000.0, -2000.0 * 0.03]])
    assert np.allclose(phi, expm(a * period), atol=1e-12, rtol=0)
    rng = np.random.default_rng(2)
    targets = np.cumsum(rng.normal(size=(700, 3)) * 1e-3, axis=0)
    q0 = np.array([0.1, -0.2, 0.3])
    q, qd = ur.servoj_model(targets, q0, 0.03, 2000.0, period)
    x = np.vstack([q0, np.zeros(3)])  # at rest at q0
    for k, u in enumerate(targets):
        x = phi @ x + gamma[:, None] * u[None, :]
        assert np.abs(x[0] - q[k]).max() < 1e-12 and np.abs(x[1] - qd[k]).max() < 1e-9


@pytest.mark.parametrize("lookahead, gain", [(ur.DRIVER_SERVOJ_LOOKAHEAD_TIME,
                                              ur.DRIVER_SERVOJ_GAIN), (0.1, 300.0)])
def test_servoj_follows_a_ramp_lookahead_time_behind_and_reaches_the_end(lookahead, gain):
    period = 1.0 / ur.UR5E_UPDATE_RATE
    ticks, q_s, qd_s = _ramp_then_hold(lookahead, gain, period)
    steady = (ticks > 0.6) & (ticks < 0.98)
    lag = ticks[steady, None] - q_s[steady] / RAMP
    assert np.abs(lag - lookahead).max() <= period  # lookahead_time, within a step
    assert np.allclose(qd_s[steady], RAMP, rtol=1e-3)
    assert np.abs(q_s[-1] - RAMP).max() < 1e-6  # the held final point is reached
    assert np.abs(qd_s[-1]).max() < 1e-5
    # The whole response is the continuous model's, qdd = gain (u - q - lookahead qd), and so
    # is its overshoot after the ramp stops, within the half step the held target lags.
    fine, predicted = _continuous_ramp_then_hold(lookahead, gain, ticks[-1], 3001)
    assert np.abs(np.interp(ticks, fine, predicted) - q_s[:, 0]).max() <= RAMP * period
    assert q_s.max() - RAMP <= predicted.max() - RAMP + RAMP * period


def test_servoj_overshoots_at_the_drivers_settings_not_with_a_long_lookahead():
    for lookahead, gain, overshoots in ((0.03, 2000.0, True), (0.2, 300.0, False)):
        zeta = lookahead * np.sqrt(gain) / 2.0
        assert (zeta < 1.0) == overshoots
        _, q_s, _ = _ramp_then_hold(lookahead, gain)
        assert (q_s.max() > RAMP + 1e-6) == overshoots


def test_servoj_ignores_a_target_beyond_joint_ignore_speed():
    period = 0.002
    ticks = np.arange(200) * period
    time = np.array([0.0, 0.001, 1.0])
    for jump, followed in ((0.1, False), (0.03, True)):  # 50 and 15 rad/s in one step
        q = np.array([[0.0], [jump], [jump]])
        q_s, _ = ur.servoj_references(time, q, None, None, ticks, 0.03, 2000.0)
        if followed:
            assert abs(q_s[-1, 0] - jump) < 1e-4
        else:  # the script keeps the last accepted target: the robot stays
            assert not q_s.any()
