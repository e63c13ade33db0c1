"""How the validation's predictions depend on MuJoCo's time step: a convergence study.

For each robot, its three planes x both styles (the shipped model's profiles, seed 0,
``closest``), the nominal execution is simulated with the spec's time step and with finer and
coarser ones that divide the controller's period; every prediction is compared with the
finest step's, and the roll-out's time is given per execution.

    .venv/bin/python -m bench.physics_convergence [--robots baxter icub panda ur5e]

Read: the largest difference from the finest step over the six cases, per metric and time
step. A step whose differences are as small as the spec's own is as good a prediction.
"""

from __future__ import annotations

import argparse
import copy
import statistics

import numpy as np

METRICS = ("pearson", "peak_ratio", "delay", "speed_rmse", "path_deviation", "legibility")
FACTORS = (0.25, 0.5, 1.0, 2.0, 2.5, 5.0)  # times the spec's step


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--robots", nargs="+", default=["baxter", "icub", "panda", "ur5e"])
    args = parser.parse_args()

    from gesto import robots
    from gesto.generative import CarefulnessClassifier, Sampler
    from gesto.planning import cartesian_path, joint_path, rescale, retime
    from gesto.planning.validation import validate
    from gesto.robots.controllers import controller_references
    from gesto.service.resources import single_threaded_kernels

    single_threaded_kernels()
    sampler = Sampler.load(None)
    classify = CarefulnessClassifier.load(None).predict_proba
    for name in args.robots:
        robot = robots.get_robot(name)
        nominal = robot.mujoco_model()
        spec_step = nominal.opt.timestep
        cases = []
        for plane in ("frontal", "sagittal", "oblique"):
            path = cartesian_path(robot, plane)
            joints = joint_path(robot, path)
            for style in ("careful", "not_careful"):
                desired = rescale(sampler.sample(style, 1, 0)[0], path.length)
                cases.append((style, desired, retime(joints, desired, "closest").trajectory))
        period = controller_references(
            robot, np.asarray(cases[0][2].time), np.asarray(cases[0][2].positions),
            np.asarray(cases[0][2].velocities), cases[0][2].accelerations, 1.0).period
        # Steps that divide the controller's period, no coarser than it.
        steps = [f * spec_step for f in FACTORS
                 if f * spec_step <= period + 1e-12
                 and abs(period / (f * spec_step) - round(period / (f * spec_step))) < 1e-9]
        results = {}
        for step in steps:
            model = copy.copy(nominal)
            model.opt.timestep = step
            # The simulation takes the robot's cached model: swapped for this step, and put
            # back whatever happens.
            robot._mujoco_model = model
            try:
                rows, walls = [], []
                for style, desired, trajectory in cases:
                    checked = validate(robot, desired, trajectory, 1, 0, classifier=classify,
                                       style=style)
                    rows.append([checked.median[m] for m in METRICS])
                    walls.append(checked.executions[0].wall_time)
            finally:
                robot._mujoco_model = nominal
            results[step] = (np.array(rows), statistics.median(walls))
        finest = results[steps[0]][0]
        print(f"\n{name}: controller period {period * 1000:g} ms, spec step "
              f"{spec_step * 1000:g} ms; largest |difference| from the "
              f"{steps[0] * 1000:g} ms step over {len(cases)} cases")
        print(f"{'step [ms]':>10} {'roll-out [ms]':>14} " + " ".join(f"{m:>14}" for m in METRICS))
        for step in steps:
            rows, wall = results[step]
            worst = np.nanmax(np.abs(rows - finest), axis=0)
            mark = " (spec)" if abs(step - spec_step) < 1e-12 else ""
            print(f"{step * 1000:>10g} {wall * 1000:>14.2f} "
                  + " ".join(f"{w:>14.4f}" for w in worst) + mark)


if __name__ == "__main__":
    main()
