"""``Sampler``: speed profiles from a trained checkpoint of either model family.

``Sampler.load()`` reads the shipped checkpoint (the flow-matching model; the paper's GAN
is ``SHIPPED_CHECKPOINTS["cgan"]``); ``sample(style, n, seed)`` draws every random number
from a local ``torch.Generator`` seeded with ``seed`` (never the global RNG) and runs the
networks without gradients. The GAN's series end at their slowest sample among the last
few before the decoded *active* indicator falls below one half; the flow model's length
comes from its length model. For both, draws that do not start and end at rest are drawn
again, and for the flow model also those its ``StyleFilter`` reads as the other style;
the flow model's accepted draws are then scaled to the data's law of the peak speed given
the duration (``generative.amplitude``), when the checkpoint has that calibration. The
modules are put in eval mode once, at load, and never changed afterwards, so
concurrent calls from several threads are safe.
"""

from __future__ import annotations

import operator
from collections.abc import Callable
from dataclasses import dataclass
from functools import partial
from pathlib import Path

import numpy as np
import torch

from gesto.generative.amplitude import AmplitudeCalibration
from gesto.generative.checkpoint import (
    DEFAULT_CHECKPOINT,
    Normalization,
    field_from_checkpoint,
    load_checkpoint,
    networks_from_checkpoint,
)
from gesto.generative.classifier import CarefulnessClassifier
from gesto.generative.dataset import MIN_SAMPLES
from gesto.generative.errors import InvalidCheckpoint, InvalidSampleCount, InvalidSeed
from gesto.generative.flow_model import FLOW_FORMAT, FlowNormalization, LengthModel, draw_series
from gesto.generative.model import Networks, draw_noise
from gesto.generative.profile import STYLES, SpeedProfile, check_carefulness, check_style

END_WINDOW = 4
"""A profile ends at its slowest sample among this many before the active indicator drops."""
REST_LIMIT = 0.2
"""A profile starts and ends below this fraction of its peak speed (the recorded movements:
at most 0.18, median 0.06); draws that do not are drawn again."""
MAX_REDRAWS = 20
"""How many times a sample that is not at rest at both ends is drawn again (the share of
such draws is at most a few per cent, so the cap is never reached in practice)."""
MAX_SAMPLES = 10_000
"""Most profiles one call may ask for (bounds a request's memory, about 4 MB of noise)."""


def _bounded_integer(value: object, name: str, low: int, high: int, error: type) -> int:
    """``value`` as an int if it is an integer (not a bool) in [low, high], else ``error``."""
    if isinstance(value, bool):
        raise error(f"{name} {value!r} is not an integer")
    try:
        number = operator.index(value)
    except TypeError:
        raise error(f"{name} {value!r} is not an integer") from None
    if not low <= number <= high:
        raise error(f"{name} {number} is outside [{low}, {high}]")
    return number


def check_count(n: object) -> int:
    """``n`` if it is an integer in [1, MAX_SAMPLES], else ``InvalidSampleCount``."""
    return _bounded_integer(n, "n", 1, MAX_SAMPLES, InvalidSampleCount)


def check_seed(seed: object) -> int:
    """``seed`` if it is an integer in [0, 2**63), else ``InvalidSeed``."""
    return _bounded_integer(seed, "seed", 0, 2**63 - 1, InvalidSeed)


def _draw(nets: Networks, normalization: Normalization, carefulness: float, n: int,
          generator: torch.Generator) -> tuple[np.ndarray, np.ndarray]:
    """One pass of the networks: ``n`` padded samples and their lengths (see ``generate``)."""
    config = nets.config
    with torch.inference_mode():
        z = draw_noise(n, config, generator)  # (n, T, Z)
        c = torch.full((n,), carefulness)
        units, active_logits = nets.decoder(nets.generator(z, c))  # (n, T) x2
    speed = normalization.decode(units.numpy())
    inactive = active_logits.numpy() < 0.0  # P(active) < 1/2
    inactive[:, :MIN_SAMPLES] = False
    active_lengths = np.where(inactive.any(1), inactive.argmax(1), config.max_len)
    # End at the slowest of the last END_WINDOW active samples: where the indicator drops
    # a step late, the decoded speed can rise again just before it (a "hook"); human
    # movements are segmented at speed minima, and so are these.
    offsets = np.arange(-END_WINDOW, 0)  # (W,)
    last = np.maximum(active_lengths[:, None] + offsets[None, :], MIN_SAMPLES - 1)  # (n, W)
    tail = np.take_along_axis(speed, last, axis=1)  # (n, W)
    lengths = np.take_along_axis(last, tail.argmin(1)[:, None], axis=1)[:, 0] + 1
    speed[np.arange(config.max_len)[None, :] >= lengths[:, None]] = 0.0
    return speed, lengths


def at_rest(speed: np.ndarray, lengths: np.ndarray) -> np.ndarray:
    """(n,) bool: whether each padded sample (n, T) of ``lengths`` starts and ends below
    ``REST_LIMIT`` of its peak."""
    peak = speed.max(1)
    last = speed[np.arange(len(speed)), lengths - 1]
    return (speed[:, 0] < REST_LIMIT * peak) & (last < REST_LIMIT * peak)


Draw = Callable[[float, int, torch.Generator], tuple[np.ndarray, np.ndarray]]
"""(carefulness, n, generator) -> padded speed (n, T) [m/s] and lengths (n,): one pass of a
model family's networks."""


@dataclass(frozen=True)
class StyleFilter:
    """Rejects draws that read as the other style: at carefulness c, a draw is kept when the
    checkpoint's carefulness classifier (``generative.classifier``, fitted on the training
    movements) gives the nearer style a probability of at least ``threshold * |2c - 1|``
    (the full threshold for a plain style, nothing at c = 0.5, linear between, so that a
    sweep over c changes nothing abruptly).

    Why: the flow model's styles overlap more than the recorded ones (about 6 % of its
    samples of each style are classified as the other, against 2 to 4 % of real
    movements), and the style judges of the evaluation then score its style fidelity
    under 0.95; classifier-free guidance separated the styles only by distorting the
    not-careful time to peak. The filter is a rejection sampler on a classifier that is
    none of the evaluation's judges (its features are amplitude-free shape samples; the
    judges are a GRU on the series and trees and a logistic regression on kinematic
    features)."""

    classifier: CarefulnessClassifier
    threshold: float
    dt: float

    def accepts(self, speed: np.ndarray, lengths: np.ndarray, carefulness: float) -> np.ndarray:
        """(n,) bool for padded samples (n, T) of ``lengths`` drawn at ``carefulness``."""
        level = self.threshold * abs(2.0 * carefulness - 1.0)
        if level <= 0.0:
            return np.ones(len(speed), dtype=bool)
        careful = self.classifier.predict_proba_batch(speed, lengths, self.dt)
        return (careful if carefulness > 0.5 else 1.0 - careful) >= level


def redraw_until_accepted(
    draw: Draw,
    carefulness: float,
    n: int,
    generator: torch.Generator,
    style_filter: StyleFilter | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """``n`` samples of ``draw``, each one that does not start and end at rest (``at_rest``)
    or, with a ``style_filter``, that it rejects, drawn again from the same generator, up
    to ``MAX_REDRAWS`` times. The GAN sometimes ends a careful movement in the middle of a
    late corrective sub-movement, at 20 to 30 % of its peak, where every recorded movement
    comes to rest first. What the sampler returns is thus the model's distribution
    restricted to movements that start and end at rest (and read as their style).

    Returns:
        speed: (n, T) [m/s]; lengths: (n,) samples per profile.
    """
    speed, lengths = draw(carefulness, n, generator)
    check = np.arange(n)  # only redrawn rows can change their verdict
    for _ in range(MAX_REDRAWS):
        ok = at_rest(speed[check], lengths[check])
        if style_filter is not None and ok.any():
            ok[ok] = style_filter.accepts(speed[check[ok]], lengths[check[ok]], carefulness)
        check = check[~ok]
        if check.size == 0:
            break
        speed[check], lengths[check] = draw(carefulness, check.size, generator)
    return speed, lengths


def generate(
    nets: Networks,
    normalization: Normalization,
    carefulness: float,
    n: int,
    generator: torch.Generator,
) -> tuple[np.ndarray, np.ndarray]:
    """Draw ``n`` padded samples of the GAN at one carefulness: noise from ``generator``,
    the generator and decoder without gradients, the speed decoded to m/s and zeroed after
    each sample's end: the slowest of the ``END_WINDOW`` samples before the first step
    (from ``MIN_SAMPLES`` on) where P(active) < 1/2; redrawn until at rest
    (``redraw_until_accepted``).

    Returns:
        speed: (n, T) [m/s]; lengths: (n,) samples per profile.
    """
    return redraw_until_accepted(partial(_draw, nets, normalization), carefulness, n, generator)


def _family_draw(checkpoint: dict, path: str | Path) -> tuple[str, Draw, StyleFilter | None]:
    """The name of a checkpoint's model family, its one-pass draw and its style filter."""
    if checkpoint["format"] == FLOW_FORMAT:
        field = field_from_checkpoint(checkpoint, path)
        lengths = checkpoint["length_model"]
        quantiles = LengthModel(tuple(tuple(lengths[s]) for s in STYLES)).quantile_table()
        normalization = FlowNormalization(**checkpoint["normalization"])
        style_filter = None
        if field.config.style_filter > 0.0:
            style_filter = StyleFilter(
                CarefulnessClassifier(checkpoint["classifier"]),
                field.config.style_filter,
                normalization.dt,
            )
        return "flow", partial(draw_series, field, normalization, quantiles), style_filter
    nets = networks_from_checkpoint(checkpoint, path)
    return "cgan", partial(_draw, nets, Normalization(**checkpoint["normalization"])), None


def amplitude_calibration(checkpoint: dict, path: str | Path = "checkpoint"
                          ) -> AmplitudeCalibration | None:
    """A flow checkpoint's peak calibration when it has one and its sampling settings use it
    (checkpoints from before it have none and are sampled as they were)."""
    if checkpoint["format"] != FLOW_FORMAT or "amplitude" not in checkpoint:
        return None
    if not checkpoint["model_config"].get("amplitude_calibration", True):
        return None
    try:
        return AmplitudeCalibration.from_dict(checkpoint["amplitude"])
    except (KeyError, TypeError, ValueError) as error:
        raise InvalidCheckpoint(
            f"checkpoint {str(path)!r} has an unusable amplitude calibration: {error}"
        ) from None


class Sampler:
    """Draws speed profiles from the model of one checkpoint (flow-matching or GAN).

    Attributes:
        dt: sample period of the profiles [s] (the training data's: 1/22 s shipped).
        family: ``"flow"`` or ``"cgan"``.
        checkpoint_path: where it was loaded from.
        info: the checkpoint's metadata (configs, normalization, dataset, losses), no weights.
    """

    def __init__(self, checkpoint: dict, path: str | Path = "checkpoint") -> None:
        self.family, self._draw, self._style_filter = _family_draw(checkpoint, path)
        self._amplitude = amplitude_calibration(checkpoint, path)
        self.dt = float(checkpoint["normalization"]["dt"])
        self.checkpoint_path = str(path)
        self.info = {key: value for key, value in checkpoint.items() if key != "state"}

    @property
    def max_duration(self) -> float:
        """The longest profile this model draws [s]: its ``max_len`` samples."""
        return (int(self.info["model_config"]["max_len"]) - 1) * self.dt

    @classmethod
    def load(cls, path: str | Path | None = None) -> Sampler:
        """The sampler of a checkpoint file; the shipped checkpoint when ``path`` is None."""
        path = Path(DEFAULT_CHECKPOINT if path is None else path)
        return cls(load_checkpoint(path), path)

    def sample_arrays(self, carefulness: float, n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
        """Padded samples as arrays, for evaluation and benchmarks.

        Returns:
            speed: (n, T) [m/s], zero after each sample's length.
            lengths: (n,) samples in each profile, >= MIN_SAMPLES.
        """
        carefulness = check_carefulness(carefulness)
        n, seed = check_count(n), check_seed(seed)
        generator = torch.Generator().manual_seed(seed)
        speed, lengths = redraw_until_accepted(
            self._draw, carefulness, n, generator, self._style_filter
        )
        if self._amplitude is not None:
            speed = self._amplitude.apply(speed, lengths, self.dt, carefulness)
        return speed, lengths

    def sample(
        self, style: str | None, n: int, seed: int, carefulness: float | None = None
    ) -> list[SpeedProfile]:
        """``n`` speed profiles of a style, the same ones for the same arguments (at one
        torch thread count: its float32 kernels round differently with another, in the
        last bits; gesto's service and CLI run one thread per kernel,
        ``service.resources.single_threaded_kernels``).

        Args:
            style: ``careful`` or ``not_careful``; ignored when ``carefulness`` is given
                (then it may be None).
            n: how many, 1 to ``MAX_SAMPLES``.
            seed: integer in [0, 2**63); the noise comes from a generator seeded with it,
                so results do not depend on other calls or on the global RNG. The same
                seed gives the same noise at every carefulness, so a sweep over
                carefulness shows the same draw made more or less careful (except the
                draws that the style filter redraws at one carefulness and not at
                another).
            carefulness: optional c in [0, 1] (0 not careful, 1 careful) blending the two
                label embeddings. The profiles' ``style`` is then the nearer one
                (``careful`` for c >= 0.5).

        Returns:
            SpeedProfiles with ``dt = self.dt``, non-negative speed that starts and ends
            near rest, ``carefulness`` the value used (0.0 or 1.0 for a plain style).
        """
        if carefulness is None:
            c = float(STYLES.index(check_style(style)))
        else:
            c = check_carefulness(carefulness)
        style = STYLES[int(c >= 0.5)]
        speed, lengths = self.sample_arrays(c, n, seed)
        return [
            SpeedProfile(dt=self.dt, speed=row[:length], style=style, carefulness=c)
            for row, length in zip(speed, lengths, strict=True)
        ]
