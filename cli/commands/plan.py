"""``gesto plan``: a speed profile (sampled from the generative model, or read from a file)
planned from where the arm is to its goal (one of the paper's planes, a target point or
waypoints), printed as a summary or as JSON, optionally plotted.

Profile files (``--profile FILE``):

- JSON: ``{"dt": 0.04545, "speed": [0.0, 0.012, ...]}``: sample period [s] and speeds [m/s];
- CSV: two columns, time [s] and speed [m/s], one sample per line, uniformly spaced in time
  (a header line and ``#`` comments are allowed), e.g. ``time,speed`` then ``0.0,0.0``.

The speeds are rescaled to the path's length (the paper's remapping keeps the duration).
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import math
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from gesto.styles import STYLES

# planning.MODES, spelled out so that building the CLI does not import the planner (a test
# checks they agree).
MODES = ("closest", "time_optimal", "scaled", "exact", "legible")
UNIFORM = 1e-6  # relative spread of CSV time steps still counted as uniform


@dataclass(frozen=True)
class FileProfile:
    """A speed series read from a file: sample period [s] and speeds [m/s]."""

    dt: float
    speed: np.ndarray
    source: str


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "plan",
        help="plan a human-like movement to a goal (plane, target or waypoints) within the "
             "robot's joint limits",
        description=__doc__.split("\n\n")[0],
        epilog="Profile files: JSON {\"dt\": s, \"speed\": [m/s, ...]} or CSV with columns "
               "time [s], speed [m/s], uniformly spaced.",
    )
    parser.add_argument("--robot", default="baxter",
                        help="robot name, in any case (default: baxter)")
    parser.add_argument("--plane", default=None,
                        help="goal: frontal, sagittal or oblique, in any case (default: "
                             "frontal, unless --target or --waypoints)")
    parser.add_argument("--target", type=_point, default=None, metavar="X,Y,Z",
                        help="goal: a straight line from the hand to this point [m]")
    parser.add_argument("--waypoints", type=Path, default=None, metavar="FILE",
                        help="goal: a smooth curve through the points of FILE (JSON "
                             "[[x, y, z], ...] or CSV, one x,y,z per line) [m]")
    parser.add_argument("--start", type=_joints, default=None, metavar="JOINT=RAD,...",
                        help="the arm's current joint positions, every joint (default: the "
                             "spec's start configuration)")
    parser.add_argument("--orientation", default="hold", choices=("hold", "free"),
                        help="hold the hand's orientation at start (default) or leave it free")
    parser.add_argument("--style", default="careful", choices=sorted(STYLES),
                        help="style to sample (default: careful)")
    parser.add_argument("--seed", type=int, default=0, help="sampling seed (default: 0)")
    parser.add_argument("--carefulness", type=float, default=None,
                        help="carefulness in [0, 1], overrides --style when sampling")
    parser.add_argument("--mode", default="closest", choices=MODES,
                        help="retiming mode (default: closest; legible: closest, slowed as "
                             "little as needed for the predicted execution to read as its "
                             "style)")
    parser.add_argument("--min-legibility", type=float, default=None, dest="min_legibility",
                        help="modes legible (default 0.9) and closest (default: none): the "
                             "P(style) the predicted execution must reach")
    parser.add_argument("--control-rate", type=float, default=100.0, dest="control_rate",
                        help="trajectory sampling rate [Hz], 10 to 1000 (default: 100)")
    parser.add_argument("--length", type=float, default=None,
                        help="path length [m] (default: the plane's own)")
    parser.add_argument("--profile", type=Path, default=None,
                        help="read the speed profile from a JSON or CSV file instead of sampling")
    parser.add_argument("--json", action="store_true",
                        help="print the JSON document POST /v1/trajectories answers instead "
                             "of a summary")
    parser.add_argument("--format", default="columnar", choices=("columnar", "ros1", "ros2"),
                        help="with --json: the trajectory as columns (default) or as a ROS 1 or "
                             "ROS 2 JointTrajectory")
    parser.add_argument("--plot", type=Path, default=None, metavar="FILE",
                        help="draw desired, planned and envelope speeds (and executed mean "
                             "and spread with --validate) to FILE, in the format its suffix "
                             "names: .png, .svg or .pdf")
    parser.add_argument("--bag", type=Path, default=None, metavar="FILE",
                        help="write a ROS 2 bag to FILE, .mcap (MCAP) or .db3 (SQLite 3): the "
                             "trajectory as trajectory_msgs/msg/JointTrajectory on "
                             "/gesto/joint_trajectory and, with --validate, the simulated "
                             "execution as sensor_msgs/msg/JointState on /gesto/joint_states")
    parser.add_argument("--validate", action="store_true",
                        help="simulate the trajectory in MuJoCo and print tracking metrics")
    parser.add_argument("--repetitions", type=_repetitions, default=None, metavar="N",
                        help="simulated repetitions, 1 or more, perturbed with seeds seed, "
                             "seed+1, ... when more than one; implies --validate (default: 1)")
    parser.set_defaults(func=run_plan)


def run_plan(args: argparse.Namespace) -> int:
    check_names(args)  # a misspelt robot or plane is refused before anything heavy loads
    if args.repetitions is not None:
        args.validate = True  # repetitions are of the validation: asking for them asks for it
    if args.plot is not None:
        check_figure_path(args.plot)  # a suffix no format has is refused before any planning
    if args.bag is not None:
        from gesto.service.bags import check_path

        check_path(args.bag)  # a wrong suffix or folder is refused before any planning
    from gesto.service import pipeline

    request, source = pipeline_request(args)
    context = LocalContext()
    try:
        outcome = pipeline.run(context, request)
    except MissingModel as error:
        print(f"gesto plan: {error}; pass --profile FILE with a speed series instead",
              file=sys.stderr)
        return 2
    result = outcome.plan
    if args.plot is not None:
        from gesto.planning.errors import InvalidArgument
        from gesto.planning.figures import plot_speeds

        try:
            plot_speeds(result, args.plot)
        except OSError as error:
            raise InvalidArgument(f"cannot write the figure to {args.plot}: "
                                  f"{error.strerror or error}") from None
    if args.bag is not None:
        from gesto.service import bags

        bags.write_bag(args.bag, bags.plan_trajectory(result, outcome.frame),
                       bags.plan_states(result))
    if args.json:
        from gesto.service.document import document

        print(document(outcome).model_dump_json(indent=1))  # the HTTP answer's document
    else:
        print(summary(result, source))
        if args.plot is not None:
            print(f"figure: {args.plot}")
        if args.bag is not None:
            print(f"bag: {args.bag}")
    return 0


def pipeline_request(args: argparse.Namespace):
    """The command line as ``service.pipeline``'s request, and where its profile comes from
    (for the summary)."""
    from gesto.service import pipeline

    if args.profile is not None:
        given = read_profile(args.profile)
        profile = pipeline.ProfileSource(speed=tuple(float(v) for v in given.speed),
                                         dt=given.dt)
        source = f"file {args.profile}"
    else:
        carefulness = args.carefulness
        profile = pipeline.ProfileSource(style=None if carefulness is not None else args.style,
                                         carefulness=carefulness)
        c = f", carefulness {carefulness:g}" if carefulness is not None else ""
        source = f"generative model, {args.style}{c}, seed {args.seed}"
    goals = [g for g in (args.plane, args.target, args.waypoints) if g is not None]
    waypoints = read_points(args.waypoints) if args.waypoints is not None else None
    goal = pipeline.Goal(
        plane=args.plane if goals else "frontal",
        target=None if args.target is None else tuple(args.target),
        waypoints=None if waypoints is None else tuple(tuple(p) for p in waypoints),
        length=args.length, orientation=args.orientation)
    request = pipeline.Request(
        robot=args.robot, goal=goal, profile=profile, start=args.start,
        timing=pipeline.Timing(mode=args.mode, control_rate=args.control_rate,
                               min_legibility=args.min_legibility),
        simulation=pipeline.Simulation(validate=args.validate,
                                       repetitions=args.repetitions or 1),
        seed=args.seed, format=args.format)
    return request, source


class MissingModel(Exception):
    """The generative model has no checkpoint: a profile must come from a file."""


class LocalContext:
    """What ``gesto plan`` runs a request with (``service.pipeline.Context``): the shipped model
    and judges, loaded when first needed with the service's kernels (so a seed gives the
    profile the service gives), the robot asked for, and no limits of the service's."""

    limits = None  # set in __init__: the pipeline's Limits, none in effect

    def __init__(self) -> None:
        from gesto.service.pipeline import Limits

        self.limits = Limits(max_duration=float("inf"), max_answer_bytes=2**62)
        self._sampler = self._classifier = self._judges = None

    @property
    def sampler(self):
        if self._sampler is None:
            from gesto.generative import CheckpointNotFound, Sampler
            from gesto.service.resources import single_threaded_kernels

            single_threaded_kernels()
            try:
                self._sampler = Sampler.load()
            except CheckpointNotFound as error:
                raise MissingModel(f"the generative model has no trained checkpoint yet "
                                   f"({error})") from None
        return self._sampler

    @property
    def classifier(self):
        if self._classifier is None:
            from gesto.generative import CarefulnessClassifier

            self._classifier = CarefulnessClassifier.load()
        return self._classifier

    @property
    def judges(self):
        if self._judges is None:
            from gesto.generative.style_judge import StyleJudge
            from gesto.service.resources import unreadable_as_nan

            self._judges = (unreadable_as_nan(self.classifier.predict_proba),
                            unreadable_as_nan(StyleJudge.shipped().predict_proba))
        return self._judges

    def robot(self, name: str):
        from gesto.robots import get_robot

        return get_robot(name)


def check_names(args: argparse.Namespace) -> None:
    """``args.robot`` and ``args.plane`` as the robots name them (``Baxter``: ``baxter``,
    ``FRONTAL``: ``frontal``), read from the spec files alone so that a typo costs no model
    loading; ``UnknownRobot`` or ``UnknownPlane`` suggesting the closest names otherwise."""
    from gesto.robots.registry import robot_name

    args.robot = robot_name(args.robot)
    if args.plane is not None:
        args.plane = plane_name(args.robot, args.plane)


def plane_name(robot: str, plane: str) -> str:
    """``plane`` as the specs name it, ignoring case; ``UnknownPlane`` suggesting the closest
    names otherwise. Every robot's spec defines the same three planes (``robots.spec``)."""
    from gesto.robots.errors import UnknownPlane
    from gesto.robots.registry import lookup_name
    from gesto.robots.spec import PLANE_NAMES

    found = lookup_name(plane, PLANE_NAMES)
    if found is None:
        raise UnknownPlane(robot, plane, list(PLANE_NAMES))
    return found


def check_figure_path(path: Path) -> str:
    """The figure format ``path``'s suffix names (``planning.figures.figure_format``), and
    ``InvalidArgument`` when no file can be written there (a folder, or no folder to hold it):
    checked before any planning, as a bag's path is."""
    from gesto.planning.figures import figure_format
    from gesto.service.errors import check_writable

    file_format = figure_format(path)
    check_writable(path, "the figure")
    return file_format


def _repetitions(text: str) -> int:
    """``--repetitions N``: an integer of at least 1 (argparse type); the planner checks the
    upper bound."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number of repetitions, 1 or more, "
                                         f"got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"at least 1 repetition is needed to validate, got "
                                         f"{value}")
    return value


def _point(text: str) -> list[float]:
    """``X,Y,Z`` as three floats (argparse type)."""
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected X,Y,Z in metres, got {text!r}") from None
    if len(values) != 3:
        raise argparse.ArgumentTypeError(f"expected three numbers X,Y,Z, got {text!r}")
    return values


def _joints(text: str) -> dict[str, float]:
    """``JOINT=RAD,...`` as a dict (argparse type); the planner checks names and limits."""
    out = {}
    for item in filter(None, (part.strip() for part in text.split(","))):
        name, sep, value = item.partition("=")
        try:
            if not sep:
                raise ValueError
            out[name.strip()] = float(value)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected JOINT=RAD,..., got {item!r}") from None
    return out


def read_points(path: Path) -> list[list[float]]:
    """Waypoints from a JSON list of [x, y, z] or a CSV of x,y,z lines (``#`` comments)."""
    from gesto.planning.errors import InvalidArgument

    try:
        text = path.read_text()
    except OSError as error:
        raise InvalidArgument(f"cannot read waypoints file {path}: "
                              f"{error.strerror or error}") from None
    try:
        if text.lstrip().startswith("["):
            return json.loads(text)
        return [[float(v) for v in line.split(",")] for line in text.splitlines()
                if line.strip() and not line.lstrip().startswith("#")]
    except ValueError as error:
        raise InvalidArgument(f"waypoints file {path}: {error}") from None


def read_profile(path: Path) -> FileProfile:
    """A profile from a JSON or CSV file (module docstring); ``InvalidArgument`` naming the
    file and the problem otherwise."""
    from gesto.planning.errors import InvalidArgument
    from gesto.planning.profile import check_profile

    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError as error:
        raise InvalidArgument(f"cannot read profile file {path}: {error.strerror}") from None
    except UnicodeDecodeError as error:
        raise InvalidArgument(f"profile file {path} is not UTF-8 text (byte {error.start}): "
                              f"give a JSON or CSV file") from None
    if text.lstrip().startswith("{"):
        try:
            data = json.loads(text)
        except json.JSONDecodeError as error:
            raise InvalidArgument(f"profile file {path} is not valid JSON: {error}") from None
        if not isinstance(data, dict) or "dt" not in data or "speed" not in data:
            raise InvalidArgument(f'profile file {path}: JSON needs "dt" [s] and "speed" '
                                  f"[m/s]")
        dt, speed = check_profile(data["dt"], data["speed"])
    else:
        dt, speed = _read_csv(text, path)
    return FileProfile(dt=dt, speed=speed, source=str(path))


def _read_csv(text: str, path: Path) -> tuple[float, np.ndarray]:
    from gesto.planning.errors import InvalidArgument
    from gesto.planning.profile import check_profile

    rows = []
    for number, row in enumerate(csv.reader(io.StringIO(text)), start=1):
        if not row or not "".join(row).strip() or row[0].lstrip().startswith("#"):
            continue
        try:
            values = [float(cell) for cell in row]
        except ValueError:
            if not rows:
                continue  # a header
            raise InvalidArgument(f"profile file {path}, line {number}: {row!r} is not two "
                                  f"numbers (time [s], speed [m/s])") from None
        if len(values) != 2:
            raise InvalidArgument(f"profile file {path}, line {number}: expected 2 columns "
                                  f"(time [s], speed [m/s]), got {len(values)}")
        rows.append(values)
    if len(rows) < 2:
        raise InvalidArgument(f"profile file {path} has {len(rows)} samples; a CSV profile "
                              f"needs lines of time [s], speed [m/s]")
    table = np.array(rows)
    steps = np.diff(table[:, 0])
    dt = float(np.mean(steps))
    if not np.all(np.isfinite(steps)) or dt <= 0 or np.ptp(steps) > UNIFORM * abs(dt) + 1e-12:
        raise InvalidArgument(f"profile file {path}: times must increase in equal steps "
                              f"(got steps from {steps.min():g} to {steps.max():g} s)")
    return check_profile(dt, table[:, 1])


def summary(result, source: str) -> str:
    """The plan as readable text."""
    d = result.distortion
    traj = result.trajectory
    goal = f"{result.plane} plane" if result.plane not in ("target", "waypoints") \
        else f"to the {result.plane}" if result.plane == "target" else "through the waypoints"
    lines = [
        f"{result.robot}, {goal}, {result.length:.3f} m, mode {result.mode} "
        f"({result.status.value}); profile from {source}",
        f"  duration   desired {result.desired.duration:6.3f} s   planned {result.duration:6.3f} s"
        f"   time-optimal {result.envelope.duration:6.3f} s   (ratio {d.duration_ratio:.3f})",
        f"  peak speed desired {result.desired.speed.max():6.3f} m/s planned "
        f"{traj.hand_speed.max():6.3f} m/s  (ratio {d.peak_speed_ratio:.3f})",
        f"  Pearson    {d.pearson:.4f} on the same clock, {d.pearson_normalized:.4f} over "
        f"normalized time",
        f"  path       orientation {result.orientation} (tilt {result.tilt:.2f} deg), largest "
        f"joint step {result.largest_joint_step:.3f} rad ({result.step_joint})",
        "  joint                 peak |qd|/limit  peak |qdd|/limit"
        + ("  peak jerk/limit" if d.peak_jerk_fraction is not None else ""),
    ]
    jerks = d.peak_jerk_fraction or [None] * len(d.joint_names)
    for name, v, a, j in zip(d.joint_names, d.peak_velocity_fraction,
                             d.peak_acceleration_fraction, jerks, strict=True):
        mark = "  <- at a limit" if max(v, a, j or 0.0) >= 0.999 else ""
        jerk = "" if j is None else f" {j:16.3f}"
        lines.append(f"  {name:<20} {v:10.3f} {a:16.3f}{jerk}{mark}")
    lines.append(f"  trajectory: {traj.time.size} ticks at {traj.control_rate:g} Hz")
    if result.validation is not None:
        lines.extend(tracking_lines(result.validation))
    if result.legibility is not None:
        lines.append(legibility_line(result))
    for note in result.warnings:
        lines.append(f"  note: {note}")
    timing = ", ".join(f"{name} {seconds * 1000:.1f} ms"
                       for name, seconds in result.timings.items())
    lines.append(f"  timings: {timing}")
    return "\n".join(lines)


def tracking_lines(checked) -> list[str]:
    """The MuJoCo validation: the median over repetitions, and the spread of the main ones."""
    m = checked.median
    n = len(checked.metrics)

    def spread(key: str) -> str:
        values = [getattr(x, key) for x in checked.metrics]
        return f" (range {min(values):.3f} to {max(values):.3f})" if n > 1 else ""

    legibility = ("" if m["legibility"] is None else
                  f"  legibility P(style) {m['legibility']:.2f}")
    lines = [
        f"  MuJoCo, {n} execution{'s' if n > 1 else ''} (median):",
        f"    Pearson planned-executed {m['pearson']:.4f}{spread('pearson')}, "
        f"desired-executed {m['pearson_desired']:.4f}",
        f"    peak speed executed {m['peak_executed']:.3f} m/s = {m['peak_ratio']:.3f} of "
        f"planned{spread('peak_ratio')}",
        f"    delay {m['delay'] * 1000:.0f} ms, speed RMSE {m['speed_rmse']:.4f} m/s, "
        f"path deviation {m['path_deviation'] * 1000:.2f} mm",
        f"    torque {m['torque_fraction']:.2f} of the effort limit at {m['torque_joint']}"
        f"{legibility}",
    ]
    for item in m["limits_exceeded"]:
        times = "" if n == 1 else f" ({item.repetitions} of {n} repetitions)"
        lines.append(f"    LIMIT PASSED: {item.describe()}{times}")
    return lines


def legibility_line(result) -> str:
    """P(style) of the desired, planned and executed movement by both judges."""
    readings = result.legibility

    def p(value) -> str:
        return "-" if value is None or not math.isfinite(value) else f"{value:.2f}"

    pairs = [("desired", readings.desired.classifier, readings.desired.style_judge),
             ("planned", readings.planned.classifier, readings.planned.style_judge)]
    if result.validation is not None:
        m = result.validation.median
        pairs.append(("executed", m["legibility"], m["legibility_style_judge"]))
    text = ", ".join(f"{name} {p(a)}/{p(b)}" for name, a, b in pairs)
    return (f"  legibility P({readings.style.replace('_', ' ')}) by classifier/style judge: "
            f"{text}")
