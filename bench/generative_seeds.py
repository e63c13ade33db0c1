"""Is the training recipe robust? Train it with several seeds and evaluate every run.

    .venv/bin/python -m bench.generative_seeds                       # flow, seeds 0-4, test split
    .venv/bin/python -m bench.generative_seeds --split validation    # for choosing a recipe
    .venv/bin/python -m bench.generative_seeds --model cgan --seeds 0 1

Each seed is trained with the family's default recipe (``generative.recipes``), the shipped
checkpoint standing in for its own seed when its settings are the defaults, and sampled
with the family's default sampling settings (guidance, style filter: they do not change
the trained weights, so a run kept from before a change of them is reused). All runs are
evaluated together by ``generative.evaluate.evaluate`` (same real movements, same judges;
the baselines are in ``gesto evaluate``'s report, not repeated here), and the table is
written to ``OUT/seeds.md`` and ``OUT/seeds.json`` with the training time of each run.
The issue's target: every evaluation target met by at least 4 of 5 seeds. Checkpoints go
to ``--keep`` if given, else a temporary folder; one already there with the same recipe
and seed is reused.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from dataclasses import asdict
from pathlib import Path

from gesto.generative.checkpoint import SHIPPED_CHECKPOINTS, load_checkpoint, save_checkpoint
from gesto.generative.dataset import load_dataset
from gesto.generative.evaluate import evaluate, markdown_table, split_ids_from_info
from gesto.generative.flow_train import recalibrate
from gesto.generative.recipes import SAMPLING_SETTINGS, configs, train_family, with_default_sampling
from gesto.generative.sample import Sampler


def _is_default_recipe(checkpoint: dict, family: str) -> bool:
    """Whether ``checkpoint`` was trained with the family's default recipe; the sampling
    settings (``SAMPLING_SETTINGS``) do not count, the defaults are applied to every run."""
    model, training = configs(family, seed=checkpoint["train_config"]["seed"])
    stored = {**checkpoint["model_config"], **checkpoint["train_config"]}
    wanted = {**asdict(model), **asdict(training)}
    for key in ("max_len", *SAMPLING_SETTINGS[family]):
        wanted.pop(key, None)
        stored.pop(key, None)
    return {k: (tuple(v) if isinstance(v, list) else v) for k, v in stored.items()} == wanted


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--model", choices=("flow", "cgan"), default="flow")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2, 3, 4])
    parser.add_argument("--split", choices=("validation", "test"), default="test")
    parser.add_argument("--out", type=Path, default=Path("results/generative/seeds"))
    parser.add_argument("--keep", type=Path, default=None, help="folder for the checkpoints")
    parser.add_argument("--jobs", type=int, default=2, help="processes for the judges")
    parser.add_argument(
        "--judge-seeds", type=int, default=3, help="fits of each judge, seeds 0..N-1 (default 3)"
    )
    args = parser.parse_args()

    dataset = load_dataset()
    keep = args.keep or Path(tempfile.mkdtemp(prefix="gesto-seeds-"))
    keep.mkdir(parents=True, exist_ok=True)
    shipped = load_checkpoint(SHIPPED_CHECKPOINTS[args.model])
    generators, seconds, ids = {}, {}, None
    for seed in args.seeds:
        name = f"{args.model} seed {seed}"
        path = keep / f"{args.model}_seed{seed}.pt"
        if shipped["train_config"]["seed"] == seed and _is_default_recipe(shipped, args.model):
            checkpoint, path = shipped, SHIPPED_CHECKPOINTS[args.model]
            print(f"{name}: the shipped checkpoint", flush=True)
        elif path.exists() and _is_default_recipe(checkpoint := load_checkpoint(path), args.model):
            print(f"{name}: {path}, trained before with the same recipe", flush=True)
        else:
            start = time.perf_counter()
            checkpoint = train_family(args.model, dataset, progress=False, seed=seed)
            save_checkpoint(checkpoint, path)
            print(f"{name}: trained in {time.perf_counter() - start:.0f} s -> {path}", flush=True)
        seconds[name] = round(float(checkpoint["train_seconds"]), 1)
        this = split_ids_from_info(checkpoint)
        if ids is not None and this != ids:
            raise SystemExit(f"{name} was trained on another split than the first run")
        ids = this
        checkpoint = with_default_sampling(checkpoint, args.model)
        if args.model == "flow":
            # The peak calibration is fitted on the field's draws with the sampling settings
            # it is used with: refitted here for the current ones (and for runs from before).
            checkpoint = recalibrate(checkpoint, dataset)
        generators[name] = Sampler(checkpoint, path)
    start = time.perf_counter()
    report = evaluate(
        generators,
        dataset,
        ids,
        split=args.split,
        judge_seeds=tuple(range(args.judge_seeds)),
        jobs=args.jobs,
    )
    report["train_seconds"] = seconds
    elapsed = time.perf_counter() - start
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "seeds.json").write_text(json.dumps(report, indent=2) + "\n")
    met = {
        name: report["generators"][name]["all_targets_met"]
        for name in generators
        if name.startswith(args.model)
    }
    lines = [
        f"# {args.model}: {len(met)} training seeds on the {args.split} split",
        "",
        f"All targets met by {sum(met.values())} of {len(met)} seeds "
        f"({', '.join(f'{k}: {v}' for k, v in met.items())}).",
        f"Training seconds: {', '.join(f'{k}: {v}' for k, v in seconds.items())}.",
        f"Evaluation: {elapsed:.0f} s.",
        "",
        markdown_table(report),
    ]
    (args.out / "seeds.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
