"""Models of the robots' own trajectory controllers: what each does with the joint trajectory
gesto hands it, down to the set-points its joint servos receive.

Each model is a port of the vendor's published controller code (cited in its module), run
open loop on the trajectory: neither controller looks at the measured state above its joint
servos, so the whole reference is computed before the physics, which then rolls out in C.

- ``rsdk_joint_trajectory_action`` (Baxter, ``rsdk.py``): the RSDK joint trajectory action
  server, Bezier interpolation at 100 Hz, raw position commands with an inverse-dynamics
  feed-forward (``position_w_id``).
- ``icub_cartesian_controller`` (iCub, ``icub.py``): iCub's Cartesian controller, its
  joint-space minimum-jerk controller at a 10 ms period, streaming position-direct set-points.
- ``franka_joint_position`` (Panda, ``franka.py``): franka_ros's joint trajectory controller
  at 1 kHz into libfranka's joint position interface, through its rate limiter.
- ``ur_servoj`` (UR5e, ``ur.py``): the UR driver's joint trajectory controller at 500 Hz,
  each sample sent to ``servoj`` with the driver's look-ahead time and gain.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gesto.robots.controllers import franka, icub, rsdk, ur
from gesto.robots.spec import ControllerSpec


@dataclass(frozen=True)
class References:
    """What the joint servos receive at every controller tick ``period`` [s] apart.

    ``positions`` [rad] and ``velocities`` [rad/s] are the servo's set-points (``velocities``
    zero where the servo gets positions only), ``efforts`` [N m] a torque feed-forward added
    at the actuator (zero where the controller sends none). Shapes (m, n).
    """

    positions: np.ndarray
    velocities: np.ndarray
    efforts: np.ndarray
    period: float

    @property
    def ticks(self) -> np.ndarray:
        return np.arange(self.positions.shape[0]) * self.period


def controller_references(robot, time: np.ndarray, positions: np.ndarray,
                          velocities: np.ndarray, accelerations: np.ndarray | None,
                          duration: float) -> References:
    """The robot's controller run on a planned trajectory from 0 to ``duration`` [s].

    ``time`` (k,), ``positions``/``velocities``/``accelerations`` (k, n) are the trajectory
    as sent (``accelerations`` None: estimated from the velocities); past the trajectory's
    end each controller holds its last point, as the real ones do.
    """
    spec: ControllerSpec = robot.spec.controller
    period = 1.0 / spec.rate
    ticks = np.arange(int(np.ceil(duration / period - 1e-9)) + 1) * period
    time = np.asarray(time, float)
    positions = np.asarray(positions, float)
    velocities = np.asarray(velocities, float)
    if accelerations is None:
        accelerations = np.gradient(velocities, time, axis=0)
    accelerations = np.asarray(accelerations, float)
    if spec.kind == "rsdk_joint_trajectory_action":
        q, qd, qdd = rsdk.interpolate(time, positions, velocities, accelerations, ticks)
        if spec.feed_forward == "inverse_dynamics":
            efforts = rsdk.inverse_dynamics_feed_forward(robot, q, qd, qdd)
        else:
            efforts = np.zeros_like(q)
        # Raw position mode sends positions only: the servo's damping acts on the measured
        # velocity, and the feed-forward carries the motion's torque.
        return References(q, np.zeros_like(q), efforts, period)
    if spec.kind == "franka_joint_position":
        limits = robot.limits
        q, qd = franka.joint_position_references(
            time, positions, velocities, accelerations, ticks, np.asarray(limits.velocity),
            np.asarray(limits.acceleration), np.asarray(limits.jerk),
            cutoff_frequency=franka.FRANKA_ROS_CUTOFF_FREQUENCY)
    elif spec.kind == "ur_servoj":
        q, qd = ur.servoj_references(time, positions, velocities, accelerations, ticks,
                                     spec.lookahead_time, spec.gain)
    else:
        q, qd = icub.minimum_jerk_loop(time, positions, ticks,
                                       icub.execution_time(spec.trajectory_time, period), period)
    return References(q, qd, np.zeros_like(q), period)


def interpolated_commands(robot, time: np.ndarray, positions: np.ndarray,
                          velocities: np.ndarray, accelerations: np.ndarray,
                          ticks: np.ndarray) -> np.ndarray | None:
    """The joint positions (m, n) the robot's trajectory controller commands at ``ticks`` from
    a trajectory's points, before any rate limiting: what the robot checks the jerk of. For
    ``franka_joint_position``, the joint trajectory controller's quintic segments from the
    held first point (``franka.py``); None for a controller that checks no jerk."""
    if robot.spec.controller.kind != "franka_joint_position":
        return None
    return franka.trajectory_commands(time, positions, velocities, accelerations, ticks)


__all__ = ["References", "controller_references", "interpolated_commands"]
