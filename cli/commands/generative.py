"""``gesto dataset``, ``gesto train``, ``gesto sample``, ``gesto evaluate``: the generative
package from the command line. Heavy imports happen inside the handlers, so building the
parser (``gesto --help``) stays fast."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path


def register(subparsers: argparse._SubParsersAction) -> None:
    dataset = subparsers.add_parser(
        "dataset",
        help="write the synthesized stand-in human dataset, or convert motion-capture "
        "recordings (CSV, gzip if FILE ends in .gz)",
        description="Synthesize the stand-in for the paper's (non-public) 22 Hz recording: "
        "1001 transport movements in the documented CSV format. With --from-recordings, "
        "convert a folder of the public objects-manipulation motion-capture recordings "
        "instead (one transport per trial; see generative/recordings.py).",
    )
    dataset.add_argument("--out", required=True, type=Path, help="file to write (.csv or .csv.gz)")
    dataset.add_argument(
        "--seed", type=int, default=0, help="synthesis seed (default 0, the shipped file)"
    )
    dataset.add_argument(
        "--from-recordings",
        type=Path,
        default=None,
        metavar="DIR",
        help="convert the recordings in DIR (one folder per participant, one CSV per trial) "
        "instead of synthesizing",
    )
    dataset.set_defaults(func=_dataset)

    train = subparsers.add_parser(
        "train",
        help="train a speed-profile model (flow matching, or the paper's GAN); write a checkpoint",
        description="Train on a dataset file or recording folder (the shipped stand-in by "
        "default) and write a checkpoint atomically. The shipped checkpoints came from "
        "`gesto train --out generative/checkpoints/flow.pt` and "
        "`gesto train --model cgan --out generative/checkpoints/cgan.pt`.",
    )
    train.add_argument(
        "--model",
        choices=("flow", "cgan"),
        default="flow",
        help="flow: conditional flow matching (default, shipped); cgan: the paper's "
        "LSTM autoencoder + conditional GAN",
    )
    train.add_argument(
        "--data",
        type=Path,
        default=None,
        help="dataset file, or a folder of motion-capture recordings (default: the shipped file)",
    )
    train.add_argument(
        "--out", type=Path, default=Path("model.pt"), help="checkpoint (default ./model.pt)"
    )
    train.add_argument("--seed", type=int, default=None, help="training seed (default 0)")
    train.add_argument("--steps", type=int, default=None, help="flow: optimizer steps")
    train.add_argument("--ae-epochs", type=int, default=None, help="cgan: autoencoder epochs")
    train.add_argument("--gan-epochs", type=int, default=None, help="cgan: GAN epochs")
    train.add_argument("--batch-size", type=int, default=None)
    train.add_argument("--threads", type=int, default=None, help="torch CPU threads (default 1)")
    train.add_argument("--quiet", action="store_true", help="no progress bars")
    train.set_defaults(func=_train)

    sample = subparsers.add_parser(
        "sample",
        help="sample speed profiles from a checkpoint",
        description="Sample speed profiles [m/s] of a style (or a carefulness in [0, 1]).",
    )
    sample.add_argument("--style", choices=("careful", "not_careful"), default=None)
    sample.add_argument(
        "--carefulness",
        type=float,
        default=None,
        help="c in [0, 1], 0 not careful, 1 careful; overrides --style",
    )
    sample.add_argument("-n", type=int, default=1, help="number of profiles (default 1)")
    sample.add_argument("--seed", type=int, default=0)
    sample.add_argument("--checkpoint", type=Path, default=None, help="default: the shipped one")
    sample.add_argument("--json", action="store_true", help="print {dt, style, profiles} as JSON")
    sample.set_defaults(func=_sample)

    evaluate = subparsers.add_parser(
        "evaluate",
        help="evaluate a checkpoint and the baselines on held-out movements",
        description="Held-out evaluation (generative.evaluate): judges fitted on the real "
        "train movements and one synthetic draw, scored on the real movements of --split "
        "and a second draw; the model beside the replay, minimum-jerk and synthesizer "
        "baselines. Writes report.json, report.md, timing.json and PNG figures.",
    )
    evaluate.add_argument("--out", required=True, type=Path, help="folder for the report")
    evaluate.add_argument("--checkpoint", type=Path, default=None, help="default: the shipped one")
    evaluate.add_argument(
        "--compare",
        type=Path,
        action="append",
        default=[],
        metavar="CKPT",
        help="another checkpoint to evaluate beside it, on the same split (repeatable); "
        "e.g. generative/checkpoints/cgan.pt",
    )
    evaluate.add_argument("--data", type=Path, default=None, help="default: the shipped dataset")
    evaluate.add_argument(
        "--split",
        choices=("validation", "test"),
        default="test",
        help="held-out movements to score on: validation to choose models, test to report "
        "(default test)",
    )
    evaluate.add_argument("--seed", type=int, default=0, help="seed of the synthetic draws")
    evaluate.add_argument(
        "--judge-seeds", type=int, default=3, help="fits of each judge, seeds 0..N-1 (default 3)"
    )
    evaluate.add_argument(
        "--jobs", type=int, default=1, help="worker processes for the judges (same results)"
    )
    evaluate.add_argument(
        "--quick",
        action="store_true",
        help="one judge seed, small short-trained judges: a smoke test, not a measurement",
    )
    evaluate.add_argument("--quiet", action="store_true", help="no progress bar")
    evaluate.set_defaults(func=_evaluate)


def _dataset(args: argparse.Namespace) -> int:
    from gesto.generative.dataset import load_dataset, write_dataset
    from gesto.generative.synthesize import dataset_comments, synthesize_dataset

    if args.from_recordings is not None:
        from gesto.generative.recordings import load_recordings, recording_comments

        recorded = load_recordings(args.from_recordings)
        print(recorded.report.summary())
        write_dataset(args.out, recorded.movements, recording_comments(recorded))
    else:
        movements = synthesize_dataset(args.seed)
        write_dataset(args.out, movements, dataset_comments(args.seed))
    dataset = load_dataset(args.out)
    counts = ", ".join(f"{s} {w}: {c}" for (s, w), c in dataset.counts().items())
    print(f"wrote {args.out}: {len(dataset)} movements at {1 / dataset.dt:.4g} Hz ({counts})")
    return 0


def _train(args: argparse.Namespace) -> int:
    from gesto.generative.checkpoint import save_checkpoint
    from gesto.generative.recipes import train_family
    from gesto.generative.recordings import load_any

    overrides = {"seed": args.seed, "batch_size": args.batch_size, "threads": args.threads}
    if args.model == "flow":
        if args.ae_epochs is not None or args.gan_epochs is not None:
            raise SystemExit("gesto train: --ae-epochs and --gan-epochs are for --model cgan")
        overrides["steps"] = args.steps
    else:
        if args.steps is not None:
            raise SystemExit("gesto train: --steps is for --model flow")
        overrides.update(ae_epochs=args.ae_epochs, gan_epochs=args.gan_epochs)
    dataset = load_any(args.data, progress=not args.quiet)
    if getattr(dataset, "report", None) is not None:  # read from recordings
        print(dataset.report.summary())
    checkpoint = train_family(args.model, dataset, progress=not args.quiet, **overrides)
    save_checkpoint(checkpoint, args.out)
    losses = checkpoint["losses"]
    if args.model == "flow":
        fit = f"validation loss {losses['validation'][-1]:.4f} after {losses['steps'][-1]} steps"
    else:
        fit = f"autoencoder loss {losses['autoencoder'][-1]:.5f}"
    print(
        f"wrote {args.out} ({args.model}): trained on {len(checkpoint['dataset']['train_ids'])} "
        f"of {len(dataset)} movements in {checkpoint['train_seconds']:.1f} s; {fit}, "
        f"carefulness classifier train accuracy {checkpoint['classifier']['train_accuracy']:.3f}"
    )
    return 0


def _sample(args: argparse.Namespace) -> int:
    from gesto.generative.errors import UnknownStyle
    from gesto.generative.profile import check_carefulness
    from gesto.generative.sample import Sampler, check_count, check_seed

    if args.style is None and args.carefulness is None:
        raise UnknownStyle("give --style careful|not_careful or --carefulness C")
    # Bad arguments are reported before the checkpoint is read.
    check_count(args.n)
    check_seed(args.seed)
    if args.carefulness is not None:
        check_carefulness(args.carefulness)
    from gesto.service.resources import single_threaded_kernels

    single_threaded_kernels()  # the service's kernels: the same profiles for a seed
    sampler = Sampler.load(args.checkpoint)
    profiles = sampler.sample(args.style, args.n, args.seed, carefulness=args.carefulness)
    style = profiles[0].style
    if args.json:
        document = {
            "dt": sampler.dt,
            "style": style,
            "carefulness": profiles[0].carefulness,
            "seed": args.seed,
            "profiles": [[round(float(v), 6) for v in p.speed] for p in profiles],
        }
        json.dump(document, sys.stdout)
        sys.stdout.write("\n")
        return 0
    first = profiles[0]
    title = f"{len(profiles)} {style} profile(s), carefulness {first.carefulness}"
    print(f"{title}, dt {sampler.dt:.6g} s")
    print(f"{'#':>4} {'samples':>7} {'duration [s]':>12} {'peak [m/s]':>10} {'length [m]':>10}")
    for i, p in enumerate(profiles):
        row = f"{i:>4} {p.speed.size:>7} {p.duration:>12.3f} {p.peak_speed:>10.3f}"
        print(f"{row} {p.path_length:>10.3f}")
    return 0


def _evaluate(args: argparse.Namespace) -> int:
    import time

    from gesto.generative import evaluate
    from gesto.generative.judges import JudgeConfig
    from gesto.generative.sample import Sampler

    started = time.perf_counter()
    seeds = range(1 if args.quick else args.judge_seeds)
    generators = None
    if args.compare:
        generators = {}
        for path in [args.checkpoint, *args.compare]:
            sampler = Sampler.load(path)
            name = sampler.family if sampler.family not in generators else str(path)
            generators[name] = sampler
    report = evaluate.write_report(
        args.out,
        args.checkpoint,
        args.data,
        generators=generators,
        split=args.split,
        seed=args.seed,
        judge_seeds=tuple(seeds),
        config=JudgeConfig.quick() if args.quick else None,
        sweep_samples=100 if args.quick else 500,
        jobs=args.jobs,
        progress=not args.quiet,
    )
    print(evaluate.markdown_table(report))
    for warning in report["warnings"]:
        print(f"warning: {warning}")
    files = ", ".join(["report.json", "report.md", "timing.json", *report["figures"]])
    print(f"wrote {args.out}: {files}")
    print(f"evaluated in {time.perf_counter() - started:.1f} s")
    return 0
