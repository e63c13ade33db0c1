"""Repetitions on one thread and in MuJoCo's roll-out threads (``robots.simulation.
PHYSICS_THREADS``), on every shipped robot: the time of ``simulate_repetitions`` (the
controller's references, the roll-out and the recorded executions) for 2, 5 and 10 perturbed
repetitions of the same plans (frontal and oblique lines, a careful and a not-careful
synthetic profile), one thread against the shipped setting, interleaved, best of
``--repeat``; and whether the executions are equal to the bit.

    .venv/bin/python bench/physics_threads.py [--repeat 9]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests" / "planning"))


def equal(first, second) -> bool:
    return all(np.array_equal(a.hand_positions, b.hand_positions)
               and np.array_equal(a.joint_positions, b.joint_positions)
               and np.array_equal(a.joint_torques, b.joint_torques)
               for a, b in zip(first, second, strict=True))


def main() -> None:
    from planning_cases import lognormal, minimum_jerk

    import robots
    from planning import plan
    from robots import simulation
    from service.resources import single_threaded_kernels

    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeat", type=int, default=9)
    args = parser.parse_args()
    single_threaded_kernels()
    shipped = simulation.PHYSICS_THREADS
    print(f"simulate_repetitions(), best of {args.repeat}, 1 thread / {shipped} threads "
          "interleaved; medians over 4 plans")
    print(f"{'robot':<8} {'reps':>4} {'1 thread [ms]':>14} {f'{shipped} threads [ms]':>15} "
          f"{'ratio':>6} {'equal':>6}")
    try:
        for name in robots.list_robots():
            robot = robots.get_robot(name)
            plans = [plan(robot, plane, profile).trajectory
                     for plane in ("frontal", "oblique")
                     for profile in (minimum_jerk(2.0), lognormal(1.4))]
            for repetitions in (2, 5, 10):
                alone, threaded, ratios, same = [], [], [], True
                for trajectory in plans:
                    times: dict[int, list[float]] = {1: [], shipped: []}
                    runs = {}
                    for _ in range(args.repeat):
                        for threads in (1, shipped):
                            simulation.PHYSICS_THREADS = threads
                            started = time.perf_counter()
                            runs[threads] = simulation.simulate_repetitions(
                                robot, trajectory, repetitions, seed=0)
                            times[threads].append(time.perf_counter() - started)
                    simulation.PHYSICS_THREADS = shipped
                    one, many = min(times[1]), min(times[shipped])
                    alone.append(one * 1e3)
                    threaded.append(many * 1e3)
                    ratios.append(many / one)
                    same = same and equal(runs[1], runs[shipped])
                print(f"{name:<8} {repetitions:>4} {statistics.median(alone):14.2f} "
                      f"{statistics.median(threaded):15.2f} {statistics.median(ratios):6.2f} "
                      f"{'yes' if same else 'NO':>6}", flush=True)
    finally:
        simulation.PHYSICS_THREADS = shipped


if __name__ == "__main__":
    main()
