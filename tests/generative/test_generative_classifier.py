"""The carefulness classifier: held-out accuracy, rate and amplitude invariance."""

from __future__ import annotations

import numpy as np
import pytest

from gesto.generative import CarefulnessClassifier, InvalidProfile
from gesto.generative.checkpoint import SHIPPED_CHECKPOINTS, load_checkpoint
from gesto.generative.classifier import FEATURES, batch_features, features, fit_classifier
from gesto.generative.dataset import load_dataset


@pytest.fixture(scope="module")
def classifier():
    return CarefulnessClassifier.load()


@pytest.fixture(scope="module")
def held_out():
    """Movements the shipped checkpoint (GAN and classifier) never saw."""
    return load_dataset().subset(load_checkpoint()["dataset"]["test_ids"])


def upsample(speed, dt, rate):
    t = np.arange(speed.size) * dt
    fine = np.arange(0.0, t[-1] + 1e-9, 1.0 / rate)
    return np.interp(fine, t, speed)


def test_held_out_accuracy_on_human_movements(classifier, held_out):
    assert len(held_out) > 150
    hits = [classifier.predict(m.speed, 1 / 22) == m.style for m in held_out]
    assert np.mean(hits) >= 0.9


@pytest.mark.parametrize(("rate", "path_length"), [(100.0, 0.60), (500.0, 0.30)])
def test_accuracy_holds_on_robot_like_signals(classifier, held_out, rate, path_length):
    """The movements as a robot would execute them: rescaled to its path length with the
    same duration, sampled at its control rate, with a little tracking noise."""
    rng = np.random.default_rng(0)
    hits = []
    for m in held_out:
        speed = m.resampled(1 / 22)
        speed = speed * path_length / np.trapezoid(speed, dx=1 / 22)
        fine = upsample(speed, 1 / 22, rate)
        fine = np.abs(fine + rng.normal(0.0, 0.005, fine.size))
        hits.append(classifier.predict(fine, 1 / rate) == m.style)
    assert np.mean(hits) >= 0.9


def test_invariant_to_amplitude(classifier, held_out):
    for m in held_out.movements[:40]:
        p = classifier.predict_proba(m.speed, 1 / 22)
        assert 0.0 <= p <= 1.0
        for k in (0.25, 0.6 / 0.3, 7.0):
            assert classifier.predict_proba(k * m.speed, 1 / 22) == pytest.approx(p, abs=1e-9)


def test_rest_around_the_movement_barely_changes_the_answer(classifier, held_out):
    """A robot's executed speed comes with rest before and after; timing is measured
    between interpolated threshold crossings, so padding moves P(careful) little."""
    changes, kept = [], []
    for m in held_out:
        p = classifier.predict_proba(m.speed, 1 / 22)
        q = classifier.predict_proba(np.concatenate([np.zeros(15), m.speed, np.zeros(30)]), 1 / 22)
        changes.append(abs(p - q))
        kept.append((p >= 0.5) == (q >= 0.5))
    assert np.mean(changes) < 0.05 and np.mean(kept) >= 0.97


def test_probabilities_are_confident_and_ordered_by_style(classifier, held_out):
    careful = [classifier.predict_proba(m.speed, 1 / 22) for m in held_out if m.style == "careful"]
    hasty = [
        classifier.predict_proba(m.speed, 1 / 22) for m in held_out if m.style == "not_careful"
    ]
    assert np.median(careful) > 0.8 and np.median(hasty) < 0.2


def test_fit_learns_a_separable_toy_problem():
    """Early peak and long deceleration (careful) against a symmetric bell."""
    t = np.linspace(0.0, 1.0, 30)
    skewed = [t ** (1.0 + 0.05 * i) * (1 - t) ** 3 for i in range(10)]
    bells = [t ** (2.0 + 0.05 * i) * (1 - t) ** 2 for i in range(10)]
    params = fit_classifier(skewed + bells, ["careful"] * 10 + ["not_careful"] * 10, dt=0.05)
    assert params["features"] == list(FEATURES) and params["train_accuracy"] == 1.0
    model = CarefulnessClassifier(params)
    assert model.predict(t * (1 - t) ** 3.2, 0.05) == "careful"
    assert model.predict(t**2.1 * (1 - t) ** 2, 0.05) == "not_careful"


@pytest.mark.parametrize("family", ["flow", "cgan"])
def test_a_refit_reproduces_the_classifier_stored_in_each_shipped_checkpoint(family):
    """The shipped classifiers were fitted by an earlier hand-written Newton solver of the
    same penalized objective; scikit-learn's fit on the same training movements must land
    on the same optimum, so the checkpoints keep their meaning."""
    checkpoint = load_checkpoint(SHIPPED_CHECKPOINTS[family])
    dataset = load_dataset()
    train = dataset.subset(list(checkpoint["dataset"]["train_ids"]))
    refit = fit_classifier([m.resampled(dataset.dt) for m in train], [m.style for m in train],
                           dataset.dt)
    stored = checkpoint["classifier"]
    for key in ("mean", "scale", "weights"):
        np.testing.assert_allclose(refit[key], stored[key], rtol=0, atol=1e-8)
    assert refit["bias"] == pytest.approx(stored["bias"], abs=1e-8)
    assert refit["train_accuracy"] == stored["train_accuracy"]


@pytest.mark.parametrize(
    ("speed", "dt", "text"),
    [
        (np.zeros(20), 0.01, "zero everywhere"),
        (np.array([0.0, np.nan, 0.1]), 0.01, "not a finite number"),
        (np.array([0.0, 0.5, 0.0]), -0.01, "dt"),
        (np.array([0.0, 1.0, 0.0]), 0.001, "under 3 samples"),
    ],
)
def test_unusable_input_raises_invalid_profile(classifier, speed, dt, text):
    with pytest.raises(InvalidProfile, match=text):
        classifier.predict_proba(speed, dt)


def test_batch_features_equal_the_row_by_row_features(classifier, held_out):
    """The style filter's vectorized features and probabilities, against ``features`` on
    each movement: recorded ones (first samples above the rest threshold, late peaks and
    all) and synthetic edge shapes (a peak on the first or last sample, a plateau)."""
    dt = 1 / 22
    speeds = [m.speed for m in held_out]
    t = np.linspace(0.0, 1.0, 15)
    speeds += [1.0 - t + 0.01, t + 0.01, np.minimum(1.0, 4 * np.sin(np.pi * t)) + 0.001,
               np.array([0.0, 0.2, 1.0, 0.3, 0.0])]
    lengths = np.array([len(s) for s in speeds])
    padded = np.zeros((len(speeds), lengths.max() + 3))
    for row, speed in zip(padded, speeds, strict=True):
        row[: len(speed)] = speed
    expected = np.array([features(s, dt, dt) for s in speeds])
    np.testing.assert_allclose(batch_features(padded, lengths, dt), expected, rtol=0, atol=1e-12)
    by_row = np.array([classifier.predict_proba(s, dt) for s in speeds])
    np.testing.assert_allclose(classifier.predict_proba_batch(padded, lengths, dt), by_row,
                               rtol=0, atol=1e-12)
    # At another rate the batch falls back to the resampling path, row by row.
    coarse = classifier.predict_proba_batch(padded, lengths, dt / 2)
    np.testing.assert_allclose(
        coarse, [classifier.predict_proba(s, dt / 2) for s in speeds], rtol=0, atol=1e-12)
