"""One trajectory request, end to end, without a transport: a ``Request`` in, an ``Outcome`` out.

The HTTP routes (one request, a batch, a bag, a plot), the command line's ``gesto plan`` and
the playground are adapters: each builds a ``Request`` from what it was given, calls ``run``
and writes the ``Outcome`` (``service.document`` makes the one JSON document of it). This is
the one place that composes ``generative`` (the profile, the style judges), ``planning`` and
``robots``; the same request gives the same outcome, bit for bit.

A refusal the service decides, rather than the domain (a limit passed), is a
``RequestRefused``; the domain's own errors pass through, and each adapter says them its way.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from gesto import planning
from gesto.robots import Robot


@dataclass(frozen=True)
class Goal:
    """Where the hand goes: exactly one of one of the robot's planes (its line, of its own
    ``length`` unless given), a ``target`` point or ``waypoints`` [m, base frame], with the
    hand's ``orientation`` held or free."""

    plane: str | None = None
    target: tuple[float, ...] | None = None
    waypoints: tuple[tuple[float, ...], ...] | None = None
    length: float | None = None
    orientation: str = "hold"

    @property
    def kind(self) -> str:
        return "plane" if self.plane is not None else (
            "target" if self.target is not None else "waypoints")


@dataclass(frozen=True)
class ProfileSource:
    """The desired speed profile: drawn from the model (``style`` or ``carefulness``, with the
    request's seed) or given (``speed`` [m/s] every ``dt`` [s]; its style is ``style`` when
    known, as the experiment's named profiles are, else read by the classifier)."""

    style: str | None = None  # of a drawn profile; of a given one, its label (else read)
    carefulness: float | None = None
    speed: tuple[float, ...] | None = None
    dt: float | None = None

    @property
    def given(self) -> bool:
        return self.speed is not None

    @property
    def duration(self) -> float | None:
        """A given profile's duration [s] (None for a drawn one: the draw decides)."""
        return None if self.speed is None else self.dt * (len(self.speed) - 1)


@dataclass(frozen=True)
class Timing:
    """How the profile is laid over the path: the retiming ``mode``, the trajectory's
    ``control_rate`` [Hz], and for modes closest and legible a legibility floor."""

    mode: str = "closest"
    control_rate: float = 100.0
    min_legibility: float | None = None


@dataclass(frozen=True)
class Simulation:
    """Whether the trajectory is replayed in MuJoCo, how many times, and whether each time on
    a perturbed robot (by default when more than once)."""

    validate: bool = True
    repetitions: int = 1
    perturb: bool | None = None


@dataclass(frozen=True)
class Request:
    robot: str
    goal: Goal
    profile: ProfileSource
    start: Mapping[str, float] | None = None  # every joint [rad]; the spec's start if None
    timing: Timing = field(default_factory=Timing)
    simulation: Simulation = field(default_factory=Simulation)
    seed: int = 0  # the profile's draw, and the simulation's perturbations
    format: str = "columnar"  # how the document writes the trajectory: columnar, ros1, ros2


@dataclass(frozen=True)
class Limits:
    """The service's own limits on one request (``GESTO_MAX_DURATION``,
    ``GESTO_MAX_ANSWER_BYTES``)."""

    max_duration: float
    max_answer_bytes: int


class Context(Protocol):
    """What a request is run with: the generative model, the judges, the robots, the limits
    (``service.resources.Resources``, or the command line's own)."""

    sampler: object  # generative.Sampler
    classifier: object  # generative.CarefulnessClassifier
    judges: tuple[Callable, Callable]  # (classifier, style judge): speed, dt -> P(careful)
    limits: Limits

    def robot(self, name: str) -> Robot: ...


class RequestRefused(Exception):
    """A request the service will not run past one of its limits: the problem ``kind``
    (``answer-too-large``, ``profile-too-long``), a sentence naming the limit, and the figures
    a caller can act on (``extra``)."""

    def __init__(self, kind: str, detail: str, **extra):
        self.kind, self.detail, self.extra = kind, detail, extra
        super().__init__(detail)


@dataclass(frozen=True)
class UserSpeedProfile:
    """A given profile, in the shape ``planning`` and the classifier take."""

    dt: float
    speed: np.ndarray
    style: str
    carefulness: float | None = None

    @property
    def duration(self) -> float:
        return self.dt * (len(self.speed) - 1)


@dataclass(frozen=True)
class Outcome:
    request: Request
    profile: object  # generative.SpeedProfile, or a UserSpeedProfile
    plan: planning.Plan
    frame: str  # the robot's base frame, which the path and the trajectory are in
    timings: dict[str, float]

    @property
    def validation(self):
        """The simulated executions (``planning.validation.Validation``), or None."""
        return self.plan.validation


def desired_profile(context: Context, request: Request):
    """The profile to plan: the given one (its style read by the classifier) or a draw."""
    source = request.profile
    if source.given:
        speed = np.asarray(source.speed, dtype=float)
        style = source.style
        if style is None:
            p_careful = context.classifier.predict_proba(speed, source.dt)
            style = "careful" if p_careful >= 0.5 else "not_careful"
        return UserSpeedProfile(source.dt, speed, style)
    style = source.style or ("careful" if source.carefulness >= 0.5 else "not_careful")
    return context.sampler.sample(style, 1, request.seed, carefulness=source.carefulness)[0]


# The answer's size, in bytes per trajectory sample: a fixed part (time, the hand's position
# and speeds, the envelope) and a part per joint (position, velocity, acceleration), each
# number about 10 bytes of JSON at the document's decimals; a ROS message adds its field
# names to every point, a validated answer the executed speeds. Set above the sizes
# tests/service/test_service_answer_size.py measures, which it checks the estimate covers.
ANSWER_FIXED = 30_000  # [bytes]: the profile, metrics, legibility, warnings, path
SAMPLE_BYTES = 90
JOINT_BYTES = 32
ROS_POINT_BYTES = 105
VALIDATED_SAMPLE_BYTES = 24
SETTLE = 0.5  # [s]: robots.simulation.SETTLE_TIME, recorded past a validated trajectory's end


def answer_bytes(request: Request, joints: int, duration: float) -> int:
    """The size of the answer to ``request`` [bytes] for a trajectory of ``duration`` s and
    ``joints`` joints at the request's control rate: an estimate from above."""
    rate = request.timing.control_rate
    samples = int(duration * rate) + 2
    per_sample = SAMPLE_BYTES + JOINT_BYTES * joints
    if request.format != "columnar":
        per_sample += ROS_POINT_BYTES
    size = ANSWER_FIXED + samples * per_sample
    if request.simulation.validate:
        size += (samples + int(SETTLE * rate)) * VALIDATED_SAMPLE_BYTES
    return size


def check_answer_size(size: int, limit: int, what: str) -> None:
    """``RequestRefused`` when an answer of ``size`` bytes would pass ``limit``."""
    if size > limit:
        raise RequestRefused(
            "answer-too-large",
            f"{what} would be about {size / 1e6:.1f} MB, more than the {limit / 1e6:g} MB "
            f"this service answers (GESTO_MAX_ANSWER_BYTES): lower the control_rate, shorten "
            f"the profile or split the batch", estimate=size, limit=limit)


def longest_duration(context: Context, request: Request) -> float:
    """The desired profile's duration [s] before it is drawn: a given profile's own, or the
    longest the model draws."""
    given = request.profile.duration
    return given if given is not None else context.sampler.max_duration


def run(context: Context, request: Request, answer_limit: int | None = None) -> Outcome:
    """Plan ``request``: refused before planning when its answer's estimate passes
    ``answer_limit`` (the context's ``max_answer_bytes`` unless given), and again once
    planned (the plan may last longer than the profile: cut by the limits, slowed to stay
    legible)."""
    robot = context.robot(request.robot)  # an unknown name is refused before any work
    limits = context.limits
    limit = limits.max_answer_bytes if answer_limit is None else answer_limit
    timings: dict[str, float] = {}
    started = time.perf_counter()
    profile = desired_profile(context, request)
    timings["sampling"] = time.perf_counter() - started
    duration = profile.dt * (len(profile.speed) - 1)
    if duration > limits.max_duration:
        raise RequestRefused("profile-too-long",
                             f"the profile lasts {duration:.2f} s, more than the "
                             f"{limits.max_duration:g} s this service plans (GESTO_MAX_DURATION)")
    check_answer_size(answer_bytes(request, robot.dof, duration), limit, "the answer")
    goal, timing, simulation = request.goal, request.timing, request.simulation
    plan = planning.plan(robot, goal.plane, profile, mode=timing.mode,
                         control_rate=timing.control_rate, length=goal.length,
                         start=request.start, target=goal.target,
                         waypoints=None if goal.waypoints is None else
                         [list(p) for p in goal.waypoints],
                         orientation=goal.orientation, validate=simulation.validate,
                         repetitions=simulation.repetitions, perturb=simulation.perturb,
                         seed=request.seed,
                         classifier=context.judges[0], style=profile.style,
                         judge=context.judges[1], min_legibility=timing.min_legibility)
    for stage in ("ik", "retime", "trajectory_sampling", "simulation"):
        if stage in plan.timings:
            timings[stage] = float(plan.timings[stage])
    timings["total"] = time.perf_counter() - started
    check_answer_size(answer_bytes(request, robot.dof, plan.duration), limit, "the answer")
    return Outcome(request, profile, plan, robot.base_frame, timings)
