"""``gesto robots``: the shipped robots; ``gesto reach``: search a robot's start configuration."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from gesto.service.robot_info import describe


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "robots", help="list the robots with joints, limits and planes; `robots check` a spec")
    parser.add_argument("--json", action="store_true", help="print JSON instead of text")
    parser.set_defaults(func=run_robots)
    actions = parser.add_subparsers(dest="action", metavar="ACTION")
    check = actions.add_parser(
        "check", help="validate spec files: schema, URDF, limits, start, each plane's reach")
    check.add_argument("specs", nargs="+", metavar="SPEC.yaml")
    check.set_defaults(func=run_check)

    reach = subparsers.add_parser(
        "reach",
        help="search a start configuration from which the arm draws all three planes' lines",
    )
    reach.add_argument("robot", help="a robot name, or the path of a spec file (.yaml)")
    reach.add_argument("--samples", type=int, default=1000,
                       help="random configurations to try; 0: refine the spec's own start "
                            "configuration (a posture you chose, e.g. clear of the table)")
    reach.add_argument("--refine", type=int, default=100, help="local search trials on the best")
    reach.add_argument("--seed", type=int, default=0)
    reach.set_defaults(func=run_reach)


def _text(info: dict) -> str:
    lines = [f"{info['name']}: {info['description']}",
             f"  end effector: {info['end_effector_frame']}",
             "  joint                 lower    upper   vel    acc    effort  start",
             "                        [rad]    [rad]   [rad/s] [rad/s2] [N m] [rad]"]
    for j in info["joints"]:
        lines.append(
            f"  {j['name']:<20} {j['position_lower']:7.3f}  {j['position_upper']:7.3f} "
            f"{j['velocity']:6.2f} {j['acceleration']:6.2f} {j['effort']:7.1f} {j['start']:6.3f}"
        )
    lines.append("  plane      direction                 center [m]                length [m]")
    for name, p in info["planes"].items():
        d = ", ".join(f"{v:+.3f}" for v in p["direction"])
        c = ", ".join(f"{v:+.3f}" for v in p["center"])
        lines.append(f"  {name:<10} ({d})  ({c})  {p['length']:.3f}")
    ctrl = info["controller"]
    extra = f", trajectory time {ctrl['trajectory_time']:g} s" if ctrl["trajectory_time"] else ""
    if ctrl["interpolation"]:
        extra += f", {ctrl['interpolation']} interpolation, feed-forward {ctrl['feed_forward']}"
    if ctrl["lookahead_time"]:
        extra += f", servoj lookahead {ctrl['lookahead_time']:g} s, gain {ctrl['gain']:g}"
    jerks = [j["jerk"] for j in info["joints"] if j["jerk"] is not None]
    if jerks:
        lines.append("  jerk limits [rad/s^3]: " + ", ".join(f"{v:g}" for v in jerks))
    lines.append(f"  controller: {ctrl['kind']} at {ctrl['rate']:g} Hz{extra}")
    return "\n".join(lines)


def run_robots(args: argparse.Namespace) -> int:
    import sys

    from gesto import robots
    infos = [describe(robots.get_robot(name)) for name in robots.list_robots()]
    for problem in robots.spec_problems():
        print(f"gesto robots: left out {problem}", file=sys.stderr)
    if args.json:
        print(json.dumps({"robots": infos}, indent=2))
    else:
        print("\n\n".join(_text(info) for info in infos))
    return 0


def run_check(args: argparse.Namespace) -> int:
    """Exit 0 when every spec passes, 2 (with each problem on stderr) otherwise."""
    import sys

    from gesto.service.robot_check import check_spec_file

    failed = False
    for path in args.specs:
        report = check_spec_file(path)
        print(report.text())
        for problem in report.problems:
            print(f"gesto robots check: {problem}", file=sys.stderr)
        failed = failed or not report.ok
    return 2 if failed else 0


def _robot_from(name_or_file: str):
    from gesto import robots
    from gesto.robots.spec import load_spec

    if name_or_file.endswith((".yaml", ".yml")):
        return robots.Robot(load_spec(name_or_file, Path(name_or_file).parent))
    return robots.get_robot(name_or_file)


def run_reach(args: argparse.Namespace) -> int:
    if not args.robot.endswith((".yaml", ".yml")):
        from gesto.robots.registry import robot_name

        args.robot = robot_name(args.robot)  # a misspelt name is refused before any import
    import dataclasses

    from tqdm import tqdm

    from gesto import robots
    from gesto.planning.workspace import evaluate, plane_reach, refine, search_start

    robot = _robot_from(args.robot)
    if args.samples > 0:
        with tqdm(total=args.samples, desc=f"{robot.name}: random starts", unit="q") as bar:
            found = search_start(robot, samples=args.samples, seed=args.seed,
                                 progress=bar.update)
        print(f"{len(found)} of {args.samples} random configurations reach all three lines")
    else:
        own = evaluate(robot, robot.start_configuration)
        found = [] if own is None else [own]
        print("the spec's start configuration " + ("reaches" if found else "does not reach")
              + " all three lines")
    if not found:
        return 1
    with tqdm(total=args.refine, desc=f"{robot.name}: refining the best", unit="q") as bar:
        best = refine(robot, found[0], trials=args.refine, seed=args.seed, progress=bar.update)
    np.set_printoptions(precision=4, suppress=True)
    print(f"start configuration: {best.configuration.round(4).tolist()}")
    print(f"hand (plane centre): {best.center.round(4).tolist()} m")
    print(f"worst limit margin: {best.limit_margin:.3f} of a joint's range; "
          f"worst manipulability: {best.manipulability:.4f}")
    # Each plane's longest line from there; a spec takes about two thirds of it, a margin
    # for starts away from the centre.
    joints = tuple(dataclasses.replace(j, start=round(float(v), 4))
                   for j, v in zip(robot.spec.joints, best.configuration, strict=True))
    proposed = robots.Robot(dataclasses.replace(robot.spec, joints=joints))
    print("proposed for the spec (start: each joint's `start`; planes: two thirds of the "
          "reachable line, orientation held):")
    print("joint starts: " + ", ".join(f"{j.name}: {j.start}" for j in joints))
    print("planes:")
    for name, plane in proposed.planes.items():
        reachable = plane_reach(proposed, name).reachable
        direction = ", ".join(f"{v:g}" for v in plane.direction.round(8))
        print(f"  {name}: {{direction: [{direction}], length: {round(2 * reachable / 3, 2)}}}"
              f"  # reachable {reachable:.2f} m")
    return 0
