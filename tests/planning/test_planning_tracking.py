"""Tracking metrics on signals with known answers."""

from types import SimpleNamespace

import numpy as np
import pytest

from gesto.planning.profile import rescale
from gesto.planning.tracking import (
    FILTER_WINDOW,
    delay,
    line_distance,
    median_metrics,
    pearson,
    tangential_speed,
    tracking_metrics,
)

DT = 0.01


def bell(n=200, center=80, width=20.0):
    t = np.arange(n)
    return np.exp(-0.5 * ((t - center) / width) ** 2)


def test_a_shifted_copy_gives_its_shift_and_pearson_one_after_alignment():
    reference = bell()
    for shift in (0, 3, 7, 15):
        late = np.concatenate([np.zeros(shift), reference[: reference.size - shift]])
        assert delay(reference, late, DT) == pytest.approx(shift * DT, abs=1e-9)
        assert pearson(reference[: reference.size - shift], late[shift:]) == pytest.approx(1.0)
    early = reference[5:]
    assert delay(reference[:-5], early, DT) == pytest.approx(-5 * DT, abs=1e-9)


def test_pearson_of_a_scaled_copy_is_one_and_of_a_mirror_is_minus_one():
    a = bell()
    assert pearson(a, 2.5 * a + 1) == pytest.approx(1.0)
    assert pearson(a, -a) == pytest.approx(-1.0)
    assert np.isnan(pearson(a, np.ones_like(a)))


def test_tangential_speed_of_a_constant_velocity_line():
    t = np.arange(100) * DT
    positions = np.outer(t, [0.3, -0.4, 0.0])
    half = round(FILTER_WINDOW / DT) // 2  # the ends are read as rest (mirrored): see below
    np.testing.assert_allclose(tangential_speed(positions, DT)[half:-half], 0.5, atol=1e-9)


def test_sensor_noise_at_rest_is_not_amplified_at_the_ends():
    """A movement from rest to rest, with marker noise: the ends read as rest, not as the
    extrapolated slope of the noise (which the judges would take as the movement's start)."""
    t = np.arange(0.0, 3.0 + 1e-9, DT)
    s = 0.3 * np.clip((t - 0.5) / 2.0, 0.0, 1.0) ** 2 * (3 - 2 * np.clip((t - 0.5) / 2.0, 0, 1))
    rng = np.random.default_rng(0)
    positions = np.outer(s, [1.0, 0.0, 0.0]) + rng.normal(0.0, 1e-4, (t.size, 3))
    speed = tangential_speed(positions, DT)
    assert speed[0] == pytest.approx(0.0, abs=1e-12) and speed[-1] == pytest.approx(0.0, abs=1e-12)
    interior_noise = speed[5:int(0.4 / DT)].max()
    assert speed[:5].max() <= 1.5 * interior_noise


def test_line_distance():
    points = np.array([[0.5, 0.2, 0.0], [2.0, 0.0, 0.0], [-1.0, 0.0, 0.1]])
    d = line_distance(points, np.zeros(3), np.array([1.0, 0, 0]))
    np.testing.assert_allclose(d, [0.2, 1.0, np.hypot(1.0, 0.1)])


def _motion(speed_scale=1.0, shift=0):
    """A planned straight 0.6 m movement and an execution that is a scaled, shifted copy."""
    n = 300
    profile = SimpleNamespace(dt=DT, speed=bell(n, 120, 25.0))
    desired = rescale(profile, 0.6)
    time = np.arange(n) * DT
    s = np.interp(time, desired.time, desired.arc_length)
    direction = np.array([0.0, 1.0, 0.0])
    hands = np.outer(s, direction)
    planned = SimpleNamespace(time=time, hand_positions=hands, joint_names=("a", "b"))
    executed_s = np.concatenate([np.zeros(shift), s[: n - shift]]) * speed_scale
    execution = SimpleNamespace(
        time=time,
        hand_positions=np.outer(executed_s, direction) + np.array([0.0, 0.0, 0.002]),
        joint_positions=np.zeros((n, 2)),
        joint_velocities=np.zeros((n, 2)),
        joint_torques=np.column_stack([np.full(n, 5.0), np.full(n, 1.0)]),
    )
    return desired, planned, execution


LIMITS = SimpleNamespace(position_lower=np.array([-1.0, -1.0]),
                         position_upper=np.array([1.0, 1.0]), velocity=np.array([2.0, 2.0]),
                         effort=np.array([50.0, 2.0]))


def test_tracking_metrics_scaled_copy_gives_the_scale_as_peak_ratio():
    desired, planned, execution = _motion(speed_scale=0.8)
    m = tracking_metrics(desired, planned, execution, limits=LIMITS)
    assert m.peak_ratio == pytest.approx(0.8, rel=1e-6)
    assert m.pearson == pytest.approx(1.0)
    assert m.delay == pytest.approx(0.0, abs=1e-9)
    assert m.path_deviation == pytest.approx(0.002, abs=1e-6)
    assert m.torque_fraction == pytest.approx(0.5)
    assert m.torque_joint == "b"
    assert m.limits_exceeded == ()
    assert m.peak_desired == pytest.approx(m.peak_planned, rel=1e-3)


def test_tracking_metrics_shifted_copy_gives_the_delay():
    desired, planned, execution = _motion(shift=12)
    m = tracking_metrics(desired, planned, execution)
    assert m.delay == pytest.approx(0.12, abs=1e-6)
    assert m.pearson < 0.99
    assert m.pearson_aligned == pytest.approx(1.0, abs=1e-3)
    assert m.peak_ratio == pytest.approx(1.0, rel=1e-6)


def test_legibility_uses_the_classifier_for_the_requested_style():
    desired, planned, execution = _motion()
    calls = []

    def classifier(speed, dt):
        calls.append((speed.size, dt))
        return 0.9

    careful = tracking_metrics(desired, planned, execution, classifier=classifier,
                               style="careful")
    not_careful = tracking_metrics(desired, planned, execution, classifier=classifier,
                                   style="not_careful")
    assert careful.legibility == pytest.approx(0.9)
    assert not_careful.legibility == pytest.approx(0.1)
    assert calls == [(300, DT), (300, DT)]


def test_joint_leaving_its_range_is_reported_and_median_summarizes():
    desired, planned, execution = _motion()
    execution.joint_positions[50, 1] = 1.25
    m = tracking_metrics(desired, planned, execution, limits=LIMITS)
    [passed] = m.limits_exceeded
    assert (passed.joint, passed.quantity, passed.value, passed.limit) == ("b", "position",
                                                                         1.25, 1.0)
    assert passed.excess == pytest.approx(0.25) and passed.ratio is None
    assert passed.time == pytest.approx(50 * DT)
    summary = median_metrics([m, m])
    assert [(x.joint, x.quantity, x.repetitions) for x in summary["limits_exceeded"]] == [
        ("b", "position", 2)]
    assert summary["pearson"] == pytest.approx(m.pearson)


def test_every_limit_passed_is_listed_at_its_worst_with_its_ratio():
    desired, planned, execution = _motion()
    execution.joint_velocities[10:20, 0] = -2.4  # limit 2 rad/s
    execution.joint_velocities[15, 0] = -2.6
    execution.joint_torques[70, 1] = -2.5  # effort limit 2 N m
    execution.joint_positions[5, 0] = -1.0 - 1e-6  # a micro-radian past the lower end
    m = tracking_metrics(desired, planned, execution, limits=LIMITS)
    found = {(x.joint, x.quantity): x for x in m.limits_exceeded}
    assert set(found) == {("a", "position"), ("a", "velocity"), ("b", "effort")}
    velocity = found["a", "velocity"]
    assert (velocity.value, velocity.limit, velocity.time) == (-2.6, -2.0, pytest.approx(0.15))
    assert velocity.ratio == pytest.approx(1.3) and velocity.excess == pytest.approx(0.6)
    assert found["b", "effort"].ratio == pytest.approx(1.25)
    assert found["a", "position"].limit == -1.0
    assert found["a", "position"].excess == pytest.approx(1e-6)
    assert found["b", "effort"].describe() == \
        "b torque reaches 1.25 of its limit (2 N m) at t = 0.70 s"
    assert m.torque_fraction == pytest.approx(1.25) and m.torque_joint == "b"


def test_at_a_limit_is_not_past_it():
    desired, planned, execution = _motion()
    execution.joint_velocities[:, 0] = 2.0
    execution.joint_torques[:, 1] = -2.0
    execution.joint_positions[:, 1] = 1.0
    assert tracking_metrics(desired, planned, execution, limits=LIMITS).limits_exceeded == ()


def test_the_summary_keeps_each_limit_once_at_its_worst_repetition():
    desired, planned, execution = _motion()
    execution.joint_torques[30, 1] = 2.2
    first = tracking_metrics(desired, planned, execution, limits=LIMITS)
    execution.joint_torques[30, 1] = 3.0
    second = tracking_metrics(desired, planned, execution, limits=LIMITS)
    third = tracking_metrics(*_motion(), limits=LIMITS)
    [merged] = median_metrics([first, second, third])["limits_exceeded"]
    assert (merged.value, merged.repetitions) == (3.0, 2)


def test_delay_is_the_first_best_lag_of_a_loop_over_lags():
    """The vectorized delay against the plain loop it replaced, on noisy, flat, spiky and
    short series, and series at rest at one end (ties must break the same way: the first best
    lag; the screen's one-pass scores must not drop the best)."""
    from gesto.planning.metrics import pearson
    from gesto.planning.tracking import delay

    def loop(reference, signal, dt, max_lag=1.0):
        n = reference.size
        limit = min(round(max_lag / dt), n - 3)
        best, best_lag = -np.inf, 0
        for k in range(-limit, limit + 1):
            score = pearson(reference[: n - k], signal[k:]) if k >= 0 else \
                pearson(reference[-k:], signal[: n + k])
            if score > best:
                best, best_lag = score, k
        return best_lag * dt

    rng = np.random.default_rng(5)
    for trial in range(400):
        n = int(rng.integers(5, 350))
        t = np.linspace(0.0, 1.0, n)
        ref = np.sin(np.pi * t) ** rng.uniform(1, 4) + rng.normal(0, rng.choice([0, 1e-3]), n)
        sig = np.roll(ref, int(rng.integers(-20, 20))) + rng.normal(0, rng.choice([0, 0.1]), n)
        if trial % 7 == 0:
            sig[:] = 1.0
        if trial % 11 == 0:
            sig = np.zeros(n)
            sig[n // 2] = 1.0
        if trial % 13 == 0:
            ref[: n // 3] = 1e-7 * rng.normal(size=n // 3)
        if trial % 5 == 0:  # the planned motion at rest past its end, as in a validation
            ref[int(0.8 * n):] = 0.0
        if trial % 17 == 0:
            sig[: n // 4] = 0.0
        assert delay(ref, sig, 0.01) == loop(ref, sig, 0.01), trial
