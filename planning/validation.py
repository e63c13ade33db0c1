"""Predicting how well the robot follows a plan: run it in MuJoCo, measure the tracking.

Repetition i is perturbed with seed ``seed + i`` (servo gains, friction, start offset, sensor
noise within the robot's spec bounds), so ten repetitions spread the way a real robot's do.
"""

from __future__ import annotations

import time as clock
from dataclasses import dataclass

import numpy as np

from gesto.planning.errors import InvalidArgument
from gesto.planning.profile import DesiredMotion
from gesto.planning.tracking import Classifier, TrackingMetrics, median_metrics, tracking_metrics
from gesto.planning.trajectory import JointTrajectory
from gesto.robots import Robot
from gesto.robots.simulation import Execution, simulate_batch, simulate_repetitions

MAX_REPETITIONS = 100
# What passing each limit means on the real robot (docs/validation.md, "Limits passed").
CONSEQUENCE = {
    "effort": "a real arm's motor saturates there, so it lags the plan more than predicted",
    "velocity": "a real controller clips or stops a joint moving this fast",
    "position": "a real joint stops at the end of its range",
}


@dataclass(frozen=True)
class Validation:
    executions: tuple[Execution, ...]
    metrics: tuple[TrackingMetrics, ...]
    median: dict  # metric name -> median over repetitions
    seconds: float  # wall time of simulation and metrics

    @property
    def time(self) -> np.ndarray:
        return self.executions[0].time

    def warnings(self) -> list[str]:
        """One sentence for each joint limit the simulated executions pass."""
        n = len(self.executions)
        return [f"in simulation, {item.describe()}"
                f"{'' if n == 1 else f' ({item.repetitions} of {n} repetitions)'}: "
                f"{CONSEQUENCE[item.quantity]}" for item in self.median["limits_exceeded"]]

    def executed_speeds(self) -> np.ndarray:
        """Executed hand speed [m/s] of every repetition, shape (repetitions, k)."""
        from gesto.planning.tracking import executed_speed

        return np.array([executed_speed(e) for e in self.executions])


def check_repetitions(repetitions) -> int:
    if isinstance(repetitions, bool) or not isinstance(repetitions, int | np.integer) \
            or not 1 <= repetitions <= MAX_REPETITIONS:
        raise InvalidArgument(f"repetitions must be an integer from 1 to {MAX_REPETITIONS}, "
                              f"got {repetitions!r}")
    return int(repetitions)


def validate(robot: Robot, desired: DesiredMotion, trajectory: JointTrajectory,
             repetitions: int = 1, seed: int = 0, classifier: Classifier | None = None,
             style: str | None = None, perturb: bool | None = None,
             judge: Classifier | None = None) -> Validation:
    """Simulate ``trajectory`` ``repetitions`` times and measure each execution.

    ``classifier`` and ``judge`` (``planning.legibility``) add the executed legibility for
    ``style``. ``perturb`` defaults to True when there are several repetitions and False for
    one, where the nominal robot gives the prediction.
    """
    repetitions = check_repetitions(repetitions)
    if perturb is None:
        perturb = repetitions > 1
    started = clock.perf_counter()
    if perturb:
        executions = simulate_repetitions(robot, trajectory, repetitions, seed)
    else:
        from gesto.robots.simulation import Perturbation

        executions = simulate_batch(robot, trajectory,
                                    [Perturbation.none(robot.dof)] * repetitions)
    limits = robot.limits
    metrics = tuple(
        tracking_metrics(desired, trajectory, e, limits=limits, classifier=classifier,
                         style=style, judge=judge)
        for e in executions
    )
    return Validation(tuple(executions), metrics, median_metrics(list(metrics)),
                      clock.perf_counter() - started)
