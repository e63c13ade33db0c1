"""Start-to-goal planning against the paper's lines: IK and ``closest`` retiming for a 0.5 m
straight path to a target from random starts, as a ratio to the same two stages on the
planes' lines, measured in one run.

    .venv/bin/python -m bench.goals_bench [--starts 20] [--repeat 3]

Starts are drawn within the joint limits (10% margins), each with a random direction; a start
whose 0.5 m path is unreachable is counted and skipped (the planner answers it with the
reason), until ``--starts`` reachable ones are timed. Profiles: the experiment's six
(ProfileC1..3 and ProfileNC1..3 of the shipped model, seed 0), each path timed with each, as
the other benchmarks do; ``--bell`` times a single 1.5 s bell instead, which the plane lines
happen to fit unchanged (no solve) while random starts near the limits often cut it.
Target: the median ratio at most 1.5. Both stages are linear in the path's length (IK nodes
1 cm apart; the retiming grid holds them), and the robots' plane lines are 0.27-0.60 m long,
so the table also gives each side per metre of path and their ratio: what a target path costs
beyond its length.
"""

from __future__ import annotations

import argparse
import statistics
import time
from types import SimpleNamespace

import numpy as np

from gesto import robots
from gesto.planning import cartesian_path, joint_path, retime
from gesto.planning.cartesian import line_to
from gesto.planning.errors import PlanningError
from gesto.planning.profile import rescale
from gesto.robots.spec import PLANE_NAMES

BELL = SimpleNamespace(dt=0.02, speed=np.sin(np.linspace(0.0, np.pi, 76)) ** 2)


def stages(robot, path, profiles, start=None) -> float:
    """Median seconds of IK plus ``closest`` over ``profiles``."""
    seconds = []
    for profile in profiles:
        started = time.perf_counter()
        joints = joint_path(robot, path, start=start)
        retime(joints, rescale(profile, path.length), mode="closest")
        seconds.append(time.perf_counter() - started)
    return statistics.median(seconds)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--starts", type=int, default=20)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--bell", action="store_true", help="one 1.5 s bell profile")
    args = parser.parse_args()
    if args.bell:
        profiles = [BELL]
    else:
        from gesto import experiment
        from gesto.generative import Sampler

        profiles = list(experiment.profiles(Sampler.load(), 0).values())
    print("| robot | plane lines [ms] | 0.5 m target paths [ms] | ratio | lines [ms/m] | "
          "target paths [ms/m] | ratio per metre | unreachable skipped |")
    print("|---|---|---|---|---|---|---|---|")
    ratios = []
    for name in robots.list_robots():
        robot = robots.get_robot(name)
        planes = [cartesian_path(robot, p) for p in PLANE_NAMES]

        def line_times(planes=planes, robot=robot):
            return [min(stages(robot, path, profiles) for _ in range(args.repeat))
                    for path in planes]

        before = line_times()
        rng = np.random.default_rng(0)
        lower = np.asarray(robot.limits.position_lower)
        upper = np.asarray(robot.limits.position_upper)
        timed, skipped = [], 0
        while len(timed) < args.starts:
            q = lower + 0.1 * (upper - lower) + 0.8 * (upper - lower) * rng.random(robot.dof)
            direction = rng.normal(size=3)
            direction /= np.linalg.norm(direction)
            try:
                path = line_to(robot, q, robot.fk(q)[:3, 3] + 0.5 * direction)
                timed.append(min(stages(robot, path, profiles, q) for _ in range(args.repeat)))
            except PlanningError:
                skipped += 1
        # The lines timed before and after the target paths, the faster of each kept: a slow
        # spell of this shared machine during one side does not inflate the ratio.
        lines = [min(b, a) for b, a in zip(before, line_times(), strict=True)]
        line_ms, goal_ms = 1000 * statistics.median(lines), 1000 * statistics.median(timed)
        ratios.append(goal_ms / line_ms)
        line_per_m = 1000 * statistics.median(t / p.length for t, p in zip(lines, planes,
                                                                            strict=True))
        goal_per_m = goal_ms / 0.5
        print(f"| {name} | {line_ms:.1f} | {goal_ms:.1f} | {goal_ms / line_ms:.2f} | "
              f"{line_per_m:.1f} | {goal_per_m:.1f} | {goal_per_m / line_per_m:.2f} | "
              f"{skipped} |")
    print(f"median ratio over robots: {statistics.median(ratios):.2f} (target <= 1.5); "
          f"profiles: {'a 1.5 s bell' if args.bell else 'the experiment six'}")


if __name__ == "__main__":
    main()
