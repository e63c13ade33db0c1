"""`format: "ros1"` (alias `ros`) and `format: "ros2"`: each response serialized into the real
message type of its ROS version (rosbags' typestores), read back, and compared field by field
with the response and with its columnar form."""

import numpy as np
import pytest
from rosbags.typesys import Stores, get_typestore
from rosbags.typesys.base import Nodetype

from gesto.service.document import seconds_nanoseconds

REQUEST = {"robot": "icub", "plane": "oblique", "style": "careful", "seed": 3,
           "validate": False}
TRAJECTORY = "trajectory_msgs/msg/JointTrajectory"
# rosbags spells ROS 1's time and duration as ROS 2's builtin_interfaces (sec, nanosec); in
# ROS 1 (rospy, roscpp, rosbridge's JSON) the fields are secs and nsecs.
ROS1_NAMES = {"sec": "secs", "nanosec": "nsecs"}


def message(store, msgtype: str, data: dict, names: dict | None = None):
    """``data`` (JSON) as the typestore's ``msgtype``: its keys must be exactly the message's
    fields (under ``names``' spellings), no more and no fewer."""
    names = names or {}
    fields = store.fielddefs[msgtype][1]
    assert set(data) == {names.get(f, f) for f, _ in fields}, (msgtype, sorted(data))
    values = {}
    for field, (kind, detail) in fields:
        value = data[names.get(field, field)]
        if kind == Nodetype.NAME:
            value = message(store, detail, value, names)
        elif kind == Nodetype.SEQUENCE and detail[0][0] == Nodetype.NAME:
            value = [message(store, detail[0][1], v, names) for v in value]
        elif kind == Nodetype.SEQUENCE and detail[0][1][0] == "float64":
            value = np.asarray(value, dtype=np.float64)
        values[field] = value
    return store.types[msgtype](**values)


def same(read, data: dict, names: dict | None = None):
    """A deserialized message equals the JSON it was made of, every field (floats exactly:
    float64 all the way)."""
    names = names or {}
    for field in read.__dataclass_fields__:
        if field == "__msgtype__":
            continue
        got, want = getattr(read, field), data[names.get(field, field)]
        if isinstance(got, np.ndarray):
            assert got.dtype == np.float64 and got.tolist() == want, field
        elif isinstance(got, list) and got and hasattr(got[0], "__msgtype__"):
            assert len(got) == len(want), field
            for g, w in zip(got, want, strict=True):
                same(g, w, names)
        elif hasattr(got, "__msgtype__"):
            same(got, want, names)
        else:
            assert got == want, field


def plan(client, fmt: str) -> dict:
    response = client.post("/v1/trajectories", json={**REQUEST, "format": fmt})
    assert response.status_code == 200, response.text
    return response.json()["trajectory"]


@pytest.fixture(scope="module")
def columnar(client):
    return plan(client, "columnar")


def check_against_columnar(trajectory: dict, columnar: dict, time_names):
    sec, nanosec = time_names
    assert trajectory["joint_names"] == columnar["joint_names"]
    assert [p["positions"] for p in trajectory["points"]] == columnar["positions"]
    assert [p["velocities"] for p in trajectory["points"]] == columnar["velocities"]
    assert [p["accelerations"] for p in trajectory["points"]] == columnar["accelerations"]
    assert all(p["effort"] == [] for p in trajectory["points"])
    times = [p["time_from_start"] for p in trajectory["points"]]
    assert all(0 <= t[nanosec] < 1_000_000_000 for t in times)
    assert [t[sec] + t[nanosec] * 1e-9 for t in times] == pytest.approx(columnar["time"],
                                                                         abs=1e-9)


@pytest.mark.parametrize("fmt", ["ros1", "ros"])
def test_ros1_round_trips_through_a_noetic_serializer(client, columnar, fmt):
    trajectory = plan(client, fmt)
    assert trajectory.pop("format") == "ros1"  # "ros" is an alias, and the answer says so
    assert trajectory["header"] == {"seq": 0, "stamp": {"secs": 0, "nsecs": 0},
                                    "frame_id": "root_link"}
    store = get_typestore(Stores.ROS1_NOETIC)
    raw = store.serialize_ros1(message(store, TRAJECTORY, trajectory, ROS1_NAMES), TRAJECTORY)
    same(store.deserialize_ros1(raw, TRAJECTORY), trajectory, ROS1_NAMES)
    check_against_columnar(trajectory, columnar, ("secs", "nsecs"))


def test_ros_alias_answers_as_ros1(client):
    assert plan(client, "ros") == plan(client, "ros1")


def test_ros2_round_trips_through_a_humble_serializer(client, columnar):
    trajectory = plan(client, "ros2")
    assert trajectory.pop("format") == "ros2"
    assert trajectory["header"] == {"stamp": {"sec": 0, "nanosec": 0}, "frame_id": "root_link"}
    store = get_typestore(Stores.ROS2_HUMBLE)
    raw = store.serialize_cdr(message(store, TRAJECTORY, trajectory), TRAJECTORY)
    same(store.deserialize_cdr(raw, TRAJECTORY), trajectory)
    check_against_columnar(trajectory, columnar, ("sec", "nanosec"))


def test_unknown_format_is_a_problem(client):
    response = client.post("/v1/trajectories", json={**REQUEST, "format": "ros3"})
    assert response.status_code == 422
    assert response.headers["content-type"].startswith("application/problem+json")
    assert "format" in response.json()["detail"]


@pytest.mark.parametrize(("t", "expected"), [
    (0.0, (0, 0)), (0.01, (0, 10_000_000)), (1.5, (1, 500_000_000)),
    (2.9999999999, (3, 0)),  # not (2, 1000000000)
    (2.99999999949, (2, 999_999_999)), (10.000000001, (10, 1)),
])
def test_seconds_and_nanoseconds(t, expected):
    assert seconds_nanoseconds(t) == expected
