"""Checkpoint files: the layout, an atomic writer, a validating reader.

A checkpoint is a ``torch.save``d dict of plain Python values and tensors, readable with
``weights_only=True`` (no pickled code):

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

from generative.errors import CheckpointNotFound, InvalidCheckpoint
from generative.model import ModelConfig, Networks

CHECKPOINT_FORMAT = "gesto-cgan/1"
DEFAULT_CHECKPOINT = Path(__file__).parent / "checkpoints" / "cgan.pt"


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
    if not isinstance(checkpoint, dict) or checkpoint.get("format") != CHECKPOINT_FORMAT:
        found = (
            checkpoint.get("format") if isinstance(checkpoint, dict) else type(checkpoint).__name__
        )
        raise InvalidCheckpoint(
            f"checkpoint {str(path)!r} has format {found!r}, expected {CHECKPOINT_FORMAT!r}"
        )
    missing = [key for key in REQUIRED_KEYS if key not in checkpoint]
    if missing:
        raise InvalidCheckpoint(f"checkpoint {str(path)!r} lacks {', '.join(missing)}")
    return checkpoint


def networks_from_checkpoint(checkpoint: dict, path: str | Path = "checkpoint") -> Networks:
    """Rebuild the four networks from a checkpoint dict (eval mode, no gradients)."""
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
