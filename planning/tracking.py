"""How well an execution followed its plan: the paper's measures and a few more.

Every speed is the end effector's tangential speed computed from positions with the same
filter (a Savitzky-Golay derivative), on the execution's time base, so the desired, planned
and executed signals are compared like for like. ``planning`` does not import ``generative``:
the legibility measures take the two judges as callables from the composing layer
(``planning.legibility``).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from scipy.ndimage import convolve1d
from scipy.signal import savgol_coeffs

from gesto.planning.errors import InvalidArgument
from gesto.planning.legibility import Classifier, legibility
from gesto.planning.metrics import pearson
from gesto.planning.profile import DesiredMotion
from gesto.planning.trajectory import JointTrajectory

FILTER_WINDOW = 0.09  # [s]: long enough to smooth marker-like noise, short against a movement
FILTER_ORDER = 3
STRAIGHT = 1e-5  # [m]: a planned path this close to its chord is measured as a line


class Execution(Protocol):
    time: np.ndarray
    hand_positions: np.ndarray
    joint_positions: np.ndarray
    joint_velocities: np.ndarray
    joint_torques: np.ndarray


class Limits(Protocol):
    """A robot's joint limits (``robots.JointLimits``), one entry per joint."""

    position_lower: np.ndarray  # [rad]
    position_upper: np.ndarray  # [rad]
    velocity: np.ndarray  # [rad/s]
    effort: np.ndarray  # [N m]


LIMIT_QUANTITIES = ("position", "velocity", "effort")
_UNITS = {"position": "rad", "velocity": "rad/s", "effort": "N m"}


@dataclass(frozen=True)
class LimitExceeded:
    """A joint limit the simulated execution passed: which, the worst value, when.

    ``value`` is the execution's worst value of the quantity (signed) and ``limit`` the bound
    it passed, signed the same way: for a position the end of the range, for a velocity or a
    torque the limit on its magnitude. ``repetitions`` counts the simulated repetitions that
    passed it (1 for one execution; in a summary, of all of them).
    """

    joint: str
    quantity: str  # "position", "velocity" or "effort" (the total actuator torque)
    value: float  # [rad, rad/s or N m]
    limit: float  # [the same]
    time: float  # [s] since the trajectory's start
    repetitions: int = 1

    @property
    def excess(self) -> float:
        """How far past the limit [the quantity's unit], > 0."""
        return abs(self.value) - abs(self.limit) if self.quantity != "position" else \
            abs(self.value - self.limit)

    @property
    def ratio(self) -> float | None:
        """|value| / |limit| for a velocity or a torque (None for a position)."""
        return None if self.quantity == "position" else abs(self.value) / abs(self.limit)

    def as_dict(self) -> dict:
        return {"joint": self.joint, "quantity": self.quantity, "value": self.value,
                "limit": self.limit, "excess": self.excess, "ratio": self.ratio,
                "time": self.time, "repetitions": self.repetitions}

    def describe(self) -> str:
        unit = _UNITS[self.quantity]
        if self.quantity == "position":
            side = "upper" if self.value > self.limit else "lower"
            what = (f"{self.joint} passes its {side} position limit ({self.limit:.3f} {unit}) "
                    f"by {self.excess:.3g} {unit}")
        else:
            name = "torque" if self.quantity == "effort" else "velocity"
            what = (f"{self.joint} {name} reaches {self.ratio:.2f} of its limit "
                    f"({abs(self.limit):.3g} {unit})")
        return f"{what} at t = {self.time:.2f} s"


def limits_passed(joint_names, time: np.ndarray, execution: Execution,
                  limits: Limits) -> tuple[LimitExceeded, ...]:
    """Every joint limit ``execution`` passes, by joint and quantity, at its worst sample.

    Any amount past a limit counts: a real controller saturates (effort), clips or faults
    (velocity) or stops at the joint's end (position) there, so the prediction no longer holds
    beyond it.
    """
    time = np.asarray(time, float)
    q = np.asarray(execution.joint_positions, float)
    found: list[LimitExceeded] = []
    lower, upper = np.asarray(limits.position_lower), np.asarray(limits.position_upper)
    below, above = lower - q, q - upper
    magnitudes = {"velocity": (np.asarray(execution.joint_velocities, float),
                               np.asarray(limits.velocity, float)),
                  "effort": (np.asarray(execution.joint_torques, float),
                             np.asarray(limits.effort, float))}
    for j, name in enumerate(joint_names):
        past = np.maximum(below[:, j], above[:, j])
        if past.max() > 0.0:
            k = int(np.argmax(past))
            bound = lower[j] if below[k, j] > above[k, j] else upper[j]
            found.append(LimitExceeded(name, "position", float(q[k, j]), float(bound),
                                       float(time[k])))
        for quantity, (values, limit) in magnitudes.items():
            k = int(np.argmax(np.abs(values[:, j])))
            if abs(values[k, j]) > limit[j]:
                found.append(LimitExceeded(name, quantity, float(values[k, j]),
                                           float(np.copysign(limit[j], values[k, j])),
                                           float(time[k])))
    return tuple(found)


def merge_limits(per_execution) -> list[LimitExceeded]:
    """The limits passed over several executions: each (joint, quantity) once, at its worst
    execution, counting the executions that passed it; in the order first met."""
    merged: dict[tuple[str, str], LimitExceeded] = {}
    for found in per_execution:
        for item in found:
            key = (item.joint, item.quantity)
            before = merged.get(key)
            if before is None:
                merged[key] = item
                continue
            worst = item if item.excess > before.excess else before
            merged[key] = LimitExceeded(worst.joint, worst.quantity, worst.value, worst.limit,
                                        worst.time, before.repetitions + item.repetitions)
    return list(merged.values())


@dataclass(frozen=True)
class TrackingMetrics:
    pearson: float  # planned vs executed speed (the paper's measure)
    pearson_desired: float  # desired vs executed speed
    pearson_aligned: float  # planned vs executed after removing the delay
    peak_desired: float  # [m/s]
    peak_planned: float  # [m/s]
    peak_executed: float  # [m/s]
    peak_ratio: float  # executed over planned peak speed
    delay: float  # [s]: the lag of the executed speed behind the planned one
    speed_rmse: float  # [m/s], planned vs executed
    path_deviation: float  # [m]: largest distance of the executed hand from the planned path
    torque_fraction: float  # largest |torque| / effort limit over joints and time
    torque_joint: str  # the joint where that happens
    limits_exceeded: tuple[LimitExceeded, ...]  # every joint limit the execution passed
    legibility: float | None  # P(requested style) of the executed speed by the classifier
    legibility_style_judge: float | None  # ... by the second judge, if one was given

    def as_dict(self) -> dict:
        out = dict(self.__dict__)
        out["limits_exceeded"] = [item.as_dict() for item in self.limits_exceeded]
        return out


def tangential_speed(positions: np.ndarray, dt: float) -> np.ndarray:
    """|dp/dt| [m/s] of positions (k, 3) sampled every ``dt`` [s], Savitzky-Golay filtered.

    The series is extended past its ends by mirroring (zero velocity at the end samples):
    every movement measured here starts and ends at rest (the desired and planned ones by
    construction, an execution from a held start and through its settling time). Fitting the
    end windows' cubic instead (``mode="interp"``) extrapolates the sensor noise: with the
    spec's 0.1 mm on the hand, its slope at the first sample reached 6-10% of a slow
    movement's peak, above the 5% at which the legibility judges take a movement to start,
    and moved their reading of one execution from 0.99 to 0.43.
    """
    positions = np.asarray(positions, dtype=float)
    window = round(FILTER_WINDOW / dt) | 1
    window = max(window, FILTER_ORDER + 2 | 1)
    if positions.shape[0] < window:
        velocity = np.gradient(positions, dt, axis=0)
    else:
        # scipy's savgol_filter is these two steps; its coefficients are fitted once per
        # window and rate here instead of on every call (the same numbers).
        velocity = convolve1d(positions, _derivative_filter(window, float(dt)), axis=0,
                              mode="mirror")
    return np.linalg.norm(velocity, axis=1)


# The lags scoring within this of the best are scored again one by one with
# ``metrics.pearson``: summed in another order, a tie could otherwise break the other way. The
# screen's one-pass scores are within about 1e-13 of the two-pass ones on motions, and 4e-8 on
# nearly constant parts (3000 random pairs): the window is far wider than either.
ROUND_OFF = 1e-6


@functools.lru_cache(maxsize=64)
def _derivative_filter(window: int, dt: float) -> np.ndarray:
    """Savitzky-Golay first-derivative coefficients (``scipy.signal.savgol_coeffs``)."""
    coefficients = savgol_coeffs(window, FILTER_ORDER, deriv=1, delta=dt)
    coefficients.setflags(write=False)
    return coefficients


def delay(reference: np.ndarray, signal: np.ndarray, dt: float,
          max_lag: float = 1.0) -> float:
    """Lag [s] of ``signal`` behind ``reference`` that maximizes their correlation.

    Positive when ``signal`` comes later. Each lag is scored by the Pearson correlation of the
    overlapping parts, so partial overlaps are not penalized; the resolution is one sample.
    Every lag is scored at once (``_lagged_pearson``); the lags within ``ROUND_OFF`` of the best
    are scored again one by one, as a loop over lags would, so the answer (the first best
    lag) is the same.
    """
    reference = np.asarray(reference, float)
    signal = np.asarray(signal, float)
    n = reference.size
    limit = min(round(max_lag / dt), n - 3)
    lags = np.arange(-limit, limit + 1)
    scores = _lagged_pearson(reference, signal, lags)
    finite = np.isfinite(scores)
    if not finite.any():
        return 0.0
    top = scores[finite].max()
    best, best_lag = -np.inf, 0
    for k in lags[finite & (scores >= top - ROUND_OFF)]:
        score = _overlap_pearson(reference, signal, int(k))
        if score > best:
            best, best_lag = score, int(k)
    return best_lag * dt


def _overlap_pearson(reference: np.ndarray, signal: np.ndarray, k: int) -> float:
    n = reference.size
    return pearson(reference[: n - k], signal[k:]) if k >= 0 else \
        pearson(reference[-k:], signal[: n + k])


def _lagged_pearson(reference: np.ndarray, signal: np.ndarray, lags: np.ndarray) -> np.ndarray:
    """Pearson correlation of ``reference[: n - k]`` with ``signal[k:]`` (``k >= 0``, and the
    mirror for ``k < 0``) for every lag k at once, NaN where either part is constant: from
    each part's sum and sum of squares and one cross-correlation of the two series, O(n) per
    lag in C. Each part is a prefix or a suffix of its series, so its sums are running sums
    taken from the nearer end (no difference of two large sums), and the one-pass formula is
    then within about n eps of the two-pass one: far inside ``ROUND_OFF``, within which
    ``delay`` scores the leading lags again with ``metrics.pearson``. A part of zeros (a motion
    at rest) has sums of exactly zero, so it is NaN here as there."""
    n = reference.size
    m = (n - np.abs(lags)).astype(float)
    later = lags >= 0  # reference's prefix against signal's suffix
    a, a2 = _part_sums(reference, m, later)
    b, b2 = _part_sums(signal, m, ~later)
    # np.correlate(signal, reference, "full")[n - 1 + k] = sum_i signal[i + k] reference[i]
    ab = np.correlate(signal, reference, "full")[n - 1 + lags]
    with np.errstate(invalid="ignore", divide="ignore"):
        variance = (a2 - a * a / m) * (b2 - b * b / m)
        return np.where(variance > 0, (ab - a * b / m) / np.sqrt(variance), np.nan)


def _part_sums(series: np.ndarray, length: np.ndarray, prefix: np.ndarray):
    """Sum and sum of squares of the first ``length`` samples of ``series`` where ``prefix``,
    else of its last ``length``, elementwise."""
    index = length.astype(int) - 1
    ahead, behind = np.cumsum(series), np.cumsum(series[::-1])
    ahead2, behind2 = np.cumsum(series * series), np.cumsum(series[::-1] ** 2)
    return (np.where(prefix, ahead[index], behind[index]),
            np.where(prefix, ahead2[index], behind2[index]))


def _shifted(signal: np.ndarray, samples: int) -> np.ndarray:
    """``signal`` moved earlier by ``samples`` (padding with its last value)."""
    if samples <= 0:
        return signal
    return np.concatenate([signal[samples:], np.full(samples, signal[-1])])


def line_distance(points: np.ndarray, start: np.ndarray, end: np.ndarray) -> np.ndarray:
    """Distance [m] of each point (k, 3) from the segment start-end."""
    axis = end - start
    length2 = float(axis @ axis)
    t = np.clip((points - start) @ axis / length2, 0.0, 1.0) if length2 > 0 else 0.0
    closest = start + np.multiply.outer(t, axis) if length2 > 0 else start
    return np.linalg.norm(points - closest, axis=1)


def polyline_distance(points: np.ndarray, polyline: np.ndarray) -> np.ndarray:
    """Distance [m] of each point (k, 3) from the polyline through ``polyline`` (m, 3): the
    planned hand path, straight or curved, sampled at the control rate.

    Each point is measured against the two segments at its nearest vertex (a k-d tree), which
    holds the closest point of a smooth path whenever the point's distance is small against the
    path's radius of curvature, as an execution's is against its plan.
    """
    from scipy.spatial import cKDTree

    points = np.asarray(points, dtype=float)
    polyline = np.asarray(polyline, dtype=float)
    if polyline.shape[0] == 1:
        return np.linalg.norm(points - polyline[0], axis=1)
    if line_distance(polyline, polyline[0], polyline[-1]).max() <= STRAIGHT:
        return line_distance(points, polyline[0], polyline[-1])  # a line: 50 times faster
    nearest = cKDTree(polyline).query(points)[1]
    best = np.full(points.shape[0], np.inf)
    for offset in (-1, 0):  # the segment ending at the vertex, and the one starting there
        first = np.clip(nearest + offset, 0, polyline.shape[0] - 2)
        a, axis = polyline[first], polyline[first + 1] - polyline[first]
        length2 = np.einsum("ij,ij->i", axis, axis)
        t = np.clip(np.einsum("ij,ij->i", points - a, axis) / np.where(length2 > 0, length2, 1.0),
                    0.0, 1.0)
        best = np.minimum(best, np.linalg.norm(points - a - t[:, None] * axis, axis=1))
    return best


def tracking_metrics(desired: DesiredMotion, planned: JointTrajectory, execution: Execution,
                     *, limits: Limits | None = None,
                     classifier: Classifier | None = None,
                     style: str | None = None,
                     judge: Classifier | None = None) -> TrackingMetrics:
    """Compare an execution with its plan and the desired profile.

    ``limits`` (the robot's) give the torque fraction and every limit the execution passes
    (``limits_passed``); ``classifier`` with ``style`` ("careful" / "not_careful") gives the
    legibility, ``judge`` (with the classifier) the second judge's.
    """
    time = np.asarray(execution.time, float)
    if time.size < 3:
        raise InvalidArgument("an execution needs at least 3 samples to measure speed")
    dt = float(time[1] - time[0])
    executed_positions = np.asarray(execution.hand_positions)
    planned_positions = _on_time_base(planned.time, planned.hand_positions, time)
    start, end = planned.hand_positions[0], planned.hand_positions[-1]
    direction = (end - start) / max(np.linalg.norm(end - start), 1e-12)
    arc = np.interp(time, desired.time, desired.arc_length, right=desired.length)
    desired_positions = start + np.multiply.outer(arc, direction)

    v_desired = tangential_speed(desired_positions, dt)
    v_planned = tangential_speed(planned_positions, dt)
    v_executed = tangential_speed(executed_positions, dt)

    lag = delay(v_planned, v_executed, dt)
    aligned = _shifted(v_executed, round(lag / dt))

    exceeded: tuple[LimitExceeded, ...] = ()
    if limits is not None:
        fractions = np.abs(np.asarray(execution.joint_torques)) / np.asarray(limits.effort)
        worst = np.unravel_index(int(np.argmax(fractions)), fractions.shape)
        torque_fraction, torque_joint = float(fractions[worst]), planned.joint_names[worst[1]]
        exceeded = limits_passed(planned.joint_names, time, execution, limits)
    else:
        torque_fraction, torque_joint = float("nan"), ""
    legible = second = None
    if classifier is not None:
        legible = legibility(classifier(v_executed, dt), style)
        if judge is not None:
            second = legibility(judge(v_executed, dt), style)

    peak_planned = float(v_planned.max())
    return TrackingMetrics(
        pearson=pearson(v_planned, v_executed),
        pearson_desired=pearson(v_desired, v_executed),
        pearson_aligned=pearson(v_planned, aligned),
        peak_desired=float(v_desired.max()),
        peak_planned=peak_planned,
        peak_executed=float(v_executed.max()),
        peak_ratio=float(v_executed.max() / peak_planned) if peak_planned > 0 else float("nan"),
        delay=lag,
        speed_rmse=float(np.sqrt(np.mean((v_planned - v_executed) ** 2))),
        path_deviation=float(polyline_distance(executed_positions,
                                               np.asarray(planned.hand_positions)).max()),
        torque_fraction=torque_fraction,
        torque_joint=torque_joint,
        limits_exceeded=exceeded,
        legibility=legible,
        legibility_style_judge=second,
    )


def median_metrics(metrics: list[TrackingMetrics]) -> dict:
    """Median of each numeric metric over repetitions (the union of exceeded joints)."""
    if not metrics:
        raise InvalidArgument("no repetitions to summarize")
    first = metrics[0].__dict__
    numeric = [name for name, value in first.items() if isinstance(value, float) or value is None]
    rows = [[getattr(m, name) for name in numeric] for m in metrics]
    missing = {name for row in rows for name, v in zip(numeric, row, strict=True) if v is None}
    # One median call for every metric: per column, the same values as np.median of each.
    table = np.array([[np.nan if v is None else v for v in row] for row in rows], dtype=float)
    medians = dict(zip(numeric, np.median(table, axis=0).tolist(), strict=True))
    out: dict = {}
    for name, value in first.items():
        if name in medians:
            out[name] = None if name in missing else medians[name]
        elif name == "limits_exceeded":
            out[name] = merge_limits(m.limits_exceeded for m in metrics)
        else:
            out[name] = value
    return out


def executed_speed(execution: Execution) -> np.ndarray:
    """The executed tangential speed [m/s] with the filter every metric uses."""
    time = np.asarray(execution.time)
    return tangential_speed(execution.hand_positions, float(time[1] - time[0]))


def _on_time_base(time: np.ndarray, values: np.ndarray, base: np.ndarray) -> np.ndarray:
    """``values`` (k, d) resampled on ``base``, holding the last value past the end."""
    values = np.asarray(values, float)
    return np.column_stack([np.interp(base, time, values[:, j]) for j in range(values.shape[1])])
