"""Training of the flow-matching model (``generative.flow_model``).

One phase: minibatches of training movements, a fresh noise series and flow time per
movement, the masked flow-matching loss, Adam with a linearly decaying learning rate, and
an exponential moving average of the weights (the field that is sampled, and the one kept
at the end of the schedule). Every ``validate_every`` steps the averaged field's
flow-matching loss on the *validation* movements, with noise and flow times fixed once,
is recorded. It is a diagnostic, not a stopping rule: it is lowest around steps 2000 to
3500 of 6000, while the samples' texture (roughness, jerk, peak counts) keeps improving
until the end; the recipe (steps, sizes, ODE steps, flow-time density) was chosen with
quick judges on the validation split (README, "Models"), and the test split is never seen. Every
random draw comes from a generator seeded by ``FlowTrainConfig.seed``; one torch thread
makes a run bit for bit repeatable on one machine.

The checkpoint (format ``gesto-flow/1``) stores the configs, the normalization, the length
model, the dataset's hash and split, the losses, the carefulness classifier, the peak
calibration (``generative.amplitude``, fitted on the training movements and the finished
field's own draws) and the weights, and is written atomically by
``generative.checkpoint.save_checkpoint``.
"""

from __future__ import annotations

import copy
import platform
import time
from dataclasses import asdict, dataclass, field, replace

import numpy as np
import torch
from tqdm import tqdm

from gesto.generative.amplitude import MIN_MOVEMENTS, fit_calibration
from gesto.generative.classifier import fit_classifier
from gesto.generative.dataset import Dataset
from gesto.generative.errors import InvalidDataset
from gesto.generative.flow_model import (
    FLOW_FORMAT,
    FlowConfig,
    FlowNormalization,
    LengthModel,
    VelocityField,
    flow_matching_loss,
    init_weights,
)
from gesto.generative.profile import STYLES
from gesto.generative.splits import check_trainable, split_dataset
from gesto.generative.train import linear_decay


@dataclass(frozen=True)
class FlowTrainConfig:
    """Training settings. ``seed`` fixes weights, batches and noise; ``split_seed`` the
    split, so that runs with other seeds are scored on the same movements.
    ``label_dropout``: the share of each batch trained with the "no label" embedding, which
    classifier-free guidance (``FlowConfig.guidance``) needs (Ho and Salimans 2022)."""

    seed: int = 0
    split_seed: int = 0
    validation_fraction: float = 0.2
    test_fraction: float = 0.2
    steps: int = 6000
    batch_size: int = 128
    lr: float = 1e-3
    final_lr_fraction: float = 0.1
    ema_decay: float = 0.995
    late_time_power: float = 3.0
    label_dropout: float = 0.1
    validate_every: int = 250
    validation_draws: int = 8
    pad_margin: int = 4
    threads: int = 1


@dataclass
class FlowLosses:
    """Training loss per ``validate_every`` steps (mean over them) and the averaged
    field's validation loss at the same steps."""

    steps: list[int] = field(default_factory=list)
    train: list[float] = field(default_factory=list)
    validation: list[float] = field(default_factory=list)


def _tensors(speeds: list[np.ndarray], normalization: FlowNormalization):
    """(N, T) float32 normalized series, zero after each movement, and (N,) lengths."""
    x = torch.zeros(len(speeds), normalization.max_len)
    lengths = torch.tensor([len(v) for v in speeds], dtype=torch.long)
    for i, speed in enumerate(speeds):
        x[i, : len(speed)] = torch.from_numpy(normalization.encode(speed).astype(np.float32))
    return x, lengths


def _carefulness(styles: list[str]) -> torch.Tensor:
    return torch.tensor([float(STYLES.index(style)) for style in styles])


def train_flow(
    dataset: Dataset,
    model_config: FlowConfig | None = None,
    train_config: FlowTrainConfig | None = None,
    progress: bool = True,
) -> dict:
    """Train on ``dataset``'s training split and return the checkpoint dict.

    ``model_config.max_len`` is replaced by the longest training movement plus
    ``train_config.pad_margin`` samples. ``progress`` shows a tqdm bar on stderr.
    """
    train_config = train_config or FlowTrainConfig()
    check_trainable(dataset)
    started = time.perf_counter()
    threads = torch.get_num_threads()
    torch.set_num_threads(max(1, train_config.threads))
    try:
        # Dropout draws from torch's global generator: seed it too, in a forked state so
        # that the caller's random numbers are left as they were.
        with torch.random.fork_rng():
            torch.manual_seed(train_config.seed)
            checkpoint = _train(dataset, model_config or FlowConfig(), train_config, progress)
    finally:
        torch.set_num_threads(threads)
    checkpoint["train_seconds"] = time.perf_counter() - started
    return checkpoint


def _train(
    dataset: Dataset, model_config: FlowConfig, train_config: FlowTrainConfig, progress: bool
) -> dict:
    split = split_dataset(
        dataset,
        train_config.validation_fraction,
        train_config.test_fraction,
        train_config.split_seed,
    )
    train_set, validation_set = dataset.subset(split.train), dataset.subset(split.validation)
    if not len(validation_set):
        raise InvalidDataset(f"{dataset.path}: the validation split is empty: too few movements")
    speeds = [m.resampled(dataset.dt) for m in train_set]
    styles = [m.style for m in train_set]
    validation_speeds = [m.resampled(dataset.dt) for m in validation_set]
    scale = float(max(s.max() for s in speeds))
    roots = np.concatenate([np.sqrt(s / scale) for s in speeds])
    max_len = max(len(s) for s in speeds) + train_config.pad_margin
    normalization = FlowNormalization(
        dt=dataset.dt,
        speed_scale=scale,
        max_len=max_len,
        mean=float(roots.mean()),
        std=float(roots.std()),
    )
    config = replace(model_config, max_len=max_len)
    # Validation movements longer than the padded length are cut: the field cannot say more.
    validation_speeds = [v[:max_len] for v in validation_speeds]
    x, lengths = _tensors(speeds, normalization)  # (N, T), (N,)
    c = _carefulness(styles)
    xv, lengths_v = _tensors(validation_speeds, normalization)
    cv = _carefulness([m.style for m in validation_set])
    generator = torch.Generator().manual_seed(train_config.seed)
    field_ = VelocityField(config)
    init_weights(field_, generator)
    average = copy.deepcopy(field_).requires_grad_(False).eval()
    # Fixed noise and flow times for the validation loss, so snapshots compare like with like.
    fixed = [
        (torch.randn(xv.shape, generator=generator), torch.rand(len(xv), generator=generator))
        for _ in range(train_config.validation_draws)
    ]
    optimizer = torch.optim.Adam(field_.parameters(), lr=train_config.lr)
    schedule = linear_decay(optimizer, train_config.steps, train_config.final_lr_fraction)
    losses = FlowLosses()
    running = 0.0
    bar = tqdm(range(train_config.steps), desc="flow", disable=not progress, unit="step")
    for step in bar:
        index = torch.randint(len(x), (train_config.batch_size,), generator=generator)
        noise = torch.randn(len(index), config.max_len, generator=generator)
        # Flow times drawn with density proportional to tau ** (power - 1): more of the
        # training near tau = 1, where the sample-to-sample texture is decided.
        tau = torch.rand(len(index), generator=generator) ** (1.0 / train_config.late_time_power)
        unlabelled = None
        if train_config.label_dropout > 0.0:
            unlabelled = torch.rand(len(index), generator=generator) < train_config.label_dropout
        loss = flow_matching_loss(
            field_, x[index], lengths[index], c[index], noise, tau, unlabelled
        )
        optimizer.zero_grad()
        loss.backward()
        optimizer.step()
        schedule.step()
        with torch.no_grad():
            for mean, current in zip(average.parameters(), field_.parameters(), strict=True):
                mean.lerp_(current, 1.0 - train_config.ema_decay)
        running += loss.item()
        done = step + 1
        if done % train_config.validate_every == 0 or done == train_config.steps:
            with torch.no_grad():
                value = float(
                    np.mean(
                        [
                            flow_matching_loss(average, xv, lengths_v, cv, noise_v, tau_v).item()
                            for noise_v, tau_v in fixed
                        ]
                    )
                )
            count = done - (losses.steps[-1] if losses.steps else 0)
            losses.steps.append(done)
            losses.train.append(running / count)
            losses.validation.append(value)
            running = 0.0
            bar.set_postfix(train=f"{losses.train[-1]:.4f}", validation=f"{value:.4f}")
    durations: dict[str, list[float]] = {style: [] for style in STYLES}
    for speed, style in zip(speeds, styles, strict=True):
        durations[style].append((len(speed) - 1) * dataset.dt)
    checkpoint = {
        "format": FLOW_FORMAT,
        "model_config": asdict(config),
        "train_config": asdict(train_config),
        "normalization": asdict(normalization),
        "length_model": {
            style: list(values)
            for style, values in zip(STYLES, LengthModel.fit(durations).log_durations, strict=True)
        },
        "dataset": split.record(dataset),
        "losses": asdict(losses),
        "classifier": fit_classifier(speeds, styles, dataset.dt),
        "versions": {"torch": str(torch.__version__), "python": platform.python_version()},
        "state": {"field": average.state_dict()},
    }
    amplitude = fit_amplitude(checkpoint, speeds, styles)
    if amplitude is not None:
        checkpoint["amplitude"] = amplitude
    return checkpoint


def fit_amplitude(checkpoint: dict, speeds: list[np.ndarray], styles: list[str]) -> dict | None:
    """The ``"amplitude"`` entry of a flow checkpoint (``generative.amplitude``): the peak
    models of the training movements ``speeds`` (with their ``styles``) and of the
    checkpoint's sampler with its own sampling settings and no calibration; None when a
    style has fewer than ``MIN_MOVEMENTS`` of them."""
    from gesto.generative.sample import Sampler  # the sampler reads checkpoints this module writes

    if min(sum(style == s for style in styles) for s in STYLES) < MIN_MOVEMENTS:
        return None
    uncalibrated = {key: value for key, value in checkpoint.items() if key != "amplitude"}
    sampler = Sampler(uncalibrated)
    dt = checkpoint["normalization"]["dt"]
    return fit_calibration(sampler.sample_arrays, speeds, styles, dt).to_dict()


def recalibrate(checkpoint: dict, dataset: Dataset) -> dict:
    """``checkpoint`` (not modified) with its ``"amplitude"`` entry refitted on
    ``dataset``'s training movements of the checkpoint's split, for its current sampling
    settings: after ``recipes.with_default_sampling`` or for a checkpoint from before the
    calibration (and without one when a style has fewer than ``MIN_MOVEMENTS``)."""
    if checkpoint["dataset"]["sha256"] != dataset.sha256:
        raise InvalidDataset(
            f"{dataset.path} is not the dataset the checkpoint was trained on (SHA-256 "
            f"{dataset.sha256[:12]}..., the checkpoint's {checkpoint['dataset']['sha256'][:12]}...)"
        )
    train_set = dataset.subset(checkpoint["dataset"]["train_ids"])
    speeds = [m.resampled(dataset.dt) for m in train_set]
    styles = [m.style for m in train_set]
    amplitude = fit_amplitude(checkpoint, speeds, styles)
    if amplitude is None:
        return {key: value for key, value in checkpoint.items() if key != "amplitude"}
    return {**checkpoint, "amplitude": amplitude}
