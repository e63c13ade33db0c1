"""``gesto experiment``: the paper's robot assessment (both robots, three planes, six
profiles, ten repetitions each, in each retiming mode asked for), written as results.csv,
figures and summary.md."""

from __future__ import annotations

import argparse
from pathlib import Path


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "experiment", help="run the paper's robot assessment in simulation",
        description=__doc__)
    parser.add_argument("--out", type=Path, required=True, help="directory for the results")
    parser.add_argument("--repetitions", type=int, default=10)
    parser.add_argument("--seed", type=int, default=0, help="chooses the six profiles")
    parser.add_argument("--robots", nargs="+", default=None,
                        help="comma- or space-separated robot names, e.g. panda,ur5e "
                             "(default: baxter,icub, the paper's)")
    parser.add_argument("--planes", nargs="+", default=None,
                        help="comma- or space-separated planes, e.g. frontal,oblique "
                             "(default: all three)")
    parser.add_argument("--profiles", nargs="+", default=None,
                        help="a subset of ProfileC1..3, ProfileNC1..3 (default: all six)")
    parser.add_argument("--mode", nargs="+", default=["closest"], dest="modes",
                        choices=("closest", "legible", "scaled", "time_optimal"),
                        help="retiming modes, each run on the same cases and perturbed robots; "
                             "with several (e.g. closest legible) the summary compares their "
                             "legibility side by side (default: closest)")
    parser.add_argument("--checkpoint", type=Path, default=None,
                        help="GAN checkpoint (default: the shipped one)")
    parser.set_defaults(func=run_experiment)


def run_experiment(args: argparse.Namespace) -> int:
    check_names(args)  # misspelt robots or planes are refused before the models load
    from tqdm import tqdm

    from gesto import experiment
    from gesto.generative import CarefulnessClassifier, Sampler
    from gesto.generative.style_judge import StyleJudge
    from gesto.planning.validation import check_repetitions
    from gesto.service.resources import single_threaded_kernels

    repetitions = check_repetitions(args.repetitions)
    single_threaded_kernels()  # the service's kernels: the same profiles for a seed
    sampler = Sampler.load(args.checkpoint)
    classifier = CarefulnessClassifier.load(args.checkpoint)
    named = experiment.profiles(sampler, args.seed)
    unknown = sorted(set(args.profiles or ()) - set(named))
    if unknown:
        from gesto.planning.errors import InvalidArgument

        raise InvalidArgument(f"unknown profile {unknown[0]!r}; known: {', '.join(named)}")
    modes = tuple(dict.fromkeys(args.modes))
    total = (len(experiment.cases(named, args.robots, args.planes, args.profiles)) * repetitions
             * len(modes))
    with tqdm(total=total, desc="executions", unit="run") as bar:
        result = experiment.run(args.out, sampler, classifier, repetitions, args.seed,
                                robot_names=args.robots, planes=args.planes,
                                profile_names=args.profiles, progress=bar.update,
                                modes=modes, judge=StyleJudge.shipped())
    print(f"{result['rows']} executions in {result['seconds']:.1f} s")
    for name, path in result["files"].items():
        print(f"  {name}: {path}")
    return 0


def check_names(args: argparse.Namespace) -> None:
    """``args.robots`` ("panda,ur5e" and "panda ur5e" alike) and ``args.planes`` as the robots
    name them, in any case, from the spec files alone; ``UnknownRobot`` or ``UnknownPlane``
    suggesting the closest names otherwise."""
    from gesto.cli.commands.plan import plane_name
    from gesto.robots.registry import robot_name

    if args.robots:
        args.robots = [robot_name(n) for arg in args.robots for n in arg.split(",") if n]
    if args.planes:
        robot = args.robots[0] if args.robots else "baxter"  # every robot has the same planes
        args.planes = [plane_name(robot, p) for arg in args.planes for p in arg.split(",")
                       if p]
