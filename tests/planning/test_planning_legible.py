"""The ``legible`` mode: the smallest slow-down whose predicted execution reads as its style.

Judges here are stand-ins with a known answer (P(careful) from the movement's duration), so
the search's choice can be recomputed independently: retime the slowed profile at every
factor of the ladder and take the first whose executions last long enough. The shipped
judges are exercised on a real case at the end.
"""

from types import SimpleNamespace

import numpy as np
import pytest

from gesto import planning
from gesto.planning import legible
from gesto.planning.errors import InvalidArgument
from gesto.planning.legibility import desired_speed, legibility, read
from gesto.planning.profile import rescale
from gesto.planning.retiming import retime
from gesto.planning.retiming.modes import FEASIBLE
from gesto.planning.retiming.usage import dense_usage, interior_points
from gesto.planning.tracking import executed_speed
from gesto.robots.simulation import Perturbation, simulate_batch
from tests.planning.planning_cases import case_for


def fast(duration: float = 0.9, dt: float = 0.01) -> SimpleNamespace:
    """A quick symmetric bell, fast enough that the limits cut it on Baxter's oblique line."""
    t = np.arange(0.0, duration + 1e-9, dt) / duration
    return SimpleNamespace(dt=dt, speed=np.sin(np.pi * t) ** 2, style="not_careful")


def moving_time(speed: np.ndarray, dt: float) -> float:
    """Seconds the speed stays above 5% of its peak."""
    return float(np.count_nonzero(speed > 0.05 * speed.max()) * dt)


def duration_judge(threshold: float):
    """P(careful) = 1 when the movement lasts more than ``threshold`` seconds, else 0."""
    return lambda speed, dt: float(moving_time(np.asarray(speed), dt) > threshold)


def test_slowed_motion_keeps_the_path_and_the_shape():
    desired = rescale(fast(), 0.6)
    slow = desired.slowed(1.5)
    assert slow.duration == pytest.approx(1.5 * desired.duration)
    np.testing.assert_array_equal(slow.arc_length, desired.arc_length)
    np.testing.assert_allclose(slow.speed, desired.speed / 1.5)
    assert np.argmax(slow.speed) == np.argmax(desired.speed)  # same peak in normalized time
    assert slow.ramps == pytest.approx((1.5 * desired.ramps[0], 1.5 * desired.ramps[1]))


def test_the_search_takes_the_smallest_slow_down_that_reads_as_the_style():
    case = case_for("baxter", "oblique")
    desired = rescale(fast(), case.path.length)
    threshold = 1.5  # [s]: the closest retiming's execution moves for less (1.44 s)
    judge = duration_judge(threshold)
    search = legible.legible_retime(case.robot, case.joints, desired, "careful", judge)

    # Independent recomputation: each ladder factor's executions on the nominal robot and the
    # scoring seeds' perturbed ones, in order; the first that all move long enough.
    robots_ = [Perturbation.none(case.robot.dof)] + [
        Perturbation.draw(case.robot, seed) for seed in legible.SCORING_SEEDS]
    expected = None
    for k in legible.SLOW_DOWNS:
        retiming = retime(case.joints, desired.slowed(k), mode="closest")
        executions = simulate_batch(case.robot, retiming.trajectory, robots_)
        if all(moving_time(executed_speed(e), float(e.time[1] - e.time[0])) > threshold
               for e in executions):
            expected = k
            break
    assert expected is not None and expected > 1.0  # the case needs a slow-down at all
    assert search.reached and search.slow_down == expected
    assert [c.slow_down for c in search.candidates] == \
        [k for k in legible.SLOW_DOWNS if k <= expected]
    # Accepted only after the perturbed robots agree.
    assert len(search.candidates[-1].legibility) == 1 + len(legible.SCORING_SEEDS)
    # Within the limits, as any closest retiming.
    grid = search.retiming.grid
    use = dense_usage(case.joints, grid, search.retiming.parametrization.b,
                      np.asarray(case.robot.limits.velocity),
                      np.asarray(case.robot.limits.acceleration),
                      interior_points(case.joints, grid))
    assert use.worst <= FEASIBLE


def test_an_unreachable_style_keeps_the_best_candidate_and_says_why():
    case = case_for("baxter", "oblique")
    desired = rescale(fast(), case.path.length)
    search = legible.legible_retime(case.robot, case.joints, desired, "careful",
                                    lambda speed, dt: 0.5)
    assert not search.reached
    assert [c.slow_down for c in search.candidates] == list(legible.SLOW_DOWNS)
    assert search.slow_down == 1.0 and search.score == 0.5  # ties: the least slowed
    result = planning.plan("baxter", "oblique", fast(), mode="legible",
                           classifier=lambda speed, dt: 0.5, style="careful")
    note = next(w for w in result.warnings if w.startswith("legible:"))
    assert "no slow-down up to 2" in note and "time-optimal" in note
    assert result.legibility.search.reached is False


def test_closest_with_a_floor_is_the_legible_mode():
    judge = duration_judge(1.5)
    a = planning.plan("baxter", "oblique", fast(), mode="legible", classifier=judge,
                      style="careful", min_legibility=0.9)
    b = planning.plan("baxter", "oblique", fast(), mode="closest", classifier=judge,
                      style="careful", min_legibility=0.9)
    plain = planning.plan("baxter", "oblique", fast(), mode="closest", classifier=judge,
                          style="careful")
    np.testing.assert_array_equal(a.trajectory.positions, b.trajectory.positions)
    assert a.time_scale == b.time_scale > 1.0
    assert plain.time_scale == 1.0 and plain.legibility.search is None
    assert a.duration > plain.duration
    assert a.mode == "legible" and b.mode == "closest"


@pytest.mark.parametrize("value", [0.3, 1.0, float("nan"), True, "0.9"])
def test_a_bad_floor_is_refused(value):
    with pytest.raises(InvalidArgument, match=r"min_legibility must be a number from 0\.5 to "):
        planning.plan("baxter", "frontal", fast(), mode="legible",
                      classifier=lambda s, d: 0.5, min_legibility=value)


def test_a_floor_needs_a_mode_that_uses_it_and_a_classifier():
    with pytest.raises(InvalidArgument, match="min_legibility applies to modes closest and "
                                              "legible, not exact"):
        planning.plan("baxter", "frontal", fast(), mode="exact", min_legibility=0.9,
                      classifier=lambda s, d: 0.5)
    with pytest.raises(InvalidArgument, match="needs a classifier"):
        planning.plan("baxter", "frontal", fast(), mode="legible")
    with pytest.raises(InvalidArgument, match="legibility needs style"):
        planning.plan("baxter", "frontal", SimpleNamespace(dt=0.01, speed=fast().speed),
                      classifier=lambda s, d: 0.5)


def test_readings_of_desired_and_planned_by_both_judges():
    classifier = duration_judge(1.0)

    def judge(speed, dt):
        return 0.25

    result = planning.plan("baxter", "frontal", fast(), classifier=classifier, judge=judge,
                           validate=True, style="not_careful")
    speed, dt = desired_speed(result.desired)
    assert dt == 0.01 and speed[0] == speed[-1] == 0.0
    assert result.legibility.desired == read(speed, dt, "not_careful", classifier, judge)
    assert result.legibility.desired.style_judge == 0.75  # 1 - P(careful)
    planned = result.trajectory
    assert result.legibility.planned.classifier == legibility(
        classifier(planned.hand_speed, 1.0 / planned.control_rate), "not_careful")
    median = result.validation.median
    assert median["legibility_style_judge"] == 0.75
    assert median["legibility"] in (0.0, 1.0)


def test_an_unreadable_movement_reads_as_none():
    reading = read(np.ones(5), 0.01, "careful", lambda s, d: float("nan"), None)
    assert reading.classifier is None and reading.style_judge is None


def test_the_shipped_judges_on_a_style_that_closest_loses():
    """Baxter's oblique line cuts a quick not-careful movement to a plateau, which executes as
    careful; slowed, the human shape survives the limits and the controller. Both judges."""
    from gesto.generative import CarefulnessClassifier
    from gesto.generative.style_judge import StyleJudge

    classifier = CarefulnessClassifier.load().predict_proba
    judge = StyleJudge.shipped().predict_proba
    runs = {mode: planning.plan("baxter", "oblique", fast(), mode=mode, validate=True,
                                repetitions=3, seed=11, classifier=classifier, judge=judge,
                                style="not_careful")
            for mode in ("closest", "legible")}
    lost, kept = (runs[m].validation.median for m in ("closest", "legible"))
    assert lost["legibility"] < 0.5
    assert kept["legibility"] >= 0.8 and kept["legibility_style_judge"] >= 0.8
    assert runs["legible"].time_scale > 1.0
    assert runs["legible"].legibility.search.reached
