"""One trajectory request, end to end: profile, plan, validation, and the response body.

This is the one place that composes ``generative`` (the profile and the legibility
classifier), ``planning`` and ``robots``; the HTTP routes, the batch endpoint and the CLI call
it. Everything here is a pure computation: the same request gives the same answer.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

import planning
from planning.retiming import TRAJECTORY_TOLERANCE
from planning.tracking import tangential_speed
from service.problems import ProblemError
from service.resources import Resources
from service.schemas import (
    ColumnarTrajectory,
    Distortion,
    Envelope,
    JointUsage,
    Legibility,
    LegibilityReading,
    PathInfo,
    Profile,
    Ros2Header,
    Ros2JointTrajectory,
    Ros2Point,
    Ros2Time,
    RosDuration,
    RosHeader,
    RosJointTrajectory,
    RosPoint,
    Speeds,
    Tracking,
    TrajectoryRequest,
    TrajectoryResponse,
    Validation,
)

DIGITS = 6  # decimals kept in responses: micro-radians and micrometres
# Joint positions keep more: a trajectory's first point is the caller's start, to 1e-9 rad.
POSITION_DIGITS = 10


@dataclass(frozen=True)
class UserSpeedProfile:
    """A profile from the request, in the shape ``planning`` and the classifier take."""

    dt: float
    speed: np.ndarray
    style: str
    carefulness: float | None = None

    @property
    def duration(self) -> float:
        return self.dt * (len(self.speed) - 1)


@dataclass(frozen=True)
class Outcome:
    profile: object
    plan: planning.Plan
    validation: object | None  # planning.validation.Validation
    timings: dict[str, float]


def request_profile(resources: Resources, request: TrajectoryRequest):
    """The desired profile: sampled from the model, or the user's own (its style classified)."""
    if request.profile is not None:
        speed = np.asarray(request.profile.speed, dtype=float)
        p_careful = resources.classifier.predict_proba(speed, request.profile.dt)
        return UserSpeedProfile(request.profile.dt, speed,
                                "careful" if p_careful >= 0.5 else "not_careful")
    style = request.style or ("careful" if request.carefulness >= 0.5 else "not_careful")
    return resources.sampler.sample(style, 1, request.seed, carefulness=request.carefulness)[0]


# The answer's size, in bytes per trajectory sample: a fixed part (time, the hand's position
# and speeds, the envelope) and a part per joint (position, velocity, acceleration), each
# number about 10 bytes of JSON at DIGITS decimals; a ROS message adds its field names to
# every point, a validated answer the executed speeds. Set above the sizes
# tests/service/test_service_answer_size.py measures, which it checks the estimate covers.
ANSWER_FIXED = 30_000  # [bytes]: the profile, metrics, legibility, warnings, path
SAMPLE_BYTES = 90
JOINT_BYTES = 32
ROS_POINT_BYTES = 105
VALIDATED_SAMPLE_BYTES = 24
SETTLE = 0.5  # [s]: robots.simulation.SETTLE_TIME, recorded past a validated trajectory's end


def answer_bytes(request: TrajectoryRequest, joints: int, duration: float) -> int:
    """The size of the answer to ``request`` [bytes] for a trajectory of ``duration`` s and
    ``joints`` joints at the request's control rate: an estimate from above."""
    samples = int(duration * request.control_rate) + 2
    per_sample = SAMPLE_BYTES + JOINT_BYTES * joints
    if request.format != "columnar":
        per_sample += ROS_POINT_BYTES
    size = ANSWER_FIXED + samples * per_sample
    if request.validate_:
        size += (samples + int(SETTLE * request.control_rate)) * VALIDATED_SAMPLE_BYTES
    return size


def check_answer_size(size: int, limit: int, what: str) -> None:
    """``ProblemError`` 422 when an answer of ``size`` bytes would pass ``limit``."""
    if size > limit:
        raise ProblemError(
            422, f"{what} would be about {size / 1e6:.1f} MB, more than the "
                 f"{limit / 1e6:g} MB this service answers (GESTO_MAX_ANSWER_BYTES): lower "
                 f"the control_rate, shorten the profile or split the batch",
            "urn:gesto:problem:answer-too-large", estimate=size, limit=limit)


def longest_duration(resources: Resources, request: TrajectoryRequest) -> float:
    """The desired profile's duration [s] before it is drawn: a given profile's own, or the
    longest the model draws."""
    if request.profile is not None:
        return request.profile.dt * (len(request.profile.speed) - 1)
    return resources.sampler.max_duration


def run(resources: Resources, request: TrajectoryRequest, answer_limit: int | None = None
        ) -> Outcome:
    """Plan ``request``: refused before planning when its answer's estimate passes
    ``answer_limit`` (``GESTO_MAX_ANSWER_BYTES`` unless given), and again once planned."""
    robot = resources.robot(request.robot)  # an unknown name is refused before any work
    limit = resources.settings.max_answer_bytes if answer_limit is None else answer_limit
    timings: dict[str, float] = {}
    started = time.perf_counter()
    profile = request_profile(resources, request)
    timings["sampling"] = time.perf_counter() - started
    duration = profile.dt * (len(profile.speed) - 1)
    if duration > resources.settings.max_duration:
        raise ProblemError(422, f"the profile lasts {duration:.2f} s, more than the "
                                f"{resources.settings.max_duration:g} s this service plans "
                                f"(GESTO_MAX_DURATION)", "urn:gesto:problem:profile-too-long")
    check_answer_size(answer_bytes(request, robot.dof, duration), limit, "the answer")
    plan = planning.plan(robot, request.plane, profile, mode=request.mode,
                         control_rate=request.control_rate, length=request.length,
                         start=request.start, target=request.target,
                         waypoints=request.waypoints, orientation=request.orientation,
                         validate=request.validate_, repetitions=request.repetitions,
                         seed=request.seed, classifier=resources.judges[0], style=profile.style,
                         judge=resources.judges[1], min_legibility=request.min_legibility)
    for stage in ("ik", "retime", "sampling", "simulation"):
        if stage in plan.timings:
            key = "trajectory_sampling" if stage == "sampling" else stage
            timings[key] = float(plan.timings[stage])
    timings["total"] = time.perf_counter() - started
    # The plan may last longer than the profile (cut by the limits, slowed to stay legible).
    check_answer_size(answer_bytes(request, robot.dof, plan.duration), limit, "the answer")
    return Outcome(profile, plan, plan.validation, timings)


def _r(values, digits: int = DIGITS) -> list:
    return np.round(np.asarray(values, dtype=float), digits).tolist()


def profile_body(profile) -> Profile:
    return Profile(dt=profile.dt, style=profile.style,
                   carefulness=getattr(profile, "carefulness", None),
                   duration=profile.dt * (len(profile.speed) - 1), speed=_r(profile.speed))


def seconds_nanoseconds(t: float) -> tuple[int, int]:
    """``t`` [s] as whole seconds and nanoseconds in [0, 1e9), rounded to the nanosecond (a
    time 1e-10 s short of a second is that second, not 1e9 nanoseconds)."""
    sec, nanosec = divmod(round(float(t) * 1e9), 1_000_000_000)
    return int(sec), int(nanosec)


def trajectory_body(trajectory, fmt: str, frame_id: str):
    """The joint trajectory in ``fmt``: columnar, ros1 (or its alias ros) or ros2."""
    if fmt == "columnar":
        return ColumnarTrajectory(
            joint_names=list(trajectory.joint_names), time=_r(trajectory.time),
            positions=_r(trajectory.positions, POSITION_DIGITS),
            velocities=_r(trajectory.velocities),
            accelerations=_r(trajectory.accelerations))
    columns = (_r(trajectory.positions, POSITION_DIGITS), _r(trajectory.velocities),
               _r(trajectory.accelerations))
    if fmt == "ros2":
        points = []
        for t, q, qd, qdd in zip(trajectory.time, *columns, strict=True):
            sec, nanosec = seconds_nanoseconds(t)
            points.append(Ros2Point(positions=q, velocities=qd, accelerations=qdd, effort=[],
                                    time_from_start=Ros2Time(sec=sec, nanosec=nanosec)))
        return Ros2JointTrajectory(
            header=Ros2Header(stamp=Ros2Time(sec=0, nanosec=0), frame_id=frame_id),
            joint_names=list(trajectory.joint_names), points=points)
    points = []
    for t, q, qd, qdd in zip(trajectory.time, *columns, strict=True):
        secs, nsecs = seconds_nanoseconds(t)
        points.append(RosPoint(positions=q, velocities=qd, accelerations=qdd, effort=[],
                               time_from_start=RosDuration(secs=secs, nsecs=nsecs)))
    return RosJointTrajectory(header=RosHeader(stamp=RosDuration(secs=0, nsecs=0),
                                               frame_id=frame_id),
                              joint_names=list(trajectory.joint_names), points=points)


def speeds_body(outcome: Outcome) -> Speeds:
    plan, checked = outcome.plan, outcome.validation
    if checked is not None:
        time_base = np.asarray(checked.time)
    else:
        time_base = np.asarray(plan.trajectory.time)
    dt = float(time_base[1] - time_base[0])
    desired = plan.desired
    arc = np.interp(time_base, desired.time, desired.arc_length, right=desired.length)
    line = np.column_stack([arc, np.zeros_like(arc), np.zeros_like(arc)])
    planned_s = np.interp(time_base, plan.trajectory.time, plan.trajectory.path_position)
    planned_line = np.column_stack([planned_s, np.zeros_like(planned_s),
                                    np.zeros_like(planned_s)])
    body = Speeds(time=_r(time_base), desired=_r(tangential_speed(line, dt)),
                  planned=_r(tangential_speed(planned_line, dt)))
    if checked is not None:
        executed = checked.executed_speeds()
        body.executed_mean = _r(executed.mean(axis=0))
        body.executed_std = _r(executed.std(axis=0))
    return body


def _tracking(values: dict) -> Tracking:
    clean = {k: (None if isinstance(v, float) and not np.isfinite(v) else v)
             for k, v in values.items()}
    clean["limits_exceeded"] = [item if isinstance(item, dict) else item.as_dict()
                                for item in clean.get("limits_exceeded") or []]
    return Tracking(**clean)


def legibility_body(outcome: Outcome) -> Legibility:
    readings = outcome.plan.legibility
    search = readings.search

    def rounded(value):
        return round(value, DIGITS) if value is not None and np.isfinite(value) else None

    def reading(classifier, style_judge) -> LegibilityReading:
        return LegibilityReading(classifier=rounded(classifier), style_judge=rounded(style_judge))

    executed = None
    if outcome.validation is not None:
        median = outcome.validation.median
        executed = reading(median["legibility"], median["legibility_style_judge"])

    return Legibility(style=readings.style,
                      desired=reading(readings.desired.classifier, readings.desired.style_judge),
                      planned=reading(readings.planned.classifier, readings.planned.style_judge),
                      executed=executed,
                      slow_down=search.slow_down if search is not None else 1.0,
                      min_legibility=search.min_legibility if search is not None else None,
                      reached=search.reached if search is not None else None)


def path_body(plan, request: TrajectoryRequest) -> PathInfo:
    trajectory = plan.trajectory
    goal = "plane" if request.plane is not None else (
        "target" if request.target is not None else "waypoints")
    return PathInfo(
        goal=goal, length=round(plan.length, DIGITS),
        start=dict(zip(trajectory.joint_names, _r(trajectory.positions[0], POSITION_DIGITS),
                       strict=True)),
        hand_start=_r(trajectory.hand_positions[0]), hand_end=_r(trajectory.hand_positions[-1]),
        hand=_r(trajectory.hand_positions),
        orientation=plan.orientation, tilt=round(plan.tilt, DIGITS),
        largest_joint_step=round(plan.largest_joint_step, DIGITS), step_joint=plan.step_joint)


def response_body(outcome: Outcome, request: TrajectoryRequest,
                  frame_id: str) -> TrajectoryResponse:
    plan = outcome.plan
    d = plan.distortion
    checked = outcome.validation
    validation = None
    if checked is not None:
        validation = Validation(repetitions=[_tracking(m.as_dict()) for m in checked.metrics],
                                median=_tracking(checked.median))
    return TrajectoryResponse(
        robot=plan.robot, plane=request.plane, path=path_body(plan, request), mode=plan.mode,
        seed=request.seed,
        profile=profile_body(outcome.profile),
        trajectory=trajectory_body(plan.trajectory, request.format, frame_id),
        speeds=speeds_body(outcome),
        envelope=Envelope(arc_length=_r(plan.envelope.s), speed_max=_r(plan.envelope.sdot_max)),
        distortion=Distortion(
            pearson=_finite(d.pearson), peak_speed_ratio=d.peak_speed_ratio,
            duration_ratio=d.duration_ratio,
            joints=[JointUsage(joint=j, velocity_fraction=round(v, DIGITS),
                               acceleration_fraction=round(a, DIGITS),
                               jerk_fraction=None if jk is None else round(jk, DIGITS))
                    for j, v, a, jk in zip(d.joint_names, d.peak_velocity_fraction,
                                           d.peak_acceleration_fraction,
                                           d.peak_jerk_fraction or [None] * len(d.joint_names),
                                           strict=True)],
            limit_tolerance=TRAJECTORY_TOLERANCE),
        legibility=legibility_body(outcome),
        validation=validation,
        warnings=request_notes(request) + list(plan.warnings),
        timings={k: round(v, DIGITS) for k, v in outcome.timings.items()},
    )


def request_notes(request: TrajectoryRequest) -> list[str]:
    """What the response should say about the request itself."""
    c = request.carefulness
    if c is not None and 0.0 < c < 1.0:
        nearer = "careful" if c >= 0.5 else "not careful"
        return [f"carefulness {c:g} blends the two styles; the profile is labelled {nearer}, "
                f"the nearer of them"]
    return []


def _finite(value: float) -> float | None:
    """JSON has no NaN: an undefined correlation (a constant signal) is null."""
    return float(value) if np.isfinite(value) else None
