"""Peak-speed calibration of the flow model: the peak given the duration, per style.

The flow field draws a whole series, amplitude included. Diagnosed against its training
and validation movements (three training seeds alike), its not-careful samples tie the peak
speed too tightly to the duration (correlation -0.33 to -0.36 against the data's -0.28: short
movements a little too fast, long ones too slow) and spread the long ones' peaks 15 %
wider than people do (0.155 against 0.135 m/s in the slowest third), which put the
not-careful peak-speed spread 6 to 11 % over the data's on five seeds.

The fix is a conditional quantile map of the amplitude. Per style, the log peak speed is
modelled as a Gaussian whose mean and log standard deviation are linear in the log
duration u = log(duration / 1 s) (``PeakModel``, maximum likelihood with scipy), once on
the real training movements and once on the sampler's own draws. Each drawn series is
then scaled by one factor so that its standardized residual z under the draws' model
lands at the same z under the real one: log peak' = mean_real(u) + std_real(u) z. The
series' shape, its duration and its rank among draws of its duration are kept; only the
law of the peak given the duration moves to the data's. For a carefulness c between the
styles both models' parameters are blended linearly (as the length model blends its
quantiles), so a sweep over c stays monotone.

Why a post-hoc map rather than a change of the field: the field's own levers (noise scale,
ODE steps, training length, weight averaging; docs/generative.md) moved the peak spread
only together with the texture the judges read. The map is fitted on the training split
only (``fit_calibration``) and stored in the checkpoint (``"amplitude"``); the sampler
applies it when ``FlowConfig.amplitude_calibration`` is on. A training set with fewer than
``MIN_MOVEMENTS`` movements of a style gets no calibration.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, fields

import numpy as np
from scipy.optimize import minimize

from gesto.generative.profile import STYLES

CALIBRATION_DRAWS = 4000
"""Draws per style the sampler's peak model is fitted on."""
CALIBRATION_SEED = 2_147_483_647
"""Seed of those draws (none of the evaluation's draw seeds)."""
MIN_MOVEMENTS = 30
"""Fewest training movements of each style the calibration is fitted on: with fewer, a
four-parameter law of the peak is more noise than correction, and training stores none
(the sampler then draws uncalibrated)."""


@dataclass(frozen=True)
class PeakModel:
    """log peak = intercept + slope u + exp(log_scale + log_scale_slope u) z, z ~ N(0, 1),
    u = log(duration / 1 s)."""

    intercept: float
    slope: float
    log_scale: float
    log_scale_slope: float

    @classmethod
    def fit(cls, durations: np.ndarray, peaks: np.ndarray) -> PeakModel:
        """Maximum-likelihood fit (BFGS from the least-squares line and its residual std)."""
        durations, peaks = np.asarray(durations, float), np.asarray(peaks, float)
        usable = np.isfinite(durations) & np.isfinite(peaks) & (durations > 0) & (peaks > 0)
        if len(durations) < 10 or not usable.all():
            raise ValueError(f"a peak model needs at least 10 movements with finite, positive "
                             f"durations and peaks, got {len(durations)} "
                             f"({int((~usable).sum())} unusable)")
        u, y = np.log(durations), np.log(peaks)
        design = np.column_stack([np.ones_like(u), u])
        line = np.linalg.lstsq(design, y, rcond=None)[0]
        start = np.array([line[0], line[1], np.log(np.std(y - design @ line)), 0.0])

        def negative_log_likelihood(p: np.ndarray) -> tuple[float, np.ndarray]:
            log_std = p[2] + p[3] * u
            z = (y - p[0] - p[1] * u) * np.exp(-log_std)
            dz = -np.exp(-log_std)  # d z / d mean
            gradient = np.array([
                np.sum(z * dz), np.sum(z * dz * u), np.sum(1.0 - z * z), np.sum((1.0 - z * z) * u)
            ])
            return float(np.sum(0.5 * z * z + log_std)), gradient

        result = minimize(negative_log_likelihood, start, jac=True, method="BFGS")
        return cls(*(float(v) for v in result.x))

    @staticmethod
    def blend(a: PeakModel, b: PeakModel, weight: float) -> PeakModel:
        """Parameters (1 - weight) a + weight b."""
        # Field by field in floats (the same IEEE arithmetic as on arrays): ``astuple``
        # deep-copies, and every sampled profile blends twice.
        keep = 1.0 - weight
        return PeakModel(*(keep * getattr(a, f.name) + weight * getattr(b, f.name)
                           for f in fields(PeakModel)))

    def mean(self, u: np.ndarray) -> np.ndarray:
        return self.intercept + self.slope * u

    def std(self, u: np.ndarray) -> np.ndarray:
        return np.exp(self.log_scale + self.log_scale_slope * u)


@dataclass(frozen=True)
class AmplitudeCalibration:
    """The real and the sampled peak models of each style (in ``STYLES`` order)."""

    real: tuple[PeakModel, PeakModel]
    sampled: tuple[PeakModel, PeakModel]

    def factors(self, peaks: np.ndarray, durations: np.ndarray, carefulness: float) -> np.ndarray:
        """(n,) factors that move draws of ``peaks`` [m/s] and ``durations`` [s] at
        ``carefulness`` from the sampled law of the peak to the real one."""
        real = PeakModel.blend(*self.real, carefulness)
        sampled = PeakModel.blend(*self.sampled, carefulness)
        u, y = np.log(durations), np.log(peaks)
        z = (y - sampled.mean(u)) / sampled.std(u)
        return np.exp(real.mean(u) + real.std(u) * z - y)

    def apply(self, speed: np.ndarray, lengths: np.ndarray, dt: float,
              carefulness: float) -> np.ndarray:
        """Padded draws (n, T) [m/s] of ``lengths`` samples, each scaled by its factor."""
        factors = self.factors(speed.max(1), (np.asarray(lengths) - 1) * dt, carefulness)
        return speed * factors[:, None]

    def to_dict(self) -> dict:
        return {
            "real": [asdict(m) for m in self.real],
            "sampled": [asdict(m) for m in self.sampled],
        }

    @classmethod
    def from_dict(cls, stored: dict) -> AmplitudeCalibration:
        real = tuple(PeakModel(**m) for m in stored["real"])
        sampled = tuple(PeakModel(**m) for m in stored["sampled"])
        if len(real) != len(STYLES) or len(sampled) != len(STYLES):
            raise ValueError(f"an amplitude calibration has one model per style {STYLES}")
        return cls(real, sampled)  # type: ignore[arg-type]


def durations_and_peaks(series: Sequence[np.ndarray], dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Duration [s] and peak speed [m/s] of each speed series sampled every ``dt`` [s]."""
    return (np.array([(len(s) - 1) * dt for s in series], dtype=float),
            np.array([np.max(s) for s in series], dtype=float))


SampleArrays = Callable[[float, int, int], tuple[np.ndarray, np.ndarray]]
"""(carefulness, n, seed) -> padded speed (n, T) [m/s] and lengths (n,)."""


def fit_calibration(
    sample_arrays: SampleArrays,
    speeds: Sequence[np.ndarray],
    styles: Sequence[str],
    dt: float,
    draws: int = CALIBRATION_DRAWS,
    seed: int = CALIBRATION_SEED,
) -> AmplitudeCalibration:
    """Fit both peak models of each style: the real one on the training movements
    ``speeds`` (m/s, with their ``styles``), the sampled one on ``draws`` draws of
    ``sample_arrays`` (the sampler without calibration) at c = 0 and 1."""
    real, sampled = [], []
    for c, style in enumerate(STYLES):
        own = [s for s, st in zip(speeds, styles, strict=True) if st == style]
        real.append(PeakModel.fit(*durations_and_peaks(own, dt)))
        speed, lengths = sample_arrays(float(c), draws, seed)
        sampled.append(PeakModel.fit((lengths - 1) * dt, speed.max(1)))
    return AmplitudeCalibration(tuple(real), tuple(sampled))  # type: ignore[arg-type]
