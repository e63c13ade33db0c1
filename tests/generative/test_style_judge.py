"""The second style judge: held-out accuracy, invariances, rate independence, errors.

Measured on the shipped dataset (scikit-learn 1.9.1, numpy 2.4.6): test accuracy 0.985
(the shipped classifier 0.970), agreement with the classifier 0.975; resampled to 100 or
500 Hz, the median change of P(careful) is 2e-4 and the decision holds for 99.5 % of the
test movements. The thresholds below sit a little under those numbers.
"""

from __future__ import annotations

import time

import numpy as np
import pytest
from scipy.signal import savgol_filter

from gesto.generative import InvalidProfile, UnknownStyle
from gesto.generative.classifier import FEATURES as CLASSIFIER_FEATURES
from gesto.generative.errors import InvalidDataset
from gesto.generative.style_judge import (
    FEATURES,
    StyleJudge,
    derivative,
    evaluate_judge,
    feature_matrix,
    human_split,
)

DT = 1 / 22


@pytest.fixture(scope="module")
def judge():
    return StyleJudge.shipped()


@pytest.fixture(scope="module")
def test_part():
    """Speeds (22 Hz) and styles of the test split, which the judge never saw."""
    speeds, styles, dt = human_split("test")
    assert dt == pytest.approx(DT) and len(speeds) > 150
    return speeds, styles


@pytest.fixture(scope="module")
def test_probabilities(judge, test_part):
    return np.array([judge.predict_proba(s, DT) for s in test_part[0]])


def upsample(speed, dt, rate):
    """Linear interpolation of a movement onto a faster grid (its last instant may fall
    between two fine samples and be lost, as when a robot logs the movement)."""
    t = np.arange(speed.size) * dt
    fine = np.arange(0.0, t[-1] + 1e-9, 1.0 / rate)
    return np.interp(fine, t, speed)


def test_held_out_accuracy_on_human_movements(test_part, test_probabilities):
    truth = np.array([style == "careful" for style in test_part[1]])
    assert np.mean((test_probabilities >= 0.5) == truth) >= 0.95  # measured 0.985
    assert np.all((test_probabilities >= 0.0) & (test_probabilities <= 1.0))


def test_shipped_is_fitted_once_on_the_train_split(judge):
    assert StyleJudge.shipped() is judge
    assert judge.dt == pytest.approx(DT) and judge.train_accuracy >= 0.95


def test_model_family_and_features_differ_from_the_classifier(judge):
    from sklearn.ensemble import HistGradientBoostingClassifier

    assert isinstance(judge.estimator, HistGradientBoostingClassifier)
    assert not set(FEATURES) & set(CLASSIFIER_FEATURES)
    assert judge.estimator.n_features_in_ == len(FEATURES)


def test_copied_trees_match_scikit_learn(judge, test_part):
    x = feature_matrix(test_part[0][:50], DT, DT)
    ours = np.array([judge.predict_proba(s, DT) for s in test_part[0][:50]])
    np.testing.assert_allclose(ours, judge.estimator.predict_proba(x)[:, 1], atol=1e-12)


def test_invariant_to_amplitude(judge, test_part, test_probabilities):
    for speed, p in zip(test_part[0][:60], test_probabilities[:60], strict=True):
        for k in (0.3, 3.0):
            assert judge.predict_proba(k * speed, DT) == pytest.approx(p, abs=1e-9)


def test_rest_before_and_after_changes_nothing(judge, test_part, test_probabilities):
    """Zero rest around the movement is the rest the judge assumes: same answer. Noisy
    rest below 2 % of the peak (under the 5 % segmentation threshold) barely matters."""
    rng = np.random.default_rng(0)
    changes = []
    for speed, p in zip(test_part[0], test_probabilities, strict=True):
        padded = np.concatenate([np.zeros(15), speed, np.zeros(30)])
        assert judge.predict_proba(padded, DT) == pytest.approx(p, abs=1e-9)
        rest = rng.uniform(0.0, 0.02 * speed.max(), 45)
        noisy = np.concatenate([rest[:15], speed, rest[15:]])
        changes.append(judge.predict_proba(noisy, DT) - p)
    changes = np.abs(changes)
    assert np.mean(changes) < 0.01
    assert np.mean(changes < 0.05) >= 0.98


@pytest.mark.parametrize("rate", [100.0, 500.0])
def test_same_answer_at_robot_rates(judge, test_part, test_probabilities, rate):
    """The human movements resampled to 100 and 500 Hz: the judge averages them back to
    22 Hz. The probability barely moves for nearly all of them; the few near the decision
    boundary move more (trees are step functions), so the bounds are on the distribution."""
    speeds, styles = test_part
    fine = np.array([judge.predict_proba(upsample(s, DT, rate), 1.0 / rate) for s in speeds])
    change = np.abs(fine - test_probabilities)
    assert change[0] < 0.01  # one movement, as a caller would see it
    assert np.median(change) < 0.005  # measured 2e-4
    assert np.quantile(change, 0.9) < 0.05  # measured 0.013
    assert np.mean((fine >= 0.5) == (test_probabilities >= 0.5)) >= 0.97  # measured 0.995
    truth = np.array([style == "careful" for style in styles])
    assert np.mean((fine >= 0.5) == truth) >= 0.95


def test_fit_is_deterministic(test_part):
    speeds, styles, dt = human_split("train")
    first = StyleJudge.fit(speeds, styles, dt, seed=3)
    second = StyleJudge.fit(speeds, styles, dt, seed=3)
    probe = test_part[0][:40]
    assert [first.predict_proba(s, DT) for s in probe] == [
        second.predict_proba(s, DT) for s in probe
    ]


def test_scoring_is_fast(judge, test_part):
    speed = upsample(test_part[0][0], DT, 500.0)
    judge.predict_proba(speed, 1 / 500)
    timings = []
    for _ in range(50):
        start = time.perf_counter()
        judge.predict_proba(speed, 1 / 500)
        timings.append(time.perf_counter() - start)
    assert np.median(timings) < 5e-3  # measured about 1 ms


@pytest.mark.parametrize(
    ("speed", "dt", "text"),
    [
        (np.array([0.0, 0.2, np.nan, 0.1, 0.0]), DT, "not a finite number"),
        (np.array([0.0, 0.2, np.inf, 0.1, 0.0]), DT, "not a finite number"),
        (np.array([0.0, 0.2, -0.1, 0.1, 0.0]), DT, "negative"),
        (np.zeros(30), DT, "zero everywhere"),
        (np.array([0.1, 0.2]), DT, "under 5 samples"),
        (np.array([0.0, 1.0, 0.5, 0.0]), 0.001, "under 5 samples"),
        (np.array([0.3]), DT, "at least 2"),
        (np.ones((5, 2)), DT, "shape"),
        (np.array([0.0, 0.5, 1.0, 0.5, 0.0]), 0.0, "dt"),
    ],
)
def test_unusable_input_raises_invalid_profile(judge, speed, dt, text):
    with pytest.raises(InvalidProfile, match=text):
        judge.predict_proba(speed, dt)


def test_fit_rejects_bad_labels():
    t = np.linspace(0.0, 1.0, 30)
    bells = [t ** (2.0 + 0.1 * i) * (1 - t) ** 2 for i in range(4)]
    with pytest.raises(InvalidDataset, match="both styles"):
        StyleJudge.fit(bells, ["careful"] * 4, 0.05)
    with pytest.raises(InvalidDataset, match="style"):
        StyleJudge.fit(bells, ["careful"] * 3, 0.05)
    with pytest.raises(UnknownStyle):
        StyleJudge.fit(bells, ["careful", "hasty", "careful", "not_careful"], 0.05)


def test_derivative_is_savitzky_golay():
    rng = np.random.default_rng(0)
    s = rng.random(25)
    for order in (1, 2):
        expected = savgol_filter(s, 7, 3, deriv=order, delta=0.05, mode="interp")
        np.testing.assert_allclose(derivative(s, 0.05, order), expected, atol=1e-9)


def test_evaluate_judge_reports_both_judges():
    result = evaluate_judge()
    assert result["classifier_split_matches"]
    assert result["test_movements"] == result["validation_movements"] == 201
    assert result["judge_validation_accuracy"] >= 0.95  # measured 0.985
    assert result["judge_test_accuracy"] >= 0.95  # measured 0.985
    assert result["classifier_test_accuracy"] >= 0.9  # measured 0.970
    assert result["test_agreement"] >= 0.9  # measured 0.975
