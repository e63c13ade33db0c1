"""What the service says of a robot, over HTTP (``GET /v1/robots/{name}``, its forward
kinematics) and on the command line (``gesto robots``): its joints and their limits, its start
configuration, planes and controller, and where its hand is."""

from __future__ import annotations

import numpy as np


def controller_info(controller) -> dict:
    from gesto.robots.controllers.icub import execution_time

    effective = None
    if controller.trajectory_time is not None:
        effective = execution_time(controller.trajectory_time, 1.0 / controller.rate)
    return {
        "kind": controller.kind,
        "rate": controller.rate,
        "trajectory_time": effective,
        "interpolation": controller.interpolation,
        "feed_forward": controller.feed_forward,
        "lookahead_time": controller.lookahead_time,
        "gain": controller.gain,
    }


def describe(robot) -> dict:
    """A robot as plain JSON-able data: joints with limits, start configuration, planes."""
    limits = robot.limits
    return {
        "name": robot.name,
        "description": robot.spec.description,
        "end_effector_frame": robot.spec.end_effector_frame,
        "joints": [
            {
                "name": name,
                "position_lower": float(limits.position_lower[i]),
                "position_upper": float(limits.position_upper[i]),
                "velocity": float(limits.velocity[i]),
                "acceleration": float(limits.acceleration[i]),
                "jerk": None if limits.jerk is None or not np.isfinite(limits.jerk[i])
                else float(limits.jerk[i]),
                "effort": float(limits.effort[i]),
                "start": float(robot.start_configuration[i]),
            }
            for i, name in enumerate(robot.joint_names)
        ],
        "planes": {
            name: {
                "direction": plane.direction.tolist(),
                "center": plane.center.tolist(),
                "length": plane.length,
            }
            for name, plane in robot.planes.items()
        },
        "controller": controller_info(robot.spec.controller),
        "hand_start": hand_pose(robot, robot.start_configuration),
        "reach": reach_info(robot),
    }


def hand_pose(robot, q) -> dict:
    pose = robot.fk(q)
    return {"position": pose[:3, 3].tolist(), "rotation": pose[:3, :3].tolist()}


def reach_info(robot) -> dict:
    from gesto.planning.goals import reach, reach_box

    lower, upper = reach_box(robot)
    center, radius = reach(robot)
    return {"box_lower": lower.tolist(), "box_upper": upper.tolist(),
            "sphere_center": center.tolist(), "sphere_radius": radius}
