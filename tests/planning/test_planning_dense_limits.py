"""Limits between the grid's nodes: the dense check finds the acceleration's true maximum in
every interval, the tightening holds only the nodes around an overshoot, and a motion that
the tightened solves leave over a limit is slowed until it fits instead of failing.

The five target paths below are from ``bench/goals_bench.py``'s random starts (seed 0, 0.5 m
from the hand, the experiment's profiles): until 2026-12-18 each failed with ``RetimingFailed``
("still uses 1.0000x of a joint limit between grid nodes after 4 tightened solves"), and on
the last iCub one the acceleration at a control tick passed its limit by 2.3e-4, between the
points the check looked at. Then the stretch made them fit; now the tightening of the nodes
around each overshoot does, and the stretch is left for motions it does not bring within.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from gesto import robots
from gesto.planning import joint_path, retime
from gesto.planning.cartesian import line_to
from gesto.planning.profile import rescale
from gesto.planning.retiming import build_grid, dense_usage, modes, parametrize
from tests.planning.planning_cases import PLANES, ROBOTS, Case, case_for
from tests.planning.test_planning_edges import check_plan

STRETCHED = {
    "baxter-NC1": ("baxter", "not_careful", 0,
                   [0.5130816519647317, -0.8338279774485938, -1.7831695300650434,
                    1.756744713310248, 0.12409419592519333, -0.2947404595612315,
                    -0.06932741973369128],
                   [-0.07661865973751408, 0.46343234173626546, 0.8828137094613271]),
    "baxter-C2": ("baxter", "careful", 1,
                  [-0.054486639703501094, -1.2338407157376508, 1.4751962014558107,
                   2.187982773041837, -1.144651995292603, 0.37574945364303236,
                   -0.2801905538670528],
                  [-0.8044145285061058, -0.4479889473452013, 0.3901578775122166]),
    "icub-NC1": ("icub", "not_careful", 0,
                 [0.8664103496239165, 0.4119296064848637, 0.0632906698249397,
                  -0.4233590038997961, 1.327272757310606, 0.15925109103712087,
                  1.1954086083024356, -0.42225008979674516, -0.22338263752042697,
                  0.29122574064542345],
                 [0.9445253705712068, -0.1661092748025848, -0.28333643107070366]),
    "icub-NC2": ("icub", "not_careful", 1,
                 [0.3553921735372989, 0.1098307966446665, 0.2955168651638973,
                  -0.3780240115350839, 1.1290423598355188, 0.008122073291983278,
                  1.5553440905600584, -0.7361195613723389, -0.46763448933798557,
                  0.3179852365359888],
                 [-0.15027443135489443, -0.6688860409296887, -0.7280172110124664]),
    "panda-C3": ("panda", "careful", 2,
                 [0.6317674073179438, 0.8146819845649476, 0.49459231964703454,
                  -2.311479386582458, -1.772491302388529, 1.8855134643405935,
                  1.462605281941046],
                 [-0.5073000629150747, -0.7578697416445866, -0.41021957640503803]),
}


def _case(key: str):
    """The target path's ``Case`` and the experiment's profile (seed 0) it was timed with."""
    from gesto.generative import Sampler

    name, style, index, start, direction = STRETCHED[key]
    robot = robots.get_robot(name)
    start = np.asarray(start)
    path = line_to(robot, start, robot.fk(start)[:3, 3] + 0.5 * np.asarray(direction))
    joints = joint_path(robot, path, start=start)
    # ProfileC1..3 are the careful draws of seed 0, ProfileNC1..3 the not-careful of seed 1.
    profile = Sampler.load().sample(style, 3, 0 if style == "careful" else 1)[index]
    return Case(robot, "target", path, joints, float("nan")), profile


@pytest.mark.parametrize("key", list(STRETCHED))
def test_a_motion_the_tightening_leaves_over_a_limit_is_stretched_to_fit(key, monkeypatch):
    """With a single solve allowed, each of these overshoots between nodes; the stretch then
    slows it uniformly until it fits (with the four rounds it is not needed: below)."""
    case, profile = _case(key)
    monkeypatch.setattr(modes, "TIGHTENING_ROUNDS", 1)
    result = check_plan(case, profile, "closest")  # finite differences within the limits
    assert 1.0 < result.stretch < 1.25
    assert result.bindings, "the stretched motion runs at a limit: its spans are reported"
    use = dense_usage(case.joints, result.grid, result.parametrization.b,
                      np.asarray(case.robot.limits.velocity),
                      np.asarray(case.robot.limits.acceleration))
    assert use.worst <= 1.0 + modes.LIMIT_TOLERANCE


@pytest.mark.parametrize("key", list(STRETCHED))
def test_the_tightening_holds_only_the_nodes_around_an_overshoot(key):
    """The nodes of an interval the motion overshoots are held lower, and no others: the
    answer is TOPP-RA's under those per-node limits (an independent toppra set-up), shorter
    than holding every node to the lowest of them (which the tightening did until
    2026-12-18), and within the limits everywhere without a stretch."""
    from tests.planning.test_planning_retime import _toppra

    case, profile = _case(key)
    assert check_plan(case, profile, "closest").stretch == 1.0
    result = retime(case.joints, rescale(profile, case.path.length), "time_optimal")
    k = result.node_factors
    assert result.stretch == 1.0
    assert k.min() < modes.FIRST_FACTOR and np.mean(k < modes.FIRST_FACTOR) <= 0.15
    b = result.parametrization.b * result.jerk_scale**2  # before the slow-down for jerk
    assert np.abs(b - _toppra(case, result.grid, factors=k)).max() <= 1e-9 * b.max()
    uniform = _toppra(case, result.grid, factors=np.full(k.size, k.min()))
    # Faster or as fast at nearly every node: with limits at both ends of every interval
    # (toppra's interpolation scheme) the fastest motion is not the pointwise largest, and
    # a node or two just past a tightened stretch can come out a few percent slower.
    assert np.mean(b >= uniform * (1.0 - 1e-9)) >= 0.95
    assert parametrize(result.grid.s, b).duration < parametrize(result.grid.s, uniform).duration


@pytest.mark.parametrize("key", ["icub-NC2", "icub-NC1", "baxter-NC1"])
def test_dense_use_is_the_maximum_over_every_interval(key):
    """Against a fine sampling of every interval (401 points): the dense acceleration and
    velocity use are the maximum to 1e-6 (never below the sampled one), where the nodes and
    three interior points of every interval (what the check used to look at) fall short of
    the acceleration's."""
    case, profile = _case(key)
    result = retime(case.joints, rescale(profile, case.path.length), "closest")
    grid, b = result.grid, result.parametrization.b
    a_max = np.asarray(case.robot.limits.acceleration)
    use = dense_usage(case.joints, grid, b, np.asarray(case.robot.limits.velocity), a_max)

    fraction = np.linspace(0.0, 1.0, 401)
    s = (grid.s[:-1, None] + grid.step[:, None] * fraction).ravel()
    b_fine = (b[:-1, None] + np.diff(b)[:, None] * fraction).ravel()
    a = np.repeat(np.diff(b) / (2.0 * grid.step), fraction.size)
    qdd = case.joints(s, 1) * a[:, None] + case.joints(s, 2) * b_fine[:, None]
    fine = (np.abs(qdd) / a_max).max(axis=0)
    assert use.acceleration == pytest.approx(fine, rel=1e-6, abs=1e-9)
    assert np.all(use.acceleration >= fine - 1e-12)  # the vertex is the exact maximum
    qd = np.abs(case.joints(s, 1)) * np.sqrt(b_fine)[:, None]
    fine_velocity = (qd / np.asarray(case.robot.limits.velocity)).max(axis=0)
    assert np.all(use.velocity >= fine_velocity - 1e-12)  # the roots are the exact maximum
    assert np.abs(use.velocity - fine_velocity).max() <= 1e-6  # the sampling's own shortfall

    points = [0.0, 0.25, 0.5, 0.75, 1.0]  # where the check used to look
    on = np.isin(np.round(fraction, 12), np.round(points, 12))
    coarse = (np.abs(qdd.reshape(grid.size - 1, fraction.size, -1)[:, on]) / a_max)
    assert coarse.max() < fine.max(), "the five points would have found it anyway"


@settings(max_examples=40, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow])
@given(robot=st.sampled_from(ROBOTS), plane=st.sampled_from(PLANES),
       waves=st.lists(st.tuples(st.floats(0.5, 12.0), st.floats(0.0, 6.3)), min_size=1,
                      max_size=3),
       rough=st.floats(0.0, 1.0))
def test_dense_use_never_falls_below_the_use_anywhere_in_an_interval(robot, plane, waves,
                                                                    rough):
    """For b >= 0 on a real grid, smooth (a few waves, at rest at both ends) or rough (noise
    added), the dense use is at least the use at 201 points of every interval: it is the
    maximum, not a sample of it (the old check, at the nodes and three interior points,
    fails this)."""
    case = case_for(robot, plane)
    grid, _ = build_grid(case.joints, case.desired(case.profile("not_careful")))
    x = (grid.s - grid.s[0]) / (grid.s[-1] - grid.s[0])
    b = np.sin(np.pi * x) ** 2 * (1.0 + sum(0.8 / len(waves) * np.sin(k * np.pi * x + phase)
                                           for k, phase in waves))
    b = 0.3 * np.maximum(b, 0.0) * (1.0 + rough * np.random.default_rng(0).random(grid.size))
    v_max = np.asarray(case.robot.limits.velocity)
    a_max = np.asarray(case.robot.limits.acceleration)
    use = dense_usage(case.joints, grid, b, v_max, a_max)

    fraction = np.linspace(0.0, 1.0, 201)
    s = (grid.s[:-1, None] + grid.step[:, None] * fraction).ravel()
    b_fine = (b[:-1, None] + np.diff(b)[:, None] * fraction).ravel()
    a = np.repeat(np.diff(b) / (2.0 * grid.step), fraction.size)
    dq, ddq = case.joints(s, 1), case.joints(s, 2)
    velocity = (np.abs(dq) * np.sqrt(b_fine)[:, None] / v_max).max(axis=0)
    acceleration = (np.abs(dq * a[:, None] + ddq * b_fine[:, None]) / a_max).max(axis=0)
    assert np.all(use.velocity >= velocity * (1 - 1e-9))
    assert np.all(use.acceleration >= acceleration * (1 - 1e-9))
    # ... and not above it by more than what 201 points can miss.
    assert np.all(use.velocity <= velocity * (1 + 1e-3) + 1e-12)
    assert np.all(use.acceleration <= acceleration * (1 + 1e-3) + 1e-12)


@pytest.mark.parametrize("key", list(STRETCHED))
def test_the_jerk_penalised_qp_tightens_the_same_way(key):
    """``closest`` with a jerk weight solves CasADi's QP instead of TOPP-RA: its rows come
    from the same per-node held grid, so it too ends within every limit, at every instant and
    by its trajectory's own finite differences, with only the nodes around an overshoot held
    lower."""
    from tests.planning.test_planning_retime import assert_within_limits

    case, profile = _case(key)
    result = retime(case.joints, rescale(profile, case.path.length), "closest",
                    jerk_weight=0.1)
    assert result.qp_rounds > 0  # the QP, not TOPP-RA, answered
    # The tightening alone brings it within, except on baxter-C2, whose QP answer needs the
    # stretch too (by 0.2%).
    assert result.stretch == 1.0 or (key == "baxter-C2" and result.stretch < 1.01)
    use = dense_usage(case.joints, result.grid, result.parametrization.b,
                      np.asarray(case.robot.limits.velocity),
                      np.asarray(case.robot.limits.acceleration))
    assert use.worst <= 1.0 + modes.LIMIT_TOLERANCE
    assert np.mean(result.node_factors < modes.FIRST_FACTOR) <= 0.15
    assert_within_limits(result.trajectory, case.robot)
