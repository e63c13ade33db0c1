"""Retiming at the edges: one table of edge profiles run on every robot in every mode, and a
property test over generated profiles (issue 12's reproductions are the table's rows).

Every mode either returns a trajectory that is finite, starts and ends at rest, stays within
the limits to the stated tolerance by its own finite differences, and does not end before the
desired profile (except ``time_optimal``, whose point is to be faster), or raises a typed
error: ``InfeasibleProfile`` in ``exact`` mode, and nothing at all on a feasible input.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from gesto.planning import RetimeStatus, retime
from gesto.planning.errors import InfeasibleProfile
from gesto.planning.profile import MAX_PLANNED_SAMPLES
from gesto.planning.retiming import GRID_MODES as MODES
from gesto.planning.retiming import TRAJECTORY_TOLERANCE, closest, dense_usage
from tests.planning.planning_cases import ROBOTS, Profile, case_for, check_jerk_slowdown


def bell(duration: float, dt: float, peak: float = 1.0) -> np.ndarray:
    n = round(duration / dt) + 1
    tau = np.linspace(0.0, 1.0, n)
    return peak * 30 * tau**2 * (1 - tau) ** 2


def humps(count: int, duration: float = 3.0, dt: float = 0.01) -> np.ndarray:
    return np.abs(np.sin(count * np.pi * np.linspace(0.0, 1.0, round(duration / dt) + 1)))


def sampled(style: str, seed: int) -> Profile:
    from gesto.generative.sample import Sampler

    profile = Sampler.load().sample(style, 1, seed)[0]
    return Profile(dt=profile.dt, speed=np.asarray(profile.speed))


_BELL = bell(0.4, 0.01)
EDGES = {
    # 1. pauses: two bells joined at one zero sample, and with a long rest between them
    "pause-one-sample": lambda: Profile(0.01, np.concatenate([_BELL, _BELL[1:]])),
    "pause-long": lambda: Profile(0.01, np.concatenate([_BELL, np.zeros(30), _BELL])),
    "humps-2": lambda: Profile(0.01, humps(2)),
    "humps-7": lambda: Profile(0.01, humps(7)),
    "humps-20": lambda: Profile(0.01, humps(20)),
    # 2. very fine sampling (resampled onto MAX_PLANNED_SAMPLES) and very coarse
    "fine-2e-4": lambda: Profile(2e-4, bell(1.5, 2e-4)),
    "fine-1e-4": lambda: Profile(1e-4, bell(1.5, 1e-4)),
    "coarse-4-samples": lambda: Profile(0.5, bell(1.5, 0.5)),
    # 3. very slow, and very fast
    "slow-30s": lambda: Profile(0.01, bell(30.0, 0.01)),
    "fast-0.2s": lambda: Profile(0.01, bell(0.2, 0.01)),
    # 4, 5. not at rest at the ends: the shipped model's own samples, and a raised bell
    "sampled-careful-5": lambda: sampled("careful", 5),
    "sampled-not-careful-3": lambda: sampled("not_careful", 3),
    "raised-ends": lambda: Profile(1 / 22, bell(1.5, 1 / 22) + 0.3),
    # 7. constant speed
    "constant": lambda: Profile(0.01, np.full(201, 0.3)),
}


def check_plan(case, profile, mode: str, control_rate: float = 100.0):
    """Retime ``profile`` on ``case`` and assert the module docstring's promises."""
    desired = case.desired(profile)
    try:
        result = retime(case.joints, desired, mode, control_rate=control_rate)
    except InfeasibleProfile as error:
        assert mode == "exact"
        if error.quantity == "jerk" or "between the sent points" in error.quantity:
            assert _jerk_use(case, desired, control_rate) > 1.0, \
                "exact rejected a profile whose command stream is within the limits"
            return None
        use = dense_usage(case.joints, *_grid(case, desired), case.robot.limits.velocity,
                          case.robot.limits.acceleration)
        assert use.worst > 1.0, "exact rejected a feasible profile"
        return None
    trajectory = result.trajectory
    limits = case.robot.limits
    for values in (trajectory.positions, trajectory.velocities, trajectory.accelerations,
                   trajectory.path_velocity, trajectory.hand_positions):
        assert np.all(np.isfinite(values))
    assert trajectory.path_velocity[0] == 0.0 and trajectory.path_velocity[-1] == 0.0
    assert np.all(trajectory.velocities[[0, -1]] == 0.0)
    h = 1.0 / trajectory.control_rate
    q = trajectory.positions
    bound = 1.0 + TRAJECTORY_TOLERANCE
    fd_velocity = np.abs(np.diff(q, axis=0)) / h / limits.velocity
    fd_acceleration = np.abs(np.diff(q, 2, axis=0)) / h**2 / limits.acceleration
    reported_velocity = np.abs(trajectory.velocities) / limits.velocity
    reported_acceleration = np.abs(trajectory.accelerations) / limits.acceleration
    assert fd_velocity.max() <= bound, f"velocity at {fd_velocity.max():.6f} of its limit"
    assert fd_acceleration.max() <= bound, \
        f"acceleration at {fd_acceleration.max():.6f} of its limit"
    assert reported_velocity.max() <= bound and reported_acceleration.max() <= bound
    if limits.jerk is not None:
        # Jerk is bounded on the controller's 1 ms ticks as libfranka reckons it, the third
        # difference of the positions (jerk.py); a third difference over a multiple of 1 ms is
        # a weighted mean of those, so the same bound holds at these control ticks.
        held = np.vstack([q[:1]] * 3 + [q] + [q[-1:]] * 3)
        fd_jerk = np.abs(np.diff(held, 3, axis=0)) / h**3
        assert (fd_jerk / limits.jerk).max() <= 1.0 + 1e-6, "jerk above its limit"
    if mode != "time_optimal":
        assert result.duration >= desired.duration * (1 - 1e-9), \
            f"ends at {result.duration:.6f} s, before the desired {desired.duration:.6f} s"
    if mode == "exact":
        assert result.duration == pytest.approx(desired.duration, rel=1e-9)
    return result


def _jerk_use(case, desired, control_rate: float = 100.0) -> float:
    """The worst use of velocity, acceleration or jerk by the command stream the Panda's
    controller makes of the desired motion sent at ``control_rate`` (jerk.stream_usage)."""
    from gesto.planning.retiming import build_grid
    from gesto.planning.retiming.jerk import stream_usage
    from gesto.planning.retiming.parametrization import parametrize

    grid, wanted = build_grid(case.joints, desired)
    return stream_usage(case.joints, parametrize(grid.s, wanted.b, wanted.dwell),
                        case.robot.limits.jerk, case.robot.spec.controller.rate,
                        control_rate)[1]


def _grid(case, desired):
    from gesto.planning.retiming import build_grid

    grid, wanted = build_grid(case.joints, desired)
    return grid, wanted.b


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("robot", ROBOTS)
@pytest.mark.parametrize("edge", list(EDGES))
def test_edge_profiles(edge, robot, mode):
    case = case_for(robot, "frontal")
    profile = EDGES[edge]()
    result = check_plan(case, profile, mode)
    if result is None:
        return
    desired = case.desired(profile)
    # A feasible profile comes back as it is, in every mode but time_optimal.
    grid, b = _grid(case, desired)
    feasible = dense_usage(case.joints, grid, b, case.robot.limits.velocity,
                           case.robot.limits.acceleration).worst <= 1.0 + 1e-6
    if feasible and mode != "time_optimal":
        if case.robot.limits.jerk is not None and _jerk_use(case, desired) > 1.0 + 1e-6:
            # Within velocity and acceleration but not jerk: slowed uniformly, just enough.
            assert result.status is RetimeStatus.LIMITED and result.jerk_scale > 1.0
            check_jerk_slowdown(case, result)
            return
        assert result.status is RetimeStatus.UNCHANGED
        assert result.duration == pytest.approx(desired.duration, rel=1e-9)


@pytest.mark.parametrize("edge", ["pause-one-sample", "humps-7", "raised-ends", "constant"])
def test_edge_profiles_with_the_jerk_term(edge):
    """The CasADi QP (jerk_weight > 0) on the shapes that stalled HPIPM."""
    for robot in ROBOTS:
        case = case_for(robot, "frontal")
        desired = case.desired(EDGES[edge]())
        result = retime(case.joints, desired, "closest", jerk_weight=0.5)
        assert result.trajectory.path_velocity[[0, -1]].tolist() == [0.0, 0.0]
        assert result.duration >= desired.duration * (1 - 1e-9)


def test_long_profiles_are_resampled_onto_a_bounded_grid():
    case = case_for("baxter", "frontal")
    desired = case.desired(EDGES["fine-1e-4"]())
    assert desired.resampled_from == 15001
    assert desired.time.size == MAX_PLANNED_SAMPLES  # a bell: at rest at both ends, no ramps
    assert desired.duration == pytest.approx(1.5, rel=1e-12)


def test_closest_builds_no_qp_without_the_jerk_term():
    """The default ``closest`` is TOPP-RA under the desired speed: no CasADi function is built
    for any size, so its cost is linear in the samples (bench/retiming_scale.py measures it)."""
    case = case_for("icub", "frontal")
    closest._PATTERNS.clear()
    for n in (101, 801, 3001):
        profile = Profile(1.0 / (n - 1), bell(1.0, 1.0 / (n - 1)))
        result = retime(case.joints, case.desired(profile), "closest")
        assert result.status is RetimeStatus.LIMITED
    assert not closest._PATTERNS


def test_the_qp_without_jerk_agrees_with_toppra_under_the_cap():
    """The QP of ``closest.py`` with J = 0 and TOPP-RA with b <= bd (what ``retime`` uses)
    are two solvers of one problem."""
    from gesto.planning.retiming import (
        AccelerationLimit,
        VelocityLimit,
        build_closest,
        solve_closest,
    )

    case = case_for("baxter", "frontal")
    result = retime(case.joints, case.desired(EDGES["pause-one-sample"]()), "closest")
    k = result.limit_factor
    limits = case.robot.limits
    problem = build_closest(result.grid, result.desired.b,
                            VelocityLimit(k * limits.velocity).bounds(result.grid),
                            AccelerationLimit(k * limits.acceleration).rows(result.grid), 0.0)
    qp = solve_closest(problem, result.envelope.sdot_max**2)
    b = result.parametrization.b
    assert np.abs(qp.b - b).max() <= 1e-4 * b.max()


# Profiles a person could send: bells of several strokes, pauses between them, noise,
# sampled at 10 Hz to 5 kHz, lasting 0.2 s to 60 s.
@st.composite
def profiles(draw):
    duration = draw(st.floats(0.2, 60.0))
    rate = draw(st.sampled_from([10.0, 22.0, 100.0, 1000.0, 5000.0]))
    n = max(3, min(int(duration * rate) + 1, 20_000))
    t = np.linspace(0.0, 1.0, n)
    speed = np.zeros(n)
    for _ in range(draw(st.integers(1, 4))):
        centre = draw(st.floats(0.1, 0.9))
        width = draw(st.floats(0.05, 0.5))
        height = draw(st.floats(0.1, 1.0))
        speed += height * np.exp(-0.5 * ((t - centre) / (0.25 * width)) ** 2)
    if draw(st.booleans()):  # a pause: a stretch at rest
        start = draw(st.floats(0.2, 0.7))
        speed[(t > start) & (t < start + draw(st.floats(0.01, 0.2)))] = 0.0
    noise = draw(st.sampled_from([0.0, 0.01, 0.05]))
    seed = draw(st.integers(0, 2**31 - 1))
    speed = np.maximum(speed + noise * np.random.default_rng(seed).standard_normal(n), 0.0)
    if draw(st.booleans()):  # cut where it crosses 5 % of its peak, as the recordings were
        inside = np.flatnonzero(speed >= 0.05 * speed.max())
        speed = speed[inside[0]: inside[-1] + 1] if inside.size >= 3 else speed
    return Profile(dt=duration / (n - 1), speed=speed)


@settings(max_examples=40, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(drawn=profiles(), robot=st.sampled_from(ROBOTS), mode=st.sampled_from(MODES),
       rate=st.sampled_from([10.0, 100.0, 500.0]))
def test_every_mode_is_sound_on_generated_profiles(drawn, robot, mode, rate):
    """Finite differences bound the true velocity and acceleration at any control rate (they
    are averages of them), so the limits are checked at 10 Hz as well as at 500."""
    if not np.any(drawn.speed > 0) or drawn.dt < 1e-4:
        return
    check_plan(case_for(robot, "frontal"), drawn, mode, control_rate=rate)


def test_gesto_plan_json_is_strict_json_for_a_constant_profile(tmp_path, capsys):
    """Issue 12, item 7: ``--json`` printed ``"pearson": NaN`` for a constant-speed profile."""
    import json

    from gesto.cli.main import main

    file = tmp_path / "constant.json"
    file.write_text(json.dumps({"dt": 0.01, "speed": [0.3] * 201}))
    assert main(["plan", "--profile", str(file), "--mode", "time_optimal", "--json"]) == 0

    def refuse(constant):
        raise AssertionError(f"{constant} in the JSON output")

    data = json.loads(capsys.readouterr().out, parse_constant=refuse)
    assert any("linear ramps of 1000 ms and 1000 ms" in note for note in data["warnings"])


@pytest.mark.parametrize("robot", ROBOTS)
def test_cut_warnings_are_never_zero_wide(robot):
    """Issue 12, item 9: sampled profiles warned "between t = 0.00 s and t = 0.00 s"."""
    import re

    from gesto.planning import plan

    spans = 0
    for style, seed in (("careful", 0), ("not_careful", 1), ("not_careful", 3)):
        result = plan(robot, "frontal", sampled(style, seed))
        for warning in result.warnings:
            match = re.match(r"the limits cut the profile between t = ([\d.]+) s and "
                             r"t = ([\d.]+) s; (.*)", warning)
            if match:
                spans += 1
                assert float(match[1]) < float(match[2]), warning
                assert "no joint limit" not in match[3], warning
    assert spans, "no profile was cut: the test says nothing"


def test_speeds_near_the_float_maximum_are_planned_as_their_shape():
    """Finite speeds up to 1.8e308 m/s (schema-valid) are rescaled by their shape: integrating
    them first would overflow to infinity and lose the movement (found by fuzzing)."""
    from types import SimpleNamespace

    from gesto.planning.profile import rescale

    huge = SimpleNamespace(dt=0.05, speed=np.array([0.0, 1.5e308, 1.7976931348623157e308,
                                                    1.3e308, 0.0]))
    small = SimpleNamespace(dt=0.05, speed=huge.speed / 1e308)
    a, b = rescale(huge, 0.3), rescale(small, 0.3)
    np.testing.assert_allclose(a.speed, b.speed, rtol=1e-12)
    np.testing.assert_allclose(a.arc_length, b.arc_length, rtol=1e-12)
    assert a.arc_length[-1] == 0.3 and np.all(np.isfinite(a.speed))
