"""The paper's networks: encoder, decoder, generator and discriminator, and the
training-only posterior that pairs generated with real embeddings.

Separate ``nn.Module``s sharing one ``ModelConfig``; the losses that tie them together
live in ``generative.train``. Shapes: B batch, T time steps (``max_len``), C input
channels, H LSTM width, E embedding width, Z noise width, L label width.

A movement enters as a padded, normalized series of two channels (see
``generative.train.to_tensors`` and ``generative.checkpoint.Normalization``): the
square root of the speed over the training set's peak speed, and an *active* indicator,
1 while the movement lasts and 0 in the padding. The indicator is our addition to the
paper: it lets the decoder say where a variable-length movement ends, so sampled
profiles are trimmed at a learned length instead of at a speed threshold.

Conditioning is a carefulness ``c`` in [0, 1] per sequence: the label embedding is
``(1 - c) * e_not_careful + c * e_careful``. Labels 0 and 1 are the paper's two classes;
values between blend them (our extension).
"""

from __future__ import annotations

from dataclasses import dataclass

import torch
from torch import nn


@dataclass(frozen=True)
class ModelConfig:
    """Sizes of the networks. ``max_len`` is the padded length T in samples (training
    sets it to the longest training movement plus a margin); ``noise_correlation`` is
    the share of the noise series held over time (see ``draw_noise``)."""

    max_len: int = 64
    channels: int = 2
    hidden: int = 32
    embedding: int = 16
    noise: int = 16
    label: int = 8
    noise_correlation: float = 1.0
    generator_hidden: int | None = 64  # the generator's LSTM width; None: ``hidden``
    minibatch_std: bool = True  # the discriminator also sees the batch's spread


def draw_noise(n: int, config: ModelConfig, generator: torch.Generator) -> torch.Tensor:
    """The generator's noise series z, (n, T, Z), every entry in (0, 1).

    Uniform as in TimeGAN: with zero-mean noise the product ``z * label`` would carry the
    label only in its variance (the sign of an embedding is invisible in ``z * e`` when z
    is symmetric); positive noise also shifts the mean. Each series is ``rho u + (1 - rho)
    e_t``: one latent ``u`` per series, held over time, which carries the movement, and a
    fresh ``e_t`` per step (rho = ``noise_correlation``). ``u`` is a standard normal draw
    through the normal CDF, so that ``noise_from_latent`` can put a posterior sample in
    its place.
    """
    latent = torch.randn(n, config.noise, generator=generator)  # (n, Z)
    return noise_from_latent(latent, config, generator)


def noise_from_latent(
    latent: torch.Tensor, config: ModelConfig, generator: torch.Generator
) -> torch.Tensor:
    """The noise series (B, T, Z) of latent vectors (B, Z) in the standard normal space:
    ``rho ndtr(latent)`` held over time plus ``(1 - rho)`` fresh uniform noise per step."""
    rho = config.noise_correlation
    held = torch.special.ndtr(latent)[:, None, :]  # (B, 1, Z)
    fresh = torch.rand(len(latent), config.max_len, config.noise, generator=generator)
    return rho * held + (1.0 - rho) * fresh  # (B, T, Z)


def blend(table: torch.Tensor, carefulness: torch.Tensor) -> torch.Tensor:
    """Label embedding for carefulness c: ``(1 - c) * table[0] + c * table[1]``.

    Args:
        table: (2, W), row 0 not careful, row 1 careful.
        carefulness: (B,) in [0, 1].

    Returns:
        (B, W).
    """
    c = carefulness.to(table.dtype)[:, None]  # (B, 1)
    return (1.0 - c) * table[0] + c * table[1]


class Encoder(nn.Module):
    """Series to embeddings: one LSTM layer and a sigmoid read-out."""

    def __init__(self, config: ModelConfig) -> None:
        super().__init__()
        self.lstm = nn.LSTM(config.channels, config.hidden, batch_first=True)
        self.out = nn.Linear(config.hidden, config.embedding)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """(B, T, C) normalized series -> (B, T, E) embeddings in (0, 1)."""
        y, _ = self.lstm(x)  # (B, T, H)
        return torch.sigmoid(self.out(y))


class Decoder(nn.Module):
    """Embeddings to series: one LSTM layer; speed through a sigmoid (non-negative),
    the active indicator as a logit."""

    def __init__(self, config: ModelConfig) -> None:
        super().__init__()
        self.lstm = nn.LSTM(config.embedding, config.hidden, batch_first=True)
        self.out = nn.Linear(config.hidden, 2)

    def forward(self, h: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """(B, T, E) -> normalized speed (B, T) in (0, 1), active logits (B, T)."""
        y, _ = self.lstm(h)  # (B, T, H)
        out = self.out(y)  # (B, T, 2)
        return torch.sigmoid(out[..., 0]), out[..., 1]


class Generator(nn.Module):
    """Noise series and carefulness to embeddings, as in the paper: the label embedding
    (size Z) multiplies the noise at every step, one LSTM layer, a sigmoid read-out."""

    def __init__(self, config: ModelConfig) -> None:
        super().__init__()
        hidden = config.generator_hidden or config.hidden
        self.config = config
        self.labels = nn.Parameter(torch.empty(2, config.noise))
        self.lstm = nn.LSTM(config.noise, hidden, batch_first=True)
        self.out = nn.Linear(hidden, config.embedding)

    def forward(self, z: torch.Tensor, carefulness: torch.Tensor) -> torch.Tensor:
        """z (B, T, Z) from ``draw_noise``, carefulness (B,) -> embeddings (B, T, E)."""
        label = blend(self.labels, carefulness)  # (B, Z)
        y, _ = self.lstm(z * label[:, None, :])  # (B, T, H)
        return torch.sigmoid(self.out(y))


class Discriminator(nn.Module):
    """Embeddings and label to one realness logit per sequence: the label embedding is
    concatenated to the embedding at every step, one LSTM layer, and a linear read-out
    of the LSTM outputs' mean and maximum over time. (Pooling over the whole sequence
    learns much faster than per-step logits, most of which see only a prefix.)"""

    def __init__(self, config: ModelConfig) -> None:
        super().__init__()
        self.labels = nn.Parameter(torch.empty(2, config.label))
        self.minibatch_std = config.minibatch_std
        self.lstm = nn.LSTM(config.embedding + config.label, config.hidden, batch_first=True)
        self.out = nn.Linear(2 * config.hidden + int(config.minibatch_std), 1)

    def forward(self, h: torch.Tensor, carefulness: torch.Tensor) -> torch.Tensor:
        """h (B, T, E), carefulness (B,) -> logits (B,).

        With ``minibatch_std`` the read-out also gets the standard deviation of the pooled
        features over the batch, averaged to one number (Karras et al. 2018): a batch of
        too similar samples then looks fake, which counters a generator that covers only
        part of the real variety. Real and generated batches carry the same labels, so
        the statistic compares like with like."""
        label = blend(self.labels, carefulness)  # (B, L)
        label = label[:, None, :].expand(-1, h.shape[1], -1)  # (B, T, L)
        y, _ = self.lstm(torch.cat([h, label], dim=-1))  # (B, T, H)
        pooled = torch.cat([y.mean(1), y.amax(1)], dim=-1)  # (B, 2H)
        if self.minibatch_std:
            spread = pooled.std(0, correction=0).mean().expand(len(pooled), 1)  # (B, 1)
            pooled = torch.cat([pooled, spread], dim=-1)  # (B, 2H + 1)
        return self.out(pooled)[:, 0]


class StyleCritic(nn.Module):
    """Embeddings to a style logit (careful vs not careful), without the label: one LSTM
    layer and a read-out of its outputs' mean and maximum over time, like the
    discriminator's. Trained on real embeddings alongside the GAN and used in training
    only, as an auxiliary classifier (AC-GAN, Odena et al. 2017) that pushes generated
    movements to read as the requested style."""

    def __init__(self, config: ModelConfig) -> None:
        super().__init__()
        self.lstm = nn.LSTM(config.embedding, config.hidden, batch_first=True)
        self.out = nn.Linear(2 * config.hidden, 1)

    def forward(self, h: torch.Tensor) -> torch.Tensor:
        """h (B, T, E) -> logits of P(careful) (B,)."""
        y, _ = self.lstm(h)  # (B, T, H)
        return self.out(torch.cat([y.mean(1), y.amax(1)], dim=-1))[:, 0]


class Posterior(nn.Module):
    """A real movement to the latent that the generator should turn into its embeddings:
    q(z | x, y) as a diagonal Gaussian, one LSTM layer over the series with the label
    embedding at every step, read at the last (padded) step. Used in training only, to
    pair generated with real embeddings (see ``generative.train.reconstruction_loss``)."""

    def __init__(self, config: ModelConfig) -> None:
        super().__init__()
        self.labels = nn.Parameter(torch.empty(2, config.label))
        self.lstm = nn.LSTM(config.channels + config.label, config.hidden, batch_first=True)
        self.out = nn.Linear(config.hidden, 2 * config.noise)

    def forward(
        self, x: torch.Tensor, carefulness: torch.Tensor
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """x (B, T, C), carefulness (B,) -> mean (B, Z), log variance (B, Z)."""
        label = blend(self.labels, carefulness)[:, None, :].expand(-1, x.shape[1], -1)
        y, _ = self.lstm(torch.cat([x, label], dim=-1))  # (B, T, H)
        mean, log_variance = self.out(y[:, -1]).chunk(2, dim=-1)  # (B, Z) x2
        return mean, log_variance


def init_weights(module: nn.Module, generator: torch.Generator) -> None:
    """Weight initialization, in one place for all four networks.

    LSTM input weights Xavier, recurrent weights orthogonal, biases zero except the
    forget gate's at 1 (keeps memory early in training); label tables standard normal,
    so the two styles start apart.
    """
    for name, parameter in module.named_parameters():
        if name == "labels":
            with torch.no_grad():
                parameter.normal_(0.0, 1.0, generator=generator)
        elif "weight_ih" in name or (name.endswith("weight") and parameter.dim() == 2):
            nn.init.xavier_uniform_(parameter, generator=generator)
        elif "weight_hh" in name:
            for gate in parameter.data.chunk(4, dim=0):
                nn.init.orthogonal_(gate, generator=generator)
        elif "bias" in name:
            nn.init.zeros_(parameter)
            if "bias_ih" in name:
                hidden = parameter.shape[0] // 4
                with torch.no_grad():
                    parameter[hidden : 2 * hidden] = 1.0


@dataclass
class Networks:
    """The four networks built from one config."""

    config: ModelConfig
    encoder: Encoder
    decoder: Decoder
    generator: Generator
    discriminator: Discriminator
    posterior: Posterior

    @classmethod
    def build(cls, config: ModelConfig, seed: int) -> Networks:
        """Fresh networks; ``seed`` fixes every initial weight (through a local generator)."""
        generator = torch.Generator().manual_seed(seed)
        parts = [
            Encoder(config),
            Decoder(config),
            Generator(config),
            Discriminator(config),
            Posterior(config),
        ]
        for part in parts:
            init_weights(part, generator)
        return cls(config, *parts)

    def state_dict(self) -> dict[str, dict[str, torch.Tensor]]:
        return {name: getattr(self, name).state_dict() for name in self.names()}

    def load_state_dict(self, state: dict[str, dict[str, torch.Tensor]]) -> None:
        for name in self.names():
            getattr(self, name).load_state_dict(state[name])

    @staticmethod
    def names() -> tuple[str, ...]:
        return ("encoder", "decoder", "generator", "discriminator", "posterior")
