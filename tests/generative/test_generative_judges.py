"""Kinematic features on analytic profiles; the GRU, trees and logistic judges."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from gesto.generative import judges as J
from gesto.generative.baselines import minimum_jerk

DT = 1 / 22
TINY = J.JudgeConfig(
    gru=J.GRUConfig(
        hidden=8, max_epochs=25, patience=5, batch_size=32, learning_rate=2e-2, speed_scale=0.1
    ),
    trees=J.TreesConfig(max_iter=40, min_samples_leaf=5),
)


def bells(rng: np.random.Generator, n: int, noise: float = 0.0) -> list[np.ndarray]:
    """Minimum-jerk bells of 0.8 to 1.6 s and 0.4 to 1.0 m/s, with white noise [m/s]."""
    out = []
    for _ in range(n):
        bell = minimum_jerk(rng.uniform(0.8, 1.6), rng.uniform(0.4, 1.0), DT)
        out.append(np.abs(bell + rng.normal(0.0, noise, bell.size)) if noise else bell)
    return out


def test_features_of_a_minimum_jerk_bell():
    peak, duration = 0.7, 1.0
    fine = minimum_jerk(duration, peak, 1 / 1000)
    # Continuous LDJ of a minimum-jerk movement: -ln(720 / 1.875^2) (Hogan & Sternad 2009).
    assert J.log_dimensionless_jerk(fine, 1 / 1000) == pytest.approx(
        -np.log(720 / 1.875**2), abs=0.01
    )
    assert J.spectral_arc_length(fine, 1 / 1000) == pytest.approx(-1.40, abs=0.02)

    bell = minimum_jerk(duration, peak, DT)
    features = dict(zip(J.KINEMATIC_FEATURES, J.kinematic_features(bell, DT), strict=True))
    assert len(features) == 12
    assert features["peak_speed"] == pytest.approx(peak)
    assert features["duration"] == pytest.approx(duration, abs=DT)
    assert features["time_to_peak_fraction"] == pytest.approx(0.5, abs=0.05)
    assert features["log_dimensionless_jerk"] == pytest.approx(-5.32, abs=0.35)
    assert features["spectral_arc_length"] == pytest.approx(-1.40, abs=0.03)
    assert features["speed_peaks"] == 1
    assert features["roughness"] < 2e-3
    assert features["start_over_peak"] == features["end_over_peak"] == 0.0
    # The distance of the bell is peak * duration / 1.875.
    assert features["path_length"] == pytest.approx(peak * duration / 1.875, rel=0.01)
    assert features["mean_speed"] == pytest.approx(peak / 1.875, rel=0.05)


def test_two_bells_are_two_peaks_and_less_smooth():
    one = minimum_jerk(1.0, 0.7, DT)
    two = np.concatenate([minimum_jerk(0.6, 0.7, DT), minimum_jerk(0.6, 0.5, DT)[1:]])
    assert J.speed_peaks(one) == 1 and J.speed_peaks(two) == 2
    assert J.spectral_arc_length(two, DT) < J.spectral_arc_length(one, DT) - 0.2
    assert J.log_dimensionless_jerk(two, DT) < J.log_dimensionless_jerk(one, DT) - 1.0
    # Ripple under the prominence threshold is not a peak.
    ripple = one + 0.01 * np.sin(np.arange(one.size) * 2.5)
    assert J.speed_peaks(ripple) == 1


def test_roughness_grows_with_noise():
    rng = np.random.default_rng(0)
    bell = minimum_jerk(1.2, 0.7, DT)
    values = [J.roughness(np.abs(bell + rng.normal(0, s, bell.size))) for s in (0.0, 0.01, 0.03)]
    assert values[0] < values[1] < values[2]
    assert values[2] == pytest.approx(0.03 / 0.7 * 0.7, rel=0.5)  # about noise / peak


def test_judges_separate_bells_from_noisy_bells():
    rng = np.random.default_rng(1)
    real_fit, real_score = bells(rng, 60), bells(rng, 40)
    noisy_fit, noisy_score = bells(rng, 60, 0.04), bells(rng, 40, 0.04)
    scores = J.discriminative_scores(real_fit, noisy_fit, real_score, noisy_score, DT, (0,), TINY)
    assert scores["trees"]["mean"] >= 0.4
    assert scores["gru"]["mean"] >= 0.3
    assert scores["worst"] == max(scores["trees"]["mean"], scores["gru"]["mean"])


def test_judges_cannot_tell_two_draws_of_one_distribution():
    rng = np.random.default_rng(2)
    a_fit, a_score = bells(rng, 60, 0.02), bells(rng, 80, 0.02)
    b_fit, b_score = bells(rng, 60, 0.02), bells(rng, 80, 0.02)
    scores = J.discriminative_scores(a_fit, b_fit, a_score, b_score, DT, (0, 1), TINY)
    assert scores["gru"]["mean"] < 0.15
    assert scores["trees"]["mean"] < 0.15
    assert len(scores["trees"]["scores"]) == 2


def test_gru_is_reproducible_bit_for_bit_and_leaves_torch_as_it_was():
    rng = np.random.default_rng(3)
    series = bells(rng, 40) + bells(rng, 40, 0.04)
    labels = np.r_[np.zeros(40, int), np.ones(40, int)]
    torch.set_num_threads(2)
    rng_state = torch.random.get_rng_state()
    runs = [J.GRUClassifier(DT, TINY.gru, seed=5).fit(series, labels) for _ in range(2)]
    assert torch.get_num_threads() == 2 and not torch.are_deterministic_algorithms_enabled()
    assert torch.equal(torch.random.get_rng_state(), rng_state)  # global RNG untouched
    first, second = (run.predict_proba(series) for run in runs)
    assert first.dtype == np.float64 and np.array_equal(first, second)
    assert runs[0].history == runs[1].history
    other = J.GRUClassifier(DT, TINY.gru, seed=6).fit(series, labels).predict_proba(series)
    assert not np.array_equal(first, other)


def test_feature_judges_are_reproducible():
    rng = np.random.default_rng(4)
    series = bells(rng, 50) + bells(rng, 50, 0.03)
    labels = np.r_[np.zeros(50, int), np.ones(50, int)]
    for name in ("trees", "logistic"):
        a, b = (J.make_judge(name, DT, 7, TINY).fit(series, labels) for _ in range(2))
        features = J.feature_matrix(series, DT)
        assert np.array_equal(
            a.estimator.predict_proba(features), b.estimator.predict_proba(features)
        )
    args = (series[:50], series[50:], series[:50], series[50:], DT, (0,), TINY, ("trees",))
    assert J.discriminative_scores(*args) == J.discriminative_scores(*args)


def test_style_scores_fidelity_and_tstr():
    rng = np.random.default_rng(5)

    def styled(n: int) -> tuple[list[np.ndarray], np.ndarray]:
        # careful (1): slower and longer, like the recordings.
        slow = [minimum_jerk(rng.uniform(1.4, 2.0), rng.uniform(0.3, 0.5), DT) for _ in range(n)]
        fast = [minimum_jerk(rng.uniform(0.7, 1.1), rng.uniform(0.7, 1.0), DT) for _ in range(n)]
        return fast + slow, np.r_[np.zeros(n, int), np.ones(n, int)]

    real_fit, real_score, fake_fit, fake_score = styled(40), styled(20), styled(40), styled(20)
    seeds = (0, 1)
    judges = J.fit_style_judges(*real_fit, DT, seeds, TINY, ("trees", "logistic"))
    assert [len(v) for v in judges.values()] == [2, 1]  # the logistic regression is unseeded
    good = J.style_scores(judges, *real_score, *fake_fit, *fake_score, DT, seeds, TINY)
    for name in ("trees", "logistic"):
        assert good[name]["fidelity"]["mean"] >= 0.95 and good[name]["reference"]["mean"] >= 0.95
        assert abs(good[name]["tstr_gap"]["mean"]) <= 0.05
    assert len(good["trees"]["tstr"]["scores"]) == 2
    # Synthetic movements labelled with the wrong style: fidelity and TSTR collapse.
    wrong_fit, wrong_score = (fake_fit[0], 1 - fake_fit[1]), (fake_score[0], 1 - fake_score[1])
    swapped = J.style_scores(judges, *real_score, *wrong_fit, *wrong_score, DT, seeds, TINY)
    assert swapped["logistic"]["fidelity"]["mean"] <= 0.05
    assert swapped["logistic"]["tstr_gap"]["mean"] >= 0.9


def test_balanced_and_summarize():
    a = [np.ones(3) * i for i in range(10)]
    b = [np.ones(3) * i for i in range(4)]
    left, right = J.balanced(a, b, seed=0)
    assert len(left) == len(right) == 4 and right == b
    assert J.balanced(a, b, seed=0)[0][0] is left[0]
    assert J.summarize([0.1, 0.3]) == {
        "scores": [0.1, 0.3],
        "mean": 0.2,
        "std": pytest.approx(0.1414, abs=1e-4),
    }
    assert J.summarize([0.2])["std"] == 0.0
