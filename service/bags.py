"""ROS 2 bags of a planned movement, written with ``rosbags``: for ``gesto plan --bag`` and
``/v1/trajectories/bag``.

A bag holds, on ``TRAJECTORY_TOPIC``, one ``trajectory_msgs/msg/JointTrajectory``: the
response's ``format: "ros2"`` trajectory, value for value (header stamp 0: "start now"; the
base frame as ``frame_id``), logged at bag time 0. When the request was validated it holds on
``JOINT_STATES_TOPIC`` a ``sensor_msgs/msg/JointState`` for every control tick of the simulated
execution (the first repetition), stamped and logged at its time from the trajectory's start:
``name``, ``position`` [rad], ``effort`` (the actuator torque [N m]) and no ``velocity`` (the
simulation does not record one). Times are from the movement's start, so the same request
gives the same messages.

The bag is one file, its metadata inside it: MCAP (``.mcap``) or SQLite 3 (``.db3``).
"""

from __future__ import annotations

import os
import re
import tempfile
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from gesto.planning.errors import InvalidArgument

TRAJECTORY_TOPIC = "/gesto/joint_trajectory"
JOINT_STATES_TOPIC = "/gesto/joint_states"
TRAJECTORY_TYPE = "trajectory_msgs/msg/JointTrajectory"
JOINT_STATE_TYPE = "sensor_msgs/msg/JointState"
STORAGES = {"mcap": ".mcap", "sqlite3": ".db3"}  # storage plugin -> file suffix
MEDIA_TYPE = "application/octet-stream"
BAG_VERSION = 8  # rosbag2's metadata version (Iron and later read it)


@dataclass(frozen=True)
class JointStates:
    """Joint states at times [s]: positions [rad] and efforts [N m], one row per time."""

    names: tuple[str, ...]
    time: np.ndarray  # (k,)
    position: np.ndarray  # (k, n)
    effort: np.ndarray  # (k, n)

    @classmethod
    def of(cls, execution, joint_names) -> JointStates:
        """The states of a ``robots.simulation.Execution`` of a trajectory on these joints."""
        return cls(tuple(joint_names), np.asarray(execution.time, dtype=float),
                   np.asarray(execution.joint_positions, dtype=float),
                   np.asarray(execution.joint_torques, dtype=float))


def storage_of(path: Path | str) -> str:
    """The storage a bag file's suffix names; ``InvalidArgument`` for any other suffix."""
    suffix = Path(path).suffix.lower()
    for storage, known in STORAGES.items():
        if suffix == known:
            return storage
    raise InvalidArgument(f"a bag file ends in .mcap (MCAP) or .db3 (SQLite 3), got "
                          f"{str(path)!r}")


def check_path(path: Path | str) -> str:
    """``storage_of(path)``, and ``InvalidArgument`` when no file can be written there (a
    folder, or no folder to hold it): checked before planning, and again when writing."""
    from gesto.service.errors import check_writable

    storage = storage_of(Path(path))
    check_writable(path, "the bag")
    return storage


def nanoseconds(sec: int, nanosec: int) -> int:
    return int(sec) * 1_000_000_000 + int(nanosec)


@lru_cache(maxsize=1)
def _typestore():
    from rosbags.typesys import Stores, get_typestore

    return get_typestore(Stores.ROS2_HUMBLE)


def trajectory_message(trajectory):
    """A ``service.schemas.Ros2JointTrajectory`` as the rosbags message."""
    types = _typestore().types
    Time = types["builtin_interfaces/msg/Time"]
    Duration = types["builtin_interfaces/msg/Duration"]
    header = types["std_msgs/msg/Header"](
        stamp=Time(sec=trajectory.header.stamp.sec, nanosec=trajectory.header.stamp.nanosec),
        frame_id=trajectory.header.frame_id)
    Point = types["trajectory_msgs/msg/JointTrajectoryPoint"]
    points = [Point(positions=np.asarray(p.positions, dtype=np.float64),
                    velocities=np.asarray(p.velocities, dtype=np.float64),
                    accelerations=np.asarray(p.accelerations, dtype=np.float64),
                    effort=np.asarray(p.effort, dtype=np.float64),
                    time_from_start=Duration(sec=p.time_from_start.sec,
                                             nanosec=p.time_from_start.nanosec))
              for p in trajectory.points]
    return types[TRAJECTORY_TYPE](header=header, joint_names=list(trajectory.joint_names),
                                  points=points)


def joint_state_messages(states: JointStates):
    """(bag time [ns], ``sensor_msgs/msg/JointState``) for every sample of ``states``."""
    from gesto.service.document import seconds_nanoseconds

    types = _typestore().types
    Time, Header = types["builtin_interfaces/msg/Time"], types["std_msgs/msg/Header"]
    JointState = types[JOINT_STATE_TYPE]
    empty = np.zeros(0, dtype=np.float64)
    for t, q, tau in zip(states.time, states.position, states.effort, strict=True):
        sec, nanosec = seconds_nanoseconds(t)
        yield nanoseconds(sec, nanosec), JointState(
            header=Header(stamp=Time(sec=sec, nanosec=nanosec), frame_id=""),
            name=list(states.names), position=np.asarray(q, dtype=np.float64),
            velocity=empty, effort=np.asarray(tau, dtype=np.float64))


def _write_directory(directory: Path, trajectory, states: JointStates | None,
                     storage: str) -> Path:
    """Write the bag as rosbags does (a folder: the storage file and metadata.yaml); the
    storage file, which carries the metadata too."""
    from rosbags.rosbag2 import StoragePlugin, Writer

    store = _typestore()
    plugin = StoragePlugin.MCAP if storage == "mcap" else StoragePlugin.SQLITE3
    writer = Writer(directory, version=BAG_VERSION, storage_plugin=plugin)
    with writer:
        connection = writer.add_connection(TRAJECTORY_TOPIC, TRAJECTORY_TYPE, typestore=store)
        writer.write(connection, nanoseconds(trajectory.header.stamp.sec,
                                             trajectory.header.stamp.nanosec),
                     store.serialize_cdr(trajectory_message(trajectory), TRAJECTORY_TYPE))
        if states is not None:
            connection = writer.add_connection(JOINT_STATES_TOPIC, JOINT_STATE_TYPE,
                                               typestore=store)
            for stamp, message in joint_state_messages(states):
                writer.write(connection, stamp, store.serialize_cdr(message, JOINT_STATE_TYPE))
    return directory / f"{directory.name}{STORAGES[storage]}"


def plan_states(plan) -> JointStates | None:
    """The first simulated execution of a ``planning.Plan``, when it was validated."""
    if plan.validation is None:
        return None
    return JointStates.of(plan.validation.executions[0], plan.trajectory.joint_names)


def plan_trajectory(plan, frame_id: str):
    """A ``planning.Plan``'s trajectory as the response's ``format: "ros2"`` gives it."""
    from gesto.service.document import trajectory_body

    return trajectory_body(plan.trajectory, "ros2", frame_id)


def bag_bytes(trajectory, states: JointStates | None = None, storage: str = "mcap") -> bytes:
    """The bag file's bytes."""
    _check_storage(storage)
    with tempfile.TemporaryDirectory(prefix="gesto-bag-") as folder:
        return _write_directory(Path(folder) / "bag", trajectory, states, storage).read_bytes()


def write_bag(path: Path | str, trajectory, states: JointStates | None = None) -> Path:
    """Write the bag to ``path`` (storage from its suffix, ``storage_of``), replacing a file
    there; ``InvalidArgument`` naming the path when it cannot be written."""
    path = Path(path)
    storage = check_path(path)
    try:
        # Beside the target, so that the finished file is moved into place in one step.
        with tempfile.TemporaryDirectory(prefix=".gesto-bag-", dir=path.parent) as tmp:
            written = _write_directory(Path(tmp) / "bag", trajectory, states, storage)
            os.replace(written, path)
    except OSError as error:
        raise InvalidArgument(f"cannot write the bag to {path}: "
                              f"{error.strerror or error}") from None
    return path


def _check_storage(storage: str) -> None:
    if storage not in STORAGES:
        raise InvalidArgument(f"storage must be one of {', '.join(STORAGES)}, got {storage!r}")


def filename(request, storage: str) -> str:
    """A download name saying what the bag holds, e.g. ``gesto-baxter-frontal-careful-0.mcap``."""
    goal = request.plane or ("target" if request.target is not None else "waypoints")
    if request.style is not None:
        style = request.style
    elif request.carefulness is not None:
        style = f"carefulness{request.carefulness:g}"
    else:
        style = "profile"
    stem = "-".join(("gesto", request.robot, goal, style, str(request.seed)))
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", stem) + STORAGES[storage]
