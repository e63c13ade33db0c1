"""A tiny training run, checkpoint round trip and atomic write."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from gesto.generative import CheckpointNotFound, InvalidCheckpoint, InvalidDataset, Sampler
from gesto.generative.checkpoint import load_checkpoint, save_checkpoint
from gesto.generative.dataset import load_dataset
from gesto.generative.model import ModelConfig
from gesto.generative.splits import split_dataset
from gesto.generative.train import TrainConfig, train

TINY_MODEL = ModelConfig(hidden=16, embedding=4, noise=4, label=2, generator_hidden=None)
TINY_TRAINING = TrainConfig(ae_epochs=40, gan_epochs=12, batch_size=16, seed=3)


@pytest.fixture(scope="module")
def tiny_dataset():
    full = load_dataset()
    careful = [m.movement_id for m in full if m.style == "careful"][:24]
    hasty = [m.movement_id for m in full if m.style == "not_careful"][:24]
    return full.subset(careful + hasty)


@pytest.fixture(scope="module")
def tiny_checkpoint(tiny_dataset):
    return train(tiny_dataset, TINY_MODEL, TINY_TRAINING, progress=False)


def test_tiny_training_reduces_its_losses(tiny_checkpoint):
    losses = tiny_checkpoint["losses"]
    assert len(losses["autoencoder"]) == 40 and len(losses["generator_l2"]) == 12
    assert losses["autoencoder"][-1] < 0.5 * losses["autoencoder"][0]
    assert np.mean(losses["generator_l2"][-3:]) < losses["generator_l2"][0]
    curves = [value for value in losses.values() if isinstance(value, list)]
    assert all(np.isfinite(v) for curve in curves for v in curve)
    # The kept generator is the best-scoring snapshot of those checked.
    assert losses["selection_epochs"] and losses["selection_epochs"][-1] == 12
    best = int(np.argmin(losses["selection_scores"]))
    assert losses["selected_epoch"] == losses["selection_epochs"][best]


def test_checkpoint_holds_what_sampling_and_reproduction_need(tiny_checkpoint, tiny_dataset):
    ck = tiny_checkpoint
    assert ck["dataset"]["sha256"] == tiny_dataset.sha256
    parts = [ck["dataset"][f"{part}_ids"] for part in ("train", "validation", "test")]
    assert sorted(i for part in parts for i in part) == sorted(m.movement_id for m in tiny_dataset)
    assert all(not set(a) & set(b) for a in parts for b in parts if a is not b)
    assert ck["normalization"]["dt"] == pytest.approx(1 / 22)
    longest = max(len(m.resampled(1 / 22)) for m in tiny_dataset.subset(ck["dataset"]["train_ids"]))
    assert ck["model_config"]["max_len"] == longest + TINY_TRAINING.pad_margin
    assert ck["train_config"]["seed"] == 3 and ck["train_seconds"] > 0
    assert set(ck["classifier"]) >= {"mean", "scale", "weights", "bias", "dt"}


def test_training_is_seeded(tiny_dataset):
    config = TrainConfig(ae_epochs=2, gan_epochs=2, batch_size=16, seed=9)
    a, b = (train(tiny_dataset, TINY_MODEL, config, progress=False) for _ in range(2))
    assert a["losses"] == b["losses"]
    for part in ("encoder", "generator", "discriminator"):
        for key, value in a["state"][part].items():
            assert torch.equal(value, b["state"][part][key]), (part, key)


def test_split_is_stratified_and_seeded(tiny_dataset):
    split = split_dataset(tiny_dataset, 0.25, 0.25, seed=1)
    assert split_dataset(tiny_dataset, 0.25, 0.25, seed=1) == split
    assert split_dataset(tiny_dataset, 0.25, 0.25, seed=2) != split
    for part in ("validation", "test"):
        styles = [m.style for m in tiny_dataset.subset(split.ids(part))]
        assert styles.count("careful") == styles.count("not_careful") == 6
    assert len(split.train) == len(tiny_dataset) - 24


def test_training_needs_both_styles(tiny_dataset):
    only = tiny_dataset.subset([m.movement_id for m in tiny_dataset if m.style == "careful"])
    with pytest.raises(InvalidDataset, match="both styles"):
        train(only, TINY_MODEL, TINY_TRAINING, progress=False)


def test_checkpoint_round_trip_gives_the_same_samples(tmp_path, tiny_checkpoint):
    path = tmp_path / "tiny.pt"
    save_checkpoint(tiny_checkpoint, path)
    from_file = Sampler.load(path).sample("careful", 4, seed=11)
    from_dict = Sampler(tiny_checkpoint).sample("careful", 4, seed=11)
    for a, b in zip(from_file, from_dict, strict=True):
        np.testing.assert_array_equal(a.speed, b.speed)
        assert np.all(a.speed >= 0)
    assert load_checkpoint(path)["losses"] == tiny_checkpoint["losses"]


def test_a_failed_write_leaves_the_old_checkpoint_intact(tmp_path, tiny_checkpoint, monkeypatch):
    path = tmp_path / "ck.pt"
    save_checkpoint(tiny_checkpoint, path)
    before = path.read_bytes()

    def broken_save(obj, handle):
        handle.write(b"half a checkpoint")
        raise OSError("disk full")

    monkeypatch.setattr(torch, "save", broken_save)
    with pytest.raises(OSError, match="disk full"):
        save_checkpoint({**tiny_checkpoint, "train_seconds": -1.0}, path)
    assert path.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["ck.pt"]  # no temporary file left
    monkeypatch.undo()
    assert load_checkpoint(path)["train_seconds"] == tiny_checkpoint["train_seconds"]


def test_missing_and_corrupt_checkpoints_raise_typed_errors(tmp_path, tiny_checkpoint):
    with pytest.raises(CheckpointNotFound, match=r"absent\.pt"):
        Sampler.load(tmp_path / "absent.pt")
    garbage = tmp_path / "garbage.pt"
    garbage.write_bytes(b"not a torch file at all")
    with pytest.raises(InvalidCheckpoint, match="cannot be read"):
        Sampler.load(garbage)
    foreign = tmp_path / "foreign.pt"
    torch.save({"format": "something-else"}, foreign)
    with pytest.raises(InvalidCheckpoint, match="'something-else'"):
        Sampler.load(foreign)
    incomplete = tmp_path / "incomplete.pt"
    torch.save({k: v for k, v in tiny_checkpoint.items() if k != "classifier"}, incomplete)
    with pytest.raises(InvalidCheckpoint, match="lacks classifier"):
        Sampler.load(incomplete)
    truncated = tmp_path / "truncated.pt"
    save_checkpoint(tiny_checkpoint, truncated)
    truncated.write_bytes(truncated.read_bytes()[:2000])
    with pytest.raises(InvalidCheckpoint):
        Sampler.load(truncated)


def test_checkpoints_from_before_the_minibatch_statistic_still_load(tmp_path, tiny_dataset):
    # Written by earlier code: no "minibatch_std" in the model config, a discriminator
    # without the extra input. It must load as what it was, not as today's default.
    from dataclasses import replace

    config = TrainConfig(ae_epochs=2, gan_epochs=2, batch_size=16, seed=9)
    old = train(tiny_dataset, replace(TINY_MODEL, minibatch_std=False), config, progress=False)
    del old["model_config"]["minibatch_std"]
    save_checkpoint(old, tmp_path / "old.pt")
    profiles = Sampler.load(tmp_path / "old.pt").sample("careful", 3, seed=0)
    assert len(profiles) == 3
