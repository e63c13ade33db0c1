"""The hot path against the speed of its libraries (issue 17): every stage of a validated
trajectory request, as a ratio to one unit U measured in the same run.

U is toppra's own ``TOPPRA(...).compute_parameterization(0, 0)`` on the same joint path, with
joint velocity and acceleration constraints on 101 grid points, the path's spline built
beforehand. Medians over Baxter and iCub x three planes x both styles (the issue's set; the
Panda and UR5e are printed beside them), each case timed ``--repeat`` times, best kept.
``rollout`` is the part of ``validation`` spent in MuJoCo's own ``mujoco.rollout`` call.

    .venv/bin/python bench/hot_path_bench.py [--repeat 5] [--robots baxter icub]
    .venv/bin/python bench/hot_path_bench.py --edges --robots baxter icub
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))


def best(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        started = time.perf_counter()
        fn()
        times.append(time.perf_counter() - started)
    return min(times)


def unit(joints, repeat: int) -> float:
    """U: toppra's parametrization of this joint path, 101 grid points."""
    import toppra

    limits = joints.robot.limits
    v, a = np.asarray(limits.velocity), np.asarray(limits.acceleration)
    grid = np.linspace(*joints.path_interval, 101)

    def solve():
        instance = toppra.algorithm.TOPPRA(
            [toppra.constraint.JointVelocityConstraint(np.column_stack([-v, v])),
             toppra.constraint.JointAccelerationConstraint(np.column_stack([-a, a]))],
            joints, gridpoints=grid, solver_wrapper="seidel")
        instance.compute_parameterization(0.0, 0.0)

    return best(solve, repeat)


def case_times(robot, plane: str, style: str, sampler, classify, repeat: int) -> dict:
    from planning import cartesian_path, joint_path, plan, rescale, retime
    from planning.validation import validate

    profile = sampler.sample(style, 1, 0)[0]
    path = cartesian_path(robot, plane)
    joints = joint_path(robot, path)
    desired = rescale(profile, path.length)
    retiming = retime(joints, desired, "closest")
    return {
        # U is short and the machine shared: the best of more tries keeps its noise from
        # inflating the ratios (a larger best-of can only make U smaller, ratios larger).
        "U": unit(joints, max(repeat, U_REPEAT)),
        "request": best(lambda: plan(robot, plane, profile, validate=True, repetitions=1,
                                     classifier=classify, style=style), repeat),
        "plan": best(lambda: plan(robot, plane, profile), repeat),
        "ik": best(lambda: joint_path(robot, path), repeat),
        "closest": best(lambda: retime(joints, desired, "closest"), repeat),
        **validation_times(lambda: validate(robot, desired, retiming.trajectory, 1, 0,
                                            classifier=classify, style=style), repeat),
        "sample": best(lambda: sampler.sample(style, 1, 0), repeat),
    }


def validation_times(run, repeat: int) -> dict:
    """The best validation, and the best time of MuJoCo's roll-out inside it (the physics
    alone, ``Execution.wall_time``): what no Python around it can save."""
    totals, physics = [], []
    for _ in range(repeat):
        started = time.perf_counter()
        result = run()
        totals.append(time.perf_counter() - started)
        physics.append(result.executions[0].wall_time)
    return {"validation": min(totals), "rollout": min(physics)}


def edge_table(names, repeat: int) -> None:
    """``closest`` with sampling at 100 Hz, as a ratio to U, on each profile of issue 12's
    edge table (``tests/planning/test_planning_edges.py``) over the robots' three planes:
    the median and the largest over the paths, and the profile's planned samples."""
    import robots
    from planning import cartesian_path, joint_path, rescale, retime
    from service.resources import single_threaded_kernels

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "planning"))
    from test_planning_edges import EDGES

    single_threaded_kernels()
    paths = []
    for name in names:
        robot = robots.get_robot(name)
        for plane in ("frontal", "sagittal", "oblique"):
            joints = joint_path(robot, cartesian_path(robot, plane))
            paths.append((joints, unit(joints, U_REPEAT)))
    print(f"closest with sampling over {', '.join(names)} x 3 planes, ratio to U (best of "
          f"{repeat}); target <= 0.6 U")
    print(f"{'edge profile':<24} {'samples':>8} {'median':>8} {'largest':>8}")
    for label, make in EDGES.items():
        profile = make()
        ratios = []
        for joints, u in paths:
            desired = rescale(profile, joints.cartesian.length)
            ratios.append(best(lambda j=joints, d=desired: retime(j, d, "closest"), repeat) / u)
        print(f"{label:<24} {desired.speed.size:>8} {statistics.median(ratios):7.2f}U "
              f"{max(ratios):7.2f}U")


U_REPEAT = 15
# None: no target of its own (``rollout`` is part of ``validation``; ``sample`` is in ms).
TARGETS = {"request": 2.5, "plan": 1.2, "ik": 0.4, "closest": 0.6, "validation": 1.0,
           "rollout": None, "sample": None}
TARGET_TEXT = {"rollout": "(in valid.)", "sample": "<= 1 ms"}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--robots", nargs="+", default=["baxter", "icub", "panda", "ur5e"])
    parser.add_argument("--edges", action="store_true",
                        help="instead: closest on every profile of the retiming edge table")
    args = parser.parse_args()
    if args.edges:
        edge_table(args.robots, args.repeat)
        return

    import robots
    from generative import CarefulnessClassifier, Sampler
    from service.resources import single_threaded_kernels

    single_threaded_kernels()
    sampler = Sampler.load(None)
    classify = CarefulnessClassifier.load(None).predict_proba
    print(f"{os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.2f}; best of "
          f"{args.repeat} per case")
    stages = list(TARGETS)
    print(f"{'case':<28} {'U [ms]':>7} " + " ".join(f"{s:>10}" for s in stages))
    ratios = {name: {s: [] for s in stages} for name in args.robots}
    for name in args.robots:
        robot = robots.get_robot(name)
        for plane in ("frontal", "sagittal", "oblique"):
            for style in ("careful", "not_careful"):
                t = case_times(robot, plane, style, sampler, classify, args.repeat)
                for s in stages:
                    ratios[name][s].append(t[s] / t["U"])
                print(f"{name + ' ' + plane + ' ' + style:<28} {t['U'] * 1000:7.2f} "
                      + " ".join(f"{t[s] / t['U']:9.2f}U" for s in stages))
    print("\nmedians, ratio to U (sample: also in ms)")
    issue_set = [n for n in ("baxter", "icub") if n in ratios]
    groups = ([("baxter+icub", issue_set)] if issue_set else []) + [(n, [n]) for n in ratios]
    for label, names in groups:
        cells = []
        for s in stages:
            median = statistics.median([r for n in names for r in ratios[n][s]])
            cells.append(f"{median:9.2f}U")
        print(f"{label:<28} {'':>7} " + " ".join(cells))
    print("targets                              " + " ".join(
        f"{'<= ' + str(TARGETS[s]) + 'U' if TARGETS[s] else TARGET_TEXT[s]:>10}"
        for s in stages))
    sample = statistics.median(best(lambda s=s: sampler.sample(s, 1, 0), args.repeat)
                               for s in ("careful", "not_careful"))
    print(f"sampling one profile: {sample * 1000:.2f} ms")
    print(f"load average now {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
