"""The flow model's peak calibration (``generative.amplitude``): the fit, the map, and the
shipped sampler with and without it."""

from __future__ import annotations

import copy

import numpy as np
import pytest

from gesto.generative import InvalidCheckpoint, InvalidDataset, Sampler
from gesto.generative.amplitude import AmplitudeCalibration, PeakModel, fit_calibration
from gesto.generative.checkpoint import SHIPPED_CHECKPOINTS, load_checkpoint, save_checkpoint
from gesto.generative.dataset import Dataset, load_dataset
from gesto.generative.flow_train import recalibrate

TRUE = PeakModel(intercept=-0.3, slope=-0.45, log_scale=-1.35, log_scale_slope=-0.7)
OTHER = PeakModel(intercept=-0.2, slope=-0.6, log_scale=-1.2, log_scale_slope=0.1)


def _draw(model: PeakModel, n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    durations = np.exp(rng.normal(0.1, 0.25, n))
    u = np.log(durations)
    return durations, np.exp(model.mean(u) + model.std(u) * rng.standard_normal(n))


def test_the_fit_recovers_a_heteroscedastic_log_linear_law():
    fitted = PeakModel.fit(*_draw(TRUE, 40_000, seed=1))
    np.testing.assert_allclose(
        [fitted.intercept, fitted.slope, fitted.log_scale, fitted.log_scale_slope],
        [TRUE.intercept, TRUE.slope, TRUE.log_scale, TRUE.log_scale_slope],
        atol=0.03,
    )


def test_the_fit_refuses_too_few_or_non_finite_movements():
    durations, peaks = _draw(TRUE, 9, seed=2)
    with pytest.raises(ValueError, match="at least 10"):
        PeakModel.fit(durations, peaks)
    durations, peaks = _draw(TRUE, 50, seed=2)
    peaks[3] = 0.0
    with pytest.raises(ValueError, match="finite"):
        PeakModel.fit(durations, peaks)


def test_the_map_carries_draws_of_one_law_onto_the_other():
    calibration = AmplitudeCalibration(real=(TRUE, TRUE), sampled=(OTHER, OTHER))
    durations, peaks = _draw(OTHER, 40_000, seed=3)
    moved = peaks * calibration.factors(peaks, durations, 0.0)
    refit = PeakModel.fit(durations, moved)
    np.testing.assert_allclose(
        [refit.intercept, refit.slope, refit.log_scale, refit.log_scale_slope],
        [TRUE.intercept, TRUE.slope, TRUE.log_scale, TRUE.log_scale_slope],
        atol=0.03,
    )
    # The rank of a draw among draws of its duration is kept.
    z_before = (np.log(peaks) - OTHER.mean(np.log(durations))) / OTHER.std(np.log(durations))
    z_after = (np.log(moved) - TRUE.mean(np.log(durations))) / TRUE.std(np.log(durations))
    np.testing.assert_allclose(z_after, z_before, atol=1e-9)


def test_equal_laws_change_nothing_and_carefulness_blends_the_styles():
    same = AmplitudeCalibration(real=(TRUE, OTHER), sampled=(TRUE, OTHER))
    durations, peaks = _draw(TRUE, 500, seed=4)
    for c in (0.0, 0.3, 1.0):
        np.testing.assert_allclose(same.factors(peaks, durations, c), 1.0, rtol=1e-12)
    half = PeakModel.blend(TRUE, OTHER, 0.5)
    assert half.slope == pytest.approx((TRUE.slope + OTHER.slope) / 2)
    assert PeakModel.blend(TRUE, OTHER, 1.0) == OTHER
    stored = AmplitudeCalibration(real=(TRUE, OTHER), sampled=(OTHER, TRUE))
    assert AmplitudeCalibration.from_dict(stored.to_dict()) == stored


@pytest.fixture(scope="module")
def shipped():
    return load_checkpoint(SHIPPED_CHECKPOINTS["flow"])


@pytest.fixture(scope="module")
def dataset():
    return load_dataset()


# The sampled peak laws are fitted to float32 draws of the network: they are not
# bit-reproducible across machines. With another CPU's arithmetic (torch's default kernels,
# numpy's baseline SIMD, OpenBLAS's Sandybridge kernels) a refit moves them by at most 1.1e-7,
# on this machine by 4.6e-8 from those the shipped checkpoint stores (fitted on another);
# the same fit on another draw of the noise (another seed) moves them by 0.1
# (``bench/fixture_tolerances.py``). 1e-5 is 90 times the first and 1e4 times under the last.
REFIT_TOLERANCE = 1e-5


def _refit_matches(stored: dict, refit: dict) -> None:
    for part in ("real", "sampled"):
        for style, (before, again) in enumerate(zip(stored[part], refit[part], strict=True)):
            for key, value in before.items():
                assert abs(again[key] - value) <= REFIT_TOLERANCE, (
                    f"{part}[{style}].{key}: {again[key]!r}, stored {value!r}")


def test_a_refit_reproduces_the_calibration_stored_in_the_shipped_checkpoint(shipped, dataset):
    _refit_matches(shipped["amplitude"], recalibrate(shipped, dataset)["amplitude"])


def test_a_refit_on_other_draws_is_told_from_the_stored_calibration(shipped, dataset,
                                                                     monkeypatch):
    from gesto.generative import amplitude

    monkeypatch.setattr(amplitude.fit_calibration, "__defaults__",
                        (amplitude.CALIBRATION_DRAWS, amplitude.CALIBRATION_SEED - 1))
    with pytest.raises(AssertionError, match=r"sampled\[\d\]"):
        _refit_matches(shipped["amplitude"], recalibrate(shipped, dataset)["amplitude"])


def test_recalibrating_on_another_dataset_is_refused(shipped, dataset):
    other = Dataset(dataset.path, "0" * 64, dataset.movements, dataset.dt)
    with pytest.raises(InvalidDataset, match="not the dataset"):
        recalibrate(shipped, other)


def test_the_calibration_only_scales_each_draw(shipped):
    off = copy.deepcopy(shipped)
    off["model_config"]["amplitude_calibration"] = False
    calibrated, plain = Sampler(shipped), Sampler(off)
    a, la = calibrated.sample_arrays(0.0, 300, seed=5)
    b, lb = plain.sample_arrays(0.0, 300, seed=5)
    np.testing.assert_array_equal(la, lb)
    factors = a.max(1) / b.max(1)
    np.testing.assert_allclose(a, b * factors[:, None], rtol=1e-12, atol=1e-15)
    assert factors.min() > 0.7 and factors.max() < 1.4 and np.std(factors) > 0.005


def test_calibrated_draws_follow_the_training_movements_law_of_the_peak(shipped):
    """What the calibration is for (module docstring): fresh not-careful draws of the
    shipped field fall with the duration too steeply (slope -0.51 against the training
    movements' -0.41) and their spread hardly narrows with it (log-std slope -0.07 against
    -0.73); calibrated, the slope is the data's and most of the narrowing is there."""
    real = PeakModel(**shipped["amplitude"]["real"][0])
    off = copy.deepcopy(shipped)
    off["model_config"]["amplitude_calibration"] = False
    fitted = {}
    for name, checkpoint in (("on", shipped), ("off", off)):
        sampler = Sampler(checkpoint)
        speed, lengths = sampler.sample_arrays(0.0, 3000, seed=6)  # not the fit's draws
        fitted[name] = PeakModel.fit((lengths - 1) * sampler.dt, speed.max(1))
    on, before = fitted["on"], fitted["off"]
    assert abs(on.slope - real.slope) < 0.03 < abs(before.slope - real.slope)
    narrowing = abs(on.log_scale_slope - real.log_scale_slope)
    assert narrowing < 0.5 * abs(before.log_scale_slope - real.log_scale_slope)


def test_checkpoints_without_the_calibration_sample_as_before(tmp_path, shipped):
    old = {k: v for k, v in shipped.items() if k != "amplitude"}
    old["model_config"] = {
        k: v for k, v in shipped["model_config"].items() if k != "amplitude_calibration"
    }
    off = copy.deepcopy(shipped)
    off["model_config"]["amplitude_calibration"] = False
    save_checkpoint(old, tmp_path / "old.pt")
    a = Sampler.load(tmp_path / "old.pt").sample_arrays(1.0, 20, seed=7)[0]
    np.testing.assert_array_equal(a, Sampler(off).sample_arrays(1.0, 20, seed=7)[0])


def test_a_broken_calibration_is_an_invalid_checkpoint(tmp_path, shipped):
    broken = copy.deepcopy(shipped)
    broken["amplitude"] = {"real": [{"intercept": 0.0}], "sampled": []}
    save_checkpoint(broken, tmp_path / "broken.pt")
    with pytest.raises(InvalidCheckpoint, match=r"broken\.pt.*unusable amplitude calibration"):
        Sampler.load(tmp_path / "broken.pt")


def test_fit_calibration_fits_each_style_from_its_own_draws():
    def sample_arrays(c, n, seed):
        durations, peaks = _draw(TRUE if c == 0 else OTHER, n, seed)
        lengths = np.rint(durations / 0.01).astype(int) + 1
        speed = np.zeros((n, lengths.max()))
        speed[np.arange(n), lengths // 2] = peaks
        return speed, lengths

    speed, lengths = sample_arrays(1.0, 4000, seed=8)  # real movements of OTHER's law
    speeds = [row[:length] for row, length in zip(speed, lengths, strict=True)]
    calibration = fit_calibration(sample_arrays, speeds, ["not_careful", "careful"] * 2000,
                                  dt=0.01, draws=20_000, seed=9)
    assert calibration.sampled[0].slope == pytest.approx(TRUE.slope, abs=0.05)
    assert calibration.sampled[1].slope == pytest.approx(OTHER.slope, abs=0.05)
    for real in calibration.real:
        assert real.slope == pytest.approx(OTHER.slope, abs=0.1)
        assert real.intercept == pytest.approx(OTHER.intercept, abs=0.03)


def test_the_peak_law_figure_is_a_png_another_library_reads(tmp_path):
    from matplotlib.image import imread

    from gesto.generative import figures

    real = {style: _draw(TRUE, 200, seed=10) for style in ("not_careful", "careful")}
    draws = {"model": {style: _draw(OTHER, 300, seed=11) for style in real}}
    path = figures.peak_law(real, draws, tmp_path / "peak.png")
    image = imread(path)
    assert image.shape[0] > 200 and image.shape[1] > 600
    assert image[..., :3].std() > 0.05  # drawn, not blank
