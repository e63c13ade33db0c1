"""The one document of a planned request: what the HTTP answer holds, and what ``gesto plan
--json`` prints, for every adapter of ``service.pipeline`` (one serializer, one shape).

Numbers keep ``DIGITS`` decimals (micro-radians and micrometres); joint positions keep
``POSITION_DIGITS``, so a trajectory's first point is the caller's start to 1e-9 rad.
"""

from __future__ import annotations

import numpy as np

from gesto.planning.retiming import TRAJECTORY_TOLERANCE
from gesto.planning.tracking import tangential_speed
from gesto.service.pipeline import Outcome, Request
from gesto.service.schemas import (
    Binding,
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
    TrajectoryResponse,
    Validation,
)

DIGITS = 6  # decimals kept in documents: micro-radians and micrometres
# Joint positions keep more: a trajectory's first point is the caller's start, to 1e-9 rad.
POSITION_DIGITS = 10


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


def path_body(plan, request: Request) -> PathInfo:
    trajectory = plan.trajectory
    return PathInfo(
        goal=request.goal.kind, length=round(plan.length, DIGITS),
        start=dict(zip(trajectory.joint_names, _r(trajectory.positions[0], POSITION_DIGITS),
                       strict=True)),
        hand_start=_r(trajectory.hand_positions[0]), hand_end=_r(trajectory.hand_positions[-1]),
        hand=_r(trajectory.hand_positions),
        orientation=plan.orientation, tilt=round(plan.tilt, DIGITS),
        largest_joint_step=round(plan.largest_joint_step, DIGITS), step_joint=plan.step_joint)


def document(outcome: Outcome) -> TrajectoryResponse:
    """The document of ``outcome``: the one every adapter writes."""
    plan, request = outcome.plan, outcome.request
    d = plan.distortion
    checked = outcome.validation
    validation = None
    if checked is not None:
        validation = Validation(repetitions=[_tracking(m.as_dict()) for m in checked.metrics],
                                median=_tracking(checked.median))
    return TrajectoryResponse(
        robot=plan.robot, plane=request.goal.plane, path=path_body(plan, request),
        mode=plan.mode, status=plan.status.value, seed=request.seed,
        profile=profile_body(outcome.profile),
        trajectory=trajectory_body(plan.trajectory, request.format, outcome.frame),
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
        bindings=[Binding(joint=b.joint, quantity=b.quantity, start=round(b.start, DIGITS),
                          end=round(b.end, DIGITS)) for b in plan.bindings],
        time_scale=round(float(plan.time_scale), DIGITS),
        legibility=legibility_body(outcome),
        validation=validation,
        warnings=request_notes(request) + list(plan.warnings),
        timings={k: round(v, DIGITS) for k, v in outcome.timings.items()},
    )


def request_notes(request: Request) -> list[str]:
    """What the document should say about the request itself."""
    c = request.profile.carefulness
    if c is not None and 0.0 < c < 1.0:
        nearer = "careful" if c >= 0.5 else "not careful"
        return [f"carefulness {c:g} blends the two styles; the profile is labelled {nearer}, "
                f"the nearer of them"]
    return []


def _finite(value: float) -> float | None:
    """JSON has no NaN: an undefined correlation (a constant signal) is null."""
    return float(value) if np.isfinite(value) else None
