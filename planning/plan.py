"""``plan``: the stages chained, from a robot, a plane and a speed profile to a ``Plan``.

``plan`` is a plain composition of the stage functions (``cartesian_path``, ``rescale``,
``joint_path``, ``retime`` or ``legible_retime``, ``distortion``), each timed; a later stage
(validation in MuJoCo) appends to it the same way, taking the ``Plan``'s trajectory.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

from gesto import cancellation
from gesto.planning import validation
from gesto.planning.errors import InvalidArgument
from gesto.planning.goals import goal_path
from gesto.planning.ik import joint_path
from gesto.planning.legibility import Classifier, Reading, check_style, desired_speed, read
from gesto.planning.legible import (
    MIN_LEGIBILITY,
    LegibleSearch,
    check_min_legibility,
    legible_retime,
)
from gesto.planning.metrics import Distortion, distortion
from gesto.planning.profile import MAX_PLANNED_SAMPLES, DesiredMotion, Profile, rescale
from gesto.planning.retiming import (
    MODES,
    Binding,
    Envelope,
    RetimeStatus,
    Retiming,
    check_mode,
    retime,
)
from gesto.planning.tracking import tangential_speed
from gesto.planning.trajectory import JointTrajectory, check_control_rate
from gesto.planning.validation import Validation, check_repetitions
from gesto.robots import Robot, get_robot

CUT = 0.01  # planned speed this far (relative) below the desired one counts as cut
NEAR_REST = 0.05  # ... where the desired speed is above this fraction of its peak
MERGE_GAP = 0.1  # [s]: cuts closer than this are reported as one


@dataclass(frozen=True)
class PlanLegibility:
    """How the requested ``style`` reads in the desired and the planned movement (each judge's
    P(style), ``planning.legibility``), and the ``legible`` search when one ran. The executed
    movement's is in ``Plan.validation``."""

    style: str
    desired: Reading
    planned: Reading
    search: LegibleSearch | None = None


@dataclass(frozen=True)
class Plan:
    """A planned movement and how it relates to the desired one.

    ``desired`` is the profile rescaled to the path; ``trajectory`` the joint motion at the
    control rate; ``envelope`` the TOPP-RA sdot_max(s) (``envelope_speed`` gives it along the
    planned motion, against time); ``warnings`` human-readable notes on where and why the plan
    departs from the profile; ``timings`` seconds per stage.
    """

    robot: str
    plane: str  # the plane's name, or "target" / "waypoints"
    mode: str
    status: RetimeStatus
    length: float  # [m]
    desired: DesiredMotion
    trajectory: JointTrajectory
    duration: float  # [s], the planned motion's own (the trajectory's last tick is >= it)
    envelope: Envelope
    distortion: Distortion
    bindings: tuple[Binding, ...]
    time_scale: float  # the slow-down factor of ``scaled`` and ``legible`` modes, 1 otherwise
    warnings: tuple[str, ...]
    timings: Mapping[str, float]
    validation: Validation | None = None  # MuJoCo executions and tracking, if asked for
    legibility: PlanLegibility | None = None  # when a classifier was given
    orientation: str = "hold"  # "free": position only; ``tilt`` says how far the hand turned
    largest_joint_step: float = 0.0  # [rad], of one joint between neighbouring IK nodes
    step_joint: str = ""  # ... that joint
    tilt: float = 0.0  # [deg]: the hand's largest angle from its orientation at the start

    @property
    def envelope_speed(self) -> np.ndarray:
        """sdot_max at the planned arc length of every trajectory tick [m/s], shape (k,)."""
        return self.envelope.at(self.trajectory.path_position)


def plan(robot: Robot | str, plane: str | None, profile: Profile, mode: str = "closest",
         control_rate: float = 100.0, length: float | None = None, validate: bool = False,
         repetitions: int = 1, seed: int = 0, classifier: Classifier | None = None,
         style: str | None = None, judge: Classifier | None = None,
         min_legibility: float | None = None, *, start=None, target=None, waypoints=None,
         orientation: str = "hold", perturb: bool | None = None) -> Plan:
    """Plan ``profile`` (anything with ``dt`` [s] and ``speed`` [m/s]) on ``robot`` (a
    ``Robot`` or its name), retimed in ``mode`` (one of ``MODES``) and sampled at
    ``control_rate`` [Hz], to exactly one goal (``planning.goals``):

    - ``plane``: that plane's straight line, of the plane's length or ``length`` [m];
    - ``target`` [x, y, z] [m] in the base frame: a straight line to it;
    - ``waypoints`` [[x, y, z], ...]: a smooth curve through them.

    ``start`` ({joint name: rad}) is where the arm is: the trajectory starts there exactly.
    Without it a target or waypoints start from the spec's start configuration, and a plane's
    line is the paper's, centred on the hand at that configuration. ``orientation`` "hold"
    keeps the hand's orientation at the start along the path (within 1 degree), "free" lets it
    turn (``Plan.tilt`` says how far it did).

    ``validate`` runs the trajectory in MuJoCo ``repetitions`` times (perturbed with seeds
    ``seed``, ``seed + 1``, ... when more than one, or as ``perturb`` says) and attaches the
    tracking metrics of each and their median (``Plan.validation``). ``classifier`` (speed,
    dt) -> P(careful) adds the legibility of the desired, planned and executed speed for
    ``style`` (default: the profile's own ``style``), ``judge`` a second judge's
    (``planning.legibility``).

    ``mode="legible"`` (``planning.legible``) needs ``classifier``: it retimes the profile,
    slowed as little as it must be, so that its predicted execution reads as ``style`` with
    P >= ``min_legibility`` (default ``legible.MIN_LEGIBILITY``); ``closest`` with
    ``min_legibility`` does the same.

    Raises ``UnknownRobot``/``UnknownPlane``, ``InvalidArgument`` (mode, rate, length,
    profile, style, min_legibility, goal, start, a point beyond the arm's reach),
    ``UnreachablePath`` (IK: where, the point and why), ``InfeasibleProfile`` (``exact`` mode)
    or ``RetimingFailed``. Arguments are checked before any work is done.
    """
    mode = check_mode(mode)
    rate = check_control_rate(control_rate)
    if validate:
        repetitions = check_repetitions(repetitions)
    legible = mode == "legible" or (mode == "closest" and min_legibility is not None)
    if min_legibility is not None:
        if mode not in ("closest", "legible"):
            raise InvalidArgument(f"min_legibility applies to modes closest and legible, not "
                                  f"{mode}")
        min_legibility = check_min_legibility(min_legibility)
    if legible and classifier is None:
        raise InvalidArgument(f"mode {mode} with a legibility floor needs a classifier "
                              f"(speed, dt) -> P(careful)")
    if classifier is not None:
        style = check_style(style or getattr(profile, "style", None))
    if not isinstance(robot, Robot | str):
        raise InvalidArgument(f"robot must be a robots.Robot or a robot's name, got "
                              f"{type(robot).__name__}")
    if not (hasattr(profile, "dt") and hasattr(profile, "speed")):
        raise InvalidArgument(f"profile must have dt [s] and speed [m/s] (a SpeedProfile, or "
                              f"any object with both), got {type(profile).__name__}")
    arm = get_robot(robot) if isinstance(robot, str) else robot
    timings: dict[str, float] = {}
    clock = time.perf_counter()

    path, first = goal_path(arm, plane, length, start, target, waypoints, orientation)
    desired = rescale(profile, path.length)
    clock = _lap(timings, "path", clock)
    cancellation.check()  # between stages: a cancelled request stops here (robots.cancellation)
    joints = joint_path(arm, path, start=first)
    clock = _lap(timings, "ik", clock)
    cancellation.check()
    search = None
    if legible:
        search = legible_retime(arm, joints, desired, style, classifier,
                                min_legibility or MIN_LEGIBILITY, rate)
        retiming = search.retiming
    else:
        retiming = retime(joints, desired, mode=mode, control_rate=rate)
    clock = _lap(timings, "retime", clock)
    cancellation.check()
    metrics = distortion(desired, retiming.trajectory, arm.limits, retiming.duration,
                         float(retiming.parametrization.sdot.max()), retiming.jerk_usage)
    readings = None
    if classifier is not None:
        trajectory = retiming.trajectory
        readings = PlanLegibility(
            style, read(*desired_speed(desired), style, classifier, judge),
            read(tangential_speed(trajectory.hand_positions, 1.0 / trajectory.control_rate),
                 1.0 / trajectory.control_rate, style, classifier, judge), search)
    _lap(timings, "metrics", clock)
    # retime's own split: its sampling at the control rate is reported as a stage of its own.
    timings["trajectory_sampling"] = retiming.timings.get("trajectory_sampling", 0.0)
    timings["retime"] -= timings["trajectory_sampling"]
    checked = None
    if validate:
        clock = time.perf_counter()
        checked = validation.validate(arm, desired, retiming.trajectory, repetitions, seed,
                                      classifier=classifier, style=style, judge=judge,
                                      perturb=perturb)
        _lap(timings, "simulation", clock)
    timings["total"] = sum(timings.values())

    return Plan(
        robot=arm.name, plane=path.plane, mode=mode, status=retiming.status, length=path.length,
        desired=desired, trajectory=retiming.trajectory, duration=retiming.duration,
        envelope=retiming.envelope, distortion=metrics, bindings=retiming.bindings,
        time_scale=search.slow_down if search is not None else retiming.time_scale,
        warnings=tuple(plan_warnings(retiming, desired, metrics, search, readings)
                       + (checked.warnings() if checked is not None else [])),
        timings=MappingProxyType(timings), validation=checked, legibility=readings,
        orientation=orientation, largest_joint_step=joints.largest_step,
        step_joint=joints.step_joint, tilt=joints.tilt,
    )


def plan_warnings(retiming: Retiming, desired: DesiredMotion, metrics: Distortion,
                  search: LegibleSearch | None = None,
                  readings: PlanLegibility | None = None) -> list[str]:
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
    elif search is not None:
        notes.append(legible_note(search, readings, desired, shape))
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
    if retiming.jerk_scale > 1.0:
        notes.append(f"then slowed uniformly by a factor {retiming.jerk_scale:.3f} to keep every "
                     f"joint's jerk, over one period of the robot's controller, within its "
                     f"limit (times above are after the slow-down)")
    return notes


def legible_note(search: LegibleSearch, readings: PlanLegibility, desired: DesiredMotion,
                 shape: str) -> str:
    """What the legible search chose and why, or why it could not keep the style."""
    wanted = readings.style.replace("_", " ")
    first = search.candidates[0]
    predictions = len(search.candidates[-1].legibility)
    tried = (f"the closest retiming of the profile itself read P {first.score:.2f}"
             if search.slow_down != 1.0 else "")
    if search.reached:
        if search.slow_down == 1.0:
            return (f"legible: the closest retiming's predicted execution reads as {wanted} "
                    f"(P {search.score:.2f} >= {search.min_legibility:g}) without slowing it")
        return (f"legible: the profile is slowed by {search.slow_down:g} so that its predicted "
                f"execution reads as {wanted} (P {search.score:.2f} >= "
                f"{search.min_legibility:g}, the lowest over {predictions} predicted "
                f"executions); {tried} ({shape})")
    return (f"legible: no slow-down up to {search.candidates[-1].slow_down:g} makes the "
            f"predicted execution read as {wanted} with P >= {search.min_legibility:g}; kept "
            f"the best, slowed by {search.slow_down:g} (P {search.score:.2f}). The desired "
            f"profile itself reads P {readings.desired.classifier:.2f}; the arm's "
            f"time-optimal movement over this path takes {search.time_optimal_duration:.2f} s, "
            f"the desired one {desired.duration:.2f} s ({shape})")


def _cut_spans(retiming: Retiming) -> list[tuple[int, int]]:
    """Runs of grid nodes where the planned speed is more than ``CUT`` below the desired one
    (ignoring the near-rest ends, where starting and stopping at rest shapes it), runs less
    than ``MERGE_GAP`` apart merged."""
    wanted = np.sqrt(retiming.desired.b)
    planned = retiming.parametrization.sdot * retiming.jerk_scale  # before slowing for jerk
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


__all__ = ["MODES", "Plan", "PlanLegibility", "plan", "plan_warnings"]
