"""Retiming at the edges: cost against profile size, the largest input the service accepts, and
what the modes do to the shipped model's own samples.

    .venv/bin/python -m bench.retiming_bench              # all three parts
    .venv/bin/python -m bench.retiming_bench --part size  # one of: size, largest, sampled

Targets (issue 12): a retiming's cost grows at most linearly with the number of samples, with
no per-size build that dominates; the largest input the service accepts plans in under 1 s.
``sampled`` reports, over 96 sampled profiles (2 robots x 3 planes x 2 styles x 8 seeds), how
many ``exact`` rejects and where, ``scaled``'s factors, how many ``closest`` returns unchanged,
and the largest limit use of any trajectory by its own finite differences.
Figures are wall-clock on this machine; it may be shared, so the load average is printed.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time
from dataclasses import dataclass

import numpy as np

from gesto.planning import cartesian_path, joint_path, plan, rescale, retime
from gesto.planning.errors import InfeasibleProfile
from gesto.planning.retiming import GRID_MODES as MODES
from gesto.planning.retiming import closest
from gesto.robots import get_robot


@dataclass(frozen=True)
class Profile:
    dt: float
    speed: np.ndarray


def bell(duration: float, samples: int) -> Profile:
    tau = np.linspace(0.0, 1.0, samples)
    return Profile(dt=duration / (samples - 1), speed=30 * tau**2 * (1 - tau) ** 2)


def part_size() -> None:
    """``closest`` on a profile the limits cut (a 1 s bell), for growing sample counts: the
    first call per size (nothing is built per size without the jerk term) and the median of
    five more."""
    print("closest on a 1 s bell, Baxter frontal, 100 Hz control rate")
    print(f"{'samples':>8} {'first [s]':>10} {'median [s]':>11} {'per sample [us]':>16} "
          f"{'grid nodes':>10}")
    arm = get_robot("baxter")
    path = cartesian_path(arm, "frontal")
    joints = joint_path(arm, path)
    for samples in (250, 1000, 2000, 3000, 10000):
        desired = rescale(bell(1.0, samples), path.length)
        closest._PATTERNS.clear()
        start = time.perf_counter()
        result = retime(joints, desired, "closest")
        first = time.perf_counter() - start
        repeats = []
        for _ in range(5):
            start = time.perf_counter()
            retime(joints, desired, "closest")
            repeats.append(time.perf_counter() - start)
        median = statistics.median(repeats)
        print(f"{samples:>8} {first:>10.3f} {median:>11.3f} {1e6 * median / samples:>16.1f} "
              f"{result.grid.size:>10}")
    print("(profiles over 1001 samples are resampled onto 1001: planning.profile)")


def part_largest() -> None:
    """The largest request the service accepts: 10,000 samples, a trajectory of up to 10 s,
    1000 Hz control; every mode on both robots (plan only, as ``planning.plan``)."""
    print("largest accepted input: 10,000 samples, 1000 Hz control, plan only")
    plan("baxter", "frontal", bell(2.0, 50))  # warm-up: imports, IK caches
    worst = 0.0
    for duration in (1.0, 3.0, 9.9):
        for mode in MODES:
            for robot in ("baxter", "icub"):
                start = time.perf_counter()
                try:
                    result = plan(robot, "frontal", bell(duration, 10_000), mode=mode,
                                  control_rate=1000.0)
                    outcome = f"{result.status.value}, {result.duration:.3f} s"
                except InfeasibleProfile:
                    outcome = "InfeasibleProfile"
                seconds = time.perf_counter() - start
                worst = max(worst, seconds)
                print(f"  {duration:4.1f} s bell {mode:12s} {robot:6s} {seconds:6.3f} s  "
                      f"({outcome})")
    print(f"worst: {worst:.3f} s (target: under 1 s)")


def part_sampled() -> None:
    from gesto.generative.sample import Sampler

    sampler = Sampler.load()
    rejects = at_ramp = unchanged = 0
    scales, worst = [], 0.0
    count = 0
    for robot in ("baxter", "icub"):
        limits = get_robot(robot).limits
        for plane in ("frontal", "sagittal", "oblique"):
            for style in ("careful", "not_careful"):
                for seed in range(8):
                    profile = sampler.sample(style, 1, seed)[0]
                    count += 1
                    scaled = plan(robot, plane, profile, mode="scaled")
                    desired = scaled.desired
                    scales.append(scaled.time_scale)
                    try:
                        plan(robot, plane, profile, mode="exact")
                    except InfeasibleProfile as error:
                        rejects += 1
                        lead, tail = desired.ramps
                        at_ramp += (error.time <= lead + 1e-9
                                    or error.time >= desired.duration - tail - 1e-9)
                    nearest = plan(robot, plane, profile, mode="closest")
                    unchanged += nearest.status.value == "unchanged"
                    for result in (scaled, nearest, plan(robot, plane, profile,
                                                         mode="time_optimal")):
                        q = result.trajectory.positions
                        h = 1.0 / result.trajectory.control_rate
                        worst = max(worst,
                                    float((np.abs(np.diff(q, axis=0)) / h
                                           / limits.velocity).max()),
                                    float((np.abs(np.diff(q, 2, axis=0)) / h**2
                                           / limits.acceleration).max()),
                                    float((np.abs(result.trajectory.velocities)
                                           / limits.velocity).max()),
                                    float((np.abs(result.trajectory.accelerations)
                                           / limits.acceleration).max()))
    scales = np.array(scales)
    print(f"{count} sampled profiles (shipped model, seeds 0-7):")
    print(f"  exact rejects {rejects} ({at_ramp} of them at a ramp to rest)")
    print(f"  scaled factor: median {np.median(scales):.3f}, max {scales.max():.3f}, "
          f"1.0 for {int(np.sum(scales == 1.0))}")
    print(f"  closest unchanged: {unchanged}")
    print(f"  largest limit use of any scaled/closest/time_optimal trajectory (finite "
          f"differences and reported values): {worst:.6f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--part", choices=("size", "largest", "sampled"), action="append")
    args = parser.parse_args()
    print(f"load average {os.getloadavg()[0]:.2f}, {os.cpu_count()} CPUs")
    for part in args.part or ("size", "largest", "sampled"):
        print()
        {"size": part_size, "largest": part_largest, "sampled": part_sampled}[part]()


if __name__ == "__main__":
    main()
