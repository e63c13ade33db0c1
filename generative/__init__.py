"""Human-like speed profiles: dataset, two model families (conditional flow matching, the
default; the paper's LSTM autoencoder + conditional GAN), sampling, evaluation.

Public API::

    from gesto.generative import Sampler, SpeedProfile, CarefulnessClassifier
    profiles = Sampler.load().sample("careful", n=5, seed=0)   # list[SpeedProfile]
    p = CarefulnessClassifier.load().predict_proba(speed, dt)   # P(careful)

Importing this package loads numpy and torch only: evaluation (scikit-learn, scipy)
and figures (matplotlib) are imported when used.
"""

from gesto.generative.classifier import CarefulnessClassifier
from gesto.generative.errors import (
    CheckpointNotFound,
    GenerativeError,
    InvalidCarefulness,
    InvalidCheckpoint,
    InvalidDataset,
    InvalidProfile,
    InvalidSampleCount,
    InvalidSeed,
    UnknownStyle,
)
from gesto.generative.profile import STYLES, SpeedProfile
from gesto.generative.sample import Sampler

__all__ = [
    "STYLES",
    "CarefulnessClassifier",
    "CheckpointNotFound",
    "GenerativeError",
    "InvalidCarefulness",
    "InvalidCheckpoint",
    "InvalidDataset",
    "InvalidProfile",
    "InvalidSampleCount",
    "InvalidSeed",
    "Sampler",
    "SpeedProfile",
    "UnknownStyle",
]
