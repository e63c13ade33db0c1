"""The flow model's peak speed against duration, with and without its peak calibration.

    .venv/bin/python -m bench.amplitude_figure [--out results/generative/amplitude.png]

Real: the shipped checkpoint's training movements (what the calibration is fitted on);
draws: 4000 per style of the shipped sampler with the calibration off and on (seed 1).
Prints the standard deviation of the peak per style as a ratio to the training movements'.
"""

from __future__ import annotations

import argparse
import copy
from pathlib import Path

from gesto.generative import figures
from gesto.generative.amplitude import durations_and_peaks
from gesto.generative.checkpoint import SHIPPED_CHECKPOINTS, load_checkpoint
from gesto.generative.dataset import load_dataset
from gesto.generative.profile import STYLES
from gesto.generative.sample import Sampler


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("results/generative/amplitude.png"))
    parser.add_argument("--draws", type=int, default=4000)
    args = parser.parse_args()
    checkpoint = load_checkpoint(SHIPPED_CHECKPOINTS["flow"])
    dataset = load_dataset()
    train = dataset.subset(list(checkpoint["dataset"]["train_ids"]))
    real = {}
    for style in STYLES:
        own = [m.resampled(dataset.dt) for m in train if m.style == style]
        real[style] = durations_and_peaks(own, dataset.dt)
    off = copy.deepcopy(checkpoint)
    off["model_config"]["amplitude_calibration"] = False
    draws = {}
    for name, ck in (("uncalibrated", off), ("calibrated (shipped)", checkpoint)):
        sampler = Sampler(ck)
        draws[name] = {}
        for c, style in enumerate(STYLES):
            speed, lengths = sampler.sample_arrays(float(c), args.draws, seed=1)
            draws[name][style] = ((lengths - 1) * sampler.dt, speed.max(1))
            ratio = speed.max(1).std() / real[style][1].std()
            print(f"{name:22s} {style:12s} peak std / training movements' = {ratio:.3f}")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    print("wrote", figures.peak_law(real, draws, args.out))


if __name__ == "__main__":
    main()
