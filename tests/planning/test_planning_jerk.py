"""Jerk limits (the Panda's): every plan keeps them on the robot's 1 ms controller ticks, judged
by libfranka's own rate limiter (the port in robots.controllers.franka), which must let the
planned command stream through unchanged; without the jerk step it would not."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from gesto import robots
from gesto.planning import plan
from gesto.planning.errors import InfeasibleProfile
from gesto.robots.controllers import franka
from tests.planning.planning_cases import Profile, minimum_jerk


def _no_jerk_panda() -> robots.Robot:
    """The Panda without jerk limits: what the retiming gives when it ignores them."""
    spec = robots.get_robot("panda").spec
    joints = tuple(dataclasses.replace(j, jerk=None) for j in spec.joints)
    return robots.Robot(dataclasses.replace(spec, joints=joints))


def _limiter_change(positions: np.ndarray) -> float:
    """How far libfranka's rate limiter (no filter) moves the 1 kHz command stream [rad]."""
    panda = robots.get_robot("panda").limits
    limited, _ = franka.limit_rate(positions, panda.velocity, panda.acceleration, panda.jerk)
    return float(np.abs(limited - positions).max())


@pytest.mark.parametrize("mode", ["time_optimal", "closest", "scaled"])
def test_the_rate_limiter_passes_every_plan_unchanged(mode):
    # Far beyond the arm: every mode must cut or slow it (at 0.5 s, closest's plan without
    # the jerk step happens to pass the limiter within 1e-8 once the IK's posture changed).
    fast = minimum_jerk(0.3)
    result = plan("panda", "frontal", fast, mode=mode, control_rate=1000.0)
    positions = np.asarray(result.trajectory.positions)
    held = np.vstack([positions[-1:]] * 50)  # the controller holds the last point
    assert _limiter_change(np.vstack([positions, held])) < 1e-9
    jerk = np.abs(np.diff(np.vstack([positions[:1]] * 3 + [positions, held]), 3, axis=0)) / 1e-9
    use = (jerk / robots.get_robot("panda").limits.jerk).max(axis=0)
    np.testing.assert_allclose(use, result.distortion.peak_jerk_fraction, atol=1e-6)
    assert use.max() <= 1.0 + 1e-6

    if mode == "scaled":  # slowed uniformly already, it happens to need no more for jerk
        return
    unlimited = plan(_no_jerk_panda(), "frontal", fast, mode=mode, control_rate=1000.0)
    positions = np.asarray(unlimited.trajectory.positions)
    assert _limiter_change(np.vstack([positions, held])) > 1e-8, \
        "the check cannot fail: the plan without the jerk step passes too"
    slowed = [w for w in result.warnings if "jerk" in w]
    assert slowed and "slowed uniformly by a factor" in slowed[0]
    assert result.duration > unlimited.duration


@pytest.mark.parametrize("rate", [100.0, 250.0, 500.0])
def test_what_the_robots_controller_makes_of_the_sent_points_passes_too(rate):
    """Sent at a lower rate, the points are joined by franka_ros's quintic segments at 1 kHz
    (robots.controllers.interpolated_commands): that stream, not the motion, is what
    libfranka limits."""
    from gesto.robots.controllers import interpolated_commands

    fast = minimum_jerk(0.5)
    for mode in ("time_optimal", "closest"):
        trajectory = plan("panda", "oblique", fast, mode=mode, control_rate=rate).trajectory
        ticks = np.arange(int(np.ceil(trajectory.duration * 1000)) + 50) / 1000
        stream = interpolated_commands(robots.get_robot("panda"), trajectory.time,
                                       trajectory.positions, trajectory.velocities,
                                       trajectory.accelerations, ticks)
        assert _limiter_change(stream) < 1e-9, (mode, rate)


def test_human_profiles_pass_without_a_slow_down():
    from gesto.generative import Sampler

    for style in ("careful", "not_careful"):
        profile = Sampler.load(None).sample(style, 1, seed=0)[0]
        result = plan("panda", "oblique", profile)
        assert max(result.distortion.peak_jerk_fraction) < 1.0
        assert not [w for w in result.warnings if "jerk" in w]


def test_exact_refuses_a_profile_that_breaks_a_jerk_limit_only():
    # Within velocity and acceleration (92% of a limit), too abrupt for jerk (109%): a
    # triangle of speed, whose acceleration flips sign at its peak.
    t = np.linspace(0.0, 1.0, 201)
    triangle = Profile(0.9 / 200, np.minimum(t, 1.0 - t))
    with pytest.raises(InfeasibleProfile) as info:
        plan("panda", "frontal", triangle, mode="exact")
    assert info.value.quantity == "jerk"
    assert "rad/s^3" in str(info.value)
    assert plan(_no_jerk_panda(), "frontal", triangle, mode="exact").duration > 0


def test_robots_without_jerk_limits_report_none():
    result = plan("baxter", "frontal", minimum_jerk(2.0))
    assert result.distortion.peak_jerk_fraction is None
