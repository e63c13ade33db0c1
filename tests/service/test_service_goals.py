"""Planning a real movement over HTTP: from the arm's current joints to a target or through
waypoints; the robot detail and forward kinematics a caller needs to ask well."""

import numpy as np
import pytest

from gesto import robots


def detail(client, name):
    return client.get(f"/v1/robots/{name}").json()


def start_of(info, offset=0.0):
    return {j["name"]: j["start"] + offset for j in info["joints"]}


@pytest.mark.parametrize("name", robots.list_robots())
def test_a_target_from_the_arms_current_joints(client, name):
    info = detail(client, name)
    start = start_of(info, 0.01)
    hand = client.post(f"/v1/robots/{name}/fk", json={"start": start}).json()
    target = (np.asarray(hand["position"]) + np.array([0.0, 0.1, 0.05])).tolist()
    body = client.post("/v1/trajectories", json={
        "robot": name, "start": start, "target": target, "style": "careful", "seed": 1,
        "repetitions": 2})
    assert body.status_code == 200, body.text
    body = body.json()
    assert body["plane"] is None and body["path"]["goal"] == "target"
    first = body["trajectory"]["positions"][0]
    joints = body["trajectory"]["joint_names"]
    np.testing.assert_allclose(first, [start[j] for j in joints], rtol=0, atol=1e-9)
    assert body["path"]["start"] == dict(zip(joints, first, strict=True))
    np.testing.assert_allclose(body["path"]["hand_start"], hand["position"], atol=1e-6)
    np.testing.assert_allclose(body["path"]["hand_end"], target, atol=1e-3)
    assert body["path"]["orientation"] == "hold" and body["path"]["tilt"] < 1.0
    assert body["validation"]["median"]["path_deviation"] < 0.05
    assert body["legibility"]["planned"]["classifier"] is not None


def test_waypoints_and_a_free_orientation(client):
    info = detail(client, "baxter")
    hand = np.asarray(info["hand_start"]["position"])
    points = (hand + np.array([[0.05, 0.05, 0.0], [0.1, 0.12, 0.05]])).tolist()
    body = client.post("/v1/trajectories", json={
        "robot": "baxter", "waypoints": points, "orientation": "free",
        "style": "careful", "validate": False}).json()
    assert body["path"]["goal"] == "waypoints" and body["path"]["orientation"] == "free"
    np.testing.assert_allclose(body["path"]["hand_end"], points[-1], atol=1e-3)
    assert body["path"]["length"] > np.linalg.norm(np.diff([hand, *points], axis=0), axis=1).sum()


def test_an_unreachable_goal_says_where_and_why(client):
    info = detail(client, "icub")
    hand = np.asarray(info["hand_start"]["position"])
    target = (hand + np.array([0.0, 0.0, 0.45])).tolist()
    response = client.post("/v1/trajectories", json={
        "robot": "icub", "target": target, "style": "careful"})
    assert response.status_code == 422
    problem = response.json()
    assert problem["type"] in ("urn:gesto:problem:unreachable-path",
                               "urn:gesto:problem:unplannable-goal")
    if problem["type"].endswith("unreachable-path"):
        where = problem["unreachable"]
        assert 0 <= where["fraction"] <= 1 and len(where["point"]) == 3 and where["reason"]


@pytest.mark.parametrize("change, words", [
    ({"start": {"right_s0": 0.0}}, "start: joint right_s1 is missing"),
    ({"start": {"right_s0": 9.0, "right_s1": 0, "right_e0": 0, "right_e1": 1, "right_w0": 0,
                "right_w1": 0, "right_w2": 0}}, "start: joint right_s0 = 9.0 rad lies outside"),
    ({"target": [9.0, 0.0, 0.0]}, "beyond the arm's reach"),
    ({"target": [0.5, 0.0, 0.1], "plane": "frontal"}, "give exactly one goal"),
    ({"target": [0.5, 0.0, 0.1], "length": 0.3}, "length applies to a plane's line only"),
    ({"waypoints": [[0.5, 0.0, 0.1]]}, "waypoints"),
    ({"target": [0.5, 0.0]}, "target"),
    ({"orientation": "upright", "plane": "frontal"}, "orientation"),
])
def test_bad_goals_are_422_naming_the_cause(client, change, words):
    body = {"robot": "baxter", "style": "careful", **change}
    if not any(k in change for k in ("plane", "target", "waypoints")):
        body["target"] = [0.7, -0.4, 0.1]
    response = client.post("/v1/trajectories", json=body)
    assert response.status_code == 422, response.text
    assert words in response.json()["detail"]


def test_no_goal_is_422(client):
    response = client.post("/v1/trajectories", json={"robot": "baxter", "style": "careful"})
    assert response.status_code == 422
    assert "give exactly one goal" in response.json()["detail"]


def test_robot_detail_and_forward_kinematics(client):
    for name in robots.list_robots():
        info = detail(client, name)
        fk = client.post(f"/v1/robots/{name}/fk", json={"start": start_of(info)}).json()
        assert fk == info["hand_start"]
        reach = info["reach"]
        hand = np.asarray(fk["position"])
        assert np.all(np.asarray(reach["box_lower"]) <= hand)
        assert np.all(hand <= np.asarray(reach["box_upper"]))
        assert np.linalg.norm(hand - reach["sphere_center"]) < reach["sphere_radius"]
        assert np.asarray(fk["rotation"]).shape == (3, 3)
    bad = client.post("/v1/robots/icub/fk", json={"start": {"torso_yaw": 0.0}})
    assert bad.status_code == 422 and "is missing" in bad.json()["detail"]
    assert client.post("/v1/robots/r2d2/fk", json={"start": {}}).status_code == 404


def test_a_target_path_the_tightening_alone_could_not_fit_is_answered_within_the_limits(client):
    """One of the random target paths whose retiming used to fail (422 ``RetimingFailed``:
    "still uses 1.0098 of a joint limit after 4 tightened solves"): over HTTP it is planned,
    slowed by a hair, and its joint trajectory stays within every limit by its own finite
    differences (tests/planning/test_planning_dense_limits.py has the planner's side)."""
    from gesto.generative import Sampler

    robot = robots.get_robot("baxter")
    q = np.array([-0.054486639703501094, -1.2338407157376508, 1.4751962014558107,
                  2.187982773041837, -1.144651995292603, 0.37574945364303236,
                  -0.2801905538670528])
    direction = np.array([-0.8044145285061058, -0.4479889473452013, 0.3901578775122166])
    target = (robot.fk(q)[:3, 3] + 0.5 * direction).tolist()
    profile = Sampler.load().sample("careful", 3, 0)[1]
    response = client.post("/v1/trajectories", json={
        "robot": "baxter", "start": dict(zip(robot.joint_names, q.tolist(), strict=True)),
        "target": target, "profile": {"dt": profile.dt, "speed": list(map(float, profile.speed))}})
    assert response.status_code == 200, response.text
    trajectory = response.json()["trajectory"]
    positions, time = np.asarray(trajectory["positions"]), np.asarray(trajectory["time"])
    h = float(time[1] - time[0])
    bound = 1.0 + 1e-4  # distortion.limit_tolerance
    velocity = np.abs(np.diff(positions, axis=0)) / h / np.asarray(robot.limits.velocity)
    acceleration = (np.abs(np.diff(positions, 2, axis=0)) / h**2
                    / np.asarray(robot.limits.acceleration))
    assert velocity.max() <= bound and acceleration.max() <= bound
    assert acceleration.max() > 0.95, "the limits bind on this path: it must be cut, not slow"
