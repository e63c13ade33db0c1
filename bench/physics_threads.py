"""Repetitions on one thread and in MuJoCo's roll-out threads (``robots.simulation.
PHYSICS_THREADS``), on every shipped robot: the time of ``simulate_repetitions`` (the
controller's references, the roll-out and the recorded executions) for 2, 5 and 10 perturbed
repetitions of the same plans (frontal and oblique lines, a careful and a not-careful
synthetic profile), one thread against the shipped setting, interleaved, best of
``--repeat``; and whether the executions are equal to the bit.

``--load``: instead, a real ``gesto serve`` (1 worker, its 2 compute threads) under 8
concurrent clients of 5-repetition validated requests for ``--duration`` seconds, with
``GESTO_PHYSICS_THREADS`` 1 (the service's default) and 2, in interleaved rounds: what the
roll-out threads do to a loaded server's throughput.

    .venv/bin/python -m bench.physics_threads [--repeat 9] [--load [--rounds 2 --duration 20]]
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def equal(first, second) -> bool:
    return all(np.array_equal(a.hand_positions, b.hand_positions)
               and np.array_equal(a.joint_positions, b.joint_positions)
               and np.array_equal(a.joint_torques, b.joint_torques)
               for a, b in zip(first, second, strict=True))


LOAD_BODY = {"robot": "baxter", "plane": "frontal", "style": "careful", "validate": True,
             "repetitions": 5}


def under_load(rounds: int, duration: float) -> None:
    import asyncio

    from bench.load import run_load
    from gesto.generative.checkpoint import DEFAULT_CHECKPOINT
    from tests.localserver import serve

    print(f"gesto serve, 1 worker, 8 clients of {LOAD_BODY['repetitions']}-repetition "
          f"validated requests, {duration:g} s a run (bare wire client)")
    print(f"{'round':>5} {'physics threads':>15} {'requests/s':>10} {'p50 [ms]':>9} "
          f"{'server cores':>12} {'errors':>6}")
    for round_ in range(rounds):
        for threads in (1, 2):
            with serve(DEFAULT_CHECKPOINT, env={"GESTO_PHYSICS_THREADS": str(threads)}) as (
                    url, process):
                result = asyncio.run(run_load(url, 8, duration, warmup=4.0, body=LOAD_BODY,
                                              pid=process.pid, stagger=0.05, client="wire"))
            print(f"{round_:>5} {threads:>15} {result['rps']:10.2f} {result['p50_ms']:9.0f} "
                  f"{result['server_cpu_cores']:12.2f} {result['errors']:>6}", flush=True)


def main() -> None:
    from gesto import robots
    from gesto.planning import plan
    from gesto.robots import simulation
    from gesto.service.resources import single_threaded_kernels
    from tests.planning.planning_cases import lognormal, minimum_jerk

    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeat", type=int, default=9)
    parser.add_argument("--load", action="store_true", help="a loaded server instead")
    parser.add_argument("--rounds", type=int, default=2)
    parser.add_argument("--duration", type=float, default=20.0)
    args = parser.parse_args()
    if args.load:
        under_load(args.rounds, args.duration)
        return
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
                            simulation.set_physics_threads(threads)
                            started = time.perf_counter()
                            runs[threads] = simulation.simulate_repetitions(
                                robot, trajectory, repetitions, seed=0)
                            times[threads].append(time.perf_counter() - started)
                    simulation.set_physics_threads(shipped)
                    one, many = min(times[1]), min(times[shipped])
                    alone.append(one * 1e3)
                    threaded.append(many * 1e3)
                    ratios.append(many / one)
                    same = same and equal(runs[1], runs[shipped])
                print(f"{name:<8} {repetitions:>4} {statistics.median(alone):14.2f} "
                      f"{statistics.median(threaded):15.2f} {statistics.median(ratios):6.2f} "
                      f"{'yes' if same else 'NO':>6}", flush=True)
    finally:
        simulation.set_physics_threads(shipped)


if __name__ == "__main__":
    main()
