"""A fixed set of draws from the shipped flow model, stored (``tests/fixtures/samples.npz``) with
the checkpoint's SHA-256, so that work on sampling's speed (issue 17) is checked to change no
profile. Covers a single profile of each style (the service's case, including seeds the style
filter redraws), a batch, and a blend of the styles.

A retrained shipped model changes every draw on purpose: regenerate the fixture in that commit
and say so:

    .venv/bin/python tests/generative/sample_cases.py --write

Tolerances, measured by ``bench/fixture_tolerances.py`` (``results/fixture_tolerances.txt``):
the lengths exactly (an integer count of samples); the speeds within ``SPEED_TOLERANCE``,
1e-5 m/s. The network runs in float32 (a relative round-off of 6e-8 an operation): with
another CPU's arithmetic (torch's default kernels, numpy's baseline SIMD, OpenBLAS's
Sandybridge kernels) the draws move by at most 1.7e-7 m/s; a guidance of 1.05 instead of 1.0
changes every case, by 5.9e-3 m/s or more (or its length), and is tested to fail. 1e-5 m/s
is 60 times the first and 590 times under the second.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np

# The repository first (its packages, not tests/' folders of the same names), then tests/.
from tests.stored_outputs import command, compare, save

SPEED_TOLERANCE = 1e-5  # [m/s]
FIXTURE = Path(__file__).parents[1] / "fixtures" / "samples.npz"
# (carefulness, n, seed)
CASES = [(c, 1, seed) for c in (0.0, 1.0) for seed in range(4)] + [(1.0, 16, 7), (0.5, 4, 3)]


def key(case) -> str:
    return "c{}-n{}-seed{}".format(*case)


def checkpoint_digest() -> str:
    from gesto.generative.checkpoint import DEFAULT_CHECKPOINT

    return hashlib.sha256(Path(DEFAULT_CHECKPOINT).read_bytes()).hexdigest()


def run(case, sampler=None) -> tuple[np.ndarray, np.ndarray]:
    from gesto.generative import Sampler

    return (sampler or Sampler.load()).sample_arrays(*case)


def check(case, now: tuple[np.ndarray, np.ndarray], stored) -> None:
    """``now`` (``run(case)``) is the stored draw: the lengths exactly, the speeds within
    ``SPEED_TOLERANCE``; or an AssertionError naming what moved and what changed."""
    speed, lengths = now
    compare(lengths, stored[f"{key(case)}/lengths"], 0, f"{key(case)} lengths", stored)
    compare(speed, stored[f"{key(case)}/speed"], SPEED_TOLERANCE, f"{key(case)} speed", stored)


def with_guidance(guidance: float):
    """The shipped sampler with another guidance weight: a change of sampling on purpose."""
    from gesto.generative import Sampler
    from gesto.generative.checkpoint import DEFAULT_CHECKPOINT, load_checkpoint

    checkpoint = load_checkpoint(DEFAULT_CHECKPOINT)
    checkpoint["model_config"] = {**checkpoint["model_config"], "guidance": guidance}
    return Sampler(checkpoint)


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
