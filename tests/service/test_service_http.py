"""Every endpoint through HTTP: success, each error, determinism."""

import numpy as np
import pytest

from gesto import robots

PROBLEM = "application/problem+json"
BASE = {"robot": "baxter", "plane": "frontal", "style": "careful", "seed": 0}


def problem(response, status):
    assert response.status_code == status, response.text
    assert response.headers["content-type"].startswith(PROBLEM)
    body = response.json()
    assert body["status"] == status and body["title"] and body["detail"]
    assert "Traceback" not in response.text
    return body


def test_health_and_readiness(client):
    assert client.get("/healthz").json() == {"status": "ok"}
    ready = client.get("/readyz")
    assert ready.status_code == 200
    assert ready.json()["status"] == "ready"
    assert ready.json()["robots"] == ["baxter", "icub", "panda", "ur5e"]
    assert ready.json()["spec_problems"] == []


def test_robots(client):
    listed = client.get("/v1/robots").json()["robots"]
    assert [r["name"] for r in listed] == ["baxter", "icub", "panda", "ur5e"]
    assert {r["name"]: r["joints"] for r in listed} == {"baxter": 7, "icub": 10, "panda": 7,
                                                         "ur5e": 6}
    baxter = client.get("/v1/robots/baxter").json()
    assert baxter["joints"][0]["name"] == "right_s0"
    assert set(baxter["planes"]) == {"frontal", "sagittal", "oblique"}
    assert baxter["planes"]["frontal"]["length"] == pytest.approx(0.6)
    body = problem(client.get("/v1/robots/r2d2"), 404)
    assert body["detail"] == "unknown robot 'r2d2'; known robots: baxter, icub, panda, ur5e"


def test_profiles_are_seeded_and_styled(client):
    careful = client.post("/v1/profiles", json={"style": "careful", "n": 5, "seed": 3}).json()
    again = client.post("/v1/profiles", json={"style": "careful", "n": 5, "seed": 3}).json()
    assert careful == again
    assert len(careful["profiles"]) == 5
    assert careful["dt"] == pytest.approx(1 / 22)
    for p in careful["profiles"]:
        assert p["style"] == "careful" and min(p["speed"]) >= 0
    blended = client.post("/v1/profiles", json={"carefulness": 0.5, "n": 2, "seed": 1})
    assert blended.status_code == 200
    assert blended.json()["profiles"][0]["carefulness"] == 0.5


@pytest.mark.parametrize(("body", "field"), [
    ({"style": "sloppy", "n": 1}, "style"),
    ({"style": "careful", "n": 0}, "n"),
    ({"style": "careful", "n": 101}, "n"),
    ({"carefulness": 1.5}, "carefulness"),
    ({"n": 2}, "give style"),
    ({"style": "careful", "carefulness": 0.2}, "not both"),
    ({"style": "careful", "seed": -1}, "seed"),
    ({"style": "careful", "colour": "red"}, "colour"),
])
def test_profile_errors_name_the_field(client, body, field):
    detail = problem(client.post("/v1/profiles", json=body), 422)["detail"]
    assert field in detail


def test_trajectory_validated(client):
    response = client.post("/v1/trajectories", json={**BASE, "repetitions": 2})
    assert response.status_code == 200, response.text
    body = response.json()
    traj = body["trajectory"]
    assert traj["format"] == "columnar"
    assert traj["joint_names"][0] == "right_s0"
    n = len(traj["time"])
    assert len(traj["positions"]) == n and len(traj["positions"][0]) == 7
    assert np.allclose(np.diff(traj["time"]), 0.01)
    speeds = body["speeds"]
    assert len(speeds["executed_mean"]) == len(speeds["time"]) == len(speeds["planned"])
    validation = body["validation"]
    assert len(validation["repetitions"]) == 2
    assert 0.5 < validation["median"]["pearson"] <= 1.0
    assert 0.0 <= validation["median"]["legibility"] <= 1.0
    for stage in ("sampling", "ik", "retime", "simulation", "total"):
        assert body["timings"][stage] >= 0
    assert body["distortion"]["joints"][0]["joint"] == "right_s0"
    # The response stays small at 100 Hz.
    assert len(response.content) < 200_000


@pytest.mark.parametrize("robot", robots.list_robots())
def test_every_robot_plans_and_reports_its_limit_use(client, robot):
    body = client.post("/v1/trajectories", json={**BASE, "robot": robot, "plane": "oblique",
                                                  "mode": "time_optimal", "validate": False})
    assert body.status_code == 200, body.text
    joints = body.json()["distortion"]["joints"]
    assert [j["joint"] for j in joints] == list(robots.get_robot(robot).joint_names)
    for j in joints:
        assert j["velocity_fraction"] <= 1 + 1e-4 and j["acceleration_fraction"] <= 1 + 1e-4
        if robot == "panda":  # the one with jerk limits: kept, and the slow-down said
            assert 0 < j["jerk_fraction"] <= 1 + 1e-6
        else:
            assert j["jerk_fraction"] is None
    jerk_notes = [w for w in body.json()["warnings"] if "jerk" in w]
    assert bool(jerk_notes) == (robot == "panda")
    info = client.get(f"/v1/robots/{robot}").json()
    assert all((j["jerk"] is not None) == (robot == "panda") for j in info["joints"])


def test_trajectory_is_deterministic(client):
    a = client.post("/v1/trajectories", json={**BASE, "repetitions": 2}).json()
    b = client.post("/v1/trajectories", json={**BASE, "repetitions": 2}).json()
    a.pop("timings")
    b.pop("timings")
    assert a == b


def test_trajectory_ros_format_and_user_profile(client):
    speed = [0.0, 0.1, 0.3, 0.45, 0.5, 0.45, 0.3, 0.15, 0.05, 0.0]
    body = client.post("/v1/trajectories", json={
        "robot": "icub", "plane": "oblique", "profile": {"dt": 0.2, "speed": speed},
        "validate": False, "format": "ros"}).json()
    traj = body["trajectory"]
    assert traj["format"] == "ros1"  # "ros" is ros1's alias; the answer names it
    assert traj["header"]["frame_id"] == "root_link"
    assert len(traj["joint_names"]) == 10
    last = traj["points"][-1]["time_from_start"]
    assert last["secs"] + last["nsecs"] * 1e-9 == pytest.approx(body["profile"]["duration"],
                                                                 abs=0.02)
    assert body["validation"] is None
    assert body["profile"]["speed"] == speed


@pytest.mark.parametrize(("change", "status", "words"), [
    ({"robot": "r2d2"}, 404, "known robots: baxter, icub"),
    ({"plane": "diagonal"}, 404, "known planes: frontal, sagittal, oblique"),
    ({"mode": "fastest"}, 422, "mode"),
    ({"control_rate": 5}, 422, "control_rate"),
    ({"repetitions": 21}, 422, "repetitions"),
    ({"length": 0}, 422, "length"),
    ({"style": None}, 422, "exactly one of style, carefulness or profile"),
    ({"style": None, "profile": {"dt": 0.1, "speed": [0, 0.1, "NaN", 0]}}, 422, "speed"),
    ({"style": None, "profile": {"dt": 0.1, "speed": [0, -0.1, 0.2, 0]}}, 422,
     "profile.speed[1]: Input should be greater than or equal to 0 (got -0.1)"),
    ({"style": None, "profile": {"dt": 0.1, "speed": []}}, 422, "speed"),
    ({"length": 3.0}, 422, "arc length"),
])
def test_trajectory_errors(client, change, status, words):
    request = {**BASE, "validate": False, **change}
    request = {k: v for k, v in request.items() if v is not None}
    body = problem(client.post("/v1/trajectories", json=request), status)
    assert words in body["detail"]


def test_infeasible_exact_profile_names_joint_time_and_limit(client):
    fast = {"dt": 0.05, "speed": [0.0, 1.0, 2.0, 2.0, 1.0, 0.0]}
    body = problem(client.post("/v1/trajectories", json={
        "robot": "baxter", "plane": "frontal", "profile": fast, "mode": "exact",
        "validate": False}), 422)
    assert "joint right_" in body["detail"] and "t = " in body["detail"]
    assert "limit" in body["detail"]
    assert body["type"] == "urn:gesto:problem:infeasible-profile"


def test_body_over_the_limit_is_413(client, settings):
    big = {**BASE, "style": None,
           "profile": {"dt": 0.01, "speed": [0.1] * (settings.max_body_bytes // 3)}}
    problem(client.post("/v1/trajectories", json=big), 413)


def test_malformed_json_is_422(client):
    response = client.post("/v1/trajectories", content=b"{not json",
                           headers={"content-type": "application/json"})
    problem(response, 422)


def test_batch_reports_each_item_in_place(client):
    items = [{**BASE, "validate": False}, {**BASE, "robot": "r2d2", "validate": False},
             {**BASE, "plane": "oblique", "style": "not_careful", "validate": False}]
    response = client.post("/v1/trajectories/batch", json={"items": items})
    assert response.status_code == 200
    results = response.json()["results"]
    assert [r["index"] for r in results] == [0, 1, 2]
    assert [r["ok"] for r in results] == [True, False, True]
    assert results[1]["problem"]["status"] == 404
    assert "known robots" in results[1]["problem"]["detail"]
    assert results[2]["result"]["plane"] == "oblique"
    too_many = {"items": [{**BASE, "validate": False}] * 51}
    problem(client.post("/v1/trajectories/batch", json=too_many), 422)


def test_batch_and_plot_for_every_robot(client):
    names = robots.list_robots()
    items = [{**BASE, "robot": name, "validate": False} for name in names]
    results = client.post("/v1/trajectories/batch", json={"items": items}).json()["results"]
    assert [r["ok"] for r in results] == [True] * len(names)
    assert [r["result"]["robot"] for r in results] == names
    for name in names:
        response = client.post("/v1/trajectories/plot",
                               json={**BASE, "robot": name, "repetitions": 1})
        assert response.status_code == 200, (name, response.text)
        assert response.content[:8] == b"\x89PNG\r\n\x1a\n"


def test_plot_is_a_png(client):
    response = client.post("/v1/trajectories/plot", json={**BASE, "repetitions": 2})
    assert response.status_code == 200
    assert response.headers["content-type"] == "image/png"
    assert response.content[:8] == b"\x89PNG\r\n\x1a\n"


def test_plot_is_octet_stream_when_only_that_is_accepted(client):
    """For generators that know no image type; the spec declares both as binary content."""
    from gesto.service.routers.trajectories import _png_media_type

    response = client.post("/v1/trajectories/plot", json={**BASE, "validate": False},
                           headers={"accept": "application/octet-stream"})
    assert response.status_code == 200
    assert response.headers["content-type"] == "application/octet-stream"
    assert response.content[:8] == b"\x89PNG\r\n\x1a\n"
    for accept in ("", "*/*", "image/png", "image/*, application/octet-stream",
                   "application/octet-stream;q=0.5, image/png"):
        assert _png_media_type(accept) == "image/png", accept
    content = client.app.openapi()["paths"]["/v1/trajectories/plot"]["post"]["responses"]
    for media in ("image/png", "application/octet-stream"):
        assert content["200"]["content"][media]["schema"] == {"type": "string",
                                                              "format": "binary"}


def test_docs_are_served_without_a_cdn(client):
    for page in ("/docs", "/redoc"):
        html = client.get(page).text
        assert "cdn.jsdelivr" not in html and "unpkg.com" not in html
        assert "/static-offline-docs/" in html
    assert client.get("/static-offline-docs/swagger-ui-bundle.js").status_code == 200


def test_request_id_is_returned_and_metrics_count(client):
    response = client.get("/v1/robots", headers={"X-Request-ID": "abc123"})
    assert response.headers["X-Request-ID"] == "abc123"
    assert len(client.get("/healthz").headers["X-Request-ID"]) == 32
    metrics = client.get("/metrics").text
    assert 'gesto_requests_total{method="GET",route="/v1/robots",status="200"}' in metrics
    assert "gesto_stage_seconds_bucket" in metrics
    assert "gesto_in_flight_requests" in metrics
