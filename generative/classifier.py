"""``CarefulnessClassifier``: P(careful) of a speed profile, at any sample rate.

Meant to judge what a robot actually executed. A robot replays a profile rescaled to
its own path length (0.60 m on Baxter, about 0.30 m on iCub) with the same duration,
so the features are invariant to a uniform scaling of the speed: they describe shape
and timing only (``FEATURES``). The profile is first resampled to the dataset's rate
(averaged over a window when coarsening, so a 500 Hz signal does not alias), and its
timing is taken between the interpolated crossings of 5 % of the peak, the threshold
the dataset was segmented at, so that rest around it does not count.

The model is a logistic regression on standardized features with a small ridge penalty,
fitted by scikit-learn; its parameters are plain lists stored in each checkpoint under
``"classifier"``. Scoring is numpy only (tens of microseconds).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from gesto.generative.errors import InvalidCheckpoint, InvalidProfile
from gesto.generative.features import (
    REST_FRACTION,
    crossing_span,
    peak_time,
    resample,
    rest_to_rest,
)
from gesto.generative.profile import STYLES, check_speed

SHAPE_POINTS = 12
FEATURES: tuple[str, ...] = (
    "log_span",
    "peak_time_fraction",
    "mean_over_peak",
    *(f"shape_{i + 1:02d}" for i in range(SHAPE_POINTS)),
)
"""Log span [log s] between the 5 %-of-peak crossings, peak time as a fraction of that span,
mean over peak speed within it, and the speed over its peak at ``SHAPE_POINTS`` interior
instants of it."""


def features(speed: np.ndarray, dt: float, dataset_dt: float) -> np.ndarray:
    """The ``FEATURES`` of one profile; shape (len(FEATURES),).

    The profile is resampled to ``dataset_dt``; its span runs between the interpolated
    crossings of 5 % of the peak (``crossing_span``), so that rest around the movement and
    the sampling phase barely matter; the shape is the speed over its peak at
    ``SHAPE_POINTS`` evenly spaced interior instants of that span.

    Args:
        speed: [m/s], shape (N,), any amplitude: the features do not depend on it.
        dt: its sample period [s].
        dataset_dt: the rate the classifier was trained at [s].

    Raises:
        InvalidProfile: bad input, a speed that is zero everywhere, or a movement under
            three samples at the dataset's rate.
    """
    speed, dt = check_speed(speed, dt)
    if speed.max() <= 0.0:
        raise InvalidProfile("speed is zero everywhere: no movement to classify")
    on_grid = resample(speed, dt, dataset_dt)
    if on_grid[rest_to_rest(on_grid)].size < 3:
        raise InvalidProfile(
            f"the movement lasts under 3 samples at the dataset's {1 / dataset_dt:.4g} Hz"
        )
    peak = on_grid.max()
    start, end = crossing_span(on_grid, dataset_dt)
    duration = max(end - start, dataset_dt)
    grid_time = np.arange(on_grid.size) * dataset_dt
    instants = start + duration * np.linspace(0.0, 1.0, SHAPE_POINTS + 2)
    shape = np.interp(instants, grid_time, on_grid) / peak
    inside = np.interp(np.linspace(start, end, 64), grid_time, on_grid)
    return np.array(
        [
            np.log(duration),
            (peak_time(on_grid, dataset_dt) - start) / duration,
            inside.mean() / peak,
            *shape[1:-1],
        ]
    )


def batch_features(speed: np.ndarray, lengths: np.ndarray, dt: float) -> np.ndarray:
    """``features`` of many profiles at once, already at the classifier's rate ``dt`` (no
    resampling): padded speed (n, T) [m/s], zero after each of the (n,) ``lengths``, each
    with a positive peak and at least 3 samples -> (n, len(FEATURES)). The same values as
    ``features`` row by row (to rounding), without its Python loop: the sampler's style
    filter scores every draw."""
    speed = np.asarray(speed, dtype=np.float64)
    lengths = np.asarray(lengths, dtype=np.int64)
    n, t = speed.shape
    rows = np.arange(n)
    inside = np.arange(t)[None, :] < lengths[:, None]
    s = np.where(inside, speed, 0.0)
    peak = s.max(1)

    def ratio(numerator, denominator, use):
        return np.divide(numerator, denominator, out=np.zeros(n), where=use)

    # The crossings of REST_FRACTION of the peak, interpolated (``crossing_span``).
    threshold = REST_FRACTION * peak
    above = inside & (s >= threshold[:, None])
    first = above.argmax(1)
    last = t - 1 - above[:, ::-1].argmax(1)
    low, high = s[rows, np.maximum(first - 1, 0)], s[rows, first]
    start = np.where(first > 0, (first - 1 + ratio(threshold - low, high - low, first > 0)) * dt,
                     0.0)
    after = last < lengths - 1
    high, low = s[rows, last], s[rows, np.minimum(last + 1, t - 1)]
    end = np.where(after, (last + ratio(high - threshold, high - low, after)) * dt,
                   (lengths - 1) * dt)
    duration = np.maximum(end - start, dt)
    # The peak refined by a parabola (``peak_time``).
    i = s.argmax(1)
    left, mid, right = s[rows, np.maximum(i - 1, 0)], s[rows, i], s[rows, np.minimum(i + 1, t - 1)]
    curvature = left - 2.0 * mid + right
    refine = (i > 0) & (i < lengths - 1) & (curvature < 0.0)
    peak_at = (i + np.where(refine, 0.5 * ratio(left - right, curvature, refine), 0.0)) * dt

    def at(times: np.ndarray) -> np.ndarray:
        """Row-wise linear interpolation at (n, K) times [s], clamped like ``np.interp``."""
        x = np.clip(times / dt, 0.0, (lengths - 1)[:, None])
        j = np.minimum(np.floor(x).astype(np.int64), (lengths - 2)[:, None])
        a, b = np.take_along_axis(s, j, 1), np.take_along_axis(s, j + 1, 1)
        return a + (x - j) * (b - a)

    shape = at(start[:, None] + duration[:, None] * np.linspace(0.0, 1.0, SHAPE_POINTS + 2))
    span = at(start[:, None] + (end - start)[:, None] * np.linspace(0.0, 1.0, 64))
    return np.column_stack([
        np.log(duration),
        (peak_at - start) / duration,
        span.mean(1) / peak,
        shape[:, 1:-1] / peak[:, None],
    ])


def _sigmoid(x: np.ndarray) -> np.ndarray:
    return 0.5 * (1.0 + np.tanh(0.5 * x))


def fit_logistic(x: np.ndarray, y: np.ndarray, ridge: float = 1e-2):
    """Logistic regression (scikit-learn, Newton-Cholesky) on already standardized x (N, F),
    y (N,) in {0, 1}: the log-loss summed over the samples plus ``ridge * N / 2`` times the
    squared weights (the bias is not penalized; scikit-learn's C is 1 / (ridge N)).
    Returns (weights (F,), bias)."""
    from sklearn.linear_model import LogisticRegression

    model = LogisticRegression(C=1.0 / (ridge * len(y)), solver="newton-cholesky", tol=1e-12,
                               max_iter=100)
    model.fit(x, y)
    return model.coef_[0].astype(np.float64), float(model.intercept_[0])


def fit_classifier(speeds: list[np.ndarray], styles: list[str], dt: float) -> dict:
    """Fit on movements sampled at ``dt`` [s]; returns the parameters as plain lists."""
    x = np.array([features(s, dt, dt) for s in speeds])  # (N, F)
    y = np.array([float(style == "careful") for style in styles])
    mean, scale = x.mean(0), x.std(0) + 1e-9
    weights, bias = fit_logistic((x - mean) / scale, y)
    accuracy = float(np.mean((_sigmoid(((x - mean) / scale) @ weights + bias) >= 0.5) == y))
    return {
        "features": list(FEATURES),
        "dt": float(dt),
        "mean": mean.tolist(),
        "scale": scale.tolist(),
        "weights": weights.tolist(),
        "bias": bias,
        "train_accuracy": accuracy,
    }


class CarefulnessClassifier:
    """P(careful) of a speed profile from its shape and timing.

    Build with ``CarefulnessClassifier.load(path)`` (the shipped checkpoint by default)
    or from the parameter dict ``fit_classifier`` returns. Immutable after construction,
    so one instance can serve many threads.
    """

    def __init__(self, parameters: dict) -> None:
        try:
            if list(parameters["features"]) != list(FEATURES):
                raise ValueError(f"features {parameters['features']} differ from {FEATURES}")
            self.dt = float(parameters["dt"])
            self._mean = np.asarray(parameters["mean"], dtype=np.float64)
            self._scale = np.asarray(parameters["scale"], dtype=np.float64)
            self._weights = np.asarray(parameters["weights"], dtype=np.float64)
            self._bias = float(parameters["bias"])
        except (KeyError, TypeError, ValueError) as error:
            raise InvalidCheckpoint(
                f"carefulness classifier parameters unusable: {error}"
            ) from None
        if not (self._mean.shape == self._scale.shape == self._weights.shape == (len(FEATURES),)):
            raise InvalidCheckpoint("carefulness classifier parameters have the wrong shapes")
        self.parameters = dict(parameters)

    @classmethod
    def load(cls, path: str | Path | None = None) -> CarefulnessClassifier:
        """The classifier stored in a GAN checkpoint (the shipped one when ``path`` is None)."""
        from gesto.generative.checkpoint import load_checkpoint

        return cls(load_checkpoint(path)["classifier"])

    def predict_proba(self, speed: np.ndarray, dt: float) -> float:
        """P(careful) in [0, 1] of the speed profile ``speed`` [m/s], shape (N,), sampled
        every ``dt`` [s]. Invariant to multiplying ``speed`` by a positive constant."""
        x = (features(speed, dt, self.dt) - self._mean) / self._scale
        return float(_sigmoid(np.array(x @ self._weights + self._bias)))

    def predict_proba_batch(self, speed: np.ndarray, lengths: np.ndarray, dt: float) -> np.ndarray:
        """(n,) P(careful) of padded profiles (n, T) [m/s] of ``lengths``, sampled every
        ``dt`` [s]: ``batch_features`` at the classifier's own rate, else row by row."""
        if abs(dt - self.dt) <= 1e-9 * self.dt:
            x = (batch_features(speed, lengths, self.dt) - self._mean) / self._scale
            return _sigmoid(x @ self._weights + self._bias)
        rows = zip(speed, lengths, strict=True)
        return np.array([self.predict_proba(row[:length], dt) for row, length in rows])

    def predict(self, speed: np.ndarray, dt: float) -> str:
        """``careful`` if P(careful) >= 0.5, else ``not_careful``."""
        return STYLES[int(self.predict_proba(speed, dt) >= 0.5)]
