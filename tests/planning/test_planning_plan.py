"""``plan`` chains the stages; its metrics, warnings, timings and figure."""

from __future__ import annotations

import re

import numpy as np
import pytest

from gesto.planning import RetimeStatus, plan, retime
from gesto.planning.metrics import distortion, pearson
from gesto.robots import get_robot
from tests.planning.planning_cases import lognormal, minimum_jerk


def test_a_plan_of_a_feasible_profile(baxter_frontal):
    case = baxter_frontal
    result = plan("baxter", "frontal", case.feasible_profile())
    assert (result.robot, result.plane, result.mode) == ("baxter", "frontal", "closest")
    assert result.status is RetimeStatus.UNCHANGED
    assert result.length == case.path.length
    d = result.distortion
    assert d.pearson == pytest.approx(1.0, abs=1e-9)
    assert d.pearson_normalized == pytest.approx(1.0, abs=1e-6)  # resampled at ticks
    assert d.duration_ratio == pytest.approx(1.0, abs=1e-9)
    assert d.peak_speed_ratio == pytest.approx(1.0, abs=1e-6)
    assert d.joint_names == case.robot.joint_names
    assert all(0 < v < 1 for v in d.peak_velocity_fraction)
    assert all(0 < a < 1 for a in d.peak_acceleration_fraction)
    assert result.warnings == ()
    assert set(result.timings) >= {"ik", "retime", "trajectory_sampling", "total"}
    assert all(t >= 0 for t in result.timings.values())
    assert result.timings["total"] == pytest.approx(sum(v for k, v in result.timings.items()
                                                        if k != "total"))
    assert result.envelope_speed.shape == result.trajectory.time.shape
    assert np.all(result.trajectory.hand_speed <= result.envelope_speed * (1 + 1e-6) + 1e-9)


def test_a_cut_profile_says_where_and_which_joint(baxter_frontal):
    result = plan("baxter", "frontal", baxter_frontal.profile("not_careful"))
    assert result.status is RetimeStatus.LIMITED
    cuts = [w for w in result.warnings if w.startswith("the limits cut the profile between")]
    assert cuts, result.warnings
    names = "|".join(result.trajectory.joint_names)
    pattern = rf"between t = (\d+\.\d\d\d) s and t = (\d+\.\d\d\d) s; joint ({names}) " \
              r"(velocity|acceleration)"
    match = re.search(pattern, cuts[0])
    assert match, cuts[0]
    assert 0 <= float(match[1]) < float(match[2]) <= result.duration
    assert any(w.startswith("closest feasible profile: planned peak speed") for w in
               result.warnings)
    assert result.distortion.peak_speed_ratio < 1.0
    assert max(max(result.distortion.peak_velocity_fraction),
               max(result.distortion.peak_acceleration_fraction)) == pytest.approx(1.0, abs=0.01)


def test_scaled_and_time_optimal_explain_themselves(baxter_frontal):
    profile = baxter_frontal.profile("not_careful")
    scaled = plan("baxter", "frontal", profile, mode="scaled")
    assert any(f"slowed uniformly by a factor {scaled.time_scale:.2f}" in w
               for w in scaled.warnings)
    assert scaled.distortion.pearson_normalized == pytest.approx(1.0, abs=1e-4)
    assert scaled.distortion.duration_ratio == pytest.approx(scaled.time_scale, rel=1e-9)
    fastest = plan("baxter", "frontal", profile, mode="time_optimal")
    assert any(w.startswith("time-optimal") for w in fastest.warnings)
    assert fastest.duration <= scaled.duration


def test_distortion_metrics_by_hand(baxter_frontal):
    case = baxter_frontal
    desired = case.desired(minimum_jerk(2.0))
    result = retime(case.joints, desired, "time_optimal")
    trajectory = result.trajectory
    metrics = distortion(desired, trajectory, case.robot.limits, result.duration)
    assert metrics.duration_ratio == pytest.approx(result.duration / desired.duration)
    # Peaks are the motions' own: the largest sample of each when no planned peak is given.
    assert metrics.peak_speed_ratio == pytest.approx(trajectory.hand_speed.max()
                                                     / desired.speed.max())
    exact = distortion(desired, trajectory, case.robot.limits, result.duration,
                       float(result.parametrization.sdot.max()))
    assert exact.peak_speed_ratio == pytest.approx(result.parametrization.sdot.max()
                                                   / desired.speed.max(), rel=1e-12)
    velocity = np.abs(trajectory.velocities).max(axis=0) / case.robot.limits.velocity
    assert np.allclose(metrics.peak_velocity_fraction, velocity)
    assert 0.0 < metrics.pearson < metrics.pearson_normalized < 1.0
    assert metrics.as_dict()["joint_names"] == case.robot.joint_names


def test_pearson():
    x = np.array([0.0, 1.0, 2.0, 1.0, 0.0])
    assert pearson(x, 3 * x + 1) == pytest.approx(1.0)
    assert pearson(x, -x) == pytest.approx(-1.0)
    assert np.isnan(pearson(x, np.ones(5)))


def test_plan_accepts_a_robot_object_and_a_length():
    result = plan(get_robot("icub"), "oblique", minimum_jerk(3.0), length=0.2)
    assert result.robot == "icub" and result.length == 0.2
    assert result.trajectory.path_position[-1] == pytest.approx(0.2)


def test_the_speed_figure(tmp_path, baxter_frontal):
    from gesto.planning.figures import plot_speeds

    result = plan("baxter", "frontal", lognormal(baxter_frontal.time_optimal))
    out = plot_speeds(result, tmp_path / "speeds.png")
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert out.stat().st_size > 10_000
