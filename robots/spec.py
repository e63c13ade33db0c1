"""Robot specs: one YAML file per robot under ``robots/specs/``, read into frozen dataclasses.

A spec says where the URDF comes from, which chain is the arm, every joint's limits (each with
the source of its value in a comment of the YAML), the simulation gains, the controller that
stands for the real one, and the three movement planes. ``load_spec`` checks every field and
raises ``InvalidSpec`` naming the file and the field, so a typo never turns into a silent
default.
"""

from __future__ import annotations

import math
import os
import re
import stat
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from gesto.robots.arrays import frozen
from gesto.robots.errors import InvalidSpec

SPEC_DIR = Path(__file__).parent / "specs"
PLANE_NAMES = ("frontal", "sagittal", "oblique")
URDF_SOURCES = ("example-robot-data", "icub-models")
CONTROLLER_KINDS = ("rsdk_joint_trajectory_action", "icub_cartesian_controller",
                    "franka_joint_position", "ur_servoj")
INTERPOLATIONS = ("bezier",)
FEED_FORWARDS = ("inverse_dynamics", "none")
PERTURBATION_KEYS = ("gain", "friction", "start_offset", "sensor_noise")
# What one spec, or the URDF it names, may be: a spec is a few kB, a URDF of an arm a few
# hundred (example-robot-data's largest is 0.6 MB).
MAX_SPEC_BYTES = 256 * 1024
MAX_URDF_BYTES = 8 * 1024 * 1024
# A spec needs no YAML aliases; a few are allowed, and a file with more (an alias bomb: each
# alias of a list of aliases multiplies what it builds) is refused before it is built.
MAX_ALIASES = 16
# YAML 1.1 reads 1e-3 (no dot) as text; a spec's number fields take it as the number it is.
NUMBER = re.compile(r"[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?")


@dataclass(frozen=True)
class UrdfSource:
    """Where the URDF comes from: a pip distribution and the model inside it, or a file.

    ``urdf: {source: example-robot-data, model: panda_description/urdf/panda.urdf}`` names a
    packaged model; ``urdf: {path: my_arm.urdf}`` a file, relative to the spec's folder.
    """

    source: str  # one of URDF_SOURCES, or "file"
    model: str  # path inside example-robot-data's robots/ folder, an icub-models robot name,
    # or the absolute path of the URDF file


@dataclass(frozen=True)
class JointSpec:
    """One arm joint: limits in SI units [rad], [rad/s], [rad/s^2], [N m], and sim gains."""

    name: str
    lower: float
    upper: float
    velocity: float
    acceleration: float
    effort: float
    start: float
    kp: float  # position actuator stiffness [N m/rad]
    kv: float  # position actuator damping [N m s/rad]
    damping: float  # passive joint damping [N m s/rad]
    armature: float  # reflected rotor inertia [kg m^2]
    friction: float  # dry friction (MuJoCo frictionloss) [N m]
    # A series-elastic joint: the servo drives a motor (inertia ``armature``) joined to the
    # link by a torsional spring of this stiffness [N m/rad] and damping [N m s/rad].
    spring: float | None = None
    spring_damping: float | None = None
    jerk: float | None = None  # [rad/s^3], where the vendor publishes (and enforces) one


@dataclass(frozen=True)
class PlaneSpec:
    """A straight movement: from ``center - length/2*direction`` to ``center + length/2*direction``.

    ``center`` is None when the spec leaves it to the hand position at the start configuration.
    """

    name: str
    direction: np.ndarray  # unit 3-vector in the base frame, shape (3,)
    length: float  # [m]
    center: np.ndarray | None  # [m], shape (3,)


@dataclass(frozen=True)
class ControllerSpec:
    """The robot's own trajectory controller that the simulation stands in for
    (``robots.controllers``).

    ``rsdk_joint_trajectory_action``: Baxter's RSDK action server at ``rate`` [Hz], with its
    ``interpolation`` and ``feed_forward`` (``inverse_dynamics`` is its ``position_w_id`` mode).
    ``icub_cartesian_controller``: iCub's Cartesian controller at ``rate`` [Hz] with the
    ``trajectory_time`` [s] the client sets (the controller raises it to 10 periods at least).
    ``franka_joint_position``: franka_ros's joint trajectory controller at ``rate`` [Hz] into
    libfranka's joint position interface, rate-limited to the joints' velocity, acceleration
    and jerk limits.
    ``ur_servoj``: the UR driver's joint trajectory controller at ``rate`` [Hz] streaming
    ``servoj`` with its ``lookahead_time`` [s] and ``gain`` [1/s^2] (``robots.controllers.ur``).
    """

    kind: str
    rate: float  # [Hz]
    trajectory_time: float | None = None  # [s], icub_cartesian_controller only
    interpolation: str | None = None  # rsdk_joint_trajectory_action only
    feed_forward: str | None = None  # rsdk_joint_trajectory_action only
    lookahead_time: float | None = None  # [s], ur_servoj only
    gain: float | None = None  # ur_servoj only


@dataclass(frozen=True)
class RobotSpec:
    name: str
    description: str
    file: Path
    urdf: UrdfSource
    end_effector_frame: str
    joints: tuple[JointSpec, ...]
    locked: dict[str, float]  # joints outside the chain held here; unlisted ones at 0
    planes: dict[str, PlaneSpec]
    controller: ControllerSpec
    timestep: float  # physics step [s]
    perturbation: dict[str, float] = field(default_factory=dict)

    @property
    def joint_names(self) -> tuple[str, ...]:
        return tuple(j.name for j in self.joints)


class _Fields:
    """Reads one mapping of a spec, keeping the dotted path of each field for error messages."""

    def __init__(self, file: Path, path: str, data: Any, folder: Path | None = None):
        self.file = file
        self.path = path
        self.folder = folder  # a user's spec folder: the paths a spec names stay inside it
        if not isinstance(data, dict):
            self.fail(path or "<top>", f"expected a mapping, got {type(data).__name__}")
        self.data = data

    def fail(self, name: str, problem: str):
        raise InvalidSpec(self.file, name, problem)

    def name(self, key: str) -> str:
        return f"{self.path}.{key}" if self.path else key

    def raw(self, key: str, default: Any = ...) -> Any:
        if key not in self.data:
            if default is ...:
                self.fail(self.name(key), "missing")
            return default
        return self.data[key]

    def string(self, key: str, choices: tuple[str, ...] | None = None) -> str:
        value = self.raw(key)
        if not isinstance(value, str) or not value:
            self.fail(self.name(key), f"expected a non-empty string, got {value!r}")
        if choices is not None and value not in choices:
            self.fail(self.name(key), f"expected one of {', '.join(choices)}, got {value!r}")
        return value

    def number(self, key: str, default: Any = ..., minimum: float | None = None,
               positive: bool = False) -> float:
        value = _numeric(self.raw(key, default))
        if value is None and default is None:
            return None  # type: ignore[return-value]
        if isinstance(value, bool) or not isinstance(value, int | float) \
                or not math.isfinite(value):
            self.fail(self.name(key), f"expected a finite number, got {value!r}")
        if positive and value <= 0:
            self.fail(self.name(key), f"expected a positive number, got {value!r}")
        if minimum is not None and value < minimum:
            self.fail(self.name(key), f"expected a number >= {minimum}, got {value!r}")
        return float(value)

    def vector3(self, key: str, default: Any = ...) -> np.ndarray | None:
        value = self.raw(key, default)
        if value is None and default is None:
            return None
        if isinstance(value, list):
            value = [_numeric(v) for v in value]
        ok = isinstance(value, list) and len(value) == 3 and all(
            isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)
            for v in value
        )
        if not ok:
            self.fail(self.name(key), f"expected a list of 3 finite numbers, got {value!r}")
        return frozen(value)

    def child(self, key: str, default: Any = ...) -> _Fields:
        return _Fields(self.file, self.name(key), self.raw(key, default), self.folder)


def _numeric(value: Any) -> Any:
    """A YAML string that is a number written without a dot (``1e-300``, which YAML 1.1 reads
    as text) as that number; anything else as it is."""
    if isinstance(value, str) and NUMBER.fullmatch(value.strip()):
        return float(value)
    return value


def _joint(fields: _Fields) -> JointSpec:
    joint = JointSpec(
        name=fields.string("name"),
        lower=fields.number("lower"),
        upper=fields.number("upper"),
        velocity=fields.number("velocity", positive=True),
        acceleration=fields.number("acceleration", positive=True),
        effort=fields.number("effort", positive=True),
        start=fields.number("start"),
        kp=fields.number("kp", positive=True),
        kv=fields.number("kv", minimum=0.0),
        damping=fields.number("damping", minimum=0.0),
        armature=fields.number("armature", minimum=0.0),
        friction=fields.number("friction", minimum=0.0),
        spring=fields.number("spring", None, positive=True),
        spring_damping=fields.number("spring_damping", None, minimum=0.0),
        jerk=fields.number("jerk", None, positive=True),
    )
    if (joint.spring is None) != (joint.spring_damping is None):
        fields.fail(fields.name("spring"), "a series-elastic joint needs both spring and "
                    "spring_damping")
    if joint.lower >= joint.upper:
        fields.fail(fields.name("upper"), f"must exceed lower ({joint.lower}), got {joint.upper}")
    if not joint.lower <= joint.start <= joint.upper:
        fields.fail(fields.name("start"),
                    f"{joint.start} lies outside [{joint.lower}, {joint.upper}]")
    return joint


def _plane(fields: _Fields, name: str, shared_center: np.ndarray | None) -> PlaneSpec:
    direction = fields.vector3("direction")
    norm = float(np.linalg.norm(direction))
    if norm < 1e-9:
        fields.fail(fields.name("direction"), "must not be the zero vector")
    center = fields.vector3("center", None)
    return PlaneSpec(
        name=name,
        direction=frozen(direction / norm),
        length=fields.number("length", positive=True),
        center=center if center is not None else shared_center,
    )


def read_confined(file: Path, folder: Path | None, limit: int, what: str) -> bytes:
    """The bytes of ``file``, a regular file of at most ``limit`` bytes inside ``folder`` (once
    every link is followed), or ``InvalidSpec`` saying why not. Checked before it is opened,
    so a FIFO, a device, a folder or a link loop is never read."""
    try:
        resolved = Path(file).resolve(strict=True)
    except FileNotFoundError:
        raise InvalidSpec(file, "<file>", f"no such {what}") from None
    except (RuntimeError, OSError) as error:  # a link loop, a name too long
        raise InvalidSpec(file, "<file>", f"cannot follow its path ({error})") from None
    if folder is not None and not resolved.is_relative_to(Path(folder).resolve()):
        raise InvalidSpec(file, "<file>", f"the {what} is {resolved}, outside the spec "
                          f"folder {Path(folder).resolve()}")
    info = os.stat(resolved)
    if not stat.S_ISREG(info.st_mode):
        raise InvalidSpec(file, "<file>", f"not a regular file (a folder, a device, a pipe "
                          f"or a socket): a {what} must be one")
    if info.st_size > limit:
        raise InvalidSpec(file, "<file>", f"{info.st_size} bytes, more than the "
                          f"{limit} a {what} may have")
    with open(resolved, "rb") as handle:
        data = handle.read(limit + 1)
    if len(data) > limit:  # it grew since it was looked at
        raise InvalidSpec(file, "<file>", f"more than the {limit} bytes a {what} may have")
    return data


def parse_yaml(file: Path, text: str):
    """``text`` as YAML (the safe loader), refusing more than ``MAX_ALIASES`` aliases before
    anything is built."""
    try:
        aliases = sum(isinstance(token, yaml.AliasToken) for token in yaml.scan(text))
        if aliases > MAX_ALIASES:
            raise InvalidSpec(file, "<file>", f"{aliases} YAML aliases, more than the "
                              f"{MAX_ALIASES} a spec may use")
        return yaml.safe_load(text)
    except yaml.YAMLError as error:
        raise InvalidSpec(file, "<file>", f"not valid YAML ({error})") from None
    except RecursionError:
        raise InvalidSpec(file, "<file>", "not valid YAML (nested too deep)") from None


def load_spec(file: str | Path, folder: str | Path | None = None) -> RobotSpec:
    """Read and check one spec file. Raises ``InvalidSpec`` naming the file and the field.

    ``folder`` (a user's spec folder) confines what is read: the spec, and the URDF it names
    by path, must be regular files of bounded size inside it (``read_confined``)."""
    file = Path(file)
    confined = Path(folder) if folder is not None else None
    raw = read_confined(file, confined, MAX_SPEC_BYTES, "spec")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as error:
        raise InvalidSpec(file, "<file>", f"not UTF-8 text (byte {error.start})") from None
    data = parse_yaml(file, text)
    top = _Fields(file, "", data, confined)

    urdf = top.child("urdf")
    joints_raw = top.raw("joints")
    if not isinstance(joints_raw, list) or not joints_raw:
        top.fail("joints", f"expected a non-empty list of joints, got {joints_raw!r}")
    joints = tuple(_joint(_Fields(file, f"joints[{i}]", j)) for i, j in enumerate(joints_raw))
    names = [j.name for j in joints]
    duplicates = sorted({n for n in names if names.count(n) > 1})
    if duplicates:
        top.fail("joints", f"duplicate joint names {duplicates}")

    locked_raw = top.raw("locked", {}) or {}
    locked_fields = _Fields(file, "locked", locked_raw)
    locked = {str(k): locked_fields.number(str(k)) for k in locked_raw}

    planes_fields = top.child("planes")
    shared_center = planes_fields.vector3("center", None)
    planes = {
        name: _plane(planes_fields.child(name), name, shared_center) for name in PLANE_NAMES
    }
    unknown = sorted(set(planes_fields.data) - {*PLANE_NAMES, "center"})
    if unknown:
        top.fail(f"planes.{unknown[0]}", f"unknown plane; expected {', '.join(PLANE_NAMES)}")

    controller = _controller(top.child("controller"))
    if controller.kind == "franka_joint_position":
        for i, joint in enumerate(joints):
            if joint.jerk is None:  # its rate limiter needs one for every joint
                top.fail(f"joints[{i}].jerk", "the franka_joint_position controller limits "
                         "jerk: every joint needs a jerk limit [rad/s^3]")

    sim = top.child("simulation")
    perturbation_fields = sim.child("perturbation", {})
    unknown = sorted(set(map(str, perturbation_fields.data)) - set(PERTURBATION_KEYS))
    if unknown:
        sim.fail(f"simulation.perturbation.{unknown[0]}",
                 f"unknown bound; expected {', '.join(PERTURBATION_KEYS)}")
    perturbation = {
        str(k): perturbation_fields.number(str(k), minimum=0.0) for k in perturbation_fields.data
    }
    timestep = sim.number("timestep", positive=True)
    if timestep > 1 / 500:
        sim.fail("simulation.timestep", f"physics must run at 500 Hz or faster, got {timestep} s")
    steps = (1.0 / controller.rate) / timestep
    if steps < 1 - 1e-9 or abs(steps - round(steps)) > 1e-6:
        sim.fail("simulation.timestep", f"must divide the controller's period "
                 f"({1.0 / controller.rate:g} s) into whole physics steps, got {timestep} s")

    name = top.string("name")
    if name != file.stem:
        top.fail("name", f"must be the file's name without .yaml ({file.stem!r}), got {name!r}")
    return RobotSpec(
        name=name,
        description=top.string("description"),
        file=file,
        urdf=_urdf(urdf),
        end_effector_frame=top.string("end_effector_frame"),
        joints=joints,
        locked=locked,
        planes=planes,
        controller=controller,
        timestep=timestep,
        perturbation=perturbation,
    )


def _urdf(fields: _Fields) -> UrdfSource:
    if "path" in fields.data:
        if set(fields.data) != {"path"}:
            fields.fail(fields.name("path"), "a URDF file is given by path alone, without "
                        "source or model")
        path = fields.file.parent / fields.string("path")
        if fields.folder is None:
            path = path.resolve()
            if not path.is_file():
                fields.fail(fields.name("path"), f"no such file {str(path)!r}")
        else:  # a user's spec: the URDF is a bounded regular file inside its folder
            try:
                read_confined(path, fields.folder, MAX_URDF_BYTES, "URDF")
            except InvalidSpec as error:
                fields.fail(fields.name("path"), error.problem)
            path = path.resolve()
        return UrdfSource(source="file", model=str(path))
    return UrdfSource(source=fields.string("source", URDF_SOURCES), model=fields.string("model"))


def _controller(ctrl: _Fields) -> ControllerSpec:
    kind = ctrl.string("kind", CONTROLLER_KINDS)
    rate = ctrl.number("rate", positive=True)
    if kind == "icub_cartesian_controller":
        return ControllerSpec(kind=kind, rate=rate,
                              trajectory_time=ctrl.number("trajectory_time", positive=True))
    if kind == "rsdk_joint_trajectory_action":
        return ControllerSpec(kind=kind, rate=rate,
                              interpolation=ctrl.string("interpolation", INTERPOLATIONS),
                              feed_forward=ctrl.string("feed_forward", FEED_FORWARDS))
    if kind == "ur_servoj":
        return ControllerSpec(kind=kind, rate=rate,
                              lookahead_time=ctrl.number("lookahead_time", positive=True),
                              gain=ctrl.number("gain", positive=True))
    return ControllerSpec(kind=kind, rate=rate)


def spec_files(robots_dir: str | Path | None = None) -> dict[str, Path]:
    """Spec files by robot name (the file stem): the shipped ones, or those of ``robots_dir``
    (every ``*.yaml`` name there; ``load_spec`` with the folder decides which are specs)."""
    folder = SPEC_DIR if robots_dir is None else Path(robots_dir)
    return {p.stem: p for p in sorted(folder.glob("*.yaml"))}
