"""Judges of synthetic speed profiles: kinematic features and three classifiers.

A *judge* is a classifier trained on labelled speed series (real against synthetic, or
careful against not careful) and scored on held-out ones. Three kinds, all with the same
``fit(series, labels)`` / ``predict(series)`` / ``score(series, labels)`` interface:

* ``GRUClassifier``: a 2-layer, 32-unit GRU on the raw series (speed over a fixed scale and
  the log length as a second, constant channel), read at each series' last valid step;
  Adam, epoch chosen by early stopping on an inner validation split. Float64, one torch
  thread, deterministic algorithms and every random draw from a seeded ``torch.Generator``:
  the same seed and data give bit-for-bit the same predictions on one machine. Across CPU
  kinds the last bits may differ (ATen and MKL choose their kernels per CPU; starting
  Python with ``MKL_CBWR=COMPATIBLE ATEN_CPU_CAPABILITY=default`` pins both, at about twice
  the GRU's time; that this gives the same bits on another machine is not verified here).
* ``TreesClassifier``: gradient-boosted trees (scikit-learn ``HistGradientBoostingClassifier``,
  one OpenMP thread, fixed ``random_state``) on the 12 ``KINEMATIC_FEATURES``.
* ``LogisticClassifier``: a logistic regression on the standardized kinematic features.

``discriminative_scores`` trains the GRU and the trees to tell real from synthetic and
reports ``|accuracy - 0.5|`` on held-out sets; ``fit_style_judges`` and ``style_scores``
measure how well synthetic movements carry their style (fidelity, TSTR).

A series is a 1-D float array of the valid samples only [m/s], sampled every ``dt`` [s];
lists of series may have different lengths. Labels are (N,) integers in {0, 1}.
``generative/__init__`` does not import this module (scipy here, scikit-learn inside the
feature judges), so importing the package stays light.
"""

from __future__ import annotations

import contextlib
import functools
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field

import numpy as np
import torch
from scipy import fft, signal

KINEMATIC_FEATURES: tuple[str, ...] = (
    "peak_speed",
    "duration",
    "time_to_peak_fraction",
    "mean_speed",
    "std_speed",
    "log_dimensionless_jerk",
    "speed_peaks",
    "spectral_arc_length",
    "roughness",
    "start_over_peak",
    "end_over_peak",
    "path_length",
)
"""Names of ``kinematic_features``' entries, in order (see its docstring for units)."""

PEAK_PROMINENCE = 0.05
"""A local maximum counts as a speed peak when its prominence is at least this fraction of
the series' peak speed: above the marker noise of the recordings (about 1 % of the peak at
22 Hz) and below the corrective sub-movements (5 to 25 % of the peak)."""
SPARC_CUTOFF = 10.0
"""Hz, the SPARC's upper frequency bound (Balasubramanian et al. 2015: 10 Hz; below the
22 Hz data's 11 Hz Nyquist frequency)."""
SPARC_THRESHOLD = 0.05
"""The SPARC's amplitude threshold on the normalized magnitude spectrum."""
SPARC_PADDING = 4
"""The SPARC's zero padding: the FFT has 2**(ceil(log2 N) + SPARC_PADDING) points."""
ROUGHNESS_WINDOW = 5
"""Samples of the Savitzky-Golay smoother (quadratic) that ``roughness`` compares against."""
_EPS = 1e-12


# --------------------------------------------------------------------------- features


def log_dimensionless_jerk(speed: np.ndarray, dt: float) -> float:
    """Log dimensionless jerk (Hogan & Sternad 2009), speed form:
    ``-ln(T^3 / v_peak^2 * integral (d2v/dt2)^2 dt)``, T the duration [s].

    The second derivative is the second finite difference on interior samples (the ends of
    a recorded movement are not at exactly zero speed, so no rest is assumed outside);
    the integral is their sum times ``dt``. A minimum-jerk bell gives ``-ln(720 / 1.875^2)``
    = -5.32 continuously; at 22 Hz, a 1 s bell reads about -5.1. Higher is smoother.

    Args:
        speed: (N,) [m/s], N >= 3; dt: sample period [s].
    """
    speed = np.asarray(speed, dtype=np.float64)
    duration = (speed.size - 1) * dt
    second = np.diff(speed, n=2) / dt**2  # (N - 2,) [m/s^3]
    cost = duration**3 / max(speed.max(), _EPS) ** 2 * float(np.sum(second**2)) * dt
    return float(-np.log(max(cost, _EPS)))


def spectral_arc_length(
    speed: np.ndarray,
    dt: float,
    cutoff: float = SPARC_CUTOFF,
    threshold: float = SPARC_THRESHOLD,
    padding: int = SPARC_PADDING,
) -> float:
    """SPARC (Balasubramanian, Melendez-Calderon, Roby-Brami & Burdet 2015, "On the
    analysis of movement smoothness", J. NeuroEng. Rehabil. 12:112), as in the paper:
    the arc length of the peak-normalized magnitude spectrum of the zero-padded speed,
    from 0 Hz to the adaptive cut-off: the last frequency below ``cutoff`` where the
    spectrum is at least ``threshold`` (the selection starts at the first such frequency,
    0 Hz for a movement), frequencies normalized by the selected band. Negative; a
    minimum-jerk bell gives about -1.40 and more submovements give lower values.

    Args:
        speed: (N,) [m/s]; dt: sample period [s].
    """
    speed = np.asarray(speed, dtype=np.float64)
    points = int(2 ** (np.ceil(np.log2(speed.size)) + padding))
    frequency = fft.rfftfreq(points, d=dt)  # (points // 2 + 1,) [Hz]
    magnitude = np.abs(fft.rfft(speed, points))
    magnitude /= max(magnitude.max(), _EPS)
    inside = frequency <= cutoff
    frequency, magnitude = frequency[inside], magnitude[inside]
    above = np.flatnonzero(magnitude >= threshold)
    frequency = frequency[above[0] : above[-1] + 1]
    magnitude = magnitude[above[0] : above[-1] + 1]
    band = max(frequency[-1] - frequency[0], _EPS)
    return float(-np.sum(np.hypot(np.diff(frequency) / band, np.diff(magnitude))))


def speed_peaks(speed: np.ndarray, prominence: float = PEAK_PROMINENCE) -> int:
    """Local maxima of the speed (scipy.signal.find_peaks) with a prominence of at least
    ``prominence`` times the peak speed; a series whose maximum is at one end (no interior
    maximum) counts one."""
    speed = np.asarray(speed, dtype=np.float64)
    peaks, _ = signal.find_peaks(speed, prominence=prominence * max(speed.max(), _EPS))
    return max(int(peaks.size), 1)


def roughness(speed: np.ndarray, window: int = ROUGHNESS_WINDOW) -> float:
    """RMS residual of the speed about its Savitzky-Golay smoothing (quadratic, ``window``
    samples, interior samples only), over the peak speed: sample-to-sample ripple (marker
    noise, jitter) that the log dimensionless jerk, dominated by the overall bell, barely
    sees. Zero for a quadratic; about 1e-3 for a 1 s minimum-jerk bell at 22 Hz."""
    speed = np.asarray(speed, dtype=np.float64)
    if speed.size < window:
        return 0.0
    smooth = np.convolve(speed, _savgol(window), mode="valid")  # symmetric kernel
    residual = speed[window // 2 : speed.size - window // 2] - smooth
    return float(np.sqrt(np.mean(residual**2)) / max(speed.max(), _EPS))


@functools.cache
def _savgol(window: int) -> np.ndarray:
    """The quadratic Savitzky-Golay smoothing kernel of ``window`` samples."""
    return signal.savgol_coeffs(window, polyorder=2)


def kinematic_features(speed: np.ndarray, dt: float) -> np.ndarray:
    """The 12 ``KINEMATIC_FEATURES`` of one speed series; shape (12,).

    peak speed [m/s]; duration (N - 1) dt [s]; time of the peak over the duration; mean and
    standard deviation of the speed [m/s]; ``log_dimensionless_jerk``; ``speed_peaks``;
    ``spectral_arc_length``; ``roughness``; first and last sample over the peak (how close
    to rest the segmentation starts and ends); and the path length, the integral of the
    speed (trapezoid) [m]. The path length is the amplitude of the movement: peak and
    duration can each match the real marginals while their coupling (Fitts' law: longer
    reaches take longer) does not, and trees, which split one feature at a time, see
    that coupling only through a feature that combines them.

    Args:
        speed: (N,) [m/s], the valid samples only, N >= 3; dt: sample period [s].
    """
    speed = np.asarray(speed, dtype=np.float64)
    peak = max(float(speed.max()), _EPS)
    return np.array(
        [
            peak,
            (speed.size - 1) * dt,
            float(np.argmax(speed)) / max(speed.size - 1, 1),
            float(speed.mean()),
            float(speed.std()),
            log_dimensionless_jerk(speed, dt),
            float(speed_peaks(speed)),
            spectral_arc_length(speed, dt),
            roughness(speed),
            float(speed[0]) / peak,
            float(speed[-1]) / peak,
            float(np.trapezoid(speed, dx=dt)),
        ]
    )


def feature_matrix(series: Sequence[np.ndarray], dt: float) -> np.ndarray:
    """``kinematic_features`` of each series: (N, 12)."""
    return np.array([kinematic_features(s, dt) for s in series]).reshape(len(series), -1)


def unpad(speed: np.ndarray, lengths: np.ndarray) -> list[np.ndarray]:
    """Padded (N, T) series and their (N,) lengths as a list of (length,) arrays."""
    return [
        np.array(row[:length], dtype=np.float64) for row, length in zip(speed, lengths, strict=True)
    ]


def pad(series: Sequence[np.ndarray], length: int | None = None) -> np.ndarray:
    """Zero-padded (or cut) to ``length`` samples (the longest by default): (N, length)."""
    length = max(len(s) for s in series) if length is None else length
    out = np.zeros((len(series), length))
    for i, s in enumerate(series):
        out[i, : min(len(s), length)] = s[:length]
    return out


# --------------------------------------------------------------------------- GRU judge


@dataclass(frozen=True)
class GRUConfig:
    """The GRU judge's architecture and training.

    ``speed_scale`` [m/s] divides the speed (fixed, so that it does not depend on the data
    judged); ``validation_fraction`` of the training data, stratified by label, chooses the
    epoch (lowest validation loss; training stops after ``patience`` epochs without an
    improvement of more than ``min_delta`` on the best, once the validation loss is below
    ``stop_loss`` (near-perfect separation, which more epochs cannot improve on), or at
    ``max_epochs``). The loss is the mean binary cross-entropy [nats].

    Why these values: a subtle difference (white noise of 0.02 m/s on the recordings) leaves
    the validation loss flat near ln 2 for tens of epochs before it falls; with a patience of
    10 and a minimum improvement of 1e-3 the judge stopped on that plateau and scored 0, with
    20 and 0 it found the noise (score 0.49). The scale 0.25 m/s brings the speed to a unit
    range (recordings: mean 0.3, standard deviation 0.25 m/s)."""

    hidden: int = 32
    layers: int = 2
    max_epochs: int = 150
    patience: int = 20
    min_delta: float = 0.0
    stop_loss: float = 0.01
    batch_size: int = 128
    learning_rate: float = 5e-3
    validation_fraction: float = 0.2
    speed_scale: float = 0.25


@contextlib.contextmanager
def deterministic_torch() -> Iterator[None]:
    """One torch thread and deterministic algorithms inside; the previous settings after."""
    threads = torch.get_num_threads()
    deterministic = torch.are_deterministic_algorithms_enabled()
    warn_only = torch.is_deterministic_algorithms_warn_only_enabled()
    torch.set_num_threads(1)
    torch.use_deterministic_algorithms(True)
    try:
        yield
    finally:
        torch.use_deterministic_algorithms(deterministic, warn_only=warn_only)
        torch.set_num_threads(threads)


class _Net(torch.nn.Module):
    """GRU over (B, T, 2) inputs, logit of the hidden state at each series' last step."""

    def __init__(self, hidden: int, layers: int, device: str | torch.device = "cpu") -> None:
        super().__init__()
        kwargs = {"dtype": torch.float64, "device": device}
        self.gru = torch.nn.GRU(2, hidden, num_layers=layers, batch_first=True, **kwargs)
        self.head = torch.nn.Linear(hidden, 1, **kwargs)

    def forward(self, x: torch.Tensor, lengths: torch.Tensor) -> torch.Tensor:
        out, _ = self.gru(x)  # (B, T, H); causal, so step length - 1 ignores the padding
        return self.head(out[torch.arange(x.shape[0]), lengths - 1])[:, 0]  # (B,)


def _init_net(config: GRUConfig, generator: torch.Generator) -> _Net:
    """A ``_Net`` initialized from ``generator`` like PyTorch's defaults (uniform in
    +-1/sqrt(fan)), built without drawing from the global RNG."""
    net = torch.nn.utils.skip_init(_Net, config.hidden, config.layers)
    with torch.no_grad():
        bound = 1.0 / np.sqrt(config.hidden)
        for parameter in net.parameters():
            parameter.uniform_(-bound, bound, generator=generator)
    return net


def stratified_split(
    labels: np.ndarray, fraction: float, generator: torch.Generator
) -> tuple[np.ndarray, np.ndarray]:
    """Indices (fit, validation) with ``fraction`` of each label's indices (at least one
    when a label has two or more) in validation, drawn from ``generator``."""
    fit, validation = [], []
    for label in np.unique(labels):
        index = np.flatnonzero(labels == label)
        order = index[torch.randperm(index.size, generator=generator).numpy()]
        count = max(round(fraction * index.size), 1) if index.size >= 2 else 0
        validation.append(order[:count])
        fit.append(order[count:])
    return np.sort(np.concatenate(fit)), np.sort(np.concatenate(validation))


def length_batches(
    index: torch.Tensor,
    lengths: torch.Tensor,
    batch_size: int,
    generator: torch.Generator,
    chunk: int = 8,
) -> list[torch.Tensor]:
    """``index`` shuffled into batches of similar lengths: shuffled, cut into chunks of
    ``chunk`` batches, each chunk sorted by length and cut into batches, the batches
    shuffled. A batch is cut to its longest series, so this spares the GRU most of the
    padding (about a third of the steps on the recordings) while keeping batches random."""
    order = index[torch.randperm(index.numel(), generator=generator)]
    batches: list[torch.Tensor] = []
    for start in range(0, order.numel(), batch_size * chunk):
        part = order[start : start + batch_size * chunk]
        part = part[torch.argsort(lengths[part], stable=True)]
        batches += list(part.split(batch_size))
    return [batches[i] for i in torch.randperm(len(batches), generator=generator).tolist()]


class GRUClassifier:
    """A GRU sequence classifier of speed series (see the module docstring).

    Attributes after ``fit``: ``history`` with the per-epoch ``train_loss`` and
    ``validation_loss`` (mean binary cross-entropy) and the kept ``best_epoch`` (0-based).
    """

    def __init__(self, dt: float, config: GRUConfig | None = None, seed: int = 0) -> None:
        self.dt = dt
        self.config = config or GRUConfig()
        self.seed = int(seed)
        self.history: dict = {}
        self._net: _Net | None = None

    def _inputs(self, series: Sequence[np.ndarray]) -> tuple[torch.Tensor, torch.Tensor]:
        """(N, T, 2) inputs (speed / scale, log length) zero-padded, and (N,) lengths."""
        lengths = np.array([len(s) for s in series])
        speed = pad(series) / self.config.speed_scale  # (N, T)
        log_length = np.broadcast_to(np.log(lengths)[:, None], speed.shape)
        x = np.stack([speed, log_length], axis=-1)
        return torch.from_numpy(np.ascontiguousarray(x)), torch.from_numpy(lengths)

    def _logits(self, x: torch.Tensor, lengths: torch.Tensor, batch: int = 512) -> torch.Tensor:
        """Logits (N,) in batches cut to their longest series."""
        out = []
        for start in range(0, x.shape[0], batch):
            chunk = lengths[start : start + batch]
            out.append(self._net(x[start : start + batch, : int(chunk.max())], chunk))
        return torch.cat(out)

    def fit(self, series: Sequence[np.ndarray], labels: np.ndarray) -> GRUClassifier:
        """Train on ``series`` with (N,) ``labels`` in {0, 1}; keeps the weights of the
        epoch with the lowest inner-validation loss (early stopping)."""
        config = self.config
        labels = np.asarray(labels).astype(np.float64)
        with deterministic_torch():
            generator = torch.Generator().manual_seed(self.seed)
            self._net = _init_net(config, generator)
            x, lengths = self._inputs(series)
            y = torch.from_numpy(labels)
            fit_index, val_index = (
                torch.from_numpy(i)
                for i in stratified_split(labels, config.validation_fraction, generator)
            )
            optimizer = torch.optim.Adam(self._net.parameters(), lr=config.learning_rate)
            best, best_state, wait = np.inf, None, 0
            history: dict = {"train_loss": [], "validation_loss": [], "best_epoch": 0}
            for epoch in range(config.max_epochs):
                history["train_loss"].append(
                    self._epoch(x, lengths, y, fit_index, optimizer, generator)
                )
                if val_index.numel() == 0:  # too little data to stop early: train on
                    continue
                validation = self._loss(x[val_index], lengths[val_index], y[val_index])
                history["validation_loss"].append(validation)
                if validation < best - config.min_delta:
                    best, wait, history["best_epoch"] = validation, 0, epoch
                    best_state = {k: v.clone() for k, v in self._net.state_dict().items()}
                    if best < config.stop_loss:
                        break
                elif (wait := wait + 1) >= config.patience:
                    break
            if best_state is not None:
                self._net.load_state_dict(best_state)
            self._net.eval()
        self.history = history
        return self

    def _epoch(
        self,
        x: torch.Tensor,
        lengths: torch.Tensor,
        y: torch.Tensor,
        index: torch.Tensor,
        optimizer: torch.optim.Optimizer,
        generator: torch.Generator,
    ) -> float:
        """One pass of Adam over ``index`` in length-bucketed batches; mean training loss."""
        self._net.train()
        total = 0.0
        for batch in length_batches(index, lengths, self.config.batch_size, generator):
            cut = int(lengths[batch].max())
            loss = torch.nn.functional.binary_cross_entropy_with_logits(
                self._net(x[batch, :cut], lengths[batch]), y[batch]
            )
            optimizer.zero_grad()
            loss.backward()
            optimizer.step()
            total += float(loss.detach()) * batch.numel()
        self._net.eval()
        return total / max(index.numel(), 1)

    def _loss(self, x: torch.Tensor, lengths: torch.Tensor, y: torch.Tensor) -> float:
        """Mean binary cross-entropy of the current weights, without gradients."""
        with torch.no_grad():
            logits = self._logits(x, lengths)
            return float(torch.nn.functional.binary_cross_entropy_with_logits(logits, y))

    def predict_proba(self, series: Sequence[np.ndarray]) -> np.ndarray:
        """P(label 1) of each series: (N,)."""
        if self._net is None:
            raise RuntimeError("GRUClassifier.predict_proba before fit")
        with deterministic_torch(), torch.no_grad():
            x, lengths = self._inputs(series)
            return torch.sigmoid(self._logits(x, lengths)).numpy()

    def predict(self, series: Sequence[np.ndarray]) -> np.ndarray:
        """Labels (N,) in {0, 1}: P(label 1) >= 1/2."""
        return (self.predict_proba(series) >= 0.5).astype(int)

    def score(self, series: Sequence[np.ndarray], labels: np.ndarray) -> float:
        """Accuracy on ``series`` with ``labels``."""
        return float(np.mean(self.predict(series) == np.asarray(labels)))


# --------------------------------------------------------------------------- feature judges


class _FeatureClassifier:
    """A scikit-learn classifier on ``feature_matrix``, fitted with one OpenMP/BLAS thread
    (the trees' histograms are then summed in a fixed order)."""

    def __init__(self, dt: float, estimator) -> None:
        self.dt = dt
        self.estimator = estimator

    def fit(self, series: Sequence[np.ndarray], labels: np.ndarray):
        from threadpoolctl import threadpool_limits

        with threadpool_limits(limits=1):
            self.estimator.fit(feature_matrix(series, self.dt), np.asarray(labels).astype(int))
        return self

    def predict(self, series: Sequence[np.ndarray]) -> np.ndarray:
        from threadpoolctl import threadpool_limits

        with threadpool_limits(limits=1):
            return self.estimator.predict(feature_matrix(series, self.dt)).astype(int)

    def score(self, series: Sequence[np.ndarray], labels: np.ndarray) -> float:
        """Accuracy on ``series`` with ``labels``."""
        return float(np.mean(self.predict(series) == np.asarray(labels)))


@dataclass(frozen=True)
class TreesConfig:
    """``HistGradientBoostingClassifier`` settings: at most ``max_iter`` trees, the number
    chosen by early stopping on ``validation_fraction`` of the training data (stratified)."""

    max_iter: int = 300
    learning_rate: float = 0.1
    max_leaf_nodes: int = 15
    min_samples_leaf: int = 10
    validation_fraction: float = 0.2
    n_iter_no_change: int = 20


class TreesClassifier(_FeatureClassifier):
    """Gradient-boosted trees on the kinematic features, ``random_state=seed``."""

    def __init__(self, dt: float, config: TreesConfig | None = None, seed: int = 0) -> None:
        from sklearn.ensemble import HistGradientBoostingClassifier

        config = config or TreesConfig()
        super().__init__(
            dt,
            HistGradientBoostingClassifier(
                max_iter=config.max_iter,
                learning_rate=config.learning_rate,
                max_leaf_nodes=config.max_leaf_nodes,
                min_samples_leaf=config.min_samples_leaf,
                early_stopping=True,
                validation_fraction=config.validation_fraction,
                n_iter_no_change=config.n_iter_no_change,
                random_state=seed,
            ),
        )


class LogisticClassifier(_FeatureClassifier):
    """Logistic regression (L2, C = 1) on the standardized kinematic features; deterministic,
    so the seed is accepted for a uniform interface and ignored."""

    def __init__(self, dt: float, seed: int = 0) -> None:
        from sklearn.linear_model import LogisticRegression
        from sklearn.pipeline import make_pipeline
        from sklearn.preprocessing import StandardScaler

        del seed
        super().__init__(dt, make_pipeline(StandardScaler(), LogisticRegression(max_iter=5000)))


# --------------------------------------------------------------------------- scores


@dataclass(frozen=True)
class JudgeConfig:
    """Settings of every judge; ``quick()`` is a cheap version for tests and smoke runs."""

    gru: GRUConfig = field(default_factory=GRUConfig)
    trees: TreesConfig = field(default_factory=TreesConfig)

    @classmethod
    def quick(cls) -> JudgeConfig:
        """Small, briefly trained judges: a smoke test of the pipeline, not a measurement."""
        return cls(
            gru=GRUConfig(hidden=16, max_epochs=15, patience=4, batch_size=64, learning_rate=1e-2),
            trees=TreesConfig(max_iter=60),
        )


DISCRIMINATIVE_JUDGES = ("gru", "trees")
"""Judges of real against synthetic."""
STYLE_JUDGES = ("gru", "trees", "logistic")
"""Judges of careful against not careful."""
SEEDED = {"gru": True, "trees": True, "logistic": False}
"""Whether a judge's result depends on its seed (the logistic regression's does not: it is
fitted once)."""


def make_judge(name: str, dt: float, seed: int, config: JudgeConfig | None = None):
    """A fresh judge ``gru``, ``trees`` or ``logistic``."""
    config = config or JudgeConfig()
    if name == "gru":
        return GRUClassifier(dt, config.gru, seed)
    if name == "trees":
        return TreesClassifier(dt, config.trees, seed)
    if name == "logistic":
        return LogisticClassifier(dt, seed)
    raise ValueError(f"unknown judge {name!r}, expected one of {STYLE_JUDGES}")


def summarize(scores: Sequence[float]) -> dict:
    """``{"scores": [...], "mean", "std"}`` over seeds (sample std; 0 for one score)."""
    values = np.asarray(scores, dtype=np.float64)
    std = float(values.std(ddof=1)) if values.size > 1 else 0.0
    return {"scores": [float(v) for v in values], "mean": float(values.mean()), "std": std}


def balanced(
    a: Sequence[np.ndarray], b: Sequence[np.ndarray], seed: int
) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """``a`` and ``b`` with the larger randomly subsampled (seeded, order kept) to the
    smaller's count."""
    rng = np.random.default_rng(seed)
    count = min(len(a), len(b))

    def take(items: Sequence[np.ndarray]) -> list[np.ndarray]:
        if len(items) == count:
            return list(items)
        return [items[i] for i in np.sort(rng.choice(len(items), count, replace=False))]

    return take(a), take(b)


def _two_class(real: Sequence[np.ndarray], fake: Sequence[np.ndarray]):
    """Series and labels (real 1, synthetic 0)."""
    return [*real, *fake], np.concatenate([np.ones(len(real), int), np.zeros(len(fake), int)])


def discriminative_score(
    name: str,
    seed: int,
    real_fit: Sequence[np.ndarray],
    fake_fit: Sequence[np.ndarray],
    real_score: Sequence[np.ndarray],
    fake_score: Sequence[np.ndarray],
    dt: float,
    config: JudgeConfig | None = None,
) -> float:
    """One judge's discriminative score ``|accuracy - 0.5|`` (see ``discriminative_scores``)."""
    fit_series, fit_labels = _two_class(*balanced(real_fit, fake_fit, seed))
    score_series, score_labels = _two_class(*balanced(real_score, fake_score, seed + 1))
    judge = make_judge(name, dt, seed, config).fit(fit_series, fit_labels)
    return abs(judge.score(score_series, score_labels) - 0.5)


def discriminative_scores(
    real_fit: Sequence[np.ndarray],
    fake_fit: Sequence[np.ndarray],
    real_score: Sequence[np.ndarray],
    fake_score: Sequence[np.ndarray],
    dt: float,
    seeds: Sequence[int] = (0, 1, 2),
    config: JudgeConfig | None = None,
    judges: Sequence[str] = DISCRIMINATIVE_JUDGES,
) -> dict:
    """Post-hoc discriminative scores: each judge, once per seed, learns real (label 1)
    against synthetic on ``real_fit`` / ``fake_fit`` and is scored on the held-out
    ``real_score`` / ``fake_score``; both pairs are first balanced (``balanced``, seeded by
    the judge's seed). Score ``|accuracy - 0.5|``: 0 when the judge cannot tell, 0.5 when
    it always can.

    Returns:
        ``{judge: {"scores": [per seed], "mean", "std"}, ..., "worst": max of the means,
        "worst_judge": its name}`` (``summarize_discriminative``).
    """
    scores = {
        name: [
            discriminative_score(name, s, real_fit, fake_fit, real_score, fake_score, dt, config)
            for s in seeds
        ]
        for name in judges
    }
    return summarize_discriminative(scores)


def summarize_discriminative(scores: dict[str, Sequence[float]]) -> dict:
    """Per-judge scores over seeds as ``summarize`` dicts, plus the worst judge's mean."""
    result: dict = {name: summarize(values) for name, values in scores.items()}
    worst = max(scores, key=lambda name: result[name]["mean"])
    result["worst"] = result[worst]["mean"]
    result["worst_judge"] = worst
    return result


def seeds_of(name: str, seeds: Sequence[int]) -> list[int]:
    """The seeds a judge is fitted with: all of them, or the first for an unseeded one."""
    return list(seeds) if SEEDED[name] else list(seeds)[:1]


def fit_style_judges(
    series: Sequence[np.ndarray],
    labels: np.ndarray,
    dt: float,
    seeds: Sequence[int] = (0, 1, 2),
    config: JudgeConfig | None = None,
    judges: Sequence[str] = STYLE_JUDGES,
) -> dict[str, list]:
    """Style classifiers (label 1 careful) fitted on ``series``: per judge, one per seed
    (one in all for the seed-independent logistic regression)."""
    return {
        name: [make_judge(name, dt, s, config).fit(series, labels) for s in seeds_of(name, seeds)]
        for name in judges
    }


def tstr_accuracy(
    name: str,
    seed: int,
    fake_fit: Sequence[np.ndarray],
    fake_fit_labels: np.ndarray,
    real_score: Sequence[np.ndarray],
    real_score_labels: np.ndarray,
    dt: float,
    config: JudgeConfig | None = None,
) -> float:
    """Train on synthetic, test on real: a style judge fitted on the synthetic movements
    and the styles they were asked for, its accuracy on held-out real movements."""
    judge = make_judge(name, dt, seed, config).fit(fake_fit, fake_fit_labels)
    return judge.score(real_score, real_score_labels)


def style_scores(
    real_judges: dict[str, list],
    real_score: Sequence[np.ndarray],
    real_score_labels: np.ndarray,
    fake_fit: Sequence[np.ndarray],
    fake_fit_labels: np.ndarray,
    fake_score: Sequence[np.ndarray],
    fake_score_labels: np.ndarray,
    dt: float,
    seeds: Sequence[int] = (0, 1, 2),
    config: JudgeConfig | None = None,
) -> dict:
    """Style fidelity and train-on-synthetic-test-on-real (TSTR), per judge.

    Args:
        real_judges: ``fit_style_judges`` on the real training movements.
        real_score, real_score_labels: held-out real movements and their styles.
        fake_fit, fake_fit_labels: a synthetic draw and the styles it was asked for, to
            train the TSTR judges on.
        fake_score, fake_score_labels: a second, independent synthetic draw.

    Returns:
        per judge ``summarize_style`` of: fidelity, the accuracy of the real-trained
        judge on ``fake_score``; reference (TRTR), its accuracy on ``real_score``; tstr,
        a judge trained on ``fake_fit`` scored on ``real_score``.
    """
    result = {}
    for name, fitted in real_judges.items():
        tstr = [
            tstr_accuracy(
                name, s, fake_fit, fake_fit_labels, real_score, real_score_labels, dt, config
            )
            for s in seeds_of(name, seeds)
        ]
        result[name] = summarize_style(
            fidelity=[j.score(fake_score, fake_score_labels) for j in fitted],
            reference=[j.score(real_score, real_score_labels) for j in fitted],
            tstr=tstr,
        )
    return result


def summarize_style(
    fidelity: Sequence[float], reference: Sequence[float], tstr: Sequence[float]
) -> dict:
    """``summarize`` dicts of one style judge's per-seed accuracies and of the TSTR gap
    ``reference - tstr`` (paired by seed)."""
    return {
        "fidelity": summarize(fidelity),
        "reference": summarize(reference),
        "tstr": summarize(tstr),
        "tstr_gap": summarize(np.subtract(reference, tstr)),
    }
