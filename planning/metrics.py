"""Stage 6, distortion metrics: how far the planned motion is from the desired one, and how much
of each joint limit it uses.

The paper compares speed profiles by their peak and by the Pearson correlation between them.
Two profiles of different durations need a common time base; two are reported:

- ``pearson``: on the same clock, both sampled at the trajectory's control rate from t = 0 to
  the end of the longer one, the shorter one at rest after its end. A slowed-down copy of the
  desired shape scores below 1 here: a person sees the delay.
- ``pearson_normalized``: each profile over its own duration (t / T), so only the shape counts;
  a uniformly slowed copy scores 1.

Peaks are the motions' own: the desired profile's largest sample, and the planned motion's
largest path speed over its parametrization (``planned_peak``; the speed is piecewise linear
in time, so that is its largest node speed). An unchanged profile has a peak ratio of exactly
1 at any control rate, and a movement shorter than a control tick still has one (sampling both
at the ticks found no peak at all there: a division by zero).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from gesto.planning.profile import DesiredMotion
from gesto.planning.trajectory import JointTrajectory
from gesto.robots import JointLimits

SHAPE_SAMPLES = 201  # points of the normalized time base


@dataclass(frozen=True)
class Distortion:
    """Planned against desired motion. Ratios are planned over desired; fractions are peaks
    over the joint's limit, one per joint in ``joint_names`` order."""

    pearson: float
    pearson_normalized: float
    peak_speed_ratio: float
    duration_ratio: float
    joint_names: tuple[str, ...]
    peak_velocity_fraction: tuple[float, ...]
    peak_acceleration_fraction: tuple[float, ...]
    # Robots with jerk limits only (``planning.retiming.jerk``): peak jerk over its limit.
    peak_jerk_fraction: tuple[float, ...] | None = None

    def as_dict(self) -> dict:
        return asdict(self)

    @property
    def binding_velocity(self) -> float:
        """The largest joint velocity fraction."""
        return max(self.peak_velocity_fraction)

    @property
    def binding_acceleration(self) -> float:
        return max(self.peak_acceleration_fraction)


def pearson(a: np.ndarray, b: np.ndarray) -> float:
    """Pearson correlation of two equally long series; NaN if either is constant."""
    a = np.asarray(a, dtype=float) - np.mean(a)
    b = np.asarray(b, dtype=float) - np.mean(b)
    norm = float(np.sqrt((a @ a) * (b @ b)))
    return float(a @ b) / norm if norm > 0 else float("nan")


def common_time_speeds(desired: DesiredMotion, trajectory: JointTrajectory,
                       duration: float | None = None
                       ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(t, desired speed, planned speed)`` on one clock at the control rate [s, m/s, m/s],
    from 0 to the end of the longer motion, each at rest past its own end."""
    end = max(desired.duration, trajectory.duration if duration is None else duration)
    t = np.arange(int(np.ceil(end * trajectory.control_rate - 1e-9)) + 1) / trajectory.control_rate
    planned = np.interp(t, trajectory.time, trajectory.hand_speed, right=0.0)
    return t, desired.speed_at(t), planned


def distortion(desired: DesiredMotion, trajectory: JointTrajectory, limits: JointLimits,
               duration: float | None = None, planned_peak: float | None = None,
               jerk_usage=None) -> Distortion:
    """The metrics of the module docstring for ``trajectory`` planned after ``desired``.

    ``duration`` [s] is the planned motion's own duration (``Retiming.duration``); the
    trajectory's last tick, the first at or after it, is used when it is not given.
    ``planned_peak`` [m/s] is the planned motion's own peak speed
    (``Retiming.parametrization.sdot.max()``); the trajectory's largest sampled hand speed
    when it is not given. ``jerk_usage`` (n,) is ``Retiming.jerk_usage``, for robots with jerk
    limits.
    """
    planned_duration = trajectory.duration if duration is None else float(duration)
    _, wanted, planned = common_time_speeds(desired, trajectory, planned_duration)
    u = np.linspace(0.0, 1.0, SHAPE_SAMPLES)
    shape_wanted = desired.speed_at(u * desired.duration)
    shape_planned = np.interp(u * planned_duration, trajectory.time, trajectory.hand_speed)
    peak = float(trajectory.hand_speed.max()) if planned_peak is None else float(planned_peak)
    velocity = np.abs(trajectory.velocities).max(axis=0) / np.asarray(limits.velocity)
    acceleration = np.abs(trajectory.accelerations).max(axis=0) / np.asarray(limits.acceleration)
    return Distortion(
        pearson=pearson(wanted, planned),
        pearson_normalized=pearson(shape_wanted, shape_planned),
        peak_speed_ratio=float(peak / float(desired.speed.max())),
        duration_ratio=planned_duration / desired.duration,
        joint_names=tuple(trajectory.joint_names),
        peak_velocity_fraction=tuple(float(v) for v in velocity),
        peak_acceleration_fraction=tuple(float(a) for a in acceleration),
        peak_jerk_fraction=None if jerk_usage is None else tuple(float(j) for j in jerk_usage),
    )
