"""Plans validated in MuJoCo: a slow careful plan is followed; repetitions are seeded."""

from types import SimpleNamespace

import numpy as np
import pytest

from gesto import planning, robots


def careful(duration: float, dt: float = 1 / 22) -> SimpleNamespace:
    """A slow, asymmetric bell: the peak at 40% of the movement, a long deceleration."""
    t = np.arange(0.0, duration + 1e-9, dt) / duration
    phase = np.where(t < 0.4, t / 0.4, 1 + (t - 0.4) / 0.6)
    return SimpleNamespace(dt=dt, speed=np.sin(0.5 * np.pi * phase) ** 2, style="careful")


@pytest.mark.parametrize("name", robots.list_robots())
@pytest.mark.parametrize("plane", ["frontal", "sagittal", "oblique"])
def test_a_slow_careful_plan_is_followed(name, plane):
    result = planning.plan(name, plane, careful(3.0), validate=True, repetitions=2, seed=5)
    median = result.validation.median
    # Baxter's series-elastic joints, behind servo gains Rethink tuned for a rigid simulated
    # arm, lag and wobble a little about the line (robots/specs/baxter.yaml, README's
    # sensitivity figure); iCub's servos hold it closer. An elastic joint's torque adds the
    # link's gravity compensation to the motor's torque, each limited on its own in the
    # model, so their sum may pass the effort limit by a few percent.
    elastic = name == "baxter"
    assert median["pearson"] >= (0.95 if elastic else 0.98)
    assert 0.9 <= median["peak_ratio"] <= 1.1
    assert median["path_deviation"] < (0.04 if elastic else 0.02)
    passed = {(item.quantity, item.joint) for item in median["limits_exceeded"]}
    assert {quantity for quantity, _ in passed} <= ({"effort"} if elastic else set())
    assert median["torque_fraction"] < (1.1 if elastic else 1.0)
    # Each limit passed is in the warnings, by joint.
    for _, joint in passed:
        assert any(note.startswith(f"in simulation, {joint} torque") for note in
                   result.warnings), (joint, result.warnings)
    assert len(result.validation.metrics) == 2
    assert result.timings["simulation"] > 0


def test_validation_is_seeded():
    profile = careful(2.5)
    a = planning.plan("icub", "frontal", profile, validate=True, repetitions=3, seed=1)
    b = planning.plan("icub", "frontal", profile, validate=True, repetitions=3, seed=1)
    c = planning.plan("icub", "frontal", profile, validate=True, repetitions=3, seed=2)
    assert a.validation.median == b.validation.median
    assert a.validation.median != c.validation.median
    speeds = a.validation.executed_speeds()
    assert speeds.shape == (3, a.validation.time.size)
    assert np.std(speeds, axis=0).max() > 0  # repetitions differ, as a real robot's do


def test_legibility_needs_a_style_and_repetitions_a_range():
    profile = careful(2.5)
    with pytest.raises(planning.InvalidArgument, match="repetitions"):
        planning.plan("baxter", "frontal", profile, validate=True, repetitions=0)
    unlabelled = SimpleNamespace(dt=profile.dt, speed=profile.speed)
    with pytest.raises(planning.InvalidArgument, match="legibility needs style"):
        planning.plan("baxter", "frontal", unlabelled, validate=True,
                      classifier=lambda speed, dt: 0.5)
    result = planning.plan("baxter", "frontal", profile, validate=True,
                           classifier=lambda speed, dt: 0.8)
    assert result.validation.median["legibility"] == pytest.approx(0.8)


def test_a_time_optimal_baxter_plan_passes_velocity_limits_and_says_so():
    """Time-optimal holds the planned velocity at the limit; the simulated servo overshoots
    it a little, which a real controller would clip: the validation says so, in the metrics
    and in the warnings, with the execution's own worst value."""
    result = planning.plan("baxter", "sagittal", careful(2.0), mode="time_optimal",
                           validate=True)
    passed = [x for x in result.validation.median["limits_exceeded"] if x.quantity == "velocity"]
    assert passed, result.validation.median["limits_exceeded"]
    arm = robots.get_robot("baxter")
    executed = np.abs(result.validation.executions[0].joint_velocities).max(axis=0)
    for item in passed:
        j = list(arm.joint_names).index(item.joint)
        assert abs(item.limit) == arm.limits.velocity[j]
        assert abs(item.value) == executed[j] > arm.limits.velocity[j]
        assert 1.0 < item.ratio < 1.2
        note = next(n for n in result.warnings if f"{item.joint} velocity reaches" in n)
        assert f"{item.ratio:.2f} of its limit" in note and "clips or stops" in note
