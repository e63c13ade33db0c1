"""One entry point to train either model family with its shipped recipe.

``FAMILIES`` names them: ``flow`` (the conditional flow-matching model, the default) and
``cgan`` (the paper's LSTM autoencoder + conditional GAN). ``train_family`` takes the
family's default configs, overridden by keyword (a field of either its model or its
training config), so the CLI, the benchmarks and the seed-robustness runs train the same
way. ``SAMPLING_SETTINGS`` names the model-config fields that only sampling reads, and
``with_default_sampling`` gives a trained checkpoint the family's current ones.
"""

from __future__ import annotations

from dataclasses import fields, replace

from gesto.generative.dataset import Dataset
from gesto.generative.flow_model import SAMPLING_SETTINGS as FLOW_SAMPLING
from gesto.generative.flow_model import FlowConfig
from gesto.generative.flow_train import FlowTrainConfig, train_flow
from gesto.generative.model import ModelConfig
from gesto.generative.train import TrainConfig, train

FAMILIES = ("flow", "cgan")
_CONFIGS = {"flow": (FlowConfig, FlowTrainConfig), "cgan": (ModelConfig, TrainConfig)}
SAMPLING_SETTINGS = {"flow": FLOW_SAMPLING, "cgan": ()}
"""Per family, the model-config fields that only sampling reads: changing them does not
change the trained weights."""


def configs(family: str, **overrides) -> tuple[object, object]:
    """The family's (model config, training config), defaults with ``overrides`` applied;
    ``None`` values are ignored. An override that is a field of neither raises
    ``TypeError`` naming it."""
    if family not in _CONFIGS:
        raise ValueError(f"unknown model family {family!r}, expected one of {', '.join(FAMILIES)}")
    model_type, train_type = _CONFIGS[family]
    overrides = {k: v for k, v in overrides.items() if v is not None}
    model_fields = {f.name for f in fields(model_type)}
    train_fields = {f.name for f in fields(train_type)}
    unknown = sorted(set(overrides) - model_fields - train_fields)
    if unknown:
        raise TypeError(f"{family} has no setting {', '.join(unknown)}")
    model = replace(model_type(), **{k: v for k, v in overrides.items() if k in model_fields})
    training = replace(train_type(), **{k: v for k, v in overrides.items() if k in train_fields})
    return model, training


def train_family(family: str, dataset: Dataset, progress: bool = True, **overrides) -> dict:
    """Train ``family`` on ``dataset`` and return its checkpoint dict."""
    model, training = configs(family, **overrides)
    trainer = train_flow if family == "flow" else train
    return trainer(dataset, model, training, progress=progress)


def with_default_sampling(checkpoint: dict, family: str) -> dict:
    """``checkpoint`` (not modified) with the family's default sampling settings."""
    model, _ = configs(family)
    settings = {key: getattr(model, key) for key in SAMPLING_SETTINGS[family]}
    return {**checkpoint, "model_config": {**checkpoint["model_config"], **settings}}
