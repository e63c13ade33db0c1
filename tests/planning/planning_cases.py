"""Helpers of the planning tests: robots, paths solved once per session, and synthetic
human-like profiles (minimum-jerk for careful, lognormal for not careful), so the tests do not
depend on the GAN. Durations are chosen from each path's own time-optimal duration, so the tests
hold whatever the robots' limits are re-tuned to."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gesto import robots
from gesto.planning import cartesian_path, joint_path, rescale, retime
from gesto.planning.errors import InfeasibleProfile
from gesto.planning.retiming.parametrization import parametrize

ROBOTS = tuple(robots.list_robots())  # every shipped robot
PLANES = ("frontal", "sagittal", "oblique")
DT = 1.0 / 22.0  # the dataset's sample period


@dataclass(frozen=True)
class Profile:
    dt: float
    speed: np.ndarray


def minimum_jerk(duration: float, dt: float = DT, peak: float = 1.0) -> Profile:
    """A careful-looking bell: symmetric, from rest to rest, ``duration`` [s] long."""
    n = round(duration / dt) + 1
    tau = np.linspace(0.0, 1.0, n)
    return Profile(dt=duration / (n - 1), speed=peak * 30 * tau**2 * (1 - tau) ** 2)


def lognormal(duration: float, dt: float = DT, sigma: float = 0.4) -> Profile:
    """A not-careful-looking stroke: a fast rise, a long tail, from rest to rest."""
    n = round(duration / dt) + 1
    x = np.linspace(0.0, 1.0, n)
    inner = np.maximum(x, 1e-12)
    v = np.exp(-((np.log(inner) - np.log(0.3)) ** 2) / (2 * sigma**2)) / inner
    v -= v[-1] * x  # exactly at rest at the end
    v[0] = 0.0
    return Profile(dt=duration / (n - 1), speed=np.maximum(v, 0.0))


@dataclass(frozen=True)
class Case:
    robot: robots.Robot
    plane: str
    path: object  # CartesianPath
    joints: object  # JointPath
    time_optimal: float  # [s], of a rest-to-rest traversal of this path

    def desired(self, profile):
        return rescale(profile, self.path.length)

    def profile(self, style: str) -> Profile:
        """A profile of ``style``: careful about 3x slower than the fastest possible,
        not careful about 1.2x faster than it (so the limits must cut it)."""
        if style == "careful":
            return minimum_jerk(3.0 * self.time_optimal)
        return lognormal(self.time_optimal / 1.2)

    def feasible_profile(self) -> Profile:
        """A careful profile slow enough for ``exact`` mode to accept it."""
        duration = 2.5 * self.time_optimal
        for _ in range(8):
            profile = minimum_jerk(duration)
            try:
                retime(self.joints, self.desired(profile), "exact")
                return profile
            except InfeasibleProfile:
                duration *= 1.5
        raise AssertionError("no feasible minimum-jerk profile found")


_CASES: dict[tuple[str, str], Case] = {}


def case_for(robot_name: str, plane: str) -> Case:
    key = (robot_name, plane)
    if key not in _CASES:
        robot = robots.get_robot(robot_name)
        path = cartesian_path(robot, plane)
        joints = joint_path(robot, path)
        probe = rescale(minimum_jerk(1.0), path.length)
        fastest = retime(joints, probe, "time_optimal").duration
        _CASES[key] = Case(robot, plane, path, joints, fastest)
    return _CASES[key]


def check_jerk_slowdown(case, result) -> None:
    """On a robot with jerk limits, a retiming slowed for them (``planning.retiming.jerk``)
    has a command stream within its limits, and is slowed as little as the search's
    resolution allows: 1% (one scan step) less slow-down breaks a limit."""
    from gesto.planning.retiming.jerk import stream_usage

    assert result.jerk_scale > 1.0
    rate = result.trajectory.control_rate

    def worst(k: float) -> float:
        p = result.parametrization
        scale = result.jerk_scale / k
        slower = parametrize(p.s, p.b * scale**2, p.dwell / scale)
        return stream_usage(case.joints, slower, case.robot.limits.jerk,
                            case.robot.spec.controller.rate, rate)[1]

    assert max(result.jerk_usage) <= 1.0 + 1e-6 and worst(result.jerk_scale) <= 1.0 + 1e-6
    assert worst(1.0) > 1.0
    k = result.jerk_scale / 1.01
    assert k < 1.0 or worst(k) > 1.0
