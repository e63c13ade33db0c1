"""``plan``: the stages chained, from a robot, a plane and a speed profile to a ``Plan``.

``plan`` is a plain composition of the stage functions (``cartesian_path``, ``rescale``,
``joint_path``, ``retime``, ``distortion``), each timed; a later stage (validation in MuJoCo)
appends to it the same way, taking the ``Plan``'s trajectory.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

from planning import validation
from planning.cartesian import cartesian_path
from planning.errors import InvalidArgument
from planning.ik import joint_path
from planning.metrics import Distortion, distortion
from planning.profile import MAX_PLANNED_SAMPLES, DesiredMotion, Profile, rescale
from planning.retiming import MODES, Binding, Envelope, RetimeStatus, Retiming, retime
from planning.retiming.modes import check_mode
from planning.tracking import Classifier
from planning.trajectory import JointTrajectory, check_control_rate
from planning.validation import Validation, check_repetitions
from robots import Robot, cancellation, get_robot

CUT = 0.01  # planned speed this far (relative) below the desired one counts as cut
NEAR_REST = 0.05  # ... where the desired speed is above this fraction of its peak
MERGE_GAP = 0.1  # [s]: cuts closer than this are reported as one


@dataclass(frozen=True)
class Plan:
    """A planned movement and how it relates to the desired one.

    ``desired`` is the profile rescaled to the path; ``trajectory`` the joint motion at the
    control rate; ``envelope`` the TOPP-RA sdot_max(s) (``envelope_speed`` gives it along the
    planned motion, against time); ``warnings`` human-readable notes on where and why the plan
    departs from the profile; ``timings`` seconds per stage.
    """

    robot: str
    plane: str
    mode: str
    status: RetimeStatus
    length: float  # [m]
    desired: DesiredMotion
    trajectory: JointTrajectory
    duration: float  # [s], the planned motion's own (the trajectory's last tick is >= it)
    envelope: Envelope
    distortion: Distortion
    bindings: tuple[Binding, ...]
    time_scale: float  # the slow-down factor of ``scaled`` mode, 1 otherwise
    warnings: tuple[str, ...]
    timings: Mapping[str, float]
    validation: Validation | None = None  # MuJoCo executions and tracking, if asked for

    @property
    def envelope_speed(self) -> np.ndarray:
        """sdot_max at the planned arc length of every trajectory tick [m/s], shape (k,)."""
        return self.envelope.at(self.trajectory.path_position)


def plan(robot: Robot | str, plane: str, profile: Profile, mode: str = "closest",
         control_rate: float = 100.0, length: float | None = None, validate: bool = False,
         repetitions: int = 1, seed: int = 0, classifier: Classifier | None = None,
         style: str | None = None) -> Plan:
    """Plan ``profile`` (anything with ``dt`` [s] and ``speed`` [m/s]) on ``plane`` of
    ``robot`` (a ``Robot`` or its name), retimed in ``mode`` (one of ``MODES``) and sampled at
    ``control_rate`` [Hz]; ``length`` [m] overrides the plane's path length.

    ``validate`` runs the trajectory in MuJoCo ``repetitions`` times (perturbed with seeds
    ``seed``, ``seed + 1``, ... when more than one) and attaches the tracking metrics of each
    and their median (``Plan.validation``). ``classifier`` (speed, dt) -> P(careful) adds the
    legibility of the executed speed for ``style`` (default: the profile's own ``style``).

    Raises ``UnknownRobot``/``UnknownPlane``, ``InvalidArgument`` (mode, rate, length,
    profile), ``UnreachablePath`` (IK), ``InfeasibleProfile`` (``exact`` mode) or
    ``RetimingFailed``. Arguments are checked before any work is done.
    """
    mode = check_mode(mode)
    rate = check_control_rate(control_rate)
    if validate:
        repetitions = check_repetitions(repetitions)
    if not isinstance(robot, Robot | str):
        raise InvalidArgument(f"robot must be a robots.Robot or a robot's name, got "
                              f"{type(robot).__name__}")
    if not (hasattr(profile, "dt") and hasattr(profile, "speed")):
        raise InvalidArgument(f"profile must have dt [s] and speed [m/s] (a SpeedProfile, or "
                              f"any object with both), got {type(profile).__name__}")
    arm = get_robot(robot) if isinstance(robot, str) else robot
    timings: dict[str, float] = {}
    clock = time.perf_counter()

    path = cartesian_path(arm, plane, length)
    desired = rescale(profile, path.length)
    clock = _lap(timings, "path", clock)
    cancellation.check()  # between stages: a cancelled request stops here (robots.cancellation)
    joints = joint_path(arm, path)
    clock = _lap(timings, "ik", clock)
    cancellation.check()
    retiming = retime(joints, desired, mode=mode, control_rate=rate)
    clock = _lap(timings, "retime", clock)
    cancellation.check()
    metrics = distortion(desired, retiming.trajectory, arm.limits, retiming.duration,
                         float(retiming.parametrization.sdot.max()))
    _lap(timings, "metrics", clock)
    # retime's own split: its sampling at the control rate is reported as a stage of its own.
    timings["sampling"] = retiming.timings.get("sampling", 0.0)
    timings["retime"] -= timings["sampling"]
    checked = None
    if validate:
        clock = time.perf_counter()
        checked = validation.validate(arm, desired, retiming.trajectory, repetitions, seed,
                                      classifier=classifier,
                                      style=style or getattr(profile, "style", None))
        _lap(timings, "simulation", clock)
    timings["total"] = sum(timings.values())

    return Plan(
        robot=arm.name, plane=plane, mode=mode, status=retiming.status, length=path.length,
        desired=desired, trajectory=retiming.trajectory, duration=retiming.duration,
        envelope=retiming.envelope, distortion=metrics, bindings=retiming.bindings,
        time_scale=retiming.time_scale, warnings=tuple(plan_warnings(retiming, desired, metrics)),
        timings=MappingProxyType(timings), validation=checked,
    )


def plan_warnings(retiming: Retiming, desired: DesiredMotion, metrics: Distortion) -> list[str]:
    """Where and why the planned motion departs from the desired one, one sentence each."""
    notes = []
    if desired.resampled_from is not None:
        notes.append(f"the profile's {desired.resampled_from} samples were resampled onto "
                     f"{MAX_PLANNED_SAMPLES} over its duration ({desired.dt * 1000:.3g} ms "
                     f"apart) for planning")
    lead, tail = desired.ramps
    if lead > 0 or tail > 0:
        what = "starts and ends" if lead > 0 and tail > 0 else "starts" if lead > 0 else "ends"
        ramps = " and ".join(f"{v * 1000:.0f} ms" for v in (lead, tail) if v > 0)
        notes.append(f"the profile {what} moving, not at rest: brought to rest by linear "
                     f"ramps of {ramps}")
    shape = (f"planned peak speed {metrics.peak_speed_ratio:.2f} of the desired, duration "
             f"{retiming.duration:.2f} s instead of {desired.duration:.2f} s")
    if retiming.mode == "time_optimal":
        notes.append(f"time-optimal: the fastest the joint limits allow, whatever the profile "
                     f"({shape})")
    elif retiming.mode == "scaled" and retiming.status is RetimeStatus.LIMITED:
        notes.append(f"the profile is slowed uniformly by a factor {retiming.time_scale:.2f} to "
                     f"fit the joint limits ({shape}); {_binding_text(retiming.bindings)}")
    elif retiming.mode == "closest" and retiming.status is RetimeStatus.LIMITED:
        for first, last in _cut_spans(retiming):
            # The span runs from the last node still on the desired profile to the first one
            # back on it: a cut at a single node is never zero wide.
            arrival = retiming.parametrization.arrival
            t0 = float(arrival[max(first - 1, 0)])
            t1 = float(arrival[min(last + 1, arrival.size - 1)])
            inside = [b for b in retiming.bindings if b.end >= t0 and b.start <= t1]
            notes.append(f"the limits cut the profile between t = {t0:.3f} s and t = {t1:.3f} s; "
                         f"{_binding_text(inside)}")
        notes.append(f"closest feasible profile: {shape}")
    return notes


def _cut_spans(retiming: Retiming) -> list[tuple[int, int]]:
    """Runs of grid nodes where the planned speed is more than ``CUT`` below the desired one
    (ignoring the near-rest ends, where starting and stopping at rest shapes it), runs less
    than ``MERGE_GAP`` apart merged."""
    wanted = np.sqrt(retiming.desired.b)
    planned = retiming.parametrization.sdot
    cut = (planned < (1.0 - CUT) * wanted) & (wanted > NEAR_REST * wanted.max())
    edges = np.diff(np.concatenate([[0], cut.astype(np.int8), [0]]))
    spans = list(zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1) - 1, strict=True))
    arrival = retiming.parametrization.arrival
    merged: list[tuple[int, int]] = []
    for first, last in spans:
        if merged and arrival[first] - arrival[merged[-1][1]] < MERGE_GAP:
            merged[-1] = (merged[-1][0], last)
        else:
            merged.append((first, last))
    return merged


def _binding_text(bindings) -> str:
    seen = []
    for b in bindings:
        item = f"joint {b.joint} {b.quantity}"
        if item not in seen:
            seen.append(item)
    if not seen:
        return "no joint limit is reached exactly"
    verb = "binds" if len(seen) == 1 else "bind"
    return f"{', '.join(seen)} {verb}"


def _lap(timings: dict[str, float], name: str, since: float) -> float:
    now = time.perf_counter()
    timings[name] = now - since
    return now


__all__ = ["MODES", "Plan", "plan", "plan_warnings"]
