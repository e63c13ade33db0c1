"""Joint jerk, for the robots whose controllers limit it (the Panda's libfranka rejects a
command stream that breaks its jerk limits, and rate-limits one that comes close).

A retimed motion has piecewise-constant path acceleration, so its joint acceleration jumps at
the grid's nodes and its jerk, as a derivative, is unbounded. What a robot checks is the
command stream: libfranka (``rate_limiting.cpp``, ``limitRate``) takes the velocity,
acceleration and jerk of the commanded positions as backward differences over its 1 ms cycle.
So the jerk here is that: the third backward difference of the joint positions on the robot's
controller ticks, over the period cubed, with the arm at rest (the first position held)
before the first tick and after the last; its peak over the limit is the jerk use, per
joint. The command stream is what the robot's trajectory controller makes of the points sent
at the request's control rate (``robots.controllers.interpolated_commands``: franka_ros's
quintic segments between them); its interpolation can also overshoot the velocity or
acceleration limits between the points, so ``stream_usage`` checks all three: a stream within
them passes libfranka's rate limiter unchanged (the port in ``robots.controllers.franka``;
a test runs it on the plans).

Slowing a motion uniformly by k divides its accelerations by k^2 and a smooth jerk by k^3:
both jerks measured this way shrink by about k^2 or more, while velocity and acceleration stay
within their limits. ``within_jerk`` searches the smallest such k: the answer's stream is
within the limits at every tick. (Sampled at fixed ticks, the jerk is not monotonic in k: where
a jump of acceleration falls between two ticks changes its third difference by up to half, so
the search scans k upwards in 1% steps and bisects the last to 0.1%, and the answer's peak use
can sit somewhat below 1.)
"""

from __future__ import annotations

import math

import numpy as np

from gesto.planning.errors import InfeasibleProfile, RetimingFailed
from gesto.planning.retiming.parametrization import PathParametrization, parametrize
from gesto.planning.trajectory import sample_joints
from gesto.robots.controllers import interpolated_commands

JERK_STEP = 0.01  # relative, of the upward scan for the smallest slow-down
JERK_MAX_SLOW_DOWN = 100.0  # beyond this something is wrong: give up
JERK_FEASIBLE = 1.0 + 1e-6
JERK_RESOLUTION = 1e-3  # relative, of the slow-down's bisection


def command_differences(path, parametrization: PathParametrization, rate: float,
                        control_rate: float | None = None):
    """Velocity, acceleration and jerk of the command stream on the controller ticks
    ``1/rate`` apart, as libfranka computes them from the commanded positions (first, second
    and third backward differences over the period), from rest to rest: three arrays (m', n).

    ``control_rate`` [Hz]: the rate the trajectory is sent at. The robot's controller makes
    its own command stream from those points (``robots.controllers.interpolated_commands``:
    franka_ros's quintic segments between them), and that stream is the one checked; at the
    controller's own rate, or for a controller without an interpolation of its own, the
    motion sampled on the ticks.
    """
    ticks = np.arange(int(np.ceil(parametrization.duration * rate - 1e-9)) + 1) / rate
    q = None
    if control_rate is not None and abs(control_rate - rate) > 1e-9:
        time, _, _, points, velocities, accelerations = sample_joints(
            path, parametrization.duration, parametrization.position, parametrization.velocity,
            parametrization.acceleration_at, control_rate)
        ticks = np.arange(int(np.ceil(time[-1] * rate - 1e-9)) + 1) / rate
        q = interpolated_commands(path.robot, time, points, velocities, accelerations, ticks)
    if q is None:
        moving = ticks < parametrization.duration
        s = np.where(moving, parametrization.position(ticks), parametrization.s[-1])
        q = path(s, 0)
    held = np.vstack([q[:1]] * 3 + [q] + [q[-1:]] * 3)
    return (np.diff(held, 1, axis=0) * rate, np.diff(held, 2, axis=0) * rate**2,
            np.diff(held, 3, axis=0) * rate**3)


def stream_usage(path, parametrization: PathParametrization, limit: np.ndarray,
                 rate: float, control_rate: float | None = None) -> tuple[np.ndarray, float]:
    """(jerk use per joint, the worst use of velocity, acceleration or jerk by the command
    stream): a stream within all three passes libfranka's rate limiter unchanged. The
    velocity and acceleration of the motion itself are within their limits by the retiming;
    the controller's interpolation between the sent points can overshoot them."""
    v, a, j = command_differences(path, parametrization, rate, control_rate)
    limits = path.robot.limits
    jerk = np.abs(j).max(axis=0) / np.asarray(limit)
    worst = max(float(jerk.max()),
                float((np.abs(v).max(axis=0) / np.asarray(limits.velocity)).max()),
                float((np.abs(a).max(axis=0) / np.asarray(limits.acceleration)).max()))
    return jerk, worst


def within_jerk(path, s: np.ndarray, b: np.ndarray, dwell, limit: np.ndarray, rate: float,
                exact: bool = False, control_rate: float | None = None
                ) -> tuple[PathParametrization, float, np.ndarray]:
    """The parametrization of ``b`` (on nodes ``s``, with ``dwell``), slowed uniformly as
    little as the jerk limits need: (parametrization, slow-down k >= 1, jerk use per joint).

    A slow-down by about the square root of the jerk use is enough (module docstring); where
    the jerk is smooth less is, so the smallest k is searched between 1 and that, to
    ``JERK_RESOLUTION``. ``exact``: never slow down; raise ``InfeasibleProfile`` naming the
    joint instead.
    """
    dwell = np.zeros_like(b) if dwell is None else np.asarray(dwell, float)

    def slowed(k: float):
        parametrization = parametrize(s, b / k**2, dwell * k)
        jerk, worst = stream_usage(path, parametrization, limit, rate, control_rate)
        return parametrization, jerk, worst

    parametrization, use, worst = slowed(1.0)
    if worst <= JERK_FEASIBLE:
        return parametrization, 1.0, use
    if exact:
        if float(use.max()) <= JERK_FEASIBLE:  # only the interpolation's overshoot
            raise InfeasibleProfile(joint=path.joint_names[int(np.argmax(use))], time=0.0,
                                    quantity="velocity or acceleration between the sent points",
                                    required=worst, limit=1.0, unit="of the limit")
        joint = int(np.argmax(use))
        raise InfeasibleProfile(joint=path.joint_names[joint], time=_peak_time(
            path, parametrization, rate, joint, control_rate), quantity="jerk",
            required=float(use[joint] * limit[joint]), limit=float(limit[joint]),
            unit="rad/s^3")
    # Sampled at fixed ticks the jerk is not monotonic in k (where a jump in acceleration
    # falls between two ticks matters), so the smallest feasible k is scanned for upwards in
    # steps of ``JERK_STEP``, then bisected within the step; the k^2 rule bounds the scan.
    bound = math.sqrt(worst) * (1.0 + 1e-4)
    lo, hi, best = 1.0, None, None
    k = 1.0
    while hi is None:
        k = min(k * (1.0 + JERK_STEP), bound)
        trial = slowed(k)
        if trial[2] <= JERK_FEASIBLE:
            hi, best = k, trial
        elif k >= bound:
            bound *= math.sqrt(trial[2]) * (1.0 + 1e-4)
            if bound > JERK_MAX_SLOW_DOWN:
                raise RetimingFailed(f"the command stream still uses {trial[2]:.6f} of a "
                                     f"limit when {k:.3f} times slower")
        else:
            lo = k
    while hi - lo > JERK_RESOLUTION * hi:
        mid = 0.5 * (lo + hi)
        trial = slowed(mid)
        if trial[2] <= JERK_FEASIBLE:
            hi, best = mid, trial
        else:
            lo = mid
    return best[0], hi, best[1]


def _peak_time(path, parametrization, rate: float, joint: int,
               control_rate: float | None) -> float:
    jerk = command_differences(path, parametrization, rate, control_rate)[2][:, joint]
    return max(float(np.argmax(np.abs(jerk)) - 1) / rate, 0.0)
