"""Timings of the generative package: sampling, the carefulness classifier, training.

    .venv/bin/python -m bench.generative_bench            # sampling and classifier
    .venv/bin/python -m bench.generative_bench --train    # also retrain the shipped model
    .venv/bin/python -m bench.generative_bench --checkpoint generative/checkpoints/cgan.pt

Targets (from the project's issues): 1000 profiles in under 0.5 s on the CPU; a classifier
call well under 5 ms; training the shipped model under 15 minutes on this machine.
Figures are wall-clock medians over repeats; the machine may be shared, so a run prints
its own thread count and load average.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import torch

from gesto.generative import CarefulnessClassifier, Sampler
from gesto.generative.checkpoint import DEFAULT_CHECKPOINT


def timed(function, repeats: int) -> list[float]:
    """Wall-clock seconds of ``repeats`` calls, after one warm-up call."""
    function()
    seconds = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        seconds.append(time.perf_counter() - start)
    return seconds


def line(name: str, seconds: list[float], unit: str = "s", scale: float = 1.0) -> None:
    median, best = statistics.median(seconds) * scale, min(seconds) * scale
    print(f"{name:<44} median {median:9.4f} {unit}   best {best:9.4f} {unit}")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--train", action="store_true", help="retrain the shipped model, timed")
    parser.add_argument("--repeats", type=int, default=10)
    parser.add_argument("--threads", type=int, default=None, help="torch threads for sampling")
    parser.add_argument("--checkpoint", type=Path, default=DEFAULT_CHECKPOINT)
    args = parser.parse_args()
    if args.threads:
        torch.set_num_threads(args.threads)

    print(
        f"torch {torch.__version__}, {torch.get_num_threads()} thread(s), "
        f"{os.cpu_count()} CPU(s), load average {os.getloadavg()[0]:.2f}"
    )
    line(f"Sampler.load({args.checkpoint.name})", timed(lambda: Sampler.load(args.checkpoint), 5))
    sampler = Sampler.load(args.checkpoint)
    for n in (1, 20, 1000):
        line(
            f"sample('careful', n={n})",
            timed(lambda n=n: sampler.sample("careful", n, 0), args.repeats),
        )
    line(
        "sample(carefulness=0.5, n=1000)",
        timed(lambda: sampler.sample(None, 1000, 0, carefulness=0.5), args.repeats),
    )

    classifier = CarefulnessClassifier.load()
    profile = sampler.sample("careful", 1, 0)[0]
    t = profile.time
    for rate in (22.0, 100.0, 500.0):
        fine = np.interp(np.arange(0.0, t[-1], 1.0 / rate), t, profile.speed)
        line(
            f"CarefulnessClassifier.predict_proba @ {rate:g} Hz",
            timed(lambda f=fine, r=rate: classifier.predict_proba(f, 1.0 / r), 200),
            "ms",
            1e3,
        )

    shipped, family = sampler.info, sampler.family
    print(
        f"{args.checkpoint.name} ({family}): trained in {shipped['train_seconds']:.1f} s "
        f"with {shipped['train_config']['threads']} thread(s)"
    )
    if args.train:
        from gesto.generative.dataset import load_dataset
        from gesto.generative.recipes import train_family

        settings = {
            k: tuple(v) if isinstance(v, list) else v
            for k, v in {**shipped["model_config"], **shipped["train_config"]}.items()
            if k != "max_len"
        }
        start = time.perf_counter()
        checkpoint = train_family(family, load_dataset(), **settings)
        elapsed = time.perf_counter() - start
        with tempfile.TemporaryDirectory() as folder:
            torch.save(checkpoint, Path(folder) / "retrained.pt")
        same = checkpoint["losses"] == shipped["losses"]
        print(
            f"retrained the shipped model in {elapsed:.1f} s; losses identical to shipped: {same}"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
