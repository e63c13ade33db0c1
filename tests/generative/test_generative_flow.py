"""The flow-matching model: a tiny training run, its checkpoint, sampling through ``Sampler``."""

from __future__ import annotations

import copy
from dataclasses import replace

import numpy as np
import pytest
import torch

from gesto.generative import InvalidCheckpoint, InvalidDataset, Sampler
from gesto.generative.checkpoint import load_checkpoint, save_checkpoint
from gesto.generative.dataset import load_dataset
from gesto.generative.flow_model import (
    FlowConfig,
    FlowNormalization,
    LengthModel,
    VelocityField,
    draw_series,
    flow_matching_loss,
    guided,
    init_weights,
)
from gesto.generative.flow_train import FlowTrainConfig, train_flow
from gesto.generative.splits import split_dataset

TINY_MODEL = FlowConfig(hidden=32, layers=2, label=4, ode_steps=4)
TINY_TRAINING = FlowTrainConfig(steps=300, batch_size=32, validate_every=100, seed=3)


@pytest.fixture(scope="module")
def tiny_dataset():
    full = load_dataset()
    careful = [m.movement_id for m in full if m.style == "careful"][:30]
    hasty = [m.movement_id for m in full if m.style == "not_careful"][:30]
    return full.subset(careful + hasty)


@pytest.fixture(scope="module")
def tiny_checkpoint(tiny_dataset):
    return train_flow(tiny_dataset, TINY_MODEL, TINY_TRAINING, progress=False)


def test_tiny_training_records_falling_losses(tiny_checkpoint):
    losses = tiny_checkpoint["losses"]
    assert losses["steps"] == [100, 200, 300]
    assert losses["validation"][-1] < 0.9 * losses["validation"][0]
    assert losses["train"][-1] < losses["train"][0]
    assert all(np.isfinite(losses["train"] + losses["validation"]))


def test_checkpoint_stores_the_three_way_split_and_the_length_model(tiny_checkpoint, tiny_dataset):
    ck = tiny_checkpoint
    data = ck["dataset"]
    parts = [set(data[f"{p}_ids"]) for p in ("train", "validation", "test")]
    assert set().union(*parts) == {m.movement_id for m in tiny_dataset}
    assert sum(map(len, parts)) == len(tiny_dataset)
    split = split_dataset(tiny_dataset, 0.2, 0.2, seed=0)
    assert list(split.train) == data["train_ids"] and list(split.test) == data["test_ids"]
    durations = np.exp(ck["length_model"]["careful"])
    train_careful = [
        m.duration for m in tiny_dataset.subset(data["train_ids"]) if m.style == "careful"
    ]
    np.testing.assert_allclose(sorted(durations), sorted(train_careful), rtol=1e-5)
    longest = max(m.time.size for m in tiny_dataset.subset(data["train_ids"]))
    assert ck["model_config"]["max_len"] == longest + TINY_TRAINING.pad_margin


def test_a_training_set_too_small_for_the_peak_calibration_gets_none(tiny_checkpoint):
    # 18 training movements per style, under generative.amplitude.MIN_MOVEMENTS (30).
    assert "amplitude" not in tiny_checkpoint
    assert Sampler(tiny_checkpoint)._amplitude is None


def test_training_is_seeded(tiny_dataset):
    config = FlowTrainConfig(steps=20, batch_size=16, validate_every=10, seed=5)
    a, b = (train_flow(tiny_dataset, TINY_MODEL, config, progress=False) for _ in range(2))
    assert a["losses"] == b["losses"]
    for key, value in a["state"]["field"].items():
        assert torch.equal(value, b["state"]["field"][key]), key


def test_sampler_loads_a_flow_checkpoint_and_samples_deterministically(tmp_path, tiny_checkpoint):
    path = tmp_path / "flow.pt"
    save_checkpoint(tiny_checkpoint, path)
    sampler = Sampler.load(path)
    assert sampler.family == "flow" and sampler.dt == pytest.approx(1 / 22)
    first = sampler.sample("careful", 6, seed=11)
    again = Sampler.load(path).sample("careful", 6, seed=11)
    for a, b in zip(first, again, strict=True):
        np.testing.assert_array_equal(a.speed, b.speed)
    speed, lengths = sampler.sample_arrays(0.0, 50, seed=1)
    assert speed.shape == (50, tiny_checkpoint["model_config"]["max_len"])
    assert np.all(speed >= 0) and np.all(np.isfinite(speed))
    for row, length in zip(speed, lengths, strict=True):
        assert np.all(row[length:] == 0.0) and row[:length].max() > 0.0


def test_carefulness_moves_the_duration_of_one_draw_monotonically(tmp_path, tiny_checkpoint):
    path = tmp_path / "flow.pt"
    save_checkpoint(tiny_checkpoint, path)
    sampler = Sampler.load(path)
    medians = [np.median(sampler.sample_arrays(c, 200, seed=2)[1]) for c in (0, 0.5, 1)]
    assert medians[0] < medians[1] < medians[2]


def test_length_model_quantiles_are_monotone_and_cover_the_data():
    model = LengthModel.fit({"not_careful": [0.8, 1.0, 1.2], "careful": [1.3, 1.5, 2.0]})
    table, levels = model.quantile_table()
    assert np.all(np.diff(table, axis=1) >= 0)
    assert np.exp(table[1, 0]) < 1.3 and np.exp(table[1, -1]) > 2.0
    assert levels[0] == 0.0 and levels[-1] == 1.0


def test_flow_matching_loss_ignores_the_padding():
    config = FlowConfig(max_len=12, hidden=16, layers=2, label=2)
    field = VelocityField(config)
    init_weights(field, torch.Generator().manual_seed(0))
    field.eval()  # no dropout
    with torch.no_grad():
        field.out.weight.normal_()
    generator = torch.Generator().manual_seed(1)
    x1, x0 = torch.randn(3, 12, generator=generator), torch.randn(3, 12, generator=generator)
    lengths = torch.tensor([5, 8, 12])
    c, tau = torch.tensor([0.0, 1.0, 0.5]), torch.tensor([0.1, 0.5, 0.9])
    loss = flow_matching_loss(field, x1, lengths, c, x0, tau)
    changed_x1, changed_x0 = x1.clone(), x0.clone()
    changed_x1[0, 5:], changed_x0[1, 8:] = 99.0, -99.0
    assert flow_matching_loss(field, changed_x1, lengths, c, changed_x0, tau) == loss


def test_training_needs_both_styles_and_a_validation_split(tiny_dataset):
    only = tiny_dataset.subset([m.movement_id for m in tiny_dataset if m.style == "careful"])
    with pytest.raises(InvalidDataset, match="both styles"):
        train_flow(only, TINY_MODEL, TINY_TRAINING, progress=False)
    with pytest.raises(InvalidDataset, match="validation split is empty"):
        train_flow(tiny_dataset, TINY_MODEL, FlowTrainConfig(validation_fraction=0.0))


def test_a_flow_checkpoint_with_broken_weights_is_refused(tmp_path, tiny_checkpoint):
    broken = {**tiny_checkpoint, "state": {"field": {"inp.weight": torch.zeros(1)}}}
    path = tmp_path / "broken.pt"
    save_checkpoint(broken, path)
    assert load_checkpoint(path)["format"] == "gesto-flow/1"
    with pytest.raises(InvalidCheckpoint, match="unusable weights"):
        Sampler.load(path)



def _random_field(max_len: int = 12, **overrides) -> VelocityField:
    field = VelocityField(FlowConfig(max_len=max_len, hidden=16, layers=2, label=2, **overrides))
    init_weights(field, torch.Generator().manual_seed(0))
    with torch.no_grad():
        field.out.weight.normal_(generator=torch.Generator().manual_seed(1))
    return field.eval()


def test_guidance_extrapolates_from_the_unlabelled_field_to_the_labelled_one():
    field = _random_field()
    generator = torch.Generator().manual_seed(2)
    x, tau = torch.randn(4, 12, generator=generator), torch.rand(4, generator=generator)
    c, lengths = torch.tensor([0.0, 1.0, 0.3, 1.0]), torch.tensor([5, 12, 8, 9])
    with torch.no_grad():
        labelled = field(x, tau, c, lengths)
        unlabelled = field(x, tau, c, lengths, torch.ones(4, dtype=torch.bool))
        assert not torch.allclose(labelled, unlabelled)
        torch.testing.assert_close(guided(field, c, lengths, 1.0)(x, tau), labelled)
        torch.testing.assert_close(
            guided(field, c, lengths, 2.5)(x, tau), unlabelled + 2.5 * (labelled - unlabelled)
        )


def test_dropout_acts_in_training_only():
    """Sampling's passes skip the dropout module in eval mode (``VelocityField.velocity``):
    training must still drop, and eval must equal the layers run one by one."""
    field = _random_field(dropout=0.5)
    generator = torch.Generator().manual_seed(4)
    x, tau = torch.randn(3, 12, generator=generator), torch.rand(3, generator=generator)
    c, lengths = torch.tensor([0.0, 1.0, 0.5]), torch.tensor([5, 12, 8])
    with torch.no_grad():
        conditioning = field.conditioning(c, lengths)
        evaluated = field.velocity(x, tau, conditioning)
        angle = tau[:, None] * field.frequencies
        t, w = 12, field.config.label
        y = (field.inp.weight[:, :t] @ x.T).T + (
            torch.cat([torch.sin(angle), torch.cos(angle)], 1)
            @ field.inp.weight[:, t + w:t + w + 2 * field.config.time_frequencies].T
        ) + conditioning
        y = torch.nn.functional.silu(y)
        for block in field.blocks:
            y = y + torch.nn.functional.silu(block(y))
        torch.testing.assert_close(evaluated, field.out(y))
        field.train()
        torch.manual_seed(0)
        assert not torch.allclose(field.velocity(x, tau, conditioning), evaluated)
        field.eval()


def test_guidance_applies_only_inside_its_interval():
    generator = torch.Generator()
    normalization = FlowNormalization(dt=0.05, speed_scale=1.0, max_len=12, mean=0.5, std=0.3)
    quantiles = LengthModel.fit({"not_careful": [0.3, 0.4], "careful": [0.4, 0.5]}).quantile_table()

    def sample(**config):
        field = _random_field(**config)
        return draw_series(field, normalization, quantiles, 1.0, 5, generator.manual_seed(3))[0]

    plain = sample(guidance=1.0)
    never = sample(guidance=3.0, guidance_from=1.0, guidance_until=1.0)
    np.testing.assert_array_equal(never, plain)
    late = sample(guidance=3.0, guidance_from=0.5, guidance_until=1.0)
    assert not np.array_equal(late, plain)
    assert not np.array_equal(late, sample(guidance=3.0, guidance_from=0.0, guidance_until=1.0))


def test_label_dropout_trains_the_no_label_embedding(tiny_dataset):
    config = FlowTrainConfig(steps=30, batch_size=16, validate_every=10, seed=5)
    fields = {}
    for dropout in (0.0, 0.3):
        checkpoint = train_flow(
            tiny_dataset, TINY_MODEL, replace(config, label_dropout=dropout), progress=False
        )
        fields[dropout] = checkpoint["state"]["field"]["labels"]
    initial = VelocityField(TINY_MODEL)
    init_weights(initial, torch.Generator().manual_seed(5))
    # Only Adam's updates of the rows that were used move them; EMA keeps the rest.
    assert torch.allclose(fields[0.0][2], initial.labels[2].detach(), atol=1e-6)
    assert not torch.allclose(fields[0.3][2], initial.labels[2].detach(), atol=1e-3)


def test_a_checkpoint_from_before_label_dropout_still_samples(tmp_path, tiny_checkpoint):
    old = copy.deepcopy(tiny_checkpoint)
    old["state"]["field"]["labels"] = old["state"]["field"]["labels"][:2].clone()
    old["model_config"] = {
        k: v for k, v in old["model_config"].items() if not k.startswith("guidance")
    }
    path = tmp_path / "old.pt"
    save_checkpoint(old, path)
    unguided = copy.deepcopy(tiny_checkpoint)
    unguided["model_config"]["guidance"] = 1.0
    new_path = tmp_path / "new.pt"
    save_checkpoint(unguided, new_path)
    a = Sampler.load(path).sample_arrays(1.0, 5, seed=3)[0]
    b = Sampler.load(new_path).sample_arrays(1.0, 5, seed=3)[0]
    np.testing.assert_array_equal(a, b)


def test_a_checkpoint_from_before_the_style_filter_samples_without_it(tmp_path, tiny_checkpoint):
    old = copy.deepcopy(tiny_checkpoint)
    del old["model_config"]["style_filter"]
    unfiltered = copy.deepcopy(tiny_checkpoint)
    unfiltered["model_config"]["style_filter"] = 0.0
    assert tiny_checkpoint["model_config"]["style_filter"] == FlowConfig().style_filter > 0
    samplers = {}
    for name, checkpoint in {"old": old, "off": unfiltered, "on": tiny_checkpoint}.items():
        save_checkpoint(checkpoint, tmp_path / f"{name}.pt")
        samplers[name] = Sampler.load(tmp_path / f"{name}.pt")
    assert samplers["old"]._style_filter is None and samplers["on"]._style_filter is not None
    a, b, c = (samplers[k].sample_arrays(1.0, 40, seed=3)[0] for k in ("old", "off", "on"))
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)
