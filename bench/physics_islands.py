"""MuJoCo's island discovery on and off, on every shipped robot: the time of ``simulate`` (the
controller's references and the roll-out) on the same plans (frontal, sagittal and oblique
lines, a careful and a not-careful synthetic profile) and the largest difference of the
simulated joint and hand positions. The shipped models
run without it (``robots.mujoco_model``); this is the measurement behind that choice.

    .venv/bin/python -m bench.physics_islands [--repeat 15]
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def set_flags(model, flags: int) -> None:
    """The nominal model's disable flags, and this thread's simulation workspace's copies of
    it (``robots.simulation`` runs on those) made again from it."""
    from gesto.robots import simulation

    model.opt.disableflags = flags
    workspace = simulation._workspace(model)
    for copy in workspace.copies:
        copy.opt.disableflags = flags


def main() -> None:
    import mujoco

    from gesto import robots
    from gesto.planning import plan
    from gesto.robots import simulation
    from gesto.service.resources import single_threaded_kernels
    from tests.planning.planning_cases import lognormal, minimum_jerk

    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeat", type=int, default=15)
    args = parser.parse_args()
    single_threaded_kernels()
    island = int(mujoco.mjtDisableBit.mjDSBL_ISLAND)
    print(f"simulate() of one nominal execution, best of {args.repeat}, islands on / off "
          "interleaved; medians over 6 plans")
    print(f"{'robot':<8} {'on [ms]':>8} {'off [ms]':>9} {'off/on':>7} {'position diff':>14}")
    for name in robots.list_robots():
        robot = robots.get_robot(name)
        model = robot.mujoco_model()
        shipped = model.opt.disableflags
        ratios, on_ms, off_ms, diff = [], [], [], 0.0
        try:
            for plane in ("frontal", "sagittal", "oblique"):
                for profile in (minimum_jerk(2.0), lognormal(1.4)):
                    trajectory = plan(robot, plane, profile).trajectory
                    runs = {}
                    times = {True: [], False: []}
                    for _ in range(args.repeat):
                        for on in (True, False):
                            set_flags(model, shipped & ~island if on else shipped | island)
                            started = time.perf_counter()
                            runs[on] = simulation.simulate(robot, trajectory)
                            times[on].append(time.perf_counter() - started)
                    on, off = min(times[True]), min(times[False])
                    on_ms.append(on * 1e3)
                    off_ms.append(off * 1e3)
                    ratios.append(off / on)
                    diff = max(diff, float(np.abs(runs[True].joint_positions
                                                  - runs[False].joint_positions).max()),
                               float(np.abs(runs[True].hand_positions
                                            - runs[False].hand_positions).max()))
        finally:
            set_flags(model, shipped)
        print(f"{name:<8} {statistics.median(on_ms):8.2f} {statistics.median(off_ms):9.2f} "
              f"{statistics.median(ratios):7.2f} {diff:14.1e}")


if __name__ == "__main__":
    main()
