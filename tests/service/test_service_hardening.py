"""Hardening (issue 13): hostile and careless inputs get problems, never a 500; responses keep
their schema; logs are really written, by a real server process."""

from __future__ import annotations

import json

import httpx
import pytest

from gesto import robots
from gesto.service.settings import Settings
from tests.localserver import serve

BASE = {"robot": "baxter", "plane": "frontal", "style": "careful", "validate": False}
NON_FINITE = ["NaN", "Infinity", "-Infinity", "1e309"]


def _post(client, path, text):
    return client.post(path, content=text, headers={"content-type": "application/json"})


@pytest.mark.parametrize("value", NON_FINITE)
@pytest.mark.parametrize("field", ["carefulness", "length", "profile.dt", "profile.speed"])
@pytest.mark.parametrize("path", ["/v1/trajectories", "/v1/trajectories/plot",
                                  "/v1/trajectories/batch"])
def test_non_finite_numbers_are_422_naming_the_field(client, value, field, path):
    body = {"robot": "baxter", "plane": "frontal", "validate": False}
    if field == "carefulness":
        text = json.dumps(body)[:-1] + f', "carefulness": {value}}}'
    elif field == "length":
        text = json.dumps({**body, "style": "careful"})[:-1] + f', "length": {value}}}'
    elif field == "profile.dt":
        text = json.dumps(body)[:-1] + f', "profile": {{"dt": {value}, "speed": [0, 1, 0]}}}}'
    else:
        text = json.dumps(body)[:-1] + f', "profile": {{"dt": 0.01, "speed": [0, {value}, 0]}}}}'
    if path.endswith("batch"):
        text = f'{{"items": [{text}]}}'
    response = _post(client, path, text)
    assert response.status_code == 422, response.text
    problem = response.json()  # strict JSON: the rejected value is named, not echoed as NaN
    assert "finite" in problem["detail"] and field.split(".")[0] in problem["detail"]


def test_non_finite_carefulness_for_profiles_is_422(client):
    for value in NON_FINITE:
        response = _post(client, "/v1/profiles", f'{{"carefulness": {value}}}')
        assert response.status_code == 422 and "finite" in response.json()["detail"]


def test_a_tiny_dt_is_422_not_500(client):
    response = client.post("/v1/trajectories", json={
        **{k: v for k, v in BASE.items() if k != "style"},
        "profile": {"dt": 1e-300, "speed": [0.0, 1.0, 0.0]}})
    assert response.status_code == 422
    assert "profile.dt" in response.json()["detail"]


def test_a_movement_shorter_than_a_control_tick_keeps_its_schema(client):
    """31 samples at dt 0.0031667 s planned at 10 Hz: the peak ratio was null (0 / 0)."""
    speed = [30 * t**2 * (1 - t) ** 2 for t in (i / 30 for i in range(31))]
    response = client.post("/v1/trajectories", json={
        "robot": "baxter", "plane": "frontal", "validate": False, "control_rate": 10,
        "profile": {"dt": 0.0031667, "speed": speed}})
    assert response.status_code == 200, response.text
    ratio = response.json()["distortion"]["peak_speed_ratio"]
    assert isinstance(ratio, float) and 0 < ratio <= 1.0 + 1e-9


def test_a_real_server_writes_one_json_access_line_per_request(model_path, tmp_path):
    """The access log is on the server's standard output, one JSON object per request, with
    the key's identity and never the key; the service's own events are JSON lines too."""
    log = tmp_path / "server.log"
    env = {"GESTO_LOG_LEVEL": "info", "GESTO_API_KEYS": "k-one-secret,k-two-secret"}
    with serve(model_path, env=env, log=log) as (url, _), \
            httpx.Client(base_url=url, timeout=30) as http:
        ok = http.get("/v1/robots", headers={"X-Request-ID": "trace-77",
                                             "Authorization": "Bearer k-two-secret"})
        denied = http.get("/v1/robots", headers={"X-Request-ID": "trace-78",
                                                 "X-API-Key": "k-one-wrong"})
        assert ok.status_code == 200 and denied.status_code == 401
    text = log.read_text()
    assert "k-one-secret" not in text and "k-two-secret" not in text and "wrong" not in text
    lines = [json.loads(line) for line in text.splitlines() if line.startswith("{")]
    access = {line["request_id"]: line for line in lines if line["logger"] == "gesto.access"}
    assert access["trace-77"]["status"] == 200 and access["trace-77"]["key"] == "key-2"
    assert access["trace-78"]["status"] == 401 and access["trace-78"]["key"] is None
    for line in access.values():
        assert {"method", "path", "route", "status", "ms", "client", "time"} <= set(line)
    assert any(line["logger"] == "gesto.service" and "resources loaded" in line["message"]
               for line in lines)


def test_a_blended_carefulness_says_it_is_a_blend(client):
    response = client.post("/v1/trajectories", json={
        "robot": "baxter", "plane": "frontal", "carefulness": 0.5, "validate": False})
    assert response.status_code == 200
    assert response.json()["warnings"][0].startswith("carefulness 0.5 blends the two styles")


def test_limits_of_the_server_are_invalid_request_problems_too(client):
    response = client.post("/v1/trajectories", json={**BASE, "repetitions": 21})
    assert response.status_code == 422
    assert response.json()["type"] == "urn:gesto:problem:invalid-request"


def test_the_cli_answers_with_messages_not_tracebacks(tmp_path, capsys):
    from gesto.cli.main import main

    assert main(["plan", "--style", "careful", "--length", "1e9"]) == 2
    assert "length must be a finite number from 0.001 to 5 m" in capsys.readouterr().err
    binary = tmp_path / "profile.csv"
    binary.write_bytes(b"\xff\xfe\x00garbage")
    assert main(["plan", "--profile", str(binary)]) == 2
    assert "is not UTF-8 text" in capsys.readouterr().err
    good = tmp_path / "profile.json"
    good.write_text(json.dumps({"dt": 0.05, "speed": [0.0, 0.2, 0.5, 0.4, 0.1, 0.0]}))
    assert main(["plan", "--profile", str(good), "--plot", "/no/such/dir/x.png"]) == 2
    assert "cannot write the figure to /no/such/dir/x.png" in capsys.readouterr().err


def test_the_python_api_names_a_wrong_argument():
    from gesto import planning
    from gesto.planning.errors import InvalidArgument

    for args in (("baxter", "frontal", None), ("baxter", "frontal", [0.0, 1.0, 0.0]),
                 (None, "frontal", None)):
        with pytest.raises(InvalidArgument):
            planning.plan(*args)

    class Bell:
        dt, speed = 0.05, [0.0, 0.5, 0.0]

    with pytest.raises(InvalidArgument, match="length must be"):
        planning.plan("baxter", "frontal", Bell(), length=1e9)


def test_gesto_serve_leaves_no_metrics_folder_behind(model_path, tmp_path):
    with serve(model_path, workers=2, env={"TMPDIR": str(tmp_path)}) as (url, _):
        assert httpx.get(f"{url}/metrics", timeout=10).status_code == 200
        assert list(tmp_path.glob("gesto-metrics-*")), "the test needs the folder to exist"
    assert not list(tmp_path.glob("gesto-metrics-*"))


def test_a_server_of_several_workers_is_ready_when_every_worker_is(model_path, tmp_path):
    """``serve`` yields once each worker has loaded its resources (a load run that starts
    earlier sends every keep-alive connection to the first worker): each logged it, and
    readiness on fresh connections, whichever worker takes them, is never 503."""
    from gesto.service.resources import LOADED

    log = tmp_path / "server.log"
    with serve(model_path, workers=2, log=log) as (url, _):
        assert log.read_text().count(LOADED) == 2
        assert {httpx.get(f"{url}/readyz", timeout=10).status_code for _ in range(20)} == {200}


def test_a_timed_out_computation_stops_within_a_second(model_path):
    """Past its deadline a request is answered 504 and its computation stops (it is checked
    between stages, items and roll-out chunks): the process is idle a second later."""
    import time

    from fastapi.testclient import TestClient

    from gesto.service.app import create_app
    from gesto.service.settings import Settings

    settings = Settings(model_path=model_path, request_timeout=1.0)
    heavy = {**BASE, "validate": True, "repetitions": 20}
    with TestClient(create_app(settings, wait=True), raise_server_exceptions=False) as client:
        started = time.monotonic()
        response = client.post("/v1/trajectories/batch", json={"items": [heavy] * 50})
        assert response.status_code == 504, response.text
        assert time.monotonic() - started < 2.0
        assert "was stopped" in response.json()["detail"]
        time.sleep(1.0)
        cpu = time.process_time()
        time.sleep(1.0)
        assert time.process_time() - cpu < 0.2, "the computation kept running after its 504"
        # ... and the server is not left saturated: the next request is answered normally.
        assert client.post("/v1/trajectories", json=BASE).status_code == 200


def test_an_overloaded_worker_answers_503_with_retry_after(model_path):
    from concurrent.futures import ThreadPoolExecutor

    from fastapi.testclient import TestClient

    from gesto.service.app import create_app
    from gesto.service.settings import Settings

    settings = Settings(model_path=model_path, compute_threads=1, compute_queue=0)
    heavy = {**BASE, "validate": True, "repetitions": 20}
    with TestClient(create_app(settings, wait=True), raise_server_exceptions=False) as client, \
            ThreadPoolExecutor(4) as pool:
        responses = list(pool.map(lambda _: client.post("/v1/trajectories", json=heavy),
                                  range(4)))
    statuses = sorted(r.status_code for r in responses)
    assert statuses[0] == 200 and 503 in statuses, statuses
    busy = next(r for r in responses if r.status_code == 503)
    assert busy.headers["retry-after"] == "1" and busy.json()["type"] == "urn:gesto:problem:busy"


def test_smaller_http_faults_get_their_own_status(client, settings):
    big = settings.max_body_bytes + 1

    def chunks():
        for _ in range(big // 10_000 + 1):
            yield b" " * 10_000

    # A chunked body over the limit: 413, as a declared one.
    streamed = client.post("/v1/trajectories", content=chunks(),
                           headers={"content-type": "application/json"})
    assert streamed.status_code == 413, streamed.text
    assert streamed.json()["type"] == "urn:gesto:problem:body-too-large"
    # Not UTF-8: 400 naming the byte.
    bad = client.post("/v1/trajectories", content=b'{"robot": "\xff"}',
                      headers={"content-type": "application/json"})
    assert bad.status_code == 400 and "not UTF-8 (byte 11)" in bad.json()["detail"]
    # Not JSON: 415 naming the type.
    form = client.post("/v1/trajectories", content=b"robot=baxter",
                       headers={"content-type": "application/x-www-form-urlencoded"})
    assert form.status_code == 415
    assert "application/x-www-form-urlencoded" in form.json()["detail"]
    # A very long robot name is refused by its length and echoed cut.
    name = "x" * 100_000
    long = client.post("/v1/trajectories", json={**BASE, "robot": name})
    assert long.status_code == 422 and len(long.text) < 2_000
    path = client.get(f"/v1/robots/{'y' * 5_000}")
    assert path.status_code == 422 and len(path.text) < 2_000


def test_authentication_comes_before_the_body(model_path):
    from fastapi.testclient import TestClient

    from gesto.service.app import create_app
    from gesto.service.settings import Settings

    settings = Settings(model_path=model_path, api_keys="k-one")
    with TestClient(create_app(settings, wait=True), raise_server_exceptions=False) as keyed:
        response = keyed.post("/v1/trajectories", content=b"not json at all",
                              headers={"content-type": "application/json"})
        assert response.status_code == 401
        assert response.headers["www-authenticate"] == "Bearer"
        ok = keyed.post("/v1/trajectories", json=BASE, headers={"X-API-Key": "k-one"})
        assert ok.status_code == 200


def test_the_spec_states_auth_and_the_bounds_it_enforces():
    from gesto.service.app import create_app

    spec = create_app().openapi()
    schemes = spec["components"]["securitySchemes"]
    assert {s["type"] for s in schemes.values()} >= {"http", "apiKey"}
    operation = spec["paths"]["/v1/trajectories"]["post"]
    assert operation["security"], "the trajectories operation names no security scheme"
    request = spec["components"]["schemas"]["TrajectoryRequest"]["properties"]
    assert request["seed"]["maximum"] == 2**53 - 1 and isinstance(request["seed"]["maximum"],
                                                                  int)
    assert request["length"]["anyOf"][0]["minimum"] == 0.001
    profile = spec["components"]["schemas"]["UserProfile"]["properties"]
    assert profile["dt"]["minimum"] == 1e-4
    text = json.dumps(spec)
    assert "9.223372036854776e+18" not in text


def test_the_spec_says_exactly_one_source_of_profile():
    """Validated by jsonschema_rs (schemathesis's validator) against the served spec."""
    import jsonschema_rs

    from gesto.service.app import create_app

    spec = create_app().openapi()
    schema = {**spec["components"]["schemas"]["TrajectoryRequest"],
              "components": spec["components"]}
    validator = jsonschema_rs.validator_for(schema)
    base = {"robot": "baxter", "plane": "frontal"}
    assert validator.is_valid({**base, "style": "careful"})
    assert validator.is_valid({**base, "carefulness": 0.5, "style": None})
    assert not validator.is_valid(base)
    assert not validator.is_valid({**base, "style": "careful", "carefulness": 0.5})


def test_silent_half_sent_and_idle_connections_are_closed(model_path):
    """uvicorn alone would hold a connection that never sends its request head forever."""
    import socket
    import time

    env = {"GESTO_HEADER_TIMEOUT": "1", "GESTO_KEEP_ALIVE": "1"}
    with serve(model_path, env=env) as (url, _):
        port = int(url.rsplit(":", 1)[1])

        def closed_within(payload: bytes, seconds: float) -> bool:
            with socket.create_connection(("127.0.0.1", port)) as connection:
                connection.settimeout(seconds)
                if payload:
                    connection.sendall(payload)
                started = time.monotonic()
                try:
                    while connection.recv(65536):  # a response first, if any, then EOF
                        pass
                except TimeoutError:
                    return False
                return time.monotonic() - started < seconds

        assert closed_within(b"", 3.0)
        assert closed_within(b"GET /healthz HTTP/1.1\r\nHost: x\r\n", 3.0)  # no blank line
        assert closed_within(b"GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n", 3.0)  # idle after


def test_the_service_simulates_repetitions_on_one_thread_unless_told(client, monkeypatch):
    """Requests run in parallel already; roll-out threads on top cost a loaded server
    throughput, so the service keeps them to ``GESTO_PHYSICS_THREADS`` (1 by default)."""
    from pydantic import ValidationError

    from gesto.robots import simulation

    assert simulation.PHYSICS_THREADS == 1  # set when the service loaded its resources
    monkeypatch.setenv("GESTO_PHYSICS_THREADS", "3")
    assert Settings().physics_threads == 3
    with pytest.raises(ValidationError, match="physics_threads"):
        Settings(physics_threads=0)
    for wrong in (0, -1, 1.5, True):
        with pytest.raises(robots.RobotError, match="physics threads"):
            simulation.set_physics_threads(wrong)
