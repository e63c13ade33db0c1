"""A fixed set of draws from the shipped flow model, stored (``tests/fixtures/samples.npz``) with
the checkpoint's SHA-256, so that work on sampling's speed (issue 17) is checked to change no
profile: the stored speeds within 1e-6 m/s and the lengths exactly. Covers a single profile of
each style (the service's case, including seeds the style filter redraws), a batch, and a blend
of the styles.

A retrained shipped model changes every draw on purpose: regenerate the fixture in that commit
and say so:

    .venv/bin/python tests/generative/sample_cases.py --write
"""

from __future__ import annotations

import hashlib
import sys
from pathlib import Path

import numpy as np

# The repository first (its packages, not tests/' folders of the same names), then tests/.
sys.path.insert(0, str(Path(__file__).parents[1]))
sys.path.insert(0, str(Path(__file__).parents[2]))
from stored_outputs import command, save

FIXTURE = Path(__file__).parents[1] / "fixtures" / "samples.npz"
# (carefulness, n, seed)
CASES = [(c, 1, seed) for c in (0.0, 1.0) for seed in range(4)] + [(1.0, 16, 7), (0.5, 4, 3)]


def key(case) -> str:
    return "c{}-n{}-seed{}".format(*case)


def checkpoint_digest() -> str:
    from generative.checkpoint import DEFAULT_CHECKPOINT

    return hashlib.sha256(Path(DEFAULT_CHECKPOINT).read_bytes()).hexdigest()


def run(case) -> tuple[np.ndarray, np.ndarray]:
    from generative import Sampler

    return Sampler.load().sample_arrays(*case)


def write() -> None:
    import torch

    torch.set_num_threads(1)  # as the tests and the service run
    arrays = {"checkpoint_sha256": np.array(checkpoint_digest())}
    for case in CASES:
        speed, lengths = run(case)
        arrays[f"{key(case)}/speed"], arrays[f"{key(case)}/lengths"] = speed, lengths
    save(FIXTURE, arrays, len(CASES))


if __name__ == "__main__":
    command(__doc__, write)
