"""Planning: IK along a path, the ``closest`` retiming, and ``closest`` against TOPP-RA on the
same path and grid. Medians over repeated runs in one process (solver objects warm), plus the
first ``closest`` solve of a fresh process (CasADi import and solver build).

    .venv/bin/python -m bench.planning_bench [--repeat 30]

The profiles are synthetic (the tests' careful and not-careful shapes), so the figures do not
depend on the generative model: "not careful" is too fast for the arm, so ``closest`` really
solves (TOPP-RA under the desired speed; the "QP" column is the jerk-free CasADi QP of the same
problem, for comparison); "careful" is feasible, so ``closest`` returns it unchanged.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

COLD = """
import time
from tests.planning.planning_cases import lognormal
from gesto import robots
from gesto.planning import cartesian_path, joint_path, rescale, retime
robot = robots.get_robot("baxter")
path = cartesian_path(robot, "frontal")
joints = joint_path(robot, path)
desired = rescale(lognormal(1.0), path.length)
retime(joints, desired, "time_optimal")
t = time.perf_counter()
retime(joints, desired, "closest")
print(time.perf_counter() - t)
"""


def median_ms(fn, repeat: int) -> float:
    fn()  # warm: caches, solver objects
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return 1e3 * statistics.median(times)


def cold_closest_ms(runs: int = 3) -> float:
    root = Path(__file__).resolve().parents[1]  # python -c puts it on the path: tests.*
    times = []
    for _ in range(runs):
        out = subprocess.run([sys.executable, "-c", COLD], check=True, cwd=root,
                             capture_output=True, text=True).stdout.split()
        times.append(float(out[-1]))
    return 1e3 * statistics.median(times)


def bench_path(robot_name: str, plane: str, repeat: int) -> dict:
    from gesto import robots
    from gesto.planning import cartesian_path, joint_path, rescale, retime
    from gesto.planning.retiming import build_closest, solve_closest
    from gesto.planning.retiming.constraints import AccelerationLimit, VelocityLimit
    from gesto.planning.retiming.grid import build_grid
    from gesto.planning.retiming.time_optimal import time_optimal
    from tests.planning.planning_cases import lognormal, minimum_jerk

    robot = robots.get_robot(robot_name)
    path = cartesian_path(robot, plane)
    joints = joint_path(robot, path)
    fastest = retime(joints, rescale(minimum_jerk(1.0), path.length), "time_optimal").duration
    fast = rescale(lognormal(fastest / 1.2), path.length)  # infeasible: closest solves
    slow = rescale(minimum_jerk(3.0 * fastest), path.length)  # feasible: returned as is

    limits = robot.limits
    grid, wanted = build_grid(joints, fast)
    bound = VelocityLimit(limits.velocity).bounds(grid)
    rows = AccelerationLimit(limits.acceleration).rows(grid)
    envelope = time_optimal(joints, grid, limits.velocity, limits.acceleration)

    def qp():
        solve_closest(build_closest(grid, wanted.b, bound, rows, 0.0), envelope)

    result = retime(joints, fast, "closest")
    return {
        "robot": robot_name, "plane": plane, "length": path.length,
        "ik nodes": joints.nodes.size, "grid": grid.size,
        "qp rounds": result.qp_rounds,
        "ik": median_ms(lambda: joint_path(robot, path), repeat),
        "closest (QP)": median_ms(lambda: retime(joints, fast, "closest"), repeat),
        "closest (feasible)": median_ms(lambda: retime(joints, slow, "closest"), repeat),
        "time_optimal": median_ms(lambda: retime(joints, fast, "time_optimal"), repeat),
        "ik + closest": median_ms(lambda: retime(joint_path(robot, path), fast, "closest"),
                                  repeat),
        "toppra solve": median_ms(
            lambda: time_optimal(joints, grid, limits.velocity, limits.acceleration), repeat),
        "qp solve": median_ms(qp, repeat),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeat", type=int, default=30)
    args = parser.parse_args()
    load = os.getloadavg()[0]
    print(f"{os.cpu_count()} CPUs, load average {load:.2f}; medians of {args.repeat} runs [ms]")
    header = ("path", "grid", "ik", "closest", "closest*", "t-opt", "ik+closest", "ratio",
              "QP", "TOPP-RA", "ratio", "ratio'")
    print("{:<17} {:>4} {:>6} {:>8} {:>9} {:>6} {:>11} {:>6} {:>6} {:>8} {:>6} {:>6}"
          .format(*header))
    for robot_name, plane in [("baxter", "frontal"), ("baxter", "sagittal"),
                              ("baxter", "oblique"), ("icub", "frontal"), ("panda", "frontal"),
                              ("ur5e", "frontal")]:
        r = bench_path(robot_name, plane, args.repeat)
        print(f"{robot_name + ' ' + plane:<17} {r['grid']:>4} {r['ik']:6.1f} "
              f"{r['closest (QP)']:8.1f} {r['closest (feasible)']:9.1f} {r['time_optimal']:6.1f}"
              f" {r['ik + closest']:11.1f} {r['closest (QP)'] / r['time_optimal']:6.2f} "
              f"{r['qp solve']:6.1f} {r['toppra solve']:8.1f} "
              f"{(r['qp solve'] + r['toppra solve']) / r['toppra solve']:6.2f} "
              f"{r['qp solve'] / r['toppra solve']:6.2f}")
    print("closest: retime of a too-fast profile (TOPP-RA under the cap); closest*: of a "
          "feasible one (returned as is);\nratios: closest / time_optimal retime; on the same "
          "grid, (TOPP-RA envelope + QP) / TOPP-RA, and ratio' = QP / TOPP-RA")
    print(f"first closest retime in a fresh process (imports, first TOPP-RA): "
          f"{cold_closest_ms():.0f} ms")
    print(f"load average now {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    np.set_printoptions(precision=3)
    main()
