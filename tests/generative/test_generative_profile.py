"""SpeedProfile validation and the kinematic feature helpers."""

from __future__ import annotations

import numpy as np
import pytest

from gesto.generative import InvalidCarefulness, InvalidProfile, SpeedProfile, UnknownStyle
from gesto.generative.features import resample, rest_to_rest, shape_on_unit_time, summary


def test_speed_profile_is_frozen_read_only_and_a_copy():
    source = np.array([0.0, 0.5, 1.0, 0.5, 0.0])
    profile = SpeedProfile(dt=0.1, speed=source, style="careful")
    source[2] = 7.0
    assert profile.speed[2] == 1.0
    with pytest.raises(ValueError):
        profile.speed[0] = 1.0
    with pytest.raises(AttributeError):
        profile.dt = 0.2  # type: ignore[misc]
    assert profile.duration == pytest.approx(0.4)  # dt * (N - 1)
    assert profile.path_length == pytest.approx(0.2)
    assert profile.peak_speed == 1.0
    np.testing.assert_allclose(profile.time, [0, 0.1, 0.2, 0.3, 0.4])


@pytest.mark.parametrize(
    ("kwargs", "error", "text"),
    [
        ({"speed": [0.0, -0.1, 0.0]}, InvalidProfile, "speed[1] = -0.1 m/s is negative"),
        ({"speed": [0.0, np.nan, 0.0]}, InvalidProfile, "speed[1] is nan, not a finite number"),
        ({"speed": [0.1]}, InvalidProfile, "1 sample(s)"),
        ({"speed": [[0.1, 0.2]]}, InvalidProfile, "shape (1, 2)"),
        ({"dt": 0.0}, InvalidProfile, "dt 0.0 s"),
        ({"style": "sloppy"}, UnknownStyle, "style 'sloppy'"),
        ({"carefulness": 1.5}, InvalidCarefulness, "carefulness 1.5"),
        ({"carefulness": True}, InvalidCarefulness, "carefulness True"),
    ],
)
def test_speed_profile_rejects_bad_fields_naming_them(kwargs, error, text):
    fields = {"dt": 0.1, "speed": [0.0, 0.3, 0.0], "style": "careful", **kwargs}
    with pytest.raises(error) as caught:
        SpeedProfile(**fields)
    assert text in str(caught.value)


def test_resample_to_a_coarser_rate_follows_a_smooth_signal():
    fine_dt, coarse_dt = 1 / 500, 1 / 22
    t = np.arange(0, 1.5 + 1e-9, fine_dt)
    speed = np.sin(np.pi * t / 1.5) ** 2
    coarse = resample(speed, fine_dt, coarse_dt)
    assert coarse.size == int(np.floor(1.5 / coarse_dt)) + 1
    grid = np.arange(coarse.size) * coarse_dt
    np.testing.assert_allclose(coarse, np.sin(np.pi * grid / 1.5) ** 2, atol=0.01)


def test_resample_averages_away_fast_ripple_when_coarsening():
    fine_dt = 1 / 440
    t = np.arange(0, 2.0, fine_dt)
    ripple = 0.2 * np.sin(2 * np.pi * 110 * t + 0.3)  # 110 Hz, far above the 11 Hz Nyquist
    coarse = resample(1.0 + ripple, fine_dt, 1 / 22)
    assert np.max(np.abs(coarse[1:-1] - 1.0)) < 0.02


def test_rest_to_rest_keeps_one_sample_either_side():
    speed = np.array([0.0, 0.0, 0.001, 0.2, 1.0, 0.3, 0.01, 0.0, 0.0])
    assert rest_to_rest(speed) == slice(2, 7)


def test_summary_and_shape():
    speed = np.array([0.0, 1.0, 2.0, 1.0, 0.5, 0.0])
    assert summary(speed, 0.1) == pytest.approx(
        {"peak_speed": 2.0, "duration": 0.5, "time_to_peak_fraction": 0.4}
    )
    shape = shape_on_unit_time(3 * speed, 11)
    assert shape.max() == pytest.approx(1.0) and shape[0] == 0.0 and shape.size == 11
