"""Baxter's RSDK joint trajectory action server, as it executes a ``FollowJointTrajectory``.

Ported from ``baxter_interface`` release 1.2.0 (RethinkRobotics/baxter_interface, BSD):
``src/joint_trajectory_action/joint_trajectory_action.py`` and its ``bezier.py``.

- The server runs at 100 Hz (``JointTrajectoryActionServer(rate=100.0)``; the script's
  ``--rate`` default).
- It fits, per joint, a cubic Bezier spline through the trajectory's points, each point the
  vector (position, velocity, acceleration) of that joint (``_compute_bezier_coeff``:
  ``bezier.de_boor_control_pts`` with natural end conditions, then
  ``bezier.bezier_coefficients``). The spline's parameter is the segment index, evaluated at
  the fraction of time elapsed within the segment (``_on_trajectory_action``): the velocity
  and acceleration it commands are the spline of the given velocities and accelerations, not
  the derivative of the position spline. The last point's velocity and acceleration are set
  to zero before the fit.
- In its default mode ``position_w_id`` it sends the interpolated positions as raw position
  commands (``Limb.set_joint_positions(raw=True)``) and the whole point (positions,
  velocities, accelerations) to ``inverse_dynamics_command``, from which the robot adds an
  inverse-dynamics torque feed-forward. After the last point it keeps commanding it
  (``goal_time``, then ``_command_stop``).

This release has the Bezier interpolation only (later Intera releases add minimum-jerk).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from scipy.linalg import solve_banded


def de_boor_control_points(points: np.ndarray) -> np.ndarray:
    """``bezier.de_boor_control_pts(points, natural=True)``: (N+1, k) -> (N+3, k)."""
    rows, k = points.shape
    n = rows - 1
    d = np.zeros((n + 3, k))
    if n > 2:
        # The tridiagonal system [4 1; 1 4 1; ...; 1 4] of the natural end conditions.
        size = n - 1
        bands = np.zeros((3, size))
        bands[0, 1:] = 1.0
        bands[1, :] = 4.0
        bands[2, :-1] = 1.0
        x = np.empty((size, k))
        x[0] = 6 * points[1] - points[0]
        x[size - 1] = 6 * points[-2] - points[-1]
        x[1:size - 1] = 6 * points[2:n - 1]
        d[2:n + 1] = solve_banded((1, 1), bands, x)
    else:
        d[2] = (6 * points[1] - points[0]) / 4.0
    d[0] = points[0]
    d[-1] = points[-1]
    d[1] = (2.0 / 3.0) * points[0] + (1.0 / 3.0) * d[2]
    d[n + 1] = (1.0 / 3.0) * d[-3] + (2.0 / 3.0) * points[-1]
    return d


def bezier_coefficients(points: np.ndarray, d: np.ndarray) -> np.ndarray:
    """``bezier.bezier_coefficients``: the four control points b0..b3 of each of the N
    segments, shape (N, 4, k)."""
    n = points.shape[0] - 1
    b = np.empty((n, 4, points.shape[1]))
    b[:, 0] = points[:-1]
    b[:, 3] = points[1:]
    left, right = d[1:n + 1], d[2:n + 2]  # d[i + 1], d[i + 2] for segment i
    b[:, 1] = (2.0 / 3.0) * left + (1.0 / 3.0) * right
    b[:, 2] = (1.0 / 3.0) * left + (2.0 / 3.0) * right
    b[n - 1, 1] = 0.5 * left[n - 1] + 0.5 * right[n - 1]
    b[n - 1, 2] = right[n - 1]
    b[0, 1] = left[0]  # the first segment's rule wins when there is only one
    b[0, 2] = 0.5 * left[0] + 0.5 * right[0]
    return b


def interpolate(time: np.ndarray, positions: np.ndarray, velocities: np.ndarray,
                accelerations: np.ndarray, ticks: np.ndarray):
    """Positions, velocities and accelerations the server commands at ``ticks`` [s].

    ``time`` (k,) and the (k, n) arrays are the trajectory's points; returns three (m, n).
    """
    n = positions.shape[1]
    velocities = velocities.copy()
    accelerations = accelerations.copy()
    velocities[-1] = 0.0  # "Force Velocites/Accelerations to zero at the final timestep"
    accelerations[-1] = 0.0
    points = np.hstack([positions, velocities, accelerations])  # each column a spline
    coefficients = bezier_coefficients(points, de_boor_control_points(points))
    segments = coefficients.shape[0]
    index = np.searchsorted(time, ticks, side="right")  # bisect.bisect(pnt_times, now)
    inside = index < time.size
    seg = np.clip(index - 1, 0, segments - 1)
    t = np.ones_like(ticks)
    span = time[np.minimum(index, time.size - 1)] - time[seg]
    t[inside] = (ticks[inside] - time[seg[inside]]) / span[inside]
    t = np.clip(t, 0.0, 1.0)[:, None]
    b = coefficients[seg]  # (m, 4, 3n)
    value = ((1 - t) ** 3 * b[:, 0] + 3 * (1 - t) ** 2 * t * b[:, 1]
             + 3 * (1 - t) * t**2 * b[:, 2] + t**3 * b[:, 3])
    value[~inside] = points[-1]  # past the end: the last point, held
    return value[:, :n], value[:, n:2 * n], value[:, 2 * n:]


def inverse_dynamics_feed_forward(robot, q: np.ndarray, qd: np.ndarray,
                                  qdd: np.ndarray) -> np.ndarray:
    """The inertial and velocity-dependent torque of the commanded motion [N m], (m, n).

    Gravity is left out: Baxter compensates it separately and always (the simulation does
    that through MuJoCo's gravity compensation).
    """
    model = pin.Model(robot.model)  # a copy without gravity: one RNEA per tick, not two
    model.gravity.setZero()
    data = model.createData()
    out = np.empty_like(q)
    for i in range(q.shape[0]):
        out[i] = pin.rnea(model, data, q[i], qd[i], qdd[i])
    return out
