"""``StyleJudge``: a second, independent P(careful) of a speed profile, at any sample rate.

Legibility is measured by asking whether a robot's executed movement still reads as the
style it was asked for. ``generative.classifier.CarefulnessClassifier`` is one judge; this
module is a second one, built to disagree with it only where the evidence is ambiguous,
not because both share a blind spot of one model:

* **another model family**: gradient-boosted decision trees (scikit-learn
  ``HistGradientBoostingClassifier``), not a logistic regression; trees split one
  feature at a time and combine them non-linearly;
* **other features** (``FEATURES``): timing and smoothness statistics of the whole
  movement (distance quantiles, moments of the speed as a distribution over time,
  half-maximum phases, normalized peak acceleration and deceleration, log dimensionless
  jerk, spectral arc length, number of speed peaks), not the classifier's speed samples
  at fixed instants of its 5 %-crossing span;
* **trained on human movements only**: the train split of the shipped dataset
  (``generative.splits.split_dataset``, seed 0), hyper-parameters chosen on its
  validation split (``tune``), the test split reported once (``evaluate_judge``). No
  generated or robot profile is used.

What it still shares with the classifier, by design: the resampling to the dataset's
rate (``generative.features.resample``, averaged over a window when coarsening) and the
5 %-of-peak rest threshold the dataset was segmented at; and the same human data, so a
quirk of the data (the shipped file is a synthesized stand-in, see
``generative.dataset``) misleads both.

Like the classifier, the features describe shape and timing only: the profile is divided
by its peak before anything is measured, so multiplying the speed by a positive constant
(a robot replaying a profile rescaled to its own path length) gives the same answer, up
to rounding. Rest outside the recording is assumed: the movement is the stretch from one
sample before the speed first reaches 5 % of its peak to one after it last does, with a
zero sample added at each end, so zero rest before and after it changes nothing at the
dataset's rate.

Scoring does not call scikit-learn: the fitted trees are copied into flat numpy arrays
at fit time (and checked against scikit-learn's own predictions on the training
features), then walked all at once; one profile takes about a millisecond, features
included.
"""

from __future__ import annotations

import functools
import math
from dataclasses import asdict, dataclass

import numpy as np

from gesto.generative.errors import InvalidDataset, InvalidProfile
from gesto.generative.features import REST_FRACTION, resample, rest_to_rest
from gesto.generative.judges import spectral_arc_length, speed_peaks
from gesto.generative.profile import STYLES, check_speed, check_style

FEATURES: tuple[str, ...] = (
    "log_duration",
    "log_time_spread",
    "acceleration_time_share",
    "acceleration_path_share",
    "half_path_time_share",
    "time_skewness",
    "time_kurtosis",
    "half_max_width_share",
    "log_deceleration_over_acceleration",
    "peak_acceleration",
    "peak_deceleration",
    "log_dimensionless_jerk",
    "spectral_arc_length",
    "speed_peaks",
)
"""The judge's features, in order. The profile is first put on the dataset's grid, cut
from rest to rest (with a zero sample added at each end) and divided by its peak; ``w`` is
the speed above ``FLOOR`` (``max(v - FLOOR, 0)``), its cumulative integral the *path*
(normalized to 1), so that rest and sensor noise below 5 % of the peak weigh nothing.

* ``log_duration``: log of the time [s] between 5 % and 95 % of the path covered.
* ``log_time_spread``: log of the standard deviation [s] of time under ``w`` taken as a
  probability density over time.
* ``acceleration_time_share``: time from 5 % of the path to the peak, over the duration;
  the peak time is the zero crossing of the acceleration (forward differences, linearly
  interpolated; it equals the vertex of the parabola through the top three samples).
* ``acceleration_path_share``: share of the path covered before the peak.
* ``half_path_time_share``: time from 5 % to 50 % of the path, over the duration.
* ``time_skewness``, ``time_kurtosis``: third and fourth standardized moments of time
  under ``w`` (a long deceleration gives a positive skew).
* ``half_max_width_share``: time the speed stays above half its peak (interpolated
  crossings), over the duration.
* ``log_deceleration_over_acceleration``: log of the time from the peak down to half the
  peak over the time from half the peak up to the peak: the deceleration phase's length
  against the acceleration phase's, measured where sensor noise does not matter.
* ``peak_acceleration``, ``peak_deceleration``: largest rise and fall of the speed
  [1/s] (of the peak-normalized speed, ``derivative``), times the duration:
  dimensionless.
* ``log_dimensionless_jerk``: ``-ln(T^3 * integral (d2v/dt2)^2 dt)`` of the
  peak-normalized speed (Hogan & Sternad 2009, the formula of
  ``generative.judges.log_dimensionless_jerk``), T the segment's length [s], but with the
  second derivative from ``derivative`` rather than plain second differences: these
  respond most at the grid's Nyquist frequency, where a profile resampled from a faster
  rate differs most from one recorded at 22 Hz.
* ``spectral_arc_length``: SPARC, ``generative.judges.spectral_arc_length``.
* ``speed_peaks``: local speed maxima with a prominence of at least 5 % of the peak
  (``generative.judges.speed_peaks``): corrective submovements.
"""

FLOOR = REST_FRACTION
"""Share of the peak speed below which the speed weighs nothing in the distance and
moment features: the 5 % the dataset was segmented at, below which is rest and noise."""
MIN_MOVEMENT_SAMPLES = 5
"""Fewest samples, at the dataset's rate, from the first to the last at or above 5 % of
the peak (the dataset's ``MIN_SAMPLES``); the shortest human movement has 17."""
DERIVATIVE_WINDOW = 7
"""Samples of the Savitzky-Golay (cubic) filter that ``derivative`` differentiates with."""
_TINY = 1e-9


@dataclass(frozen=True)
class JudgeSettings:
    """``HistGradientBoostingClassifier`` settings; no early stopping, so the number of
    trees is fixed (``max_iter``) and chosen, with the rest, on the validation split
    (``tune``). With these settings the fit draws no random numbers: ``seed`` is passed
    as ``random_state`` for the interface's sake and does not change the trees."""

    learning_rate: float = 0.1
    max_iter: int = 400
    max_leaf_nodes: int = 4
    min_samples_leaf: int = 20
    l2_regularization: float = 1.0


SETTINGS = JudgeSettings()
"""The settings ``StyleJudge.fit`` uses: the lowest validation log loss over
``TUNING_GRID`` (``tune()``: 0.029, validation accuracy 0.985; the runners-up are within
0.005 of it, so the choice matters little)."""
TUNING_GRID: dict[str, tuple] = {
    "learning_rate": (0.05, 0.1),
    "max_iter": (50, 100, 200, 400),
    "max_leaf_nodes": (4, 8, 16),
    "l2_regularization": (0.0, 1.0),
}
"""The grid ``tune`` searches (``min_samples_leaf`` stays at 20)."""


# --------------------------------------------------------------------------- features


def _movement(speed: np.ndarray, dt: float, dataset_dt: float) -> np.ndarray:
    """The profile on the dataset's grid, from rest to rest with a zero sample added at
    each end, divided by its peak; raises ``InvalidProfile`` on unusable input."""
    speed, dt = check_speed(speed, dt)
    if speed.max() <= 0.0:
        raise InvalidProfile("speed is zero everywhere: no movement to judge")
    on_grid = resample(speed, dt, dataset_dt)
    peak = on_grid.max()
    if peak <= 0.0:
        raise InvalidProfile(
            f"the speed is zero everywhere on the dataset's {1 / dataset_dt:.4g} Hz grid"
        )
    above = np.flatnonzero(on_grid >= REST_FRACTION * peak)
    if above[-1] - above[0] + 1 < MIN_MOVEMENT_SAMPLES:
        raise InvalidProfile(
            f"the movement lasts under {MIN_MOVEMENT_SAMPLES} samples at the dataset's "
            f"{1 / dataset_dt:.4g} Hz ({speed.size} sample(s) at {1 / dt:.4g} Hz given)"
        )
    padded = np.concatenate([[0.0], on_grid / peak, [0.0]])
    return padded[rest_to_rest(padded)]


def _half_max_crossings(s: np.ndarray, i: int, dt: float) -> tuple[float, float]:
    """Interpolated times [s] where ``s`` (peak 1 at sample ``i``, below 1/2 at both ends)
    last rises through 1/2 before ``i`` and first falls through it after ``i``."""
    below = s < 0.5
    j = int(np.flatnonzero(below[:i])[-1])  # s[j] < 1/2 <= s[j + 1]
    k = i + int(np.flatnonzero(below[i:])[0])  # s[k - 1] >= 1/2 > s[k]
    up = (j + (0.5 - s[j]) / (s[j + 1] - s[j])) * dt
    down = (k - 1 + (s[k - 1] - 0.5) / (s[k - 1] - s[k])) * dt
    return up, down


def derivative(s: np.ndarray, dt: float, order: int) -> np.ndarray:
    """First or second time derivative of ``s`` (shape (N,), N >= ``DERIVATIVE_WINDOW``)
    sampled every ``dt`` [s]: a cubic Savitzky-Golay filter over ``DERIVATIVE_WINDOW``
    samples, the end samples from the cubic fitted to the first or last window (what
    ``scipy.signal.savgol_filter(..., mode="interp")`` computes, without refitting the
    filter on every call). It damps the grid's highest frequencies, where resampling from
    a faster rate (averaged over a window) and the 22 Hz recordings (point samples with
    marker noise) differ, and which plain differences amplify most."""
    interior, head, tail = _derivative_operator(order)
    half = DERIVATIVE_WINDOW // 2
    out = np.empty(s.size)
    out[half:-half] = np.correlate(s, interior, mode="valid")
    out[:half] = head @ s[:DERIVATIVE_WINDOW]
    out[-half:] = tail @ s[-DERIVATIVE_WINDOW:]
    return out / dt**order


@functools.cache
def _derivative_operator(order: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Weights (unit sample period) giving the ``order``-th derivative at each position of
    a ``DERIVATIVE_WINDOW``-sample window from a least-squares cubic through it: the
    centre row (the filter), the rows before it (head) and after it (tail)."""
    positions = np.arange(DERIVATIVE_WINDOW, dtype=np.float64)
    fit = np.linalg.pinv(np.vander(positions, 4, increasing=True))  # (4, W) coefficients
    powers = np.arange(4)
    factor = np.array([math.perm(int(k), order) for k in powers], dtype=np.float64)
    exponent = np.maximum(powers - order, 0)
    at = factor * positions[:, None] ** exponent  # (W, 4), d^order/dx^order of x^k
    weights = at @ fit  # (W, W)
    half = DERIVATIVE_WINDOW // 2
    weights.setflags(write=False)
    return weights[half], weights[:half], weights[half + 1 :]


def features(speed: np.ndarray, dt: float, dataset_dt: float) -> np.ndarray:
    """The ``FEATURES`` of one profile; shape (len(FEATURES),).

    Args:
        speed: [m/s], shape (N,), any amplitude and sample rate; rest before and after
            the movement is allowed.
        dt: its sample period [s].
        dataset_dt: the rate the judge was trained at [s]; the profile is resampled to it.

    Raises:
        InvalidProfile: a non-finite or negative sample, a bad ``dt``, fewer than 2
            samples, a speed that is zero everywhere, or a movement under
            ``MIN_MOVEMENT_SAMPLES`` samples at the dataset's rate.
    """
    s = _movement(speed, dt, dataset_dt)
    dt = dataset_dt
    time = np.arange(s.size) * dt
    w = np.maximum(s - FLOOR, 0.0)
    path = np.concatenate([[0.0], np.cumsum(0.5 * (w[1:] + w[:-1]))])
    path /= path[-1]
    t05, t50, t95 = np.interp([0.05, 0.5, 0.95], path, time)
    duration = max(t95 - t05, _TINY)

    density = w / w.sum()
    mean = float(density @ time)
    centred = time - mean
    variance = max(float(density @ centred**2), _TINY**2)
    skewness = float(density @ centred**3) / variance**1.5
    kurtosis = float(density @ centred**4) / variance**2

    i = int(np.argmax(s))  # interior: both ends are below 5 % of the peak
    rise, fall = s[i] - s[i - 1], s[i + 1] - s[i]
    t_peak = (i - 0.5 + rise / (rise - fall)) * dt if rise > fall else i * dt
    up, down = _half_max_crossings(s, i, dt)
    acceleration = derivative(s, dt, 1)
    jerk_cost = (s.size - 1) ** 3 * dt**4 * float(np.sum(derivative(s, dt, 2) ** 2))

    values = np.array(
        [
            math.log(duration),
            0.5 * math.log(variance),
            (t_peak - t05) / duration,
            float(np.interp(t_peak, time, path)),
            (t50 - t05) / duration,
            skewness,
            kurtosis,
            (down - up) / duration,
            math.log(max(down - t_peak, _TINY) / max(t_peak - up, _TINY)),
            float(acceleration.max()) * duration,
            -float(acceleration.min()) * duration,
            -math.log(max(jerk_cost, _TINY)),
            spectral_arc_length(s, dt),
            float(speed_peaks(s)),
        ]
    )
    if not np.all(np.isfinite(values)):
        bad = FEATURES[int(np.flatnonzero(~np.isfinite(values))[0])]
        raise InvalidProfile(f"the profile's {bad} is not finite: it cannot be judged")
    return values


def feature_matrix(speeds: list[np.ndarray], dt: float, dataset_dt: float) -> np.ndarray:
    """``features`` of each profile: (N, len(FEATURES))."""
    rows = [features(s, dt, dataset_dt) for s in speeds]
    return np.array(rows).reshape(len(rows), len(FEATURES))


# --------------------------------------------------------------------------- trees


@dataclass(frozen=True, eq=False)
class _Forest:
    """Fitted binary boosted trees as flat arrays, (trees, nodes) each; a leaf points to
    itself, so walking ``depth`` steps from the roots lands every tree on its leaf."""

    feature: np.ndarray
    threshold: np.ndarray
    left: np.ndarray
    right: np.ndarray
    value: np.ndarray
    depth: int
    baseline: float

    @classmethod
    def from_estimator(cls, estimator) -> _Forest:
        """Copy a fitted binary ``HistGradientBoostingClassifier`` (numerical features, no
        missing values). Reads its ``_predictors`` and ``_baseline_prediction`` (private
        but unchanged since scikit-learn 0.21); ``StyleJudge.fit`` checks the copy against
        ``decision_function``, so a changed layout fails loudly, not silently."""
        trees = [iteration[0].nodes for iteration in estimator._predictors]
        if any(np.any(nodes["is_categorical"]) for nodes in trees):
            raise RuntimeError("categorical splits are not supported")
        size = max(len(nodes) for nodes in trees)
        shape = (len(trees), size)
        feature = np.zeros(shape, dtype=np.intp)
        threshold = np.zeros(shape)
        value = np.zeros(shape)
        own = np.broadcast_to(np.arange(size), shape)
        left, right = own.copy(), own.copy()
        for t, nodes in enumerate(trees):
            n = len(nodes)
            leaf = nodes["is_leaf"].astype(bool)
            feature[t, :n] = np.where(leaf, 0, nodes["feature_idx"])
            threshold[t, :n] = np.where(leaf, 0.0, nodes["num_threshold"])
            left[t, :n] = np.where(leaf, np.arange(n), nodes["left"])
            right[t, :n] = np.where(leaf, np.arange(n), nodes["right"])
            value[t, :n] = np.where(leaf, nodes["value"], 0.0)
        depth = max(int(nodes["depth"].max()) for nodes in trees)
        baseline = float(np.ravel(estimator._baseline_prediction)[0])
        arrays = (feature, threshold, left, right, value)
        for array in arrays:
            array.setflags(write=False)
        return cls(*arrays, depth, baseline)

    def raw(self, x: np.ndarray) -> np.ndarray:
        """Log-odds of careful for feature rows x (N, F); shape (N,)."""
        rows = np.arange(self.feature.shape[0])[None, :]  # (1, T)
        node = np.zeros((x.shape[0], self.feature.shape[0]), dtype=np.intp)  # (N, T)
        samples = np.arange(x.shape[0])[:, None]
        for _ in range(self.depth):
            go_left = x[samples, self.feature[rows, node]] <= self.threshold[rows, node]
            node = np.where(go_left, self.left[rows, node], self.right[rows, node])
        return self.baseline + self.value[rows, node].sum(axis=1)


def _probability(raw: np.ndarray) -> np.ndarray:
    return 0.5 * (1.0 + np.tanh(0.5 * raw))


def _estimator(settings: JudgeSettings, seed: int):
    from sklearn.ensemble import HistGradientBoostingClassifier

    return HistGradientBoostingClassifier(
        learning_rate=settings.learning_rate,
        max_iter=settings.max_iter,
        max_leaf_nodes=settings.max_leaf_nodes,
        min_samples_leaf=settings.min_samples_leaf,
        l2_regularization=settings.l2_regularization,
        early_stopping=False,
        random_state=seed,
    )


def _fit_estimator(x: np.ndarray, y: np.ndarray, settings: JudgeSettings, seed: int):
    """Fit with one OpenMP thread, so that the histograms are summed in a fixed order."""
    from threadpoolctl import threadpool_limits

    with threadpool_limits(limits=1):
        return _estimator(settings, seed).fit(x, y)


def _labels(styles: list[str], count: int) -> np.ndarray:
    if len(styles) != count:
        raise InvalidDataset(f"{count} speed profile(s) but {len(styles)} style(s)")
    y = np.array([STYLES.index(check_style(style)) for style in styles], dtype=int)
    if set(y.tolist()) != {0, 1}:
        raise InvalidDataset("the judge needs movements of both styles to learn from")
    return y


class StyleJudge:
    """P(careful) of a speed profile from its timing and smoothness, by boosted trees.

    Build with ``StyleJudge.shipped()`` (fitted on the shipped dataset's train split,
    once per process) or ``StyleJudge.fit``. Scoring only reads read-only arrays, so one
    instance can serve many threads. ``predict_proba`` has ``CarefulnessClassifier.predict_proba``'s
    signature: either can be passed where a ``(speed, dt) -> P(careful)`` is wanted.

    Attributes:
        dt: the sample period it was trained at [s]; inputs are resampled to it.
        settings: the ``JudgeSettings`` it was fitted with; seed: the fit's seed.
        estimator: the fitted scikit-learn model (for inspection; scoring does not use it).
        train_accuracy: accuracy on the movements it was fitted on.
    """

    def __init__(
        self,
        forest: _Forest,
        dt: float,
        settings: JudgeSettings,
        seed: int,
        estimator,
        train_accuracy: float,
    ) -> None:
        self._forest = forest
        self.dt = float(dt)
        self.settings = settings
        self.seed = seed
        self.estimator = estimator
        self.train_accuracy = train_accuracy

    @classmethod
    def fit(
        cls,
        speeds: list[np.ndarray],
        styles: list[str],
        dt: float,
        seed: int = 0,
        settings: JudgeSettings = SETTINGS,
    ) -> StyleJudge:
        """Fit on profiles sampled every ``dt`` [s] (which becomes the judge's rate) with
        their styles (``careful`` / ``not_careful``); same data and seed, same judge.

        Raises:
            InvalidProfile: a profile ``features`` rejects.
            InvalidDataset: as many styles as profiles are needed, of both kinds.
            UnknownStyle: a style other than the two.
        """
        y = _labels(list(styles), len(speeds))
        x = feature_matrix(list(speeds), dt, dt)
        estimator = _fit_estimator(x, y, settings, seed)
        forest = _Forest.from_estimator(estimator)
        raw = forest.raw(x)
        reference = estimator.decision_function(x)
        if not np.allclose(raw, reference, rtol=0.0, atol=1e-9):
            raise RuntimeError(
                "this scikit-learn version lays out its fitted trees differently: the copied "
                f"trees are off by {np.max(np.abs(raw - reference)):.3g} in log-odds"
            )
        accuracy = float(np.mean((raw >= 0.0) == (y == 1)))
        return cls(forest, dt, settings, seed, estimator, accuracy)

    @classmethod
    @functools.lru_cache(maxsize=1)
    def shipped(cls) -> StyleJudge:
        """The judge fitted (seed 0) on the train split of the shipped human dataset;
        fitted once per process (about a second, plus loading the dataset) and then
        shared."""
        speeds, styles, dt = human_split("train")
        return cls.fit(speeds, styles, dt, seed=0)

    def predict_proba(self, speed: np.ndarray, dt: float) -> float:
        """P(careful) in [0, 1] of the speed profile ``speed`` [m/s], shape (N,), sampled
        every ``dt`` [s]. Invariant to multiplying ``speed`` by a positive constant.

        Raises:
            InvalidProfile: see ``features``.
        """
        x = features(speed, dt, self.dt)[None, :]
        return float(_probability(self._forest.raw(x))[0])

    def predict(self, speed: np.ndarray, dt: float) -> str:
        """``careful`` if P(careful) >= 0.5, else ``not_careful``."""
        return STYLES[int(self.predict_proba(speed, dt) >= 0.5)]


# --------------------------------------------------------------------------- protocol


def human_split(part: str) -> tuple[list[np.ndarray], list[str], float]:
    """Speeds on the dataset's grid, styles and sample period [s] of one part (``train``,
    ``validation`` or ``test``) of the project's split of the shipped dataset."""
    from gesto.generative.splits import split_dataset

    dataset = _shipped_dataset()
    subset = dataset.subset(split_dataset(dataset).ids(part))
    return [m.resampled(dataset.dt) for m in subset], [m.style for m in subset], dataset.dt


@functools.lru_cache(maxsize=1)
def _shipped_dataset():
    from gesto.generative.dataset import load_dataset

    return load_dataset()


def tune(seed: int = 0, grid: dict[str, tuple] | None = None) -> list[dict]:
    """Fit one judge per combination of ``grid`` (``TUNING_GRID`` by default) on the train
    split and score it on the validation split; the rows, lowest validation log loss
    first: the settings, ``validation_log_loss`` and ``validation_accuracy``. The test
    split is not touched."""
    import itertools

    grid = TUNING_GRID if grid is None else grid
    train, train_styles, dt = human_split("train")
    validation, validation_styles, _ = human_split("validation")
    x, y = feature_matrix(train, dt, dt), _labels(train_styles, len(train))
    x_val = feature_matrix(validation, dt, dt)
    y_val = _labels(validation_styles, len(validation))
    rows = []
    for combination in itertools.product(*grid.values()):
        settings = JudgeSettings(**dict(zip(grid, combination, strict=True)))
        estimator = _fit_estimator(x, y, settings, seed)
        p = np.clip(_probability(_Forest.from_estimator(estimator).raw(x_val)), 1e-12, 1 - 1e-12)
        loss = -float(np.mean(y_val * np.log(p) + (1 - y_val) * np.log(1 - p)))
        rows.append(
            {
                **asdict(settings),
                "validation_log_loss": loss,
                "validation_accuracy": float(np.mean((p >= 0.5) == (y_val == 1))),
            }
        )
    return sorted(rows, key=lambda row: row["validation_log_loss"])


def evaluate_judge(seed: int = 0) -> dict:
    """Accuracy of the judge (fitted with ``seed`` on the train split) and of the shipped
    ``CarefulnessClassifier`` on the validation and test splits of the shipped human
    dataset, and how often the two agree.

    Keys: ``judge_validation_accuracy``, ``judge_test_accuracy``,
    ``classifier_validation_accuracy``, ``classifier_test_accuracy``,
    ``validation_agreement``, ``test_agreement`` (share of movements both call the same
    style), the part sizes, ``seed`` and ``classifier_split_matches`` (whether the
    classifier's checkpoint was trained on the same train split, so that its numbers are
    held-out too).
    """
    from gesto.generative.checkpoint import load_checkpoint
    from gesto.generative.classifier import CarefulnessClassifier
    from gesto.generative.splits import split_dataset

    judge = StyleJudge.shipped() if seed == 0 else StyleJudge.fit(*human_split("train"), seed=seed)
    checkpoint = load_checkpoint()
    classifier = CarefulnessClassifier(checkpoint["classifier"])
    dataset = _shipped_dataset()
    split = split_dataset(dataset)
    result: dict = {"seed": seed}
    for part in ("validation", "test"):
        speeds, styles, dt = human_split(part)
        truth = np.array([style == "careful" for style in styles])
        judged = np.array([judge.predict_proba(s, dt) >= 0.5 for s in speeds])
        classified = np.array([classifier.predict_proba(s, dt) >= 0.5 for s in speeds])
        result[f"judge_{part}_accuracy"] = float(np.mean(judged == truth))
        result[f"classifier_{part}_accuracy"] = float(np.mean(classified == truth))
        result[f"{part}_agreement"] = float(np.mean(judged == classified))
        result[f"{part}_movements"] = len(speeds)
    result["train_movements"] = len(split.train)
    recorded = checkpoint.get("dataset", {})
    result["classifier_split_matches"] = bool(
        recorded.get("sha256") == dataset.sha256
        and list(recorded.get("train_ids", [])) == list(split.train)
    )
    return result


if __name__ == "__main__":
    import json

    print(json.dumps(evaluate_judge(), indent=2))
