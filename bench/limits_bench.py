"""Limits at every control tick on random target paths: for each robot, 0.5 m straight paths
from random starts (as ``goals_bench.py`` draws them), each retimed with the experiment's six
profiles in the ``closest``, ``time_optimal`` and ``scaled`` modes. Counts the retimings that
fail, those the tightening alone did not bring within the limits (``Retiming.stretch`` > 1),
and the worst velocity and acceleration use at the trajectory's ticks, as the response
reports them (and the jerk's, on the controller's own ticks, where the robot has limits).

    .venv/bin/python -m bench.limits_bench [--starts 30] [--seed 0]
"""

from __future__ import annotations

import argparse

import numpy as np

from gesto import robots
from gesto.planning import joint_path, retime
from gesto.planning.cartesian import line_to
from gesto.planning.errors import PlanningError
from gesto.planning.profile import rescale

MODES = ("closest", "time_optimal", "scaled")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--starts", type=int, default=30)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    from gesto import experiment
    from gesto.generative import Sampler

    profiles = experiment.profiles(Sampler.load(), 0)
    print("| robot | retimings | failed | stretched | worst velocity use | worst acceleration "
          "use | worst jerk use |")
    print("|---|---|---|---|---|---|---|")
    for name in robots.list_robots():
        robot = robots.get_robot(name)
        rng = np.random.default_rng(args.seed)
        lower = np.asarray(robot.limits.position_lower)
        upper = np.asarray(robot.limits.position_upper)
        v_max, a_max = np.asarray(robot.limits.velocity), np.asarray(robot.limits.acceleration)
        paths, tries = 0, 0
        total = failed = stretched = 0
        worst_v = worst_a = worst_j = 0.0
        while paths < args.starts and tries < 10000:
            tries += 1
            q = lower + 0.1 * (upper - lower) + 0.8 * (upper - lower) * rng.random(robot.dof)
            direction = rng.normal(size=3)
            direction /= np.linalg.norm(direction)
            try:
                path = line_to(robot, q, robot.fk(q)[:3, 3] + 0.5 * direction)
                joints = joint_path(robot, path, start=q)
            except PlanningError:
                continue  # unreachable: the planner says why; not a retiming
            paths += 1
            for profile in profiles.values():
                for mode in MODES:
                    total += 1
                    try:
                        result = retime(joints, rescale(profile, path.length), mode=mode)
                    except PlanningError:
                        failed += 1
                        continue
                    stretched += result.stretch > 1.0
                    trajectory = result.trajectory
                    worst_v = max(worst_v, float((np.abs(trajectory.velocities) / v_max).max()))
                    worst_a = max(worst_a,
                                  float((np.abs(trajectory.accelerations) / a_max).max()))
                    if result.jerk_usage is not None:  # on the controller's own ticks
                        worst_j = max(worst_j, float(np.max(result.jerk_usage)))
        jerk = f"{worst_j:.6f}" if robot.limits.jerk is not None else "(no limit)"
        print(f"| {name} | {total} | {failed} | {stretched} | {worst_v:.6f} | {worst_a:.6f} | "
              f"{jerk} |")


if __name__ == "__main__":
    main()
