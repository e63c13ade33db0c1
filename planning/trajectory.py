"""Stage 5: a joint trajectory sampled at a control rate, and how to make one from s(t).

Given the path parametrization s(t), sdot(t), sddot(t) on a time grid, the joint motion is
q(s(t)), qd = q'(s) sdot and qdd = q'(s) sddot + q''(s) sdot^2: exact chain-rule derivatives
of the same spline, so positions, velocities and accelerations agree with each other.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gesto.planning.errors import InvalidArgument
from gesto.planning.ik import JointPath
from gesto.robots.arrays import frozen

MIN_CONTROL_RATE = 10.0  # [Hz]
MAX_CONTROL_RATE = 1000.0  # [Hz]


def check_control_rate(rate) -> float:
    if isinstance(rate, bool) or not isinstance(rate, int | float | np.floating) \
            or not np.isfinite(rate) or not MIN_CONTROL_RATE <= rate <= MAX_CONTROL_RATE:
        raise InvalidArgument(
            f"control_rate must be between {MIN_CONTROL_RATE:g} and {MAX_CONTROL_RATE:g} Hz, "
            f"got {rate!r}"
        )
    return float(rate)


@dataclass(frozen=True)
class JointTrajectory:
    """Joint motion on a uniform time grid, with the hand motion it produces.

    Arrays are read-only; ``positions`` etc. have shape (k, n) for k ticks and n joints.
    """

    joint_names: tuple[str, ...]
    time: np.ndarray  # [s], shape (k,), uniform at control_rate, from 0
    positions: np.ndarray  # [rad]
    velocities: np.ndarray  # [rad/s]
    accelerations: np.ndarray  # [rad/s^2]
    path_position: np.ndarray  # arc length s(t) [m], shape (k,)
    path_velocity: np.ndarray  # sdot(t) [m/s], the planned hand speed, shape (k,)
    hand_positions: np.ndarray  # end-effector position by FK of ``positions`` [m], (k, 3)
    control_rate: float  # [Hz]

    @property
    def duration(self) -> float:
        return float(self.time[-1])

    @property
    def hand_speed(self) -> np.ndarray:
        """Planned end-effector speed [m/s]: the path is arc-length parametrized, so |sdot|."""
        return np.abs(self.path_velocity)


def sample_joints(path: JointPath, duration: float, position, velocity, acceleration,
                  rate: float):
    """The joint motion of a parametrization on a uniform grid at ``rate`` [Hz]:
    ``(time, s, sdot, q, qd, qdd)``, the arm at rest at the path's end from the last tick on
    (the first at or after ``duration``). ``position``, ``velocity``, ``acceleration`` as in
    ``sample_trajectory``."""
    count = int(np.ceil(duration * rate - 1e-9)) + 1
    time = np.arange(count) / rate
    moving = time < duration
    moving[-1] = False  # the last tick ends the motion (within round-off of ``duration``)
    lo, hi = path.path_interval
    s = np.where(moving, np.clip(position(np.minimum(time, duration)), lo, hi), hi)
    sd = np.where(moving, velocity(np.minimum(time, duration)), 0.0)
    sdd = np.where(moving, acceleration(np.minimum(time, duration)), 0.0)
    dq = path(s, 1)
    velocities = dq * sd[:, None]
    accelerations = dq * sdd[:, None] + path(s, 2) * (sd**2)[:, None]
    return time, s, sd, path(s, 0), velocities, accelerations


def sample_trajectory(path: JointPath, duration: float, position, velocity, acceleration,
                      control_rate: float) -> JointTrajectory:
    """Sample a parametrization on the control grid.

    ``position``, ``velocity`` and ``acceleration`` are callables of time [s] giving s [m],
    sdot [m/s] and sddot [m/s^2] on [0, duration]. The grid is uniform and its last tick is the
    first at or after ``duration``: past the end the arm rests at the end of the path.
    """
    rate = check_control_rate(control_rate)
    time, s, sd, q, velocities, accelerations = sample_joints(
        path, duration, position, velocity, acceleration, rate)
    hands = path.robot.hand_positions(q)
    return JointTrajectory(
        joint_names=tuple(path.joint_names),
        time=frozen(time),
        positions=frozen(q),
        velocities=frozen(velocities),
        accelerations=frozen(accelerations),
        path_position=frozen(s),
        path_velocity=frozen(sd),
        hand_positions=frozen(hands),
        control_rate=rate,
    )
