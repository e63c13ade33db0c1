"""Sampling from the shipped checkpoint."""

from __future__ import annotations

import itertools
import threading

import numpy as np
import pytest

from gesto.generative import (
    InvalidCarefulness,
    InvalidSampleCount,
    InvalidSeed,
    Sampler,
    SpeedProfile,
    UnknownStyle,
)


@pytest.fixture(scope="module")
def sampler():
    return Sampler.load()


@pytest.fixture(scope="module")
def batches(sampler):
    return {style: sampler.sample(style, 300, seed=0) for style in ("careful", "not_careful")}


def test_profiles_are_non_negative_rest_to_rest_speed_profiles(sampler, batches):
    for style, profiles in batches.items():
        assert len(profiles) == 300
        for p in profiles:
            assert isinstance(p, SpeedProfile) and p.style == style
            assert p.dt == pytest.approx(1 / 22) and p.dt == sampler.dt
            assert np.all(p.speed >= 0) and np.all(np.isfinite(p.speed))
            assert p.speed[0] < 0.25 * p.peak_speed and p.speed[-1] < 0.25 * p.peak_speed
            assert 0.3 < p.duration < 4.0 and 0.1 < p.peak_speed < 2.0
        lengths = {p.speed.size for p in profiles}
        assert len(lengths) > 5  # variable-length movements, trimmed at the learned end


def test_careful_profiles_are_slower_and_longer(batches):
    def median(style, attribute):
        return np.median([getattr(p, attribute) for p in batches[style]])

    assert median("careful", "peak_speed") < 0.9 * median("not_careful", "peak_speed")
    assert median("careful", "duration") > 1.15 * median("not_careful", "duration")


def test_plain_style_records_its_carefulness(batches):
    assert {p.carefulness for p in batches["careful"]} == {1.0}
    assert {p.carefulness for p in batches["not_careful"]} == {0.0}


def test_same_seed_same_profiles_whatever_happens_in_between(sampler):
    first = sampler.sample("careful", 5, seed=42)
    sampler.sample("not_careful", 7, seed=1)
    np.random.seed(0)  # the global RNGs play no part
    import torch

    torch.manual_seed(123)
    again = sampler.sample("careful", 5, seed=42)
    other = sampler.sample("careful", 5, seed=43)
    for a, b in zip(first, again, strict=True):
        np.testing.assert_array_equal(a.speed, b.speed)
    assert any(
        a.speed.size != b.speed.size or not np.array_equal(a.speed, b.speed)
        for a, b in zip(first, other, strict=True)
    )


def test_peak_speed_falls_monotonically_with_carefulness(sampler):
    grid = [0.0, 0.25, 0.5, 0.75, 1.0]
    peaks = [
        np.median([p.peak_speed for p in sampler.sample(None, 300, 7, carefulness=c)]) for c in grid
    ]
    assert all(a > b for a, b in itertools.pairwise(peaks)), peaks


def test_carefulness_overrides_style_and_sets_the_nearer_style(sampler):
    profiles = sampler.sample("not_careful", 3, seed=0, carefulness=0.8)
    assert {p.style for p in profiles} == {"careful"} and {p.carefulness for p in profiles} == {0.8}
    assert {p.style for p in sampler.sample("careful", 2, 0, carefulness=0.2)} == {"not_careful"}
    ones = sampler.sample(None, 4, seed=5, carefulness=1.0)
    plain = sampler.sample("careful", 4, seed=5)
    for a, b in zip(ones, plain, strict=True):
        np.testing.assert_array_equal(a.speed, b.speed)


def test_concurrent_sampling_matches_serial_sampling(sampler):
    expected = {seed: sampler.sample("careful", 20, seed) for seed in range(6)}
    results: dict[int, list] = {}

    def work(seed):
        results[seed] = sampler.sample("careful", 20, seed)

    threads = [threading.Thread(target=work, args=(seed,)) for seed in range(6)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    for seed, profiles in expected.items():
        for a, b in zip(profiles, results[seed], strict=True):
            np.testing.assert_array_equal(a.speed, b.speed)


@pytest.mark.parametrize(
    ("args", "error", "text"),
    [
        (("hasty", 1, 0), UnknownStyle, "style 'hasty'"),
        ((None, 1, 0), UnknownStyle, "style None"),
        (("careful", 0, 0), InvalidSampleCount, "n 0 is outside"),
        (("careful", 2.5, 0), InvalidSampleCount, "n 2.5"),
        (("careful", True, 0), InvalidSampleCount, "n True"),
        (("careful", 10**6, 0), InvalidSampleCount, "n 1000000"),
        (("careful", 1, -1), InvalidSeed, "seed -1"),
        (("careful", 1, "0"), InvalidSeed, "seed '0'"),
    ],
)
def test_bad_arguments_raise_typed_errors_naming_the_value(sampler, args, error, text):
    with pytest.raises(error) as caught:
        sampler.sample(*args)
    assert text in str(caught.value)


@pytest.mark.parametrize("value", [-0.1, 1.5, float("nan"), "high"])
def test_bad_carefulness(sampler, value):
    with pytest.raises(InvalidCarefulness, match="carefulness"):
        sampler.sample("careful", 1, 0, carefulness=value)


def test_draws_not_at_rest_or_read_as_the_other_style_are_drawn_again(sampler):
    # The first pass is kept where it starts and ends at rest and the style filter accepts
    # it; the rest are redrawn from the same generator, so every returned profile is at
    # rest at both ends and read as its style; then every draw is scaled by the peak
    # calibration (tests/generative/test_generative_amplitude.py), which neither check reads.
    import torch

    from gesto.generative.sample import REST_LIMIT, at_rest

    style_filter = sampler._style_filter
    assert style_filter is not None and style_filter.threshold == 0.7
    for carefulness in (0.0, 1.0):
        first, first_lengths = sampler._draw(carefulness, 3000, torch.Generator().manual_seed(5))
        speed, lengths = sampler.sample_arrays(carefulness, 3000, seed=5)
        rest = at_rest(first, first_lengths)
        style = style_filter.accepts(first, first_lengths, carefulness)
        kept = rest & style
        assert 0 < int((~rest).sum()) < 0.05 * len(kept)
        assert 0.03 * len(kept) < int((~style).sum()) < 0.2 * len(kept)
        calibrated = sampler._amplitude.apply(first, first_lengths, sampler.dt, carefulness)
        assert np.array_equal(speed[kept], calibrated[kept])
        assert np.array_equal(lengths[kept], first_lengths[kept])
        assert not np.array_equal(speed[~kept], calibrated[~kept])
        assert at_rest(speed, lengths).all()
        assert style_filter.accepts(speed, lengths, carefulness).all()
        careful = style_filter.classifier.predict_proba_batch(speed, lengths, sampler.dt)
        agree = careful if carefulness == 1.0 else 1.0 - careful
        assert agree.min() >= 0.7
        ends = speed[np.arange(len(speed)), lengths - 1] / speed.max(1)
        assert ends.max() < REST_LIMIT


def test_the_style_filter_fades_out_towards_the_middle_carefulness(sampler):
    # The threshold is 0.7 |2c - 1|: nothing is filtered at c = 0.5, so a carefulness
    # between the styles draws from the model itself; at c = 0.75 half the threshold.
    import torch

    from gesto.generative.sample import at_rest, redraw_until_accepted

    middle = sampler.sample_arrays(0.5, 500, seed=8)
    unfiltered = redraw_until_accepted(sampler._draw, 0.5, 500, torch.Generator().manual_seed(8))
    calibrated = sampler._amplitude.apply(*unfiltered, sampler.dt, 0.5)
    np.testing.assert_array_equal(middle[0], calibrated)
    speed, lengths = sampler.sample_arrays(0.75, 500, seed=8)
    careful = sampler._style_filter.classifier.predict_proba_batch(speed, lengths, sampler.dt)
    assert careful.min() >= 0.35 and at_rest(speed, lengths).all()
