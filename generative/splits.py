"""The held-out protocol's three splits of a dataset: train, validation, test.

Every model family is trained on *train*; its recipe and checkpoint are chosen on
*validation*; *test* is scored once per configuration and never used to choose. The split
is stratified by (style, weight) and seeded, so runs with other training seeds are scored
on the same movements.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from gesto.generative.dataset import WEIGHTS, Dataset
from gesto.generative.errors import InvalidDataset
from gesto.generative.profile import STYLES

PARTS = ("train", "validation", "test")


@dataclass(frozen=True)
class Split:
    """Movement ids of each part, sorted."""

    train: tuple[str, ...]
    validation: tuple[str, ...]
    test: tuple[str, ...]

    def ids(self, part: str) -> tuple[str, ...]:
        if part not in PARTS:
            raise ValueError(f"unknown split part {part!r}, expected one of {', '.join(PARTS)}")
        return getattr(self, part)

    def as_dict(self) -> dict[str, list[str]]:
        """``{train_ids, validation_ids, test_ids}``, as checkpoints store them."""
        return {f"{part}_ids": list(self.ids(part)) for part in PARTS}

    def record(self, dataset: Dataset) -> dict:
        """A checkpoint's ``dataset`` entry: the file's name and SHA-256, its number of
        movements and this split's ids."""
        return {
            "path": Path(dataset.path).name,
            "sha256": dataset.sha256,
            "movements": len(dataset),
            **self.as_dict(),
        }


def check_trainable(dataset: Dataset) -> None:
    """``InvalidDataset`` unless the dataset has at least 4 movements and both styles."""
    if len(dataset) < 4:
        raise InvalidDataset(f"{dataset.path}: {len(dataset)} movements, at least 4 needed")
    styles = {m.style for m in dataset}
    if styles != set(STYLES):
        raise InvalidDataset(
            f"{dataset.path}: needs movements of both styles, has {sorted(styles)}"
        )


def split_dataset(
    dataset: Dataset, validation_fraction: float = 0.2, test_fraction: float = 0.2, seed: int = 0
) -> Split:
    """Stratified by (style, weight): in each group, ``round(n * test_fraction)`` test and
    ``round(n * validation_fraction)`` validation movements, the rest for training."""
    if min(validation_fraction, test_fraction) < 0 or validation_fraction + test_fraction >= 1:
        raise InvalidDataset(
            f"validation ({validation_fraction}) and test ({test_fraction}) fractions must be "
            "non-negative and leave movements to train on"
        )
    rng = np.random.default_rng(seed)
    parts: dict[str, list[str]] = {part: [] for part in PARTS}
    for style in STYLES:
        for weight in WEIGHTS:
            ids = [m.movement_id for m in dataset if m.style == style and m.weight == weight]
            ids = [ids[i] for i in rng.permutation(len(ids))]
            n_test = round(len(ids) * test_fraction)
            n_validation = round(len(ids) * validation_fraction)
            parts["test"] += ids[:n_test]
            parts["validation"] += ids[n_test : n_test + n_validation]
            parts["train"] += ids[n_test + n_validation :]
    return Split(*(tuple(sorted(parts[part])) for part in PARTS))
