"""ROS 2 bags (`/v1/trajectories/bag`, `gesto plan --bag`): read back with rosbags' Reader and
compared field by field with the JSON answer of the same request (`format: "ros2"`) and with
the simulated execution."""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_typestore

from gesto.cli.main import main
from gesto.service import bags, document, pipeline
from gesto.service.schemas import TrajectoryRequest

STORE = get_typestore(Stores.ROS2_HUMBLE)
REQUEST = {"robot": "baxter", "plane": "frontal", "style": "careful", "seed": 0}
PROBLEM = "application/problem+json"


def read_bag(path: Path) -> dict:
    """{topic: [(bag time [ns], message), ...]}, and the topics' types."""
    out, types = {}, {}
    with Reader(path) as reader:
        for connection in reader.connections:
            types[connection.topic] = connection.msgtype
        for connection, stamp, raw in reader.messages():
            out.setdefault(connection.topic, []).append(
                (stamp, STORE.deserialize_cdr(raw, connection.msgtype)))
    return {"messages": out, "types": types}


def bag_of(content: bytes, suffix: str, tmp_path: Path) -> dict:
    path = tmp_path / f"answer{suffix}"
    path.write_bytes(content)
    return read_bag(path)


def check_trajectory(message, expected: dict):
    """The bag's JointTrajectory against the JSON ros2 trajectory, every field."""
    assert message.__msgtype__ == bags.TRAJECTORY_TYPE
    assert message.header.frame_id == expected["header"]["frame_id"]
    assert (message.header.stamp.sec, message.header.stamp.nanosec) == (0, 0)
    assert message.joint_names == expected["joint_names"]
    assert len(message.points) == len(expected["points"])
    for got, want in zip(message.points, expected["points"], strict=True):
        for field in ("positions", "velocities", "accelerations", "effort"):
            assert getattr(got, field).tolist() == want[field], field
        assert got.time_from_start.sec == want["time_from_start"]["sec"]
        assert got.time_from_start.nanosec == want["time_from_start"]["nanosec"]


def check_states(samples, execution, joint_names):
    """The bag's JointStates against the execution: one per recorded tick, at its time."""
    assert len(samples) == len(execution.time)
    for (stamp, state), t, q, tau in zip(samples, execution.time, execution.joint_positions,
                                         execution.joint_torques, strict=True):
        sec, nanosec = document.seconds_nanoseconds(t)
        assert (state.header.stamp.sec, state.header.stamp.nanosec) == (sec, nanosec)
        assert stamp == sec * 10**9 + nanosec
        assert state.header.frame_id == ""
        assert state.name == list(joint_names)
        assert state.position.tolist() == q.tolist()
        assert state.effort.tolist() == tau.tolist()
        assert state.velocity.size == 0  # the simulation records none


def ros2_json(client, request: dict) -> dict:
    response = client.post("/v1/trajectories", json={**request, "format": "ros2"})
    assert response.status_code == 200, response.text
    return response.json()


def execution_of(client, request: dict):
    resources = client.app.state.loader.resources
    outcome = pipeline.run(resources, TrajectoryRequest.model_validate(request).pipeline_request())
    return outcome.validation.executions[0]


def test_post_mcap_validated_holds_the_trajectory_and_the_execution(client, tmp_path):
    request = {**REQUEST, "repetitions": 2}
    response = client.post("/v1/trajectories/bag", json=request)
    assert response.status_code == 200, response.text
    assert response.headers["content-type"] == "application/octet-stream"
    assert response.headers["content-disposition"] == \
        'attachment; filename="gesto-baxter-frontal-careful-0.mcap"'
    assert response.content.startswith(b"\x89MCAP")
    bag = bag_of(response.content, ".mcap", tmp_path)
    assert bag["types"] == {bags.TRAJECTORY_TOPIC: bags.TRAJECTORY_TYPE,
                            bags.JOINT_STATES_TOPIC: bags.JOINT_STATE_TYPE}
    [(stamp, trajectory)] = bag["messages"][bags.TRAJECTORY_TOPIC]
    assert stamp == 0
    body = ros2_json(client, request)
    check_trajectory(trajectory, body["trajectory"])
    # The first of the two (perturbed) repetitions; it ends where the validation's clock ends.
    execution = execution_of(client, request)
    check_states(bag["messages"][bags.JOINT_STATES_TOPIC], execution,
                 body["trajectory"]["joint_names"])
    assert len(execution.time) == len(body["speeds"]["time"])
    # Same request, same bytes.
    assert client.post("/v1/trajectories/bag", json=request).content == response.content


def test_get_sqlite3_unvalidated_holds_the_trajectory_only(client, tmp_path):
    response = client.get("/v1/trajectories/bag", params={
        "robot": "icub", "plane": "oblique", "carefulness": 0.3, "seed": 4, "mode": "legible",
        "validate": "false", "storage": "sqlite3"})
    assert response.status_code == 200, response.text
    assert response.headers["content-disposition"] == \
        'attachment; filename="gesto-icub-oblique-carefulness0.3-4.db3"'
    assert response.content.startswith(b"SQLite format 3\x00")
    bag = bag_of(response.content, ".db3", tmp_path)
    assert list(bag["messages"]) == [bags.TRAJECTORY_TOPIC]
    body = ros2_json(client, {"robot": "icub", "plane": "oblique", "carefulness": 0.3,
                              "seed": 4, "mode": "legible", "validate": False})
    check_trajectory(bag["messages"][bags.TRAJECTORY_TOPIC][0][1], body["trajectory"])
    assert body["trajectory"]["header"]["frame_id"] == "root_link"


def test_get_and_post_give_the_same_bag(client):
    posted = client.post("/v1/trajectories/bag?storage=mcap",
                         json={**REQUEST, "validate": False, "length": 0.3})
    got = client.get("/v1/trajectories/bag", params={**REQUEST, "validate": "false",
                                                     "length": 0.3})
    assert posted.status_code == got.status_code == 200
    assert posted.content == got.content


def test_a_query_takes_any_mix_of_its_parameters(client):
    """Each query parameter is optional on its own (no rule across them fits in the spec):
    the style is careful unless given, and carefulness, if given, decides it."""
    plain = client.get("/v1/trajectories/bag", params={"robot": "baxter", "plane": "frontal",
                                                       "validate": False})
    careful = client.get("/v1/trajectories/bag", params={**REQUEST, "validate": False,
                                                         "style": "careful"})
    assert plain.status_code == careful.status_code == 200
    assert plain.content == careful.content
    both = client.get("/v1/trajectories/bag", params={**REQUEST, "validate": False,
                                                      "style": "careful", "carefulness": 0.2})
    unstyled = {k: v for k, v in REQUEST.items() if k != "style"}
    alone = client.get("/v1/trajectories/bag", params={**unstyled, "validate": False,
                                                       "carefulness": 0.2})
    assert both.status_code == 200 and both.content == alone.content != plain.content


@pytest.mark.parametrize(("method", "query", "body", "status", "words"), [
    ("post", "storage=zip", REQUEST, 422, "storage: Input should be 'mcap' or 'sqlite3'"),
    ("get", {**REQUEST, "storage": "bag"}, None, 422, "storage"),
    ("get", {"robot": "baxter", "style": "careful"}, None, 422, "plane: Field required"),
    ("get", {**REQUEST, "colour": "red"}, None, 422, "colour"),
    ("get", {**REQUEST, "seed": -1}, None, 422, "seed"),
    ("get", {"robot": "baxter", "plane": "frontal", "carefulness": "nan"}, None, 422,
     "carefulness: Input should be a finite number"),
    ("get", {**REQUEST, "min_legibility": 0.8}, None, 422, "min_legibility"),  # POST's alone
    ("get", {**REQUEST, "robot": "r2d2"}, None, 404, "known robots: baxter"),
    ("get", {**REQUEST, "plane": "diagonal"}, None, 404, "known planes"),
    ("post", "", {**REQUEST, "plane": None}, 422, "give exactly one goal"),
])
def test_bag_errors_are_problems(client, method, query, body, status, words):
    if method == "post":
        response = client.post(f"/v1/trajectories/bag?{query}", json=body)
    else:
        response = client.get("/v1/trajectories/bag", params=query)
    assert response.status_code == status, response.text
    assert response.headers["content-type"].startswith(PROBLEM)
    assert words in response.json()["detail"]


@pytest.mark.slow  # a process of its own: some seconds of imports
def test_cli_writes_an_mcap_bag(tmp_path):
    """A real ``gesto plan --bag`` process; the bag against its own --json output."""
    gesto = Path(sys.executable).with_name("gesto")
    out = tmp_path / "out.mcap"
    run = subprocess.run([str(gesto), "plan", "--robot", "baxter", "--plane", "sagittal",
                          "--validate", "--json", "--bag", str(out)],
                         capture_output=True, text=True, timeout=300,
                         env={**os.environ, "OMP_NUM_THREADS": "1"})
    assert run.returncode == 0, run.stderr
    plan = json.loads(run.stdout)
    bag = read_bag(out)
    [(stamp, trajectory)] = bag["messages"][bags.TRAJECTORY_TOPIC]
    columns = plan["trajectory"]
    assert stamp == 0 and trajectory.header.frame_id == "base"
    assert trajectory.joint_names == columns["joint_names"]
    positions = np.array([p.positions for p in trajectory.points])
    assert positions.tolist() == np.round(columns["positions"], document.POSITION_DIGITS).tolist()
    velocities = np.array([p.velocities for p in trajectory.points])
    assert velocities.tolist() == np.round(columns["velocities"], document.DIGITS).tolist()
    accelerations = np.array([p.accelerations for p in trajectory.points])
    assert accelerations.tolist() == np.round(columns["accelerations"], document.DIGITS).tolist()
    assert [document.seconds_nanoseconds(t) for t in columns["time"]] == [
        (p.time_from_start.sec, p.time_from_start.nanosec) for p in trajectory.points]
    states = bag["messages"][bags.JOINT_STATES_TOPIC]
    assert [stamp for stamp, _ in states] == [
        s * 10**9 + n for s, n in map(document.seconds_nanoseconds, plan["speeds"]["time"])]
    assert all(state.name == columns["joint_names"] for _, state in states)
    # The simulated arm starts at rest where the plan starts.
    assert np.allclose(states[0][1].position, columns["positions"][0], atol=1e-3)


def test_cli_bag_suffix_and_folder_are_refused(tmp_path, capsys):
    assert main(["plan", "--bag", str(tmp_path / "out.bag")]) == 2
    assert "a bag file ends in .mcap (MCAP) or .db3 (SQLite 3)" in capsys.readouterr().err
    assert main(["plan", "--bag", str(tmp_path / "missing" / "out.db3")]) == 2
    assert "no folder" in capsys.readouterr().err
    assert main(["plan", "--bag", str(tmp_path)]) == 2  # a folder itself: no suffix
    assert list(tmp_path.iterdir()) == []


def test_cli_writes_a_db3_bag(tmp_path, capsys):
    out = tmp_path / "out.db3"
    assert main(["plan", "--robot", "baxter", "--bag", str(out)]) == 0
    assert f"bag: {out}" in capsys.readouterr().out
    bag = read_bag(out)
    assert list(bag["messages"]) == [bags.TRAJECTORY_TOPIC]  # not validated: no states
    assert [p.name for p in tmp_path.iterdir()] == ["out.db3"]  # nothing else left behind
