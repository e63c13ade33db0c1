"""The UR5e under Universal_Robots_ROS2_Driver: the joint trajectory controller streaming
``servoj``.

The driver's side is ported, from these repositories and commits:

- ``UniversalRobots/Universal_Robots_ROS2_Driver`` 7.0.0+
  (696e1a7b7f46edd7092c9a9237f33b526a981cf1, BSD-3):
  ``ur_robot_driver/config/ur5e_update_rate.yaml`` (``update_rate: 500``);
  ``ur_robot_driver/config/ur_controllers.yaml`` (``joint_trajectory_controller``, the launch
  files' default ``initial_joint_controller``: command interface ``position``);
  ``ur_robot_driver/urdf/ur.ros2_control.xacro`` (``servoj_gain`` 2000,
  ``servoj_lookahead_time`` 0.03); ``ur_robot_driver/src/hardware_interface.cpp``
  (``URPositionHardwareInterface::write``: each cycle's position command goes to
  ``writeJointCommand(..., MODE_SERVOJ)``).
- ``ros-controls/ros2_controllers`` (94e74de35f9d04f313aca8f29df66c3a76004aa7, 6.9.0+, Apache-2.0),
  ``joint_trajectory_controller``: ``src/trajectory.cpp`` (``Trajectory::sample``: the segment
  with t0 <= t < t1, past the end the last point; ``interpolate_between_points``: linear,
  cubic or quintic by the derivatives given, the formulas of ROS 1's
  ``QuinticSplineSegment``, hence ``franka.sample_splines``);
  ``include/joint_trajectory_controller/interpolation_methods.hpp``
  (``DEFAULT_INTERPOLATION = VARIABLE_DEGREE_SPLINE``); ``src/joint_trajectory_controller.cpp``
  (``update``: ``traj_time_`` starts at the first update and advances by ``period *
  scaling_factor_``; the command is the sample at ``traj_time_ + update_period_``, since
  ros2_controllers 4.17, PR #1306).
- ``UniversalRobots/Universal_Robots_Client_Library`` 2.14.0+
  (c5d1e26c719d4c681ba03bf1a43d64806021557d, Apache-2.0): ``resources/external_control.urscript``
  (``servoThread``: every robot step, ``servoj(q, t=steptime, lookahead_time=..., gain=...)``
  on the latest target; ``set_servo_setpoint``/``targetWithinLimits``: a target that would
  need more than ``JOINT_IGNORE_SPEED = 20.0`` rad/s from the last accepted one, and from where
  the robot is, is ignored); ``src/ur/ur_driver.cpp`` (``SERVO_J_REPLACE`` becomes
  ``lookahead_time=..., gain=...``).

Timing: the command the controller writes at a cycle is sampled one period ahead, and it
reaches the robot's servo thread one cycle later (the guess here: one cycle of transport, no
late packets, so the servo thread never extrapolates); the two cancel and the target servoj
gets at tick k is the trajectory sampled at tick k. Speed scaling is taken at 100 %.

``servoj`` itself runs in UR's closed firmware: what follows is a model, not a port. UR
documents it as a proportional tracker with a look-ahead: "The gain parameter works the same
way as the P-term of a PID controller, where it adjusts the current position towards the
desired (q) ... The parameter lookahead_time is used to project the current position forward
in time with the current velocity. A low value gives fast reaction, a high value prevents
overshoot. ... A high gain or a short lookahead time may cause instability and vibrations"
(universal-robots.com/articles/ur/programming/servoj-command), and in the script manual
"lookahead_time: time [S], range [0.03,0.2] smoothens the trajectory with this lookahead time;
gain: proportional gain for following target position, range [100,2000]". Read literally, the
set-point's acceleration is proportional to the target minus the current set-point projected
ahead by its velocity,

    qdd_s = gain * (q_target - (q_s + lookahead_time * qd_s)),

a second-order tracker with natural frequency sqrt(gain) and damping ratio
lookahead_time * sqrt(gain) / 2 (0.67 at the driver's 0.03 s and 2000; 0.87 at the script
manual's defaults 0.1 s and 300), whose steady lag behind a ramp is exactly lookahead_time,
whatever the gain. That matches what is measured: Universal_Robots_Client_Library issue #86
(a UR10e at 500 Hz, servoj(q, 0, 0, 0.002, 0.03, 1200)) finds the actual joints 34 ms behind
the sent targets by cross-correlation against 4-6 ms for the communication alone, i.e. about
the 30 ms lookahead; the driver's documentation says a larger lookahead_time "will also
introduce a higher delay"; and position-streaming users report overshoot
(ur_modern_driver issues #47 and #110, Universal_Robots_ROS_Driver issue #555), which a
first-order lag could not produce. (UR's warning that a high gain may cause vibrations the
model does not reproduce: its damping grows with the gain; that comes from the delays and
compliance of the real arm.) The alternatives the docs allow fit worse: a first-order
lag of time constant lookahead_time (or a velocity law qd_s = gain * (q_target - q_s -
lookahead_time * qd_s), a lag of lookahead_time + 1/gain) never overshoots and leaves the gain
almost no effect, and extrapolating the target ahead would lead it rather than lag it. The
gain is taken in 1/s^2 and acts on the set-point (UR's "current position" is the robot's; the
model runs open loop, as the joint servos below it are taken to track their set-point). The
model is integrated exactly over each robot step with the target held (zero-order hold).

Left out: the speed scaling of the scaled trajectory controller and the robot's speed slider,
the servo thread's extrapolation when a target is late, the JTC's tolerance checks (a goal
aborted for tracking error), and whatever limits the firmware puts on servoj's accelerations
(undocumented).
"""

from __future__ import annotations

import numpy as np

from gesto.robots.controllers.franka import sample_splines

JOINT_IGNORE_SPEED = 20.0  # [rad/s], external_control.urscript
DRIVER_SERVOJ_GAIN = 2000.0  # ur.ros2_control.xacro / ur_driver.h's default
DRIVER_SERVOJ_LOOKAHEAD_TIME = 0.03  # [s], ur.ros2_control.xacro / ur_driver.h's default
UR5E_UPDATE_RATE = 500.0  # [Hz], ur5e_update_rate.yaml (the e-Series' 2 ms steptime)


def _expm(matrix):
    """exp(matrix) of a small matrix, by scaling and squaring a Taylor series (scipy's
    expm costs milliseconds here for a 3 x 3)."""
    norm = np.abs(matrix).sum(axis=1).max()
    squarings = max(0, int(np.ceil(np.log2(norm / 0.25)))) if norm > 0.25 else 0
    scaled = matrix / 2.0**squarings
    term = np.eye(matrix.shape[0])
    result = term.copy()
    for i in range(1, 14):  # |scaled| <= 1/4: the remainder is below 1e-17
        term = term @ scaled / i
        result += term
    for _ in range(squarings):
        result = result @ result
    return result


def servoj_step(lookahead_time: float, gain: float, period: float):
    """The servoj model over one step with the target held: x' = Phi x + Gamma u, for the
    state x = (q_s, qd_s) of one joint and its target u. Returns Phi (2, 2), Gamma (2,)."""
    block = np.zeros((3, 3))
    block[:2, :2] = [[0.0, 1.0], [-gain, -gain * lookahead_time]]
    block[1, 2] = gain
    e = _expm(block * period)
    return e[:2, :2], e[:2, 2]


def _impulse_response(phi, gamma, m: int):
    """Phi^j Gamma for j = 0 .. m-1, (m, 2): the end-of-step state after a unit target held
    for the step j steps before, filled by doubling."""
    h = np.empty((m, 2))
    h[0] = gamma
    power = phi
    filled = 1
    while filled < m:
        take = min(filled, m - filled)
        h[filled:filled + take] = h[:take] @ power.T
        power = power @ power
        filled += take
    return h


def servoj_model(targets, initial_position, lookahead_time: float, gain: float,
                 period: float):
    """The servoj set-points, position and velocity, at the end of each step, each (m, n),
    for the targets (m, n) it receives, from rest at ``initial_position`` (n,).

    The model is linear, time-invariant and the same for every joint: the state after step
    k is sum_i Phi^(k-i) Gamma u_i, a convolution of the targets (from the start) with the
    impulse response, computed by FFT."""
    targets = np.asarray(targets, float)
    q0 = np.asarray(initial_position, float)
    m = targets.shape[0]
    phi, gamma = servoj_step(lookahead_time, gain, period)
    h = _impulse_response(phi, gamma, m)
    size = 1 << (2 * m - 1).bit_length()
    spectrum = np.fft.rfft(targets - q0, size, axis=0)
    response = np.fft.rfft(h, size, axis=0)
    q = np.fft.irfft(spectrum * response[:, :1], size, axis=0)[:m]
    qd = np.fft.irfft(spectrum * response[:, 1:], size, axis=0)[:m]
    return q + q0, qd


def _accept(targets, q0, period, lookahead_time, gain):
    """``set_servo_setpoint``: the target each step keeps, a target that would need more than
    JOINT_IGNORE_SPEED from the last accepted one, and from the robot (its servoj set-point
    here), being ignored. Returns the accepted targets and, where one was ignored, the
    set-points computed along the way (else None)."""
    step = np.abs(np.diff(targets, axis=0, prepend=q0[None, :])) / period
    if not (step > JOINT_IGNORE_SPEED).any():
        return targets, None
    phi, gamma = servoj_step(lookahead_time, gain, period)
    accepted = np.empty_like(targets)
    q = np.empty_like(targets)
    qd = np.empty_like(targets)
    last = q0.copy()
    x = np.vstack([q0, np.zeros_like(q0)])  # (2, n)
    for k, target in enumerate(targets):
        if (np.abs(target - last) / period <= JOINT_IGNORE_SPEED).all() or (
                np.abs(target - x[0]) / period <= JOINT_IGNORE_SPEED).all():
            last = target
        accepted[k] = last
        x = phi @ x + gamma[:, None] * last[None, :]
        q[k], qd[k] = x
    return accepted, (q, qd)


def servoj_references(time, positions, velocities, accelerations, ticks, lookahead_time,
                      gain):
    """The joint set-points servoj produces at ``ticks`` [s] (the driver's update period
    apart, ``ticks[1] - ticks[0]``) for a trajectory, and their velocities.

    ``time`` (k,), ``positions``/``velocities``/``accelerations`` (k, n) are the trajectory's
    points (``velocities``/``accelerations`` None: the controller's cubic/linear segments);
    ``lookahead_time`` [s] and ``gain`` [1/s^2] servoj's. The joint trajectory controller
    samples the trajectory at each tick (past the end: the last point, held), servoj tracks
    it from rest at the first point. Returns positions and velocities, each (m, n).
    """
    ticks = np.asarray(ticks, float)
    positions = np.asarray(positions, float)
    period = float(ticks[1] - ticks[0]) if ticks.size > 1 else 1.0 / UR5E_UPDATE_RATE
    targets, _, _ = sample_splines(time, positions, velocities, accelerations, ticks)
    q0 = positions[0]
    targets, stepped = _accept(targets, q0, period, lookahead_time, gain)
    if stepped is not None:
        return stepped
    return servoj_model(targets, q0, lookahead_time, gain, period)


__all__ = ["DRIVER_SERVOJ_GAIN", "DRIVER_SERVOJ_LOOKAHEAD_TIME", "JOINT_IGNORE_SPEED",
           "UR5E_UPDATE_RATE", "servoj_model", "servoj_references", "servoj_step"]
