"""Reference generators for the evaluation: what a model's scores are compared against.

Each has the interface ``generative.evaluate`` needs from a generator: ``dt`` [s] and
``sample_arrays(carefulness, n, seed) -> (speed (n, T) [m/s] zero-padded, lengths (n,))``,
the same draws for the same arguments. They only know the two styles: carefulness must
be 0 (not careful) or 1 (careful), and ``supports_carefulness`` is False so that the
evaluation skips the carefulness sweep for them.

* ``Replay``: training movements drawn with replacement. Indistinguishable from real data
  by construction, but every sample is a copy (novelty 0): the floor of the
  discriminative score and the ceiling of memorization.
* ``MinimumJerkBells``: a minimum-jerk bell (Flash & Hogan 1985) with the duration and
  peak speed of a training movement: right amplitude and timing, wrong shape (symmetric,
  perfectly smooth, starting and ending at exactly zero). What a judge must catch.
* ``Synthesizer``: the stand-in's own synthesizer (``generative.synthesize``) with fresh
  seeds: new movements from the very process that made the data, so the best any model
  can do on this stand-in (up to the participants, which are drawn anew).
"""

from __future__ import annotations

import functools
from collections.abc import Sequence

import numpy as np

from gesto.generative.dataset import Dataset
from gesto.generative.judges import pad
from gesto.generative.profile import STYLES

DEFAULT_SYNTHESIZER_SEED = 12345
"""Base seed of ``Synthesizer`` (the shipped data used seed 0)."""


def style_of(carefulness: float) -> str:
    """``not_careful`` for 0, ``careful`` for 1; ValueError otherwise (the baselines have
    no notion of an intermediate carefulness)."""
    if carefulness not in (0, 1):
        raise ValueError(f"carefulness {carefulness!r}: this baseline supports only 0 and 1")
    return STYLES[int(carefulness)]


def padded(series: Sequence[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """Series of different lengths as ``(speed (n, T), lengths (n,))``, T the longest."""
    return pad(series), np.array([len(s) for s in series], dtype=int)


def _per_style(dataset: Dataset, ids: Sequence[str], dt: float) -> dict[str, list[np.ndarray]]:
    """The movements with ``ids``, resampled to ``dt``, per style."""
    pools: dict[str, list[np.ndarray]] = {style: [] for style in STYLES}
    for movement in dataset.subset(list(ids)):
        pools[movement.style].append(movement.resampled(dt))
    return pools


class Replay:
    """Training movements, drawn uniformly with replacement (``numpy`` generator seeded
    with ``seed``) from the requested style."""

    supports_carefulness = False

    def __init__(self, dataset: Dataset, train_ids: Sequence[str], dt: float) -> None:
        self.dt = dt
        self._pools = _per_style(dataset, train_ids, dt)

    def sample_arrays(self, carefulness: float, n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
        pool = self._pools[style_of(carefulness)]
        picks = np.random.default_rng(seed).integers(len(pool), size=n)
        return padded([pool[i] for i in picks])


def minimum_jerk(duration: float, peak: float, dt: float) -> np.ndarray:
    """The minimum-jerk speed bell ``peak * (30 tau^2 - 60 tau^3 + 30 tau^4) / 1.875``,
    ``tau = t / duration``, at ``t = 0, dt, ...`` up to ``duration`` [s]: shape
    (round(duration / dt) + 1,), zero at both ends, ``peak`` [m/s] at the middle."""
    count = round(duration / dt) + 1
    tau = np.minimum(np.arange(count) * dt / duration, 1.0)
    return peak * (30 * tau**2 - 60 * tau**3 + 30 * tau**4) / 1.875


class MinimumJerkBells:
    """Minimum-jerk bells with the (duration, peak speed) pair of a training movement of
    the requested style, drawn with replacement (seeded): the real marginals and their
    coupling, none of the real shape."""

    supports_carefulness = False

    def __init__(self, dataset: Dataset, train_ids: Sequence[str], dt: float) -> None:
        self.dt = dt
        self._pairs = {
            style: [((len(s) - 1) * dt, float(s.max())) for s in pool]
            for style, pool in _per_style(dataset, train_ids, dt).items()
        }

    def sample_arrays(self, carefulness: float, n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
        pairs = self._pairs[style_of(carefulness)]
        picks = np.random.default_rng(seed).integers(len(pairs), size=n)
        return padded([minimum_jerk(*pairs[i], self.dt) for i in picks])


@functools.lru_cache(maxsize=4)
def _synthesized(seed: int, dt: float) -> dict[str, tuple[np.ndarray, ...]]:
    """The stand-in synthesized with ``seed``, resampled to ``dt``, per style (cached: one
    synthesis takes about a second)."""
    from gesto.generative.synthesize import synthesize_dataset

    pools: dict[str, list[np.ndarray]] = {style: [] for style in STYLES}
    for movement in synthesize_dataset(seed=seed):
        pools[movement.style].append(movement.resampled(dt))
    return {style: tuple(pool) for style, pool in pools.items()}


class Synthesizer:
    """Fresh movements of the stand-in's synthesizer.

    A call with ``seed`` synthesizes a whole stand-in dataset with seed ``self.seed + seed``
    and returns its movements of the requested style in a seeded random order, without
    replacement (cycling through new orders when more are asked for than the style has,
    about 500). Different call seeds thus give independent draws, with no movement shared
    between them: the evaluation's fit and score draws do not overlap.
    """

    supports_carefulness = False

    def __init__(self, seed: int = DEFAULT_SYNTHESIZER_SEED, dt: float = 1 / 22) -> None:
        self.seed = int(seed)
        self.dt = dt

    def sample_arrays(self, carefulness: float, n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
        pool = _synthesized(self.seed + int(seed), self.dt)[style_of(carefulness)]
        rng = np.random.default_rng(seed)
        order = np.concatenate([rng.permutation(len(pool)) for _ in range(-(-n // len(pool)))])[:n]
        return padded([pool[i] for i in order])


def baselines(dataset: Dataset, train_ids: Sequence[str], dt: float) -> dict[str, object]:
    """The three baselines by name: ``replay``, ``minimum_jerk``, ``synthesizer``."""
    return {
        "replay": Replay(dataset, train_ids, dt),
        "minimum_jerk": MinimumJerkBells(dataset, train_ids, dt),
        "synthesizer": Synthesizer(dt=dt),
    }
