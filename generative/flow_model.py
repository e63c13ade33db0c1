"""A conditional flow-matching model of speed series: the velocity field and the length model.

Why a second family beside the paper's LSTM autoencoder + GAN: under strong judges (a
2-layer GRU on the series, gradient-boosted trees on smoothness features) the GAN's
samples were told from recorded movements almost perfectly, because they were smoother
and less varied than the data. Flow matching (Lipman et al. 2023, "Flow Matching for
Generative Modeling", ICLR; rectified flow, Liu et al. 2023) regresses a velocity field
that carries Gaussian noise to the data along straight lines; it has no adversarial game
to collapse and matches the data's spread and texture, marker noise included. See the
README's generative section for the evaluation of both.

A movement of ``L`` samples is modelled as p(L | c) p(x | L, c):

* ``LengthModel``: per style, a Gaussian kernel density of the training movements' log
  durations (Silverman's bandwidth). A carefulness c between the styles takes, for one
  uniform draw u, ``exp((1 - c) Q_nc(u) + c Q_c(u))``: the same quantile of each style's
  distribution, blended, so that a sweep over c moves one draw monotonically.
* ``VelocityField``: an MLP on the whole padded series x (T values: the normalized square
  root of the speed, zero after the movement), the flow time tau, the blended label
  embedding, log L, and each step's phase ``t / (L - 1)`` (-1 after the end). The loss is
  masked to the movement's samples, so padding never matters.

Shapes: B batch, T ``max_len``. Sampling integrates dx/dtau = v(x, tau) from tau = 0
(standard normal) to 1 with ``ode_steps`` midpoint steps.

Classifier-free guidance (Ho and Salimans 2022): training replaces the label of a share
of each batch by a third, "no label" embedding, so that one field is both v(x | c) and
v(x); sampling may then use ``v_none + w (v_c - v_none)``, which with w > 1 separates the
styles more than the conditional field alone, in the ODE steps between ``guidance_from``
and ``guidance_until`` only (Kynkäänniemi et al. 2024, "Applying guidance in a limited
interval"). It is off by default (w = 1): it separated the styles only by distorting the
not-careful time to peak, and the sampler's style filter (``generative.sample.StyleFilter``,
``FlowConfig.style_filter``) does that job instead.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch
from torch import nn
from torch.nn import functional as F

from gesto.generative.dataset import MIN_SAMPLES
from gesto.generative.profile import STYLES

FLOW_FORMAT = "gesto-flow/1"


@dataclass(frozen=True)
class FlowConfig:
    """Sizes of the velocity field. ``max_len`` is the padded length T in samples (training
    sets it to the longest training movement plus a margin). ``guidance`` w is the
    classifier-free guidance weight of sampling: the field used is
    ``v_none + w (v_c - v_none)`` (w = 1: the conditional field alone; w > 1 moves a
    sample further from the other style), in the ODE steps that start at a flow time in
    [``guidance_from``, ``guidance_until``) only (guidance in a limited interval,
    Kynkäänniemi et al. 2024); the other steps use the conditional field.
    ``style_filter``: the threshold of the sampler's ``StyleFilter`` (0: none), which
    redraws samples that the checkpoint's carefulness classifier reads as the other style.
    ``amplitude_calibration``: whether the sampler scales each draw's peak speed to the
    data's law of the peak given the duration (``generative.amplitude``; the checkpoint's
    ``"amplitude"``). Guidance, the filter and the calibration are sampling settings
    (``SAMPLING_SETTINGS``): the trained weights do not depend on them."""

    max_len: int = 60
    hidden: int = 512
    layers: int = 4
    label: int = 16
    time_frequencies: int = 8
    ode_steps: int = 4
    dropout: float = 0.3
    guidance: float = 1.0
    guidance_from: float = 0.25
    guidance_until: float = 0.75
    style_filter: float = 0.7
    amplitude_calibration: bool = True


SAMPLING_SETTINGS = (
    "ode_steps", "guidance", "guidance_from", "guidance_until", "style_filter",
    "amplitude_calibration",
)
"""``FlowConfig`` fields that only sampling reads."""


@dataclass(frozen=True)
class FlowNormalization:
    """Speed v [m/s] enters as ``(sqrt(v / speed_scale) - mean) / std``: the square root
    spreads the near-rest samples (marker noise, a few per cent of the peak) that a linear
    scale squeezes against zero; mean and std are over the training movements' samples."""

    dt: float
    speed_scale: float
    max_len: int
    mean: float
    std: float

    def encode(self, speed: np.ndarray) -> np.ndarray:
        return (np.sqrt(np.asarray(speed) / self.speed_scale) - self.mean) / self.std

    def decode(self, units: np.ndarray) -> np.ndarray:
        root = np.clip(np.asarray(units, dtype=np.float64) * self.std + self.mean, 0.0, None)
        return root**2 * self.speed_scale


def _blend(table: torch.Tensor, carefulness: torch.Tensor) -> torch.Tensor:
    """(2, W) label table and (B,) carefulness -> (B, W): ``(1 - c) row 0 + c row 1``."""
    c = carefulness.to(table.dtype)[:, None]
    return (1.0 - c) * table[0] + c * table[1]


class VelocityField(nn.Module):
    """v(x, tau | c, L): (B, T) series, (B,) flow time, carefulness and length -> (B, T)."""

    def __init__(self, config: FlowConfig) -> None:
        super().__init__()
        t, h = config.max_len, config.hidden
        self.config = config
        # Rows: not careful, careful, and "no label" (classifier-free guidance).
        self.labels = nn.Parameter(torch.empty(3, config.label))
        self.register_buffer(
            "frequencies", torch.pi * torch.arange(1, config.time_frequencies + 1).float()
        )
        width = t + config.label + 2 * config.time_frequencies + 1 + t
        self.inp = nn.Linear(width, h)
        self.blocks = nn.ModuleList(nn.Linear(h, h) for _ in range(config.layers - 1))
        self.dropout = nn.Dropout(config.dropout)
        self.out = nn.Linear(h, t)

    def forward(
        self,
        x: torch.Tensor,
        tau: torch.Tensor,
        carefulness: torch.Tensor,
        lengths: torch.Tensor,
        unlabelled: torch.Tensor | None = None,
    ) -> torch.Tensor:
        """``unlabelled`` (B,) bool, optional: rows that get the "no label" embedding
        instead of their carefulness."""
        return self.velocity(x, tau, self.conditioning(carefulness, lengths, unlabelled))

    def conditioning(
        self,
        carefulness: torch.Tensor,
        lengths: torch.Tensor,
        unlabelled: torch.Tensor | None = None,
    ) -> torch.Tensor:
        """(B, H): the input layer's share of the label, log length and phase, bias
        included. It does not change along a sampling ODE, so sampling computes it once
        (``guided``) instead of at every step."""
        t, w = self.config.max_len, self.config.label
        label = _blend(self.labels[:2], carefulness)  # (B, W)
        if unlabelled is not None:
            label = torch.where(unlabelled[:, None], self.labels[2].expand_as(label), label)
        lengths = lengths.to(label.dtype)
        phase = torch.arange(t, dtype=label.dtype)[None, :] / (lengths[:, None] - 1.0)  # (B, T)
        phase = torch.where(phase <= 1.0, phase, -torch.ones_like(phase))
        rest = torch.cat([torch.log(lengths)[:, None] - 3.5, phase], dim=1)  # ~0: median length
        weight = self.inp.weight
        first = t + w + 2 * self.config.time_frequencies
        return (F.linear(label, weight[:, t:t + w]) + F.linear(rest, weight[:, first:])
                + self.inp.bias)

    def velocity(self, x: torch.Tensor, tau: torch.Tensor,
                 conditioning: torch.Tensor) -> torch.Tensor:
        """v for (B, T) series and (B,) flow times, given their ``conditioning``."""
        t, w = self.config.max_len, self.config.label
        angle = tau[:, None] * self.frequencies  # (B, F)
        weight = self.inp.weight
        y = (F.linear(x, weight[:, :t])
             + F.linear(torch.cat([torch.sin(angle), torch.cos(angle)], dim=1),
                        weight[:, t + w:t + w + 2 * self.config.time_frequencies])
             + conditioning)
        y = F.silu(y)  # (B, H)
        # The layers' weights called directly, and dropout only in training: sampling makes
        # eight passes per profile of ~10 kernels each, where nn.Module's call overhead was a
        # sixth to a fifth of a pass; the arithmetic is the same, kernel for kernel.
        training = self.training
        for block in self.blocks:
            # Residual: deeper fields train as easily as shallow ones.
            z = F.silu(F.linear(y, block.weight, block.bias))
            y = y + (self.dropout(z) if training else z)
        return F.linear(y, self.out.weight, self.out.bias)  # (B, T)


def init_weights(field: VelocityField, generator: torch.Generator) -> None:
    """Xavier weights, zero biases, label table standard normal; the read-out starts at
    zero so that the initial field is the zero velocity."""
    for name, parameter in field.named_parameters():
        with torch.no_grad():
            if name == "labels":
                parameter.normal_(0.0, 1.0, generator=generator)
            elif name.startswith("out."):
                parameter.zero_()
            elif name.endswith("weight"):
                nn.init.xavier_uniform_(parameter, generator=generator)
            else:
                parameter.zero_()


def mask(lengths: torch.Tensor, max_len: int) -> torch.Tensor:
    """(B,) lengths -> (B, T) float mask, 1 inside each movement."""
    return (torch.arange(max_len)[None, :] < lengths[:, None]).to(torch.float32)


def flow_matching_loss(
    field: VelocityField,
    x1: torch.Tensor,
    lengths: torch.Tensor,
    carefulness: torch.Tensor,
    x0: torch.Tensor,
    tau: torch.Tensor,
    unlabelled: torch.Tensor | None = None,
) -> torch.Tensor:
    """Conditional flow matching on the straight path x_tau = (1 - tau) x0 + tau x1: the
    mean squared error between v(x_tau) and x1 - x0 over the movements' samples.
    x1, x0 (B, T) data and noise, lengths and carefulness (B,), tau (B,) in [0, 1];
    ``unlabelled`` (B,) bool: rows trained without their label (label dropout)."""
    m = mask(lengths, field.config.max_len)  # (B, T)
    x_tau = (1.0 - tau[:, None]) * x0 + tau[:, None] * x1
    predicted = field(x_tau * m, tau, carefulness, lengths, unlabelled)
    return (((predicted - (x1 - x0)) ** 2) * m).sum() / m.sum()


@dataclass(frozen=True)
class LengthModel:
    """p(duration | style): a Gaussian kernel density of log durations [log s] per style.

    Attributes:
        log_durations: per style (``STYLES`` order), the training movements' log durations.
    """

    log_durations: tuple[tuple[float, ...], tuple[float, ...]]

    @classmethod
    def fit(cls, durations: dict[str, list[float]]) -> LengthModel:
        """From durations [s] per style."""
        return cls(tuple(tuple(float(np.log(d)) for d in durations[s]) for s in STYLES))

    def quantile_table(self, points: int = 1025) -> tuple[np.ndarray, np.ndarray]:
        """(2, P) log durations at the probabilities ``np.linspace(0, 1, P)`` of each style's
        kernel density, and those probabilities (P,); the extreme quantiles are cut at
        4 bandwidths beyond the data."""
        table = []
        levels = np.linspace(0.0, 1.0, points)
        for values in self.log_durations:
            data = np.asarray(values)
            bandwidth = 1.06 * data.std() * data.size ** (-1 / 5)  # Silverman
            grid = np.linspace(data.min() - 4 * bandwidth, data.max() + 4 * bandwidth, 4096)
            cdf = torch.special.ndtr(
                torch.from_numpy((grid[:, None] - data[None, :]) / bandwidth)
            ).numpy().mean(1)
            cdf = (cdf - cdf[0]) / (cdf[-1] - cdf[0])
            table.append(np.interp(levels, cdf, grid))
        return np.array(table), levels


def guided(
    field: VelocityField,
    carefulness: torch.Tensor,
    lengths: torch.Tensor,
    weight: float | None = None,
):
    """(x, tau) -> the sampling velocity at guidance weight w (``field.config.guidance``
    unless ``weight`` is given): the conditional field when w = 1, else
    ``v_none + w (v_c - v_none)`` with both halves in one batch."""
    w = field.config.guidance if weight is None else weight
    if w == 1.0:
        alone = field.conditioning(carefulness, lengths)
        return lambda x, tau: field.velocity(x, tau, alone)
    n = len(carefulness)
    unlabelled = torch.arange(2 * n) >= n
    both = field.conditioning(carefulness.repeat(2), lengths.repeat(2), unlabelled)

    def velocity(x: torch.Tensor, tau: torch.Tensor) -> torch.Tensor:
        v = field.velocity(x.repeat(2, 1), tau.repeat(2), both)
        return v[n:] + w * (v[:n] - v[n:])

    return velocity


def draw_series(
    field: VelocityField,
    normalization: FlowNormalization,
    quantiles: tuple[np.ndarray, np.ndarray],
    carefulness: float,
    n: int,
    generator: torch.Generator,
) -> tuple[np.ndarray, np.ndarray]:
    """``n`` padded samples at one carefulness: lengths from the length model, series by
    integrating the field from standard normal noise; every draw from ``generator``.

    Returns:
        speed: (n, T) [m/s], zero after each length; lengths: (n,) samples.
    """
    t_max, steps = field.config.max_len, field.config.ode_steps
    table, levels = quantiles
    u = torch.rand(n, generator=generator, dtype=torch.float64).numpy()  # (n,)
    log_duration = (1.0 - carefulness) * np.interp(u, levels, table[0]) + carefulness * np.interp(
        u, levels, table[1]
    )
    lengths = np.clip(
        np.rint(np.exp(log_duration) / normalization.dt).astype(np.int64) + 1, MIN_SAMPLES, t_max
    )
    with torch.inference_mode():
        x = torch.randn(n, t_max, generator=generator)  # (n, T)
        length_tensor = torch.from_numpy(lengths)
        m = mask(length_tensor, t_max)
        c = torch.full((n,), float(carefulness))
        config = field.config
        plain = guided(field, c, length_tensor, 1.0)
        with_guidance = plain if config.guidance == 1.0 else guided(field, c, length_tensor)
        for k in range(steps):
            inside = config.guidance_from <= k / steps < config.guidance_until
            velocity = with_guidance if inside else plain
            tau = torch.full((n,), k / steps)
            half = x + 0.5 / steps * velocity(x * m, tau)
            x = x + velocity(half * m, tau + 0.5 / steps) / steps
    speed = normalization.decode(x.numpy()) * m.numpy()
    return speed, lengths
