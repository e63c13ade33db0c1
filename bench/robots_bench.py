"""Robots: first get_robot (cold, in a fresh process), fk and jacobian per call, and the
real-time factor of one simulated execution of a 3 s trajectory.

    .venv/bin/python -m bench.robots_bench
"""

from __future__ import annotations

import statistics
import subprocess
import sys
import timeit
from types import SimpleNamespace

import numpy as np

COLD = """
import time
t = time.perf_counter()
from gesto import robots
t_import = time.perf_counter() - t
t = time.perf_counter()
robots.get_robot({name!r})
print(t_import, time.perf_counter() - t)
"""


def cold_get_robot(name: str, runs: int = 3) -> tuple[float, float]:
    """(import robots, first get_robot) wall times [s], median over fresh processes."""
    imports, builds = [], []
    for _ in range(runs):
        out = subprocess.run([sys.executable, "-c", COLD.format(name=name)], check=True,
                             capture_output=True, text=True).stdout.split()
        imports.append(float(out[0]))
        builds.append(float(out[1]))
    return statistics.median(imports), statistics.median(builds)


def per_call(fn, number=2000, repeat=7) -> float:
    """Best-of-``repeat`` mean time per call [s]."""
    return min(timeit.repeat(fn, number=number, repeat=repeat)) / number


def sweep(robot, duration=3.0, rate=100.0):
    time = np.arange(int(duration * rate) + 1) / rate
    tau = time / duration
    shape = 10 * tau**3 - 15 * tau**4 + 6 * tau**5
    room = np.minimum(np.asarray(robot.limits.position_upper) - robot.start_configuration, 0.3)
    q = robot.start_configuration + np.outer(shape, room * 0.5)
    qd = np.gradient(q, 1 / rate, axis=0)
    return SimpleNamespace(joint_names=robot.joint_names, time=time, positions=q, velocities=qd)


def main() -> None:
    from gesto import robots
    from gesto.robots.simulation import simulate

    print("robot    import[s]  first get_robot[s]  fk[us]  jacobian[us]  sim RTF (3 s)")
    for name in robots.list_robots():
        t_import, t_build = cold_get_robot(name)
        robot = robots.get_robot(name)
        q = np.array(robot.start_configuration)
        fk = per_call(lambda robot=robot, q=q: robot.fk(q))
        jac = per_call(lambda robot=robot, q=q: robot.jacobian(q))
        trajectory = sweep(robot)
        simulate(robot, trajectory)  # warm-up: thread pool, caches
        factors = []
        for _ in range(7):
            # The whole call: controller model, model set-up and the rollout.
            seconds = min(timeit.repeat(lambda r=robot, t=trajectory: simulate(r, t),
                                        number=1, repeat=1))
            factors.append(3.0 / seconds)
        print(f"{name:<8} {t_import:9.3f}  {t_build:18.3f}  {fk * 1e6:6.1f}  {jac * 1e6:12.1f}"
              f"  {statistics.median(factors):8.0f}x")


if __name__ == "__main__":
    main()
