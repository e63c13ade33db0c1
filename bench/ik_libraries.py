"""The IK along the path against the maintained IK libraries issue 17 names: pink (on
Pinocchio) and mink (on MuJoCo), each solving the same nodes from the same warm starts to
the same tolerance (1e-5 m, 1e-4 rad) with a posture task towards the same rest posture in
the first step (as gesto's null-space pull) and the joint limits, on their default QP
solver (daqp). U is toppra's pass on the same joint path (``hot_path_bench.unit``),
measured in the same run.

Neither library is a dependency of gesto: install them beside it to run this, e.g.

    .venv/bin/pip install --target /tmp/iklibs mink pin-pink qpsolvers daqp --no-deps
    PYTHONPATH=/tmp/iklibs .venv/bin/python -m bench.ik_libraries [--robots baxter icub]

Both libraries take one differential step per QP (``solve_ik`` returns a velocity, here
integrated over dt = 1 s, so the step is that velocity), as gesto's solver takes one damped
least-squares step per Jacobian; what differs is the work around each step.
"""

from __future__ import annotations

import argparse
import statistics

import numpy as np

POSITION, ORIENTATION = 1e-5, 1e-4  # [m], [rad]: what gesto's IK solves each node to
MAX_ITERATIONS = 100
POSTURE_COST = 1e-3  # the posture task's weight against the frame task's 1


def march(nodes_targets, rotation, first_q, solve_node) -> tuple[np.ndarray, list[int]]:
    """Solve the nodes in order from ``first_q``, each warm-started by extrapolating the last
    two solutions, as gesto's march does. Returns the solutions and each node's iterations."""
    solutions, iterations = [np.asarray(first_q, float)], [0]
    for k, target in enumerate(nodes_targets[1:], start=1):
        guess = solutions[-1] if k < 2 else 2 * solutions[-1] - solutions[-2]
        q, n = solve_node(guess, target, rotation)
        solutions.append(q)
        iterations.append(n)
    return np.array(solutions), iterations


def errors(robot, q, target, rotation) -> tuple[float, float]:
    from gesto.planning.ik import pose_error

    pose = np.eye(4)
    pose[:3, :3], pose[:3, 3] = rotation, target
    return pose_error(robot, q, pose)


def pink_solver(robot, rest):
    import pink
    import pinocchio as pin
    from pink.tasks import FrameTask, PostureTask

    frame = robot.model.frames[robot.frame_id].name
    task = FrameTask(frame, position_cost=1.0, orientation_cost=1.0, lm_damping=1e-4)
    posture = PostureTask(cost=POSTURE_COST)
    posture.set_target(np.asarray(rest, float))
    data = robot.model.createData()

    def solve_node(guess, target, rotation):
        configuration = pink.Configuration(robot.model, data, guess.copy())
        task.set_target(pin.SE3(np.asarray(rotation), np.asarray(target)))
        for n in range(1, MAX_ITERATIONS + 1):
            velocity = pink.solve_ik(configuration, [task, posture] if n == 1 else [task],
                                     1.0, solver="daqp", damping=1e-12, safety_break=False)
            configuration.integrate_inplace(velocity, 1.0)
            position, orientation = errors(robot, configuration.q, target, rotation)
            if position < POSITION and orientation < ORIENTATION:
                break
        return configuration.q.copy(), n

    return solve_node


def mink_solver(robot, rest):
    import mink

    model = robot.mujoco_model()
    dof = robot.dof  # the arm's joints come first; Baxter's motor rotors after them
    configuration = mink.Configuration(model)
    task = mink.FrameTask("end_effector", "site", position_cost=1.0, orientation_cost=1.0,
                          lm_damping=1e-4)
    posture = mink.PostureTask(model, cost=POSTURE_COST)
    full_rest = np.zeros(model.nq)
    full_rest[:dof] = rest
    posture.set_target(full_rest)
    limits = [mink.ConfigurationLimit(model)]

    def solve_node(guess, target, rotation):
        q = np.zeros(model.nq)
        q[:dof] = guess
        configuration.update(q)
        task.set_target(mink.SE3.from_rotation_and_translation(
            mink.SO3.from_matrix(np.asarray(rotation)), np.asarray(target)))
        for n in range(1, MAX_ITERATIONS + 1):
            velocity = mink.solve_ik(configuration, [task, posture] if n == 1 else [task],
                                     1.0, solver="daqp", damping=1e-12, limits=limits)
            configuration.integrate_inplace(velocity, 1.0)
            position, orientation = errors(robot, configuration.q[:dof], target, rotation)
            if position < POSITION and orientation < ORIENTATION:
                break
        return configuration.q[:dof].copy(), n

    return solve_node


def path_row(robot, plane: str, repeat: int) -> tuple[float, dict, list[str], int]:
    """U, each solver's best time on this path, a note per library and the node count."""
    from bench.hot_path_bench import U_REPEAT, best, unit
    from gesto.planning import cartesian_path, joint_path

    rest = np.asarray(robot.start_configuration, float)
    path = cartesian_path(robot, plane)
    joints = joint_path(robot, path)
    targets = path(np.asarray(joints.nodes))
    rotation = np.asarray(path.rotation)
    times = {"gesto": best(lambda: joint_path(robot, path), repeat)}
    notes = []
    for library, make in (("pink", pink_solver), ("mink", mink_solver)):
        solve_node = make(robot, rest)

        def run(solve_node=solve_node):
            return march(targets, rotation, joints.configurations[0], solve_node)

        solutions, iterations = run()  # and warms the library up
        times[library] = best(run, repeat)
        worst = max(errors(robot, q, t, rotation)[0]
                    for q, t in zip(solutions, targets, strict=True))
        notes.append(f"{library} {statistics.mean(iterations[1:]):.1f} it, "
                     f"{worst * 1000:.3f} mm, "
                     f"{np.abs(solutions - joints.configurations).max():.3f} rad")
    return unit(joints, U_REPEAT), times, notes, len(targets)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--robots", nargs="+", default=["baxter", "icub"])
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()

    from gesto import robots
    from gesto.service.resources import single_threaded_kernels

    single_threaded_kernels()
    print(f"{'path':<18} {'U [ms]':>7} {'gesto':>8} {'pink':>8} {'mink':>8}   iterations a "
          f"node (pink, mink), worst error, largest joint difference from gesto's nodes")
    ratios = {"gesto": [], "pink": [], "mink": []}
    for name in args.robots:
        robot = robots.get_robot(name)
        for plane in ("frontal", "sagittal", "oblique"):
            u, times, notes, count = path_row(robot, plane, args.repeat)
            for library, seconds in times.items():
                ratios[library].append(seconds / u)
            print(f"{name + ' ' + plane:<18} {u * 1000:7.2f} "
                  + " ".join(f"{times[k] / u:7.2f}U" for k in ("gesto", "pink", "mink"))
                  + f"   {count} nodes; " + "; ".join(notes))
    print("\nmedians, ratio to U: " + ", ".join(
        f"{k} {statistics.median(v):.2f}U" for k, v in ratios.items()) + " (target <= 0.4U)")
    print("gesto's time is its whole joint_path (the march, the refinement of the spline "
          "midpoints, the spline and the limit check); the libraries' the march alone; each "
          f"the best of {args.repeat} after a warm-up")


if __name__ == "__main__":
    main()
