"""Training: the autoencoder first, then the conditional GAN on its embeddings.

Phase 1 (autoencoder): encoder and decoder learn to reconstruct the normalized, padded
series (speed and active indicator). Phase 2 (GAN): the encoder and decoder are frozen;
the generator learns to produce embedding sequences that the discriminator cannot tell
from the encoder's embeddings of real movements of the same style (``adversarial_loss``),
plus lambda = 100 times the paper's L2 term between generated and real embeddings, made
paired by an inference network (``paired_l2``), plus a KL term on that network.
Snapshots of the (weight-averaged) generator are scored on the training split
(``selection_score``) and the best is kept. The split into train, validation and test is
``generative.splits.split_dataset``'s, shared with the flow-matching model.

The losses are plain functions of the networks and tensors, so tests can call them. Every
random draw (split, batches, noise, initial weights) comes from generators seeded by
``TrainConfig.seed``. The checkpoint stores the configs, the normalization, the dataset's
hash and split, the losses, the carefulness classifier and the weights, and is written
atomically (temporary file, then ``os.replace``).
"""

from __future__ import annotations

import copy
import dataclasses
import math
import platform
import time
from dataclasses import asdict, dataclass, field

import numpy as np
import torch
import torch.nn.functional as F
from scipy.stats import ks_2samp
from tqdm import tqdm

from gesto.generative.checkpoint import CHECKPOINT_FORMAT, Normalization
from gesto.generative.classifier import CarefulnessClassifier, fit_classifier
from gesto.generative.dataset import Dataset
from gesto.generative.features import summary
from gesto.generative.model import (
    Decoder,
    Discriminator,
    Encoder,
    Generator,
    ModelConfig,
    Networks,
    Posterior,
    StyleCritic,
    draw_noise,
    init_weights,
    noise_from_latent,
)
from gesto.generative.profile import STYLES
from gesto.generative.sample import generate
from gesto.generative.splits import check_trainable, split_dataset


@dataclass(frozen=True)
class TrainConfig:
    """Training settings. ``seed`` fixes weights, batches and noise; ``split_seed`` the
    held-out movements, so that runs with other seeds are scored on the same ones. Epochs
    are passes over the training split; learning rates fall
    linearly over each phase to ``*final_lr_fraction`` of their start. Every
    ``select_every`` GAN epochs from ``select_from`` of the phase on (0 disables it), the
    averaged generator is scored by ``selection_score`` and the best one is kept."""

    seed: int = 0
    split_seed: int = 0
    validation_fraction: float = 0.2
    test_fraction: float = 0.2
    ae_epochs: int = 200
    ae_batch_size: int = 32
    ae_lr: float = 5e-3
    ae_final_lr_fraction: float = 0.05
    active_weight: float = 0.1
    gan_epochs: int = 300
    batch_size: int = 64
    generator_lr: float = 1e-3
    discriminator_lr: float = 2e-3
    final_lr_fraction: float = 0.1
    adam_betas: tuple[float, float] = (0.5, 0.9)
    l2_weight: float = 100.0
    l2_norm: bool = False
    kl_weight: float = 1.0
    style_weight: float = 0.0
    ema_decay: float = 0.998
    select_every: int = 10
    select_from: float = 0.3
    pad_margin: int = 4
    threads: int = 1


@dataclass
class Losses:
    """Per-epoch mean losses of both phases."""

    autoencoder: list[float] = field(default_factory=list)
    discriminator: list[float] = field(default_factory=list)
    generator_adversarial: list[float] = field(default_factory=list)
    generator_l2: list[float] = field(default_factory=list)
    generator_kl: list[float] = field(default_factory=list)
    generator_style: list[float] = field(default_factory=list)
    selection_epochs: list[int] = field(default_factory=list)
    selection_scores: list[float] = field(default_factory=list)
    selected_epoch: int | None = None


def to_tensors(
    speeds: list[np.ndarray], normalization: Normalization
) -> tuple[torch.Tensor, torch.Tensor]:
    """Padded network input and lengths.

    Args:
        speeds: per movement, speed [m/s] on the grid of period ``normalization.dt``.

    Returns:
        x: (N, T, 2) float32, channel 0 ``normalization.encode(speed)``, channel 1 active (1 inside
           the movement, 0 in the padding); movements longer than T are cut.
        lengths: (N,) int64.
    """
    n, t_max = len(speeds), normalization.max_len
    x = torch.zeros(n, t_max, 2)
    lengths = torch.zeros(n, dtype=torch.long)
    for i, speed in enumerate(speeds):
        length = min(len(speed), t_max)
        units = normalization.encode(speed[:length]).astype(np.float32)
        x[i, :length, 0] = torch.from_numpy(units)
        x[i, :length, 1] = 1.0
        lengths[i] = length
    return x, lengths


def autoencoder_loss(
    encoder: Encoder, decoder: Decoder, x: torch.Tensor, active_weight: float
) -> torch.Tensor:
    """Reconstruction loss of x (B, T, 2): MSE on the speed channel plus ``active_weight``
    times the binary cross-entropy of the active indicator."""
    speed, active_logits = decoder(encoder(x))  # (B, T), (B, T)
    mse = F.mse_loss(speed, x[..., 0])
    bce = F.binary_cross_entropy_with_logits(active_logits, x[..., 1])
    return mse + active_weight * bce


def discriminator_loss(
    discriminator: Discriminator,
    h_real: torch.Tensor,
    h_fake: torch.Tensor,
    carefulness: torch.Tensor,
) -> torch.Tensor:
    """The paper's GAN loss on D's side: -[log D(real, y) + log(1 - D(G(z, y), y))], as
    binary cross-entropy on logits. h_* (B, T, E), carefulness (B,)."""
    real = discriminator(h_real, carefulness)  # (B,)
    fake = discriminator(h_fake.detach(), carefulness)  # (B,)
    return F.binary_cross_entropy_with_logits(
        real, torch.ones_like(real)
    ) + F.binary_cross_entropy_with_logits(fake, torch.zeros_like(fake))


def paired_l2(
    posterior: Posterior,
    generator: Generator,
    x: torch.Tensor,
    h_real: torch.Tensor,
    carefulness: torch.Tensor,
    rng: torch.Generator,
    norm: bool = True,
) -> tuple[torch.Tensor, torch.Tensor]:
    """The paper's L2 term, made paired by an inference network.

    The paper's term is ``||x - G(z, y)||_2`` between generated embeddings and the
    encoder's embeddings of real movements. Between a random draw and an unrelated real
    movement its gradient pulls every sample to the class mean (for the squared form it
    is exactly 2 (G - mean h_real)) and, at lambda = 100, collapses the variety. Here the
    posterior encodes each real movement x (B, T, 2) into a latent z ~ q(z | x, y), the
    generator turns that z into embeddings, and the distance is to the encoder's
    embeddings ``h_real`` (B, T, E) of that same movement: the generator becomes the
    decoder of a conditional VAE on embedding sequences, trained jointly with the GAN
    (VAE-GAN, Larsen et al. 2016). With ``norm`` the distance is the paper's L2 norm per
    movement over all steps and channels, averaged over the batch; else the mean square.

    Returns:
        (l2, kl): kl is KL(q || N(0, I)), summed over latent dimensions, batch mean.
    """
    mean, log_variance = posterior(x, carefulness)  # (B, Z) x2
    latent = mean + torch.exp(0.5 * log_variance) * torch.randn(mean.shape, generator=rng)
    h_rec = generator(noise_from_latent(latent, generator.config, rng), carefulness)  # (B, T, E)
    difference = (h_rec - h_real).flatten(1)  # (B, T * E)
    l2 = difference.norm(dim=1).mean() if norm else difference.pow(2).mean()
    kl = 0.5 * (mean.pow(2) + log_variance.exp() - 1.0 - log_variance).sum(-1).mean()
    return l2, kl


def style_loss(critic: StyleCritic, h: torch.Tensor, carefulness: torch.Tensor) -> torch.Tensor:
    """Binary cross-entropy of the style critic's logits on embeddings h (B, T, E) against
    the carefulness (B,): the critic's loss on real embeddings, the generator's auxiliary
    loss on generated ones."""
    return F.binary_cross_entropy_with_logits(critic(h), carefulness)


def adversarial_loss(
    discriminator: Discriminator, h_fake: torch.Tensor, carefulness: torch.Tensor
) -> torch.Tensor:
    """The generator's side of the GAN loss, non-saturating: -log D(G(z, y), y).
    h_fake (B, T, E) generated from prior noise, carefulness (B,)."""
    fake = discriminator(h_fake, carefulness)  # (B,)
    return F.binary_cross_entropy_with_logits(fake, torch.ones_like(fake))


SUMMARY_KEYS = ("peak_speed", "duration", "time_to_peak_fraction")


def _summaries(speeds: list[np.ndarray], dt: float) -> np.ndarray:
    """(N, 3): peak speed [m/s], duration [s], time-to-peak fraction per profile."""
    rows = [summary(v, dt) for v in speeds]
    return np.array([[row[k] for k in SUMMARY_KEYS] for row in rows]).reshape(len(rows), 3)


def _style_summaries(
    speeds: list[np.ndarray], styles: list[str], dt: float
) -> dict[str, np.ndarray]:
    """Per style, ``_summaries`` of its movements."""
    return {
        style: _summaries([v for v, s in zip(speeds, styles, strict=True) if s == style], dt)
        for style in STYLES
    }


def selection_score(
    nets: Networks,
    normalization: Normalization,
    reference: dict[str, np.ndarray],
    classifier: dict,
    seed: int,
    n: int = 800,
) -> float:
    """How far the generator is from the training movements, for choosing among snapshots:
    the worst per-style KS statistic of peak speed, duration and time-to-peak fraction of
    ``n`` samples per style against ``reference`` (the training split's), plus the share
    of samples the carefulness classifier (fitted on the training split) puts in the other
    style. Lower is better; the noise is the same at every call (``seed``). It uses the
    training split only, never the held-out movements the evaluation scores on.
    """
    model = CarefulnessClassifier(classifier)
    worst, wrong = 0.0, 0.0
    for label, style in enumerate(STYLES):
        generator = torch.Generator().manual_seed(seed + 7919 * (label + 1))
        speed, lengths = generate(nets, normalization, float(label), n, generator)
        rows = [row[:length] for row, length in zip(speed, lengths, strict=True)]
        values = _summaries(rows, normalization.dt)
        gaps = [ks_2samp(values[:, k], reference[style][:, k]).statistic for k in range(3)]
        worst = max(worst, *(float(gap) for gap in gaps))
        wrong += np.mean([model.predict(v, normalization.dt) != style for v in rows]) / len(STYLES)
    return worst + float(wrong)


def linear_decay(
    optimizer: torch.optim.Optimizer, epochs: int, final_fraction: float
) -> torch.optim.lr_scheduler.LambdaLR:
    """Learning rate falling linearly from its start to ``final_fraction`` of it over
    ``epochs`` (stepped once per epoch)."""
    span = max(epochs - 1, 1)
    return torch.optim.lr_scheduler.LambdaLR(
        optimizer, lambda epoch: 1.0 - (1.0 - final_fraction) * min(epoch, span) / span
    )


def _batches(n: int, batch_size: int, generator: torch.Generator) -> list[torch.Tensor]:
    order = torch.randperm(n, generator=generator)
    return [order[i : i + batch_size] for i in range(0, n, batch_size)]


def train(
    dataset: Dataset,
    model_config: ModelConfig | None = None,
    train_config: TrainConfig | None = None,
    progress: bool = True,
) -> dict:
    """Train both phases on ``dataset``'s training split and return the checkpoint dict.

    ``model_config.max_len`` is replaced by the longest training movement plus
    ``train_config.pad_margin`` samples. ``progress`` shows tqdm bars on stderr.
    """
    train_config = train_config or TrainConfig()
    check_trainable(dataset)
    started = time.perf_counter()
    torch.set_num_threads(max(1, train_config.threads))
    split = split_dataset(
        dataset,
        train_config.validation_fraction,
        train_config.test_fraction,
        train_config.split_seed,
    )
    train_set = dataset.subset(split.train)
    speeds = [m.resampled(dataset.dt) for m in train_set]
    normalization = Normalization(
        dt=dataset.dt,
        speed_scale=float(max(s.max() for s in speeds)),
        max_len=max(len(s) for s in speeds) + train_config.pad_margin,
    )
    config = ModelConfig(
        **{**asdict(model_config or ModelConfig()), "max_len": normalization.max_len}
    )
    nets = Networks.build(config, train_config.seed)
    styles = [m.style for m in train_set]
    x, _ = to_tensors(speeds, normalization)  # (N, T, 2)
    carefulness = torch.tensor([float(STYLES.index(style)) for style in styles])  # (N,)
    generator = torch.Generator().manual_seed(train_config.seed + 1)
    losses = Losses()

    # Phase 1: autoencoder.
    parameters = [*nets.encoder.parameters(), *nets.decoder.parameters()]
    optimizer = torch.optim.Adam(parameters, lr=train_config.ae_lr)
    schedule = linear_decay(optimizer, train_config.ae_epochs, train_config.ae_final_lr_fraction)
    bar = tqdm(range(train_config.ae_epochs), desc="autoencoder", disable=not progress, unit="ep")
    for _ in bar:
        total = 0.0
        batches = _batches(len(x), train_config.ae_batch_size, generator)
        for index in batches:
            loss = autoencoder_loss(
                nets.encoder, nets.decoder, x[index], train_config.active_weight
            )
            optimizer.zero_grad()
            loss.backward()
            optimizer.step()
            total += loss.item()
        losses.autoencoder.append(total / len(batches))
        bar.set_postfix(loss=f"{losses.autoencoder[-1]:.5f}")
        schedule.step()

    autoencoder_seconds = time.perf_counter() - started

    # Phase 2: GAN on the frozen encoder's embeddings.
    for part in (nets.encoder, nets.decoder):
        part.requires_grad_(False)
    with torch.no_grad():
        h_all = nets.encoder(x)  # (N, T, E)
    g_parameters = [*nets.generator.parameters(), *nets.posterior.parameters()]
    g_optimizer = torch.optim.Adam(
        g_parameters, lr=train_config.generator_lr, betas=train_config.adam_betas
    )
    d_optimizer = torch.optim.Adam(
        nets.discriminator.parameters(),
        lr=train_config.discriminator_lr,
        betas=train_config.adam_betas,
    )
    optimizers = [g_optimizer, d_optimizer]
    critic = None
    if train_config.style_weight > 0:
        # Built only when used, from its own seed, so that runs without it stay the same.
        critic = StyleCritic(config)
        init_weights(critic, torch.Generator().manual_seed(train_config.seed + 2))
        c_optimizer = torch.optim.Adam(
            critic.parameters(), lr=train_config.discriminator_lr, betas=train_config.adam_betas
        )
        optimizers.append(c_optimizer)
    schedules = [
        linear_decay(optimizer, train_config.gan_epochs, train_config.final_lr_fraction)
        for optimizer in optimizers
    ]
    # Samples come from an exponential moving average of the generator's weights, which
    # smooths the oscillation of adversarial training (Yazici et al. 2019).
    average = copy.deepcopy(nets.generator).requires_grad_(False)
    sampling_nets = dataclasses.replace(nets, generator=average)
    classifier = fit_classifier(speeds, styles, dataset.dt)
    reference = _style_summaries(speeds, styles, dataset.dt)
    best_state, first_check = None, math.ceil(train_config.select_from * train_config.gan_epochs)
    bar = tqdm(range(train_config.gan_epochs), desc="gan", disable=not progress, unit="ep")
    for epoch in bar:
        sums = np.zeros(5)
        batches = _batches(len(x), train_config.batch_size, generator)
        for index in batches:
            h_real, c = h_all[index], carefulness[index]
            h_fake = nets.generator(draw_noise(len(index), config, generator), c)  # (B, T, E)
            d_loss = discriminator_loss(nets.discriminator, h_real, h_fake, c)
            d_optimizer.zero_grad()
            d_loss.backward()
            d_optimizer.step()
            style = torch.zeros(())
            if critic is not None:
                c_loss = style_loss(critic, h_real, c)
                c_optimizer.zero_grad()
                c_loss.backward()
                c_optimizer.step()
                style = style_loss(critic, h_fake, c)
            adversarial = adversarial_loss(nets.discriminator, h_fake, c)
            l2, kl = paired_l2(
                nets.posterior, nets.generator, x[index], h_real, c, generator, train_config.l2_norm
            )
            g_loss = (
                adversarial
                + train_config.l2_weight * l2
                + train_config.kl_weight * kl
                + train_config.style_weight * style
            )
            g_optimizer.zero_grad()
            g_loss.backward()
            g_optimizer.step()
            with torch.no_grad():
                for mean, current in zip(
                    average.parameters(), nets.generator.parameters(), strict=True
                ):
                    mean.lerp_(current, 1.0 - train_config.ema_decay)
            sums += (d_loss.item(), adversarial.item(), l2.item(), kl.item(), style.item())
        d_mean, adv_mean, l2_mean, kl_mean, style_mean = (float(v) for v in sums / len(batches))
        losses.discriminator.append(d_mean)
        losses.generator_adversarial.append(adv_mean)
        losses.generator_l2.append(l2_mean)
        losses.generator_kl.append(kl_mean)
        losses.generator_style.append(style_mean)
        for schedule in schedules:
            schedule.step()
        done = epoch + 1
        if (
            train_config.select_every > 0
            and done >= first_check
            and (done % train_config.select_every == 0 or done == train_config.gan_epochs)
        ):
            score = selection_score(
                sampling_nets, normalization, reference, classifier, train_config.seed
            )
            losses.selection_epochs.append(done)
            losses.selection_scores.append(score)
            if score < min(losses.selection_scores[:-1], default=math.inf):
                best_state = copy.deepcopy(average.state_dict())
                losses.selected_epoch = done
        bar.set_postfix(d=f"{d_mean:.3f}", adv=f"{adv_mean:.3f}", l2=f"{l2_mean:.4f}")
    if best_state is not None:
        average.load_state_dict(best_state)
    if train_config.gan_epochs > 0:
        nets.generator = average

    return {
        "format": CHECKPOINT_FORMAT,
        "model_config": asdict(config),
        "train_config": asdict(train_config),
        "normalization": asdict(normalization),
        "dataset": split.record(dataset),
        "losses": asdict(losses),
        "classifier": classifier,
        "train_seconds": time.perf_counter() - started,
        "autoencoder_seconds": autoencoder_seconds,
        "versions": {"torch": str(torch.__version__), "python": platform.python_version()},
        "state": nets.state_dict(),
    }
