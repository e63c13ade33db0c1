"""The hot path against the speed of its libraries (issue 17): every stage of a validated
trajectory request, as a ratio to one unit U measured in the same run.

U is toppra's own ``TOPPRA(...).compute_parameterization(0, 0)`` on the same joint path, with
joint velocity and acceleration constraints on 101 grid points, the path's spline built
beforehand. Medians over Baxter and iCub x three planes x both styles (the issue's set; the
Panda and UR5e are printed beside them), each case timed ``--repeat`` times, best kept.
``rollout`` is the part of ``validation`` spent in MuJoCo's own ``mujoco.rollout`` call, and
``pinocchio`` the time of the library calls the IK makes at the least (a Jacobian and a frame
placement at each node, twice): what each stage cannot go below without changing what it
computes. ``--edges`` likewise times toppra's own parametrization on each retiming's grid,
and the last line the shipped network's forward passes inside one profile.

    .venv/bin/python -m bench.hot_path_bench [--repeat 5] [--robots baxter icub]
    .venv/bin/python -m bench.hot_path_bench --edges --robots baxter icub
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

import numpy as np


def best(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        started = time.perf_counter()
        fn()
        times.append(time.perf_counter() - started)
    return min(times)


def unit(joints, repeat: int) -> float:
    """U: toppra's parametrization of this joint path, 101 grid points."""
    grid = np.linspace(*joints.path_interval, 101)
    return best(lambda: toppra_on(joints, grid), repeat)


def case_times(robot, plane: str, style: str, sampler, classify, repeat: int) -> dict:
    from gesto.planning import cartesian_path, joint_path, plan, rescale, retime
    from gesto.planning.validation import validate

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
        "pinocchio": best(lambda: pinocchio_calls(joints), repeat),
        "closest": best(lambda: retime(joints, desired, "closest"), repeat),
        **validation_times(lambda: validate(robot, desired, retiming.trajectory, 1, 0,
                                            classifier=classify, style=style), repeat),
    }


def pinocchio_calls(joints) -> None:
    """The Pinocchio calls of the IK at the least: two evaluations (Jacobian and frame
    placement) per node, which is what a converged node takes (pose, step, pose)."""
    import pinocchio as pin

    robot = joints.robot
    model, data, frame = robot.model, robot._data, robot.frame_id
    aligned = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    for q in joints.configurations:
        for _ in range(2):
            pin.computeFrameJacobian(model, data, q, frame, aligned)
            pin.updateFramePlacement(model, data, frame)


def toppra_on(joints, grid_s: np.ndarray) -> None:
    """toppra's own ``TOPPRA(...).compute_parameterization(0, 0)`` of ``joints`` on the grid
    ``grid_s``, under joint velocity and acceleration constraints (U's set-up)."""
    import toppra

    limits = joints.robot.limits
    v, a = np.asarray(limits.velocity), np.asarray(limits.acceleration)
    toppra.algorithm.TOPPRA(
        [toppra.constraint.JointVelocityConstraint(np.column_stack([-v, v])),
         toppra.constraint.JointAccelerationConstraint(np.column_stack([-a, a]))],
        joints, gridpoints=np.array(grid_s), solver_wrapper="seidel",
    ).compute_parameterization(0.0, 0.0)


def network_passes(sampler, style: str, repeat: int) -> float:
    """Seconds of the flow model's forward passes inside one profile: its ODE's
    evaluations (two per midpoint step) on one series, nothing around them."""
    import torch

    from gesto.generative.checkpoint import field_from_checkpoint, load_checkpoint
    from gesto.generative.flow_model import guided

    path = sampler.checkpoint_path
    field = field_from_checkpoint(load_checkpoint(path), path)
    steps, length = field.config.ode_steps, field.config.max_len
    with torch.inference_mode():
        velocity = guided(field, torch.full((1,), float(style == "careful")),
                          torch.tensor([length // 2]), 1.0)
        x, tau = torch.zeros(1, length), torch.zeros(1)

        def passes():
            for _ in range(2 * steps):
                velocity(x, tau)

        return best(passes, repeat)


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
    from gesto import robots
    from gesto.planning import cartesian_path, joint_path, rescale, retime
    from gesto.planning.retiming.grid import build_grid
    from gesto.service.resources import single_threaded_kernels
    from tests.planning.test_planning_edges import EDGES

    single_threaded_kernels()
    paths = []
    for name in names:
        robot = robots.get_robot(name)
        for plane in ("frontal", "sagittal", "oblique"):
            joints = joint_path(robot, cartesian_path(robot, plane))
            paths.append((joints, unit(joints, U_REPEAT)))
    print(f"closest with sampling over {', '.join(names)} x 3 planes, ratio to U (best of "
          f"{repeat}); target <= 0.6 U")
    print(f"{'edge profile':<24} {'samples':>8} {'grid':>6} {'median':>8} {'largest':>8} "
          f"{'toppra on that grid':>20}")
    for label, make in EDGES.items():
        profile = make()
        ratios, floors, sizes = [], [], []
        for joints, u in paths:
            desired = rescale(profile, joints.cartesian.length)
            ratios.append(best(lambda j=joints, d=desired: retime(j, d, "closest"), repeat) / u)
            grid = build_grid(joints, desired)[0].s  # the grid ``retime`` solves on
            floors.append(best(lambda j=joints, g=grid: toppra_on(j, g), repeat) / u)
            sizes.append(grid.size)
        print(f"{label:<24} {desired.speed.size:>8} {int(statistics.median(sizes)):>6} "
              f"{statistics.median(ratios):7.2f}U {max(ratios):7.2f}U "
              f"{statistics.median(floors):19.2f}U")


U_REPEAT = 15
# None: no target of its own (part of another stage). One profile, whose target is in ms, is
# timed once per style after the table: it is the same draw on every robot and plane.
TARGETS = {"request": 2.5, "plan": 1.2, "ik": 0.4, "pinocchio": None, "closest": 0.6,
           "validation": 1.0, "rollout": None}
TARGET_TEXT = {"pinocchio": "(in ik)", "rollout": "(in valid.)"}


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

    from gesto import robots
    from gesto.generative import CarefulnessClassifier, Sampler
    from gesto.service.resources import single_threaded_kernels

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
    print("\nmedians, ratio to U")
    issue_set = [n for n in ("baxter", "icub") if n in ratios]
    # The issue's set, when both of its robots ran; then each robot alone.
    both = [("+".join(issue_set), issue_set)] if len(issue_set) > 1 else []
    groups = both + [(n, [n]) for n in ratios]
    for label, names in groups:
        cells = []
        for s in stages:
            median = statistics.median([r for n in names for r in ratios[n][s]])
            cells.append(f"{median:9.2f}U")
        print(f"{label:<28} {'':>7} " + " ".join(cells))
    print("targets                              " + " ".join(
        f"{'<= ' + str(TARGETS[s]) + 'U' if TARGETS[s] else TARGET_TEXT[s]:>10}"
        for s in stages))
    # A few milliseconds each: the best of as many tries as U's keeps the noise out.
    tries = max(args.repeat, U_REPEAT)
    sample = statistics.median(best(lambda s=s: sampler.sample(s, 1, 0), tries)
                               for s in ("careful", "not_careful"))
    print(f"sampling one profile: {sample * 1000:.2f} ms (target 1 ms)")
    if sampler.family == "flow":
        passes = statistics.median(network_passes(sampler, s, tries)
                                   for s in ("careful", "not_careful"))
        print(f"  of which at least the network's own forward passes: {passes * 1000:.2f} ms")
    print(f"load average now {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
