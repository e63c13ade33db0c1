"""Bad arguments and impossible requests raise typed errors with messages naming the cause."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from gesto import robots
from gesto.planning import plan, rescale, retime
from gesto.planning.errors import InvalidArgument, PlanningError, UnreachablePath
from gesto.robots import UnknownPlane
from tests.planning.planning_cases import Profile, minimum_jerk

PROFILE = minimum_jerk(3.0)


@pytest.mark.parametrize("length", [0.0, -0.3, math.nan, math.inf, 1e-6, 5.01, 1e9])
def test_bad_length(length):
    with pytest.raises(InvalidArgument,
                       match=r"^length must be a finite number from 0.001 to 5 m, got"):
        plan("baxter", "frontal", PROFILE, length=length)


@pytest.mark.parametrize("rate", [0.0, 5.0, 9.99, 1000.5, 2000.0, math.nan, "100"])
def test_control_rate_out_of_range(rate):
    with pytest.raises(InvalidArgument,
                       match=r"^control_rate must be between 10 and 1000 Hz, got "):
        plan("baxter", "frontal", PROFILE, control_rate=rate)


@pytest.mark.parametrize(
    ("speed", "message"),
    [
        ([], r"needs at least 3 samples, got 0"),
        ([0.0, 0.1], r"needs at least 3 samples, got 2"),
        ([0.0, math.nan, 0.2, 0.0], r"^profile speed\[1\] is nan; speeds must be finite"),
        ([0.0, math.inf, 0.0], r"^profile speed\[1\] is inf; speeds must be finite"),
        ([0.0, -0.1, 0.0], r"^profile speed\[1\] is -0.1 m/s; speeds must be non-negative"),
        ([0.0, 0.0, 0.0, 0.0], r"^profile speed is zero throughout"),
        ([[0.0, 0.1], [0.2, 0.0]], r"^profile speed must be one series"),
    ],
)
def test_bad_profile(speed, message):
    with pytest.raises(InvalidArgument, match=message):
        plan("baxter", "frontal", Profile(dt=0.05, speed=np.array(speed, dtype=float)))


@pytest.mark.parametrize("dt", [0.0, -0.05, math.nan])
def test_bad_profile_period(dt):
    with pytest.raises(InvalidArgument, match=r"^profile dt must be a finite number"):
        plan("baxter", "frontal", Profile(dt=dt, speed=PROFILE.speed))


@pytest.mark.parametrize("mode", ["fastest", "", None, "Closest"])
def test_unknown_mode(mode):
    with pytest.raises(InvalidArgument, match=r"^mode must be one of closest, time_optimal, "
                                              r"scaled, exact, legible; got"):
        plan("baxter", "frontal", PROFILE, mode=mode)


def test_unknown_plane():
    with pytest.raises(UnknownPlane, match="transverse"):
        plan("baxter", "transverse", PROFILE)


def test_arguments_are_checked_before_any_work():
    """A bad mode or rate is reported even when the path itself is impossible."""
    with pytest.raises(InvalidArgument, match=r"^mode"):
        plan("baxter", "frontal", PROFILE, mode="bogus", length=3.0)
    with pytest.raises(InvalidArgument, match=r"^control_rate"):
        plan("baxter", "frontal", PROFILE, control_rate=1e4, length=3.0)


@pytest.mark.parametrize("robot", robots.list_robots())
def test_a_three_metre_path_is_unreachable(robot):
    with pytest.raises(UnreachablePath) as raised:
        plan(robot, "frontal", PROFILE, length=3.0)
    error = raised.value
    assert error.robot == robot
    assert 0.0 <= error.s <= 3.0
    assert error.position_error > 1e-3 or error.orientation_error > 1.0
    # How far along (metres and fraction), the point, the remaining error, and why.
    assert re.match(rf"^{robot} cannot reach the path at arc length s = \d+\.\d{{3}} m "
                    r"\(\d+% of the path\), point \[-?\d\.\d{3}, -?\d\.\d{3}, -?\d\.\d{3}\] m: "
                    r"remaining error \d+\.\d mm, \d+\.\d\d deg; "
                    r"(joint limit|position|orientation): ", str(error)), str(error)
    assert 0.0 <= error.fraction <= 1.0 and len(error.point) == 3


@pytest.mark.parametrize("weight", [-0.1, 1.5, math.nan, True])
def test_bad_jerk_weight(baxter_frontal, weight):
    case = baxter_frontal
    with pytest.raises(InvalidArgument, match=r"^jerk_weight must be a number between 0 and 1"):
        retime(case.joints, case.desired(PROFILE), jerk_weight=weight)


def test_desired_motion_of_another_length(baxter_frontal):
    case = baxter_frontal
    with pytest.raises(InvalidArgument, match=r"covers 0\.500000 m but the joint path is "
                                              r"0\.600000 m long"):
        retime(case.joints, rescale(PROFILE, 0.5))


def test_every_planning_error_is_a_value_error():
    """The service maps PlanningError to 4xx; it stays a ValueError for plain callers."""
    assert issubclass(InvalidArgument, PlanningError)
    assert issubclass(PlanningError, ValueError)
