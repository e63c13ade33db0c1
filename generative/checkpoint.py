"""Checkpoint files: the layout, an atomic writer, a validating reader.

Two model families have checkpoints: the paper's LSTM autoencoder + conditional GAN
(``"gesto-cgan/1"``, laid out below) and the flow-matching model (``"gesto-flow/1"``, see
``generative.flow_train``: the same keys, with ``length_model`` added, ``amplitude`` (the
peak calibration, ``generative.amplitude``; optional, absent in checkpoints from before it)
and the state of one velocity field). A checkpoint is a ``torch.save``d dict of plain Python
values and tensors, readable with ``weights_only=True`` (no pickled code):

* ``format``: ``"gesto-cgan/1"``;
* ``model_config``, ``train_config``: the dataclasses as dicts (nanoGPT style: the file
  alone rebuilds the networks);
* ``normalization``: ``dt`` [s], ``speed_scale`` [m/s], ``max_len`` [samples], ``power``;
* ``dataset``: file name, SHA-256 of its text, movement count, train and test ids;
* ``losses``: per-epoch training losses of both phases;
* ``classifier``: the carefulness classifier's parameters (``generative.classifier``);
* ``train_seconds``, ``versions``;
* ``state``: the four networks' state dicts.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch

from gesto.generative.errors import CheckpointNotFound, InvalidCheckpoint
from gesto.generative.flow_model import FLOW_FORMAT
from gesto.generative.model import ModelConfig, Networks

CHECKPOINT_FORMAT = "gesto-cgan/1"
SHIPPED_CHECKPOINTS = {
    "flow": Path(__file__).parent / "checkpoints" / "flow.pt",
    "cgan": Path(__file__).parent / "checkpoints" / "cgan.pt",
}
"""The shipped checkpoint of each model family."""
DEFAULT_CHECKPOINT = SHIPPED_CHECKPOINTS["flow"]
"""The flow-matching model: it passes the strong evaluation, the GAN does not (README)."""


@dataclass(frozen=True)
class Normalization:
    """How speeds become network inputs and back.

    A speed v [m/s] on the grid of period ``dt`` [s] enters as ``(v / speed_scale) **
    power``, zero-padded to ``max_len`` samples; ``speed_scale`` [m/s] is the training
    split's peak speed. ``power`` 1/2 spreads out the near-rest samples at both ends of a
    movement, which a linear scale squeezes against zero (the autoencoder then
    reconstructs a near-constant start speed).
    """

    dt: float
    speed_scale: float
    max_len: int
    power: float = 0.5

    def encode(self, speed: np.ndarray) -> np.ndarray:
        """Speed [m/s] to network units in [0, 1] for the training data."""
        return (np.asarray(speed) / self.speed_scale) ** self.power

    def decode(self, units: np.ndarray) -> np.ndarray:
        """Network units to speed [m/s]."""
        return np.asarray(units, dtype=np.float64) ** (1.0 / self.power) * self.speed_scale


def save_checkpoint(checkpoint: dict, path: str | Path) -> None:
    """Write ``checkpoint`` to ``path`` atomically: into a temporary file in the same
    folder, flushed to disk, then renamed over ``path``. A failure at any point leaves
    the previous file as it was."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    temporary = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        with open(temporary, "wb") as handle:
            torch.save(checkpoint, handle)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(temporary, path)
    finally:
        temporary.unlink(missing_ok=True)


REQUIRED_KEYS = (
    "format",
    "model_config",
    "normalization",
    "dataset",
    "losses",
    "classifier",
    "state",
)
FORMATS = {CHECKPOINT_FORMAT: REQUIRED_KEYS, FLOW_FORMAT: (*REQUIRED_KEYS, "length_model")}
"""Each known format and the keys its checkpoints must have."""


def load_checkpoint(path: str | Path | None = None) -> dict:
    """Read a checkpoint (the shipped one when ``path`` is None) and check its layout.

    Raises:
        CheckpointNotFound: no file at ``path``.
        InvalidCheckpoint: unreadable, not a gesto checkpoint, or missing a part.
    """
    path = Path(DEFAULT_CHECKPOINT if path is None else path)
    if not path.is_file():
        raise CheckpointNotFound(f"checkpoint {str(path)!r}: no such file")
    try:
        checkpoint = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as error:  # torch raises many kinds for a truncated or foreign file
        raise InvalidCheckpoint(f"checkpoint {str(path)!r} cannot be read: {error}") from None
    if not isinstance(checkpoint, dict) or checkpoint.get("format") not in FORMATS:
        found = (
            checkpoint.get("format") if isinstance(checkpoint, dict) else type(checkpoint).__name__
        )
        raise InvalidCheckpoint(
            f"checkpoint {str(path)!r} has format {found!r}, expected one of "
            f"{', '.join(map(repr, FORMATS))}"
        )
    missing = [key for key in FORMATS[checkpoint["format"]] if key not in checkpoint]
    if missing:
        raise InvalidCheckpoint(f"checkpoint {str(path)!r} lacks {', '.join(missing)}")
    return checkpoint


def networks_from_checkpoint(checkpoint: dict, path: str | Path = "checkpoint") -> Networks:
    """Rebuild the GAN's networks from a ``gesto-cgan/1`` checkpoint dict (eval mode, no
    gradients)."""
    try:
        # Checkpoints from before the minibatch statistic existed were trained without it.
        config = ModelConfig(**{"minibatch_std": False, **checkpoint["model_config"]})
        nets = Networks.build(config, seed=0)
        nets.load_state_dict(checkpoint["state"])
    except (TypeError, KeyError, RuntimeError) as error:
        raise InvalidCheckpoint(f"checkpoint {str(path)!r} has unusable weights: {error}") from None
    for name in nets.names():
        part = getattr(nets, name)
        part.eval()
        part.requires_grad_(False)
    return nets


def field_from_checkpoint(checkpoint: dict, path: str | Path = "checkpoint"):
    """Rebuild the velocity field of a ``gesto-flow/1`` checkpoint dict (eval mode, no
    gradients)."""
    from gesto.generative.flow_model import FlowConfig, VelocityField

    try:
        state = dict(checkpoint["state"]["field"])
        config = dict(checkpoint["model_config"])
        if "guidance" not in config:
            # Trained before classifier-free guidance: sampled without it, and its label
            # table lacks the "no label" row, which unguided sampling never reads.
            config["guidance"] = 1.0
            state["labels"] = torch.cat([state["labels"], torch.zeros_like(state["labels"][:1])])
        # Checkpoints from before the style filter are sampled without it.
        config.setdefault("style_filter", 0.0)
        field = VelocityField(FlowConfig(**config))
        field.load_state_dict(state)
    except (TypeError, KeyError, RuntimeError) as error:
        raise InvalidCheckpoint(f"checkpoint {str(path)!r} has unusable weights: {error}") from None
    field.eval()
    field.requires_grad_(False)
    return field
