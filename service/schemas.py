"""Request and response bodies of the HTTP API. pydantic lives in ``service`` only: here, in
the settings and in the playground's two small bodies."""

from __future__ import annotations

import math
from typing import Annotated, Literal

from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    field_validator,
    model_validator,
)
from typing_extensions import TypeAliasType

from gesto.service.settings import get_settings

# A TypeAliasType is one named schema in the spec (components/schemas/<its name>), so
# generated clients get one type for it (`Style`), not one per field that uses it
# (`TrajectoryRequestStyleType0`, `ProfileRequestStyleType0`, `ProfileStyle`, ...).
Style = TypeAliasType("Style", Literal["careful", "not_careful"])
Mode = TypeAliasType("RetimingMode", Literal["closest", "time_optimal", "scaled", "exact",
                                             "legible"])
Orientation = TypeAliasType("Orientation", Literal["hold", "free"])
GoalKind = TypeAliasType("GoalKind", Literal["plane", "target", "waypoints"])
# "ros" is an alias of "ros1" (the format's name before ROS 2 was offered); a response says
# which it is: "columnar", "ros1" or "ros2".
TrajectoryFormat = Literal["columnar", "ros1", "ros2", "ros"]


# The largest seed: every JSON parser (JavaScript's included) holds integers up to 2^53 - 1
# exactly, so a generated client can send any seed the spec allows.
MAX_SEED = 2**53 - 1
MIN_DT = 1e-4  # [s], as planning.profile.MIN_DT
MIN_LENGTH = 1e-3  # [m], as planning enforces
NAME_LENGTH = 64  # characters of a robot or plane name
# The request limits are the service's settings (GESTO_MAX_BATCH, GESTO_MAX_REPETITIONS,
# GESTO_MAX_PROFILES, GESTO_MAX_PROFILE_SAMPLES), read when this module is first imported: the
# schema is the one place they are enforced, and the OpenAPI spec states the running
# service's. ``create_app`` refuses settings that disagree with them.
LIMITS = get_settings().request_limits()


def exactly_one_of(*fields: str) -> dict:
    """JSON Schema for "exactly one of ``fields`` is given and not null" (the validators'
    rule): none of them all null or absent (``not``), and each one given makes the others
    null or absent (``if``/``then``). Not a ``oneOf`` of partial schemas, which client
    generators turn into a union of field-less models."""
    def given(name):
        return {"required": [name], "properties": {name: {"not": {"type": "null"}}}}

    return {
        "not": {"properties": {name: {"type": "null"} for name in fields}},
        "allOf": [{"if": given(name), "then": {"properties": {
            other: {"type": "null"} for other in fields if other != name}}}
            for name in fields],
    }


def _integral(value):
    """A JSON number with no fraction (``15.0``) as the integer it is: JSON Schema's
    ``integer`` includes it; a string or a boolean stays what it is, and is refused."""
    if isinstance(value, float) and value.is_integer():
        return int(value)
    return value


# An integer field of a request: the spec's "integer" exactly (strict mode alone would refuse
# 15.0, which the spec allows).
Integer = Annotated[int, BeforeValidator(_integral)]


class Strict(BaseModel):
    """Request bodies: each value of the type the spec says (no "7" for an integer, no "yes"
    for a boolean: pydantic's strict mode, which still takes an integer for a number), no
    unknown fields, no NaN or infinity (JSON has neither; Python's parser accepts both, and
    1e309 becomes infinity)."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, strict=True)


# --- robots -------------------------------------------------------------------------------


class JointInfo(BaseModel):
    name: str
    position_lower: float = Field(description="[rad]")
    position_upper: float = Field(description="[rad]")
    velocity: float = Field(description="limit [rad/s]")
    acceleration: float = Field(description="limit [rad/s^2]")
    jerk: float | None = Field(None, description="limit [rad/s^3], where the vendor publishes "
                               "one (Panda); null otherwise")
    effort: float = Field(description="limit [N m]")
    start: float = Field(description="start configuration [rad]")


class PlaneInfo(BaseModel):
    direction: list[float] = Field(description="unit vector in the base frame")
    center: list[float] = Field(description="midpoint of the movement [m]")
    length: float = Field(description="[m]")


ControllerKind = TypeAliasType("ControllerKind", Literal[
    "rsdk_joint_trajectory_action", "icub_cartesian_controller", "franka_joint_position",
    "ur_servoj"])
Interpolation = TypeAliasType("Interpolation", Literal["bezier"])
FeedForward = TypeAliasType("FeedForward", Literal["inverse_dynamics", "none"])


class ControllerInfo(BaseModel):
    kind: ControllerKind
    rate: float = Field(description="[Hz]")
    trajectory_time: float | None = Field(
        description="icub_cartesian_controller: the trajectory time that runs (90% of a step) "
                    "[s], after the controller's lower bound of 10 periods")
    interpolation: Interpolation | None = Field(
        description="rsdk_joint_trajectory_action: interpolation between the trajectory's points")
    feed_forward: FeedForward | None = Field(
        description="rsdk_joint_trajectory_action: inverse_dynamics is its position_w_id mode")
    lookahead_time: float | None = Field(
        None, description="ur_servoj: servoj's lookahead_time [s]")
    gain: float | None = Field(None, description="ur_servoj: servoj's gain")


class RobotSummary(BaseModel):
    name: str
    description: str
    joints: int


class RobotList(BaseModel):
    robots: list[RobotSummary]


class HandPose(BaseModel):
    position: list[float] = Field(description="[m], base frame")
    rotation: list[list[float]] = Field(description="3x3 rotation matrix, base frame")


class ReachEstimate(BaseModel):
    """Estimates, not guarantees: a box the hand reaches from the start configuration by
    straight lines along each axis with its orientation held, and a sphere it never leaves."""

    box_lower: list[float] = Field(description="[m]")
    box_upper: list[float] = Field(description="[m]")
    sphere_center: list[float] = Field(description="the arm's first joint [m]")
    sphere_radius: float = Field(description="no sampled hand position lies farther, plus 5% "
                                             "[m]")


class RobotDetail(BaseModel):
    name: str
    description: str
    end_effector_frame: str
    joints: list[JointInfo]
    planes: dict[str, PlaneInfo]
    controller: ControllerInfo
    hand_start: HandPose = Field(description="the hand at the start configuration")
    reach: ReachEstimate


# Joint positions a request gives, {joint name: rad}: one schema, JointPositions.
JointPositions = TypeAliasType("JointPositions", Annotated[
    dict[Annotated[str, Field(max_length=NAME_LENGTH)], float], Field(max_length=64)])


class ForwardKinematicsRequest(Strict):
    start: JointPositions = Field(
        description="joint positions {joint name: rad}, every joint")


# --- profiles -----------------------------------------------------------------------------


class ProfileRequest(Strict):
    """Give ``style`` or ``carefulness`` (0 = not careful, 1 = careful), not both."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, json_schema_extra={
        **exactly_one_of("style", "carefulness"),
        "examples": [{"style": "careful", "n": 3, "seed": 0}, {"carefulness": 0.5, "n": 1}]})

    style: Style | None = None
    carefulness: float | None = Field(None, ge=0.0, le=1.0)
    n: Integer = Field(1, ge=1, le=LIMITS["max_profiles"],
                   description="how many profiles (at most GESTO_MAX_PROFILES)")
    seed: Integer = Field(0, ge=0, le=MAX_SEED)

    @model_validator(mode="after")
    def _one_style(self):
        if self.style is None and self.carefulness is None:
            raise ValueError("give style ('careful' or 'not_careful') or carefulness in [0, 1]")
        if self.style is not None and self.carefulness is not None:
            raise ValueError("give style or carefulness, not both")
        return self


class Profile(BaseModel):
    dt: float = Field(description="sample period [s]")
    style: Style = Field(description="the style, or for a blend (carefulness strictly between "
                                     "0 and 1) the nearer of the two")
    carefulness: float | None
    duration: float = Field(description="[s]")
    speed: list[float] = Field(description="hand speed [m/s], one value per dt")


class ProfileList(BaseModel):
    dt: float
    profiles: list[Profile]


# --- trajectories -------------------------------------------------------------------------


class UserProfile(Strict):
    """A speed series of your own: ``speed`` [m/s] sampled every ``dt`` [s]."""

    dt: float = Field(ge=MIN_DT, le=1.0, description="[s]")
    speed: list[Annotated[float, Field(ge=0.0)]] = Field(
        min_length=3, max_length=LIMITS["max_profile_samples"],
        description="[m/s], non-negative (at most GESTO_MAX_PROFILE_SAMPLES samples)")

    @field_validator("speed")
    @classmethod
    def _finite_non_negative(cls, values: list[float]):
        for i, v in enumerate(values):
            if not math.isfinite(v):
                raise ValueError(f"speed[{i}] is {v!r}; speeds must be finite")
            if v < 0:
                raise ValueError(f"speed[{i}] is {v!r}; speeds must be non-negative")
        return values


# min_legibility is for the modes that search for legibility; JSON Schema says so, so that a
# client (or a fuzzer) knows a floor with another mode is invalid before sending it.
FLOOR_MODES = ("closest", "legible")
FLOOR_NEEDS_ITS_MODE = {
    "if": {"required": ["min_legibility"],
           "properties": {"min_legibility": {"not": {"type": "null"}}}},
    "then": {"properties": {"mode": {"enum": list(FLOOR_MODES)}}},
}


def all_of(*rules: dict) -> dict:
    """JSON Schema requiring every one of ``rules``."""
    return {"allOf": list(rules)}


LENGTH_NEEDS_A_PLANE = {
    "if": {"required": ["length"], "properties": {"length": {"not": {"type": "null"}}}},
    "then": {"required": ["plane"], "properties": {"plane": {"type": "string"}}},
}
Point = Annotated[list[Annotated[float, Field(ge=-10.0, le=10.0)]],
                  Field(min_length=3, max_length=3, description="[x, y, z] [m], base frame")]
MAX_WAYPOINTS = 50


TRAJECTORY_EXAMPLE = {"robot": "baxter", "plane": "frontal", "style": "careful", "seed": 0}


class TrajectoryRequest(Strict):
    """One movement: which robot, plane and style (or your own profile), and how to plan it."""

    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, populate_by_name=True,
                              json_schema_extra={
        **all_of(exactly_one_of("style", "carefulness", "profile"),
                 exactly_one_of("plane", "target", "waypoints"), FLOOR_NEEDS_ITS_MODE,
                 LENGTH_NEEDS_A_PLANE),
        "examples": [
        TRAJECTORY_EXAMPLE,
        {"robot": "icub", "plane": "oblique", "carefulness": 0.3, "seed": 7,
         "mode": "time_optimal", "validate": True, "repetitions": 5},
        {"robot": "baxter", "plane": "sagittal",
         "profile": {"dt": 0.05, "speed": [0.0, 0.2, 0.5, 0.6, 0.4, 0.15, 0.0]},
         "validate": False, "format": "ros"},
        {"robot": "icub", "target": [-0.30, 0.20, 0.15], "style": "careful", "seed": 2},
        {"robot": "baxter", "waypoints": [[0.75, -0.45, 0.1], [0.8, -0.3, 0.2]],
         "style": "not_careful", "mode": "legible"},
    ]})

    robot: str = Field(max_length=NAME_LENGTH, description="a robot name, see GET /v1/robots")
    start: JointPositions | None = Field(
        None,
        description="the arm's current joint positions {joint name: rad}, every joint; the "
                    "trajectory starts exactly there. Default: the spec's start configuration "
                    "(a plane's line: the paper's, centred on its hand)")
    plane: str | None = Field(None, max_length=NAME_LENGTH,
                              description="goal: that plane's straight line (frontal, sagittal "
                                          "or oblique), from the hand at start")
    target: Point | None = Field(None, description="goal: a straight line from the hand at "
                                                   "start to this point [m]")
    waypoints: list[Point] | None = Field(
        None, min_length=2, max_length=MAX_WAYPOINTS,
        description="goal: a smooth curve (natural cubic spline, arc-length parametrized) "
                    "from the hand at start through these points [m]")
    orientation: Orientation = Field(
        "hold", description="hold: the hand keeps its orientation at start (within 1 degree); "
                            "free: position only (the response says how far it tilted)")
    style: Style | None = Field(None, description="sample a profile of this style")
    carefulness: float | None = Field(None, ge=0.0, le=1.0,
                                      description="sample a blended style, 0 to 1")
    profile: UserProfile | None = Field(None, description="use this speed profile instead")
    seed: Integer = Field(0, ge=0, le=MAX_SEED, description="sampling and simulation seed")
    mode: Mode = Field("closest", description="closest: nearest the profile within the limits; "
                       "legible: closest, slowed as little as needed for the predicted execution "
                       "to read as its style; time_optimal; scaled; exact")
    min_legibility: float | None = Field(
        None, ge=0.5, le=0.99,
        description="modes legible (default 0.9) and closest (default: none): the P(style) "
                    "the predicted execution must reach by the classifier")
    control_rate: float = Field(100.0, ge=10.0, le=1000.0, description="[Hz]")
    length: float | None = Field(None, ge=MIN_LENGTH, le=5.0, description="a plane's path "
                                 "length [m]; the plane's own if unset")
    validate_: bool = Field(True, alias="validate", description="simulate in MuJoCo")
    repetitions: Integer = Field(1, ge=1, le=LIMITS["max_repetitions"],
                             description="simulated repetitions (at most "
                                         "GESTO_MAX_REPETITIONS)")
    format: TrajectoryFormat = Field(
        "columnar", description="columnar: joint_names, time and one row per time; ros1: "
        "trajectory_msgs/JointTrajectory as JSON in ROS 1's field names (header.seq, "
        "secs/nsecs); ros2: trajectory_msgs/msg/JointTrajectory in ROS 2's (builtin_interfaces "
        "sec/nanosec, no seq); ros: an alias of ros1, answered as ros1")

    def pipeline_request(self):
        """This body as the transport-free request ``service.pipeline.run`` takes."""
        from gesto.service import pipeline

        profile = self.profile
        return pipeline.Request(
            robot=self.robot,
            goal=pipeline.Goal(plane=self.plane,
                               target=None if self.target is None else tuple(self.target),
                               waypoints=None if self.waypoints is None else
                               tuple(tuple(p) for p in self.waypoints),
                               length=self.length, orientation=self.orientation),
            profile=pipeline.ProfileSource(
                style=self.style, carefulness=self.carefulness,
                speed=None if profile is None else tuple(profile.speed),
                dt=None if profile is None else profile.dt),
            start=self.start,
            timing=pipeline.Timing(mode=self.mode, control_rate=self.control_rate,
                                   min_legibility=self.min_legibility),
            simulation=pipeline.Simulation(validate=self.validate_,
                                           repetitions=self.repetitions),
            seed=self.seed, format=self.format)

    @model_validator(mode="after")
    def _one_source(self):
        given = [k for k in ("style", "carefulness", "profile") if getattr(self, k) is not None]
        if len(given) != 1:
            raise ValueError("give exactly one of style, carefulness or profile"
                             + (f" (got {', '.join(given)})" if given else ""))
        goals = [k for k in ("plane", "target", "waypoints") if getattr(self, k) is not None]
        if len(goals) != 1:
            raise ValueError("give exactly one goal: plane, target or waypoints"
                             + (f" (got {', '.join(goals)})" if goals else ""))
        if self.length is not None and self.plane is None:
            raise ValueError("length applies to a plane's line only")
        if self.min_legibility is not None and self.mode not in FLOOR_MODES:
            raise ValueError(f"min_legibility applies to modes {' and '.join(FLOOR_MODES)}, "
                             f"not {self.mode}")
        return self


# GET /v1/trajectories/bag: a plane's line and the request's scalar fields as query parameters,
# each declared as TrajectoryRequest declares it; the endpoint then validates them as a
# TrajectoryRequest, so its rules and errors are the POST form's.
BagStorage = TypeAliasType("BagStorage", Literal["mcap", "sqlite3"])
# Only fields any combination of which a query can give (a query's parameters are each
# optional on their own: no rule across them can be stated in the spec): carefulness, if
# given, sets the style; min_legibility, which only some modes take, needs the POST form.
TRAJECTORY_QUERY_FIELDS = ("robot", "plane", "length", "orientation", "style", "carefulness",
                           "seed", "mode", "control_rate", "validate_", "repetitions")


def _trajectory_query() -> type[BaseModel]:
    from copy import copy

    from pydantic import create_model

    fields = {name: (TrajectoryRequest.model_fields[name].annotation,
                     copy(TrajectoryRequest.model_fields[name]))
              for name in TRAJECTORY_QUERY_FIELDS}
    # The one goal a query gives: required here.
    fields["plane"] = (str, Field(max_length=NAME_LENGTH, description="goal: that plane's "
                                  "straight line (frontal, sagittal or oblique)"))
    fields["style"] = (Style, Field("careful", description="the style to sample (careful "
                                    "unless given); carefulness, if given, decides instead"))
    fields["carefulness"] = (float | None, Field(None, ge=0.0, le=1.0, description="the "
                             "carefulness to sample, in [0, 1]; given, it decides the style"))
    fields["storage"] = (BagStorage, Field("mcap", description="mcap (one .mcap file) or "
                                           "sqlite3 (one .db3 file)"))
    return create_model("TrajectoryBagQuery",
                        __config__=ConfigDict(extra="forbid", populate_by_name=True,
                                              allow_inf_nan=False), **fields)


TrajectoryBagQuery = _trajectory_query()


class ColumnarTrajectory(BaseModel):
    format: Literal["columnar"] = "columnar"
    joint_names: list[str]
    time: list[float] = Field(description="[s]")
    positions: list[list[float]] = Field(description="[rad], one row per time")
    velocities: list[list[float]] = Field(description="[rad/s]")
    accelerations: list[list[float]] = Field(description="[rad/s^2]")


class RosDuration(BaseModel):
    secs: int
    nsecs: int


class RosPoint(BaseModel):
    positions: list[float]
    velocities: list[float]
    accelerations: list[float]
    effort: list[float]
    time_from_start: RosDuration


class RosHeader(BaseModel):
    seq: int = 0
    stamp: RosDuration
    frame_id: str


class RosJointTrajectory(BaseModel):
    """ROS 1's ``trajectory_msgs/JointTrajectory`` as JSON (format ``ros1``, or its alias
    ``ros``)."""

    format: Literal["ros1"] = "ros1"
    header: RosHeader
    joint_names: list[str]
    points: list[RosPoint]


class Ros2Time(BaseModel):
    """``builtin_interfaces/msg/Time`` (and ``Duration``, the same fields)."""

    sec: int
    nanosec: int = Field(ge=0, lt=1_000_000_000)


class Ros2Point(BaseModel):
    positions: list[float]
    velocities: list[float]
    accelerations: list[float]
    effort: list[float]
    time_from_start: Ros2Time


class Ros2Header(BaseModel):
    stamp: Ros2Time
    frame_id: str


class Ros2JointTrajectory(BaseModel):
    """ROS 2's ``trajectory_msgs/msg/JointTrajectory`` as JSON (format ``ros2``)."""

    format: Literal["ros2"] = "ros2"
    header: Ros2Header
    joint_names: list[str]
    points: list[Ros2Point]


class Speeds(BaseModel):
    """Hand speeds [m/s] on one time base [s], all through the same filter."""

    time: list[float]
    desired: list[float]
    planned: list[float]
    executed_mean: list[float] | None = None
    executed_std: list[float] | None = None


class Envelope(BaseModel):
    """TOPP-RA's fastest feasible hand speed sdot_max(s) [m/s] along the path [m]."""

    arc_length: list[float]
    speed_max: list[float]


class JointUsage(BaseModel):
    joint: str
    velocity_fraction: float = Field(description="peak |qd| over its limit")
    acceleration_fraction: float = Field(description="peak |qdd| over its limit")
    jerk_fraction: float | None = Field(
        None, description="robots with jerk limits (Panda): peak jerk over its limit, the "
        "jerk being the change of acceleration over one period of the robot's controller "
        "(1 ms on the Panda), from rest to rest; null for robots without jerk limits")


class Distortion(BaseModel):
    """How the limits changed the desired profile."""

    pearson: float | None
    peak_speed_ratio: float = Field(description="planned over desired peak speed")
    duration_ratio: float = Field(description="planned over desired duration")
    joints: list[JointUsage]
    limit_tolerance: float = Field(
        description="relative amount by which a joint velocity or acceleration of the "
                    "trajectory may exceed its limit: the limits are held exactly at the "
                    "retiming's check points, and to this between them")


class LimitPassed(BaseModel):
    """A joint limit the simulated execution passed (docs/validation.md, "Limits passed"):
    the prediction does not hold past it on a real robot, whose motor saturates (effort),
    whose controller clips or stops the motion (velocity), or whose joint stops at its end
    (position)."""

    joint: str
    quantity: Literal["position", "velocity", "effort"] = Field(
        description="effort: the joint's total actuator torque against its effort limit")
    value: float = Field(description="the worst value the execution reached [rad, rad/s or "
                                     "N m], signed")
    limit: float = Field(description="the bound it passed, signed as value: the end of the "
                                     "joint's range, or the limit on the magnitude")
    excess: float = Field(description="how far past the limit, in the quantity's unit (> 0)")
    ratio: float | None = Field(description="|value| / |limit| for a velocity or a torque; "
                                            "null for a position")
    time: float = Field(description="[s] since the trajectory's start, at the worst value")
    repetitions: int = Field(description="of the simulated repetitions, how many passed it")


class Tracking(BaseModel):
    """Predicted tracking of the plan by the robot (MuJoCo), one execution. Correlations are
    null when a signal is constant (the arm did not move)."""

    pearson: float | None
    pearson_desired: float | None
    pearson_aligned: float | None
    peak_desired: float
    peak_planned: float
    peak_executed: float
    peak_ratio: float | None
    delay: float = Field(description="[s]")
    speed_rmse: float = Field(description="[m/s]")
    path_deviation: float = Field(description="[m]")
    torque_fraction: float | None
    torque_joint: str
    limits_exceeded: list[LimitPassed] = Field(description="every joint limit the simulated "
                                               "execution passed (also named in the "
                                               "response's warnings); empty if none")
    legibility: float | None = Field(
        description="P(requested style) of the executed speed, by the classifier")
    legibility_style_judge: float | None = Field(
        description="P(requested style) of the executed speed, by the second judge")


class Validation(BaseModel):
    repetitions: list[Tracking]
    median: Tracking


class LegibilityReading(BaseModel):
    """P(requested style) of one movement by each judge."""

    classifier: float | None = Field(
        description="the carefulness classifier (logistic regression on the speed's shape); the "
                    "legible mode steers by it; null for a movement too short to read")
    style_judge: float | None = Field(
        description="the second, independent judge (gradient-boosted trees on timing and "
                    "smoothness); never steered by; null for a movement too short to read")


class Legibility(BaseModel):
    """Whether the movement reads as its style: desired, planned and executed (the median over
    the repetitions, when validated), so a caller sees where a style was lost."""

    style: Style
    desired: LegibilityReading
    planned: LegibilityReading
    executed: LegibilityReading | None
    slow_down: float = Field(description="legible mode: the factor the profile was slowed by "
                                         "(1 otherwise)")
    min_legibility: float | None = Field(description="the floor the legible search aimed for")
    reached: bool | None = Field(description="whether the legible search reached it on its "
                                             "predicted executions (null without a search)")


class PathInfo(BaseModel):
    """Where the hand went: the goal, the start, and how the arm followed the path."""

    goal: GoalKind
    length: float = Field(description="[m], along the path")
    start: dict[str, float] = Field(description="the trajectory's first point {joint: rad}")
    hand_start: list[float] = Field(description="the hand at start [m]")
    hand_end: list[float] = Field(description="the hand at the path's end [m]")
    hand: list[list[float]] = Field(description="the planned hand position at every tick of "
                                                "the trajectory [m]")
    orientation: Orientation
    tilt: float = Field(description="largest angle of the hand from its start orientation "
                                    "along the path [deg]")
    largest_joint_step: float = Field(description="largest change of one joint between "
                                                  "neighbouring IK nodes (about 1 cm) [rad]")
    step_joint: str


class Binding(BaseModel):
    """A joint limit the planned trajectory runs at, from ``start`` to ``end`` [s]."""

    joint: str
    quantity: Literal["velocity", "acceleration", "jerk"]
    start: float = Field(description="[s]")
    end: float = Field(description="[s]")


class TrajectoryResponse(BaseModel):
    robot: str
    plane: str | None = Field(description="the plane, for a plane goal")
    path: PathInfo
    mode: Mode
    status: Literal["unchanged", "limited", "time_optimal"] = Field(
        description="what the retiming did to the desired profile: kept it, changed it to "
                    "fit the limits (or to start and end at rest), or moved as fast as they "
                    "allow")
    seed: int
    profile: Profile
    trajectory: ColumnarTrajectory | RosJointTrajectory | Ros2JointTrajectory = Field(
        discriminator="format")
    speeds: Speeds
    envelope: Envelope
    distortion: Distortion
    bindings: list[Binding] = Field(description="where the trajectory runs at a joint limit")
    time_scale: float = Field(description="the factor the profile was slowed by as a whole "
                                          "(modes scaled and legible, and for jerk; 1 "
                                          "otherwise)")
    legibility: Legibility
    validation: Validation | None
    warnings: list[str]
    timings: dict[str, float] = Field(description="seconds per stage")


class BatchRequest(Strict):
    model_config = ConfigDict(extra="forbid", json_schema_extra={
        "examples": [{"items": [TRAJECTORY_EXAMPLE,
                                {**TRAJECTORY_EXAMPLE, "style": "not_careful"}]}]})

    items: list[TrajectoryRequest] = Field(min_length=1, max_length=LIMITS["max_batch"],
                                           description="at most GESTO_MAX_BATCH")


class FieldError(BaseModel):
    field: str = Field(description="where in the request, e.g. items[2].plane")
    message: str
    value: str | int | float | bool | None = None


class Unreachable(BaseModel):
    s: float = Field(description="arc length of the first point missed [m]")
    fraction: float = Field(description="... as a fraction of the path")
    point: list[float] = Field(description="that point [m]")
    reason: str = Field(description="position, orientation, joint limit, or a joint jump")


class Problem(BaseModel):
    """An RFC 9457 problem detail (``application/problem+json``)."""

    model_config = ConfigDict(json_schema_extra={"examples": [{
        "type": "urn:gesto:problem:unknown-robot", "title": "Not found", "status": 404,
        "detail": "unknown robot 'r2d2'; known robots: baxter, icub, panda, ur5e"}]})

    type: str
    title: str
    status: int
    detail: str
    errors: list[FieldError] | None = Field(None, description="each invalid field (422), the "
                                                      "first GESTO_MAX_PROBLEMS of them")
    errors_omitted: int | None = Field(None, description="how many more invalid fields there "
                                                         "are than the errors list holds")
    estimate: int | None = Field(None, description="answer-too-large: the answer's estimated "
                                                   "size [bytes]")
    limit: int | None = Field(None, description="answer-too-large: GESTO_MAX_ANSWER_BYTES")
    unreachable: Unreachable | None = Field(None, description="unreachable-path: where and why")


PROBLEM_DESCRIPTIONS = {
    400: "the body cannot be decoded (not UTF-8 text)",
    401: "missing or wrong API key",
    404: "unknown robot or plane; the detail lists the known ones",
    413: "request body over the size limit",
    422: "invalid field (the detail names it and its value), an infeasible exact profile "
         "(joint, time, limit) or an unreachable path (arc length)",
    503: "the model and robots are still loading",
    504: "the computation took longer than the request timeout",
}


def problem_responses(*codes: int) -> dict:
    """OpenAPI ``responses`` for these error codes, each a Problem."""
    return {code: {"model": Problem, "description": PROBLEM_DESCRIPTIONS[code]}
            for code in codes}


class BatchItem(BaseModel):
    index: int
    ok: bool
    result: TrajectoryResponse | None = None
    problem: Problem | None = None


class BatchResponse(BaseModel):
    results: list[BatchItem]


class Health(BaseModel):
    status: Literal["ok"]


class SpecProblemInfo(BaseModel):
    file: str = Field(description="the spec file left out")
    field: str = Field(description="the field at fault, dotted (e.g. joints[2].velocity)")
    problem: str


class Readiness(BaseModel):
    status: Literal["ready", "loading", "failed"]
    robots: list[str]
    model: str | None
    detail: str | None = None
    spec_problems: list[SpecProblemInfo] = Field(
        default_factory=list, description="user robot specs (GESTO_ROBOTS_DIR) that failed "
        "their checks and are not served; the other robots are")
