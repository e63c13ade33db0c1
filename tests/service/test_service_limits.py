"""Readiness, API keys, the compute timeout and CORS: each its own app."""

import pytest
from fastapi.testclient import TestClient

from gesto.service.app import create_app
from gesto.service.resources import Loader
from gesto.service.settings import Settings

BASE = {"robot": "baxter", "plane": "frontal", "style": "careful", "validate": False}


def test_not_ready_is_503_and_health_still_answers(model_path):
    settings = Settings(model_path=model_path)
    app = create_app(settings)
    client = TestClient(app, raise_server_exceptions=False)
    app.state.loader = Loader(settings)  # never started: still loading
    assert client.get("/healthz").status_code == 200
    ready = client.get("/readyz")
    assert ready.status_code == 503 and ready.json()["status"] == "loading"
    response = client.post("/v1/trajectories", json=BASE)
    assert response.status_code == 503
    assert response.headers["content-type"].startswith("application/problem+json")
    assert response.headers["retry-after"] == "2"


def test_a_model_that_fails_to_load_is_reported(tmp_path):
    settings = Settings(model_path=tmp_path / "missing.pt")
    with TestClient(create_app(settings, wait=True)) as client:
        ready = client.get("/readyz").json()
        assert ready["status"] == "failed" and "missing.pt" in ready["detail"]
        assert client.get("/v1/robots").status_code == 503


@pytest.fixture(scope="module")
def keyed(model_path):
    settings = Settings(model_path=model_path, api_keys="k-one,k-two")
    with TestClient(create_app(settings, wait=True), raise_server_exceptions=False) as c:
        yield c


def test_api_keys_guard_v1_but_not_health(keyed):
    missing = keyed.get("/v1/robots")
    assert missing.status_code == 401
    assert missing.headers["www-authenticate"] == "Bearer"
    assert "missing" in missing.json()["detail"]
    wrong = keyed.get("/v1/robots", headers={"Authorization": "Bearer nope"})
    assert wrong.status_code == 401 and "not valid" in wrong.json()["detail"]
    assert keyed.get("/v1/robots", headers={"Authorization": "Bearer k-two"}).status_code == 200
    assert keyed.get("/v1/robots", headers={"X-API-Key": "k-one"}).status_code == 200
    assert keyed.get("/healthz").status_code == 200
    assert keyed.get("/readyz").status_code == 200
    assert keyed.post("/v1/trajectories", json=BASE).status_code == 401
    # Keys are never shown by the settings (nor logged: test_service_hardening reads a real
    # server's output for that).
    assert "k-one" not in repr(Settings(api_keys="k-one"))


def test_compute_timeout_is_504(model_path):
    settings = Settings(model_path=model_path, request_timeout=0.001)
    with TestClient(create_app(settings, wait=True), raise_server_exceptions=False) as client:
        response = client.post("/v1/trajectories", json={**BASE, "validate": True})
        assert response.status_code == 504
        assert "GESTO_REQUEST_TIMEOUT" in response.json()["detail"]


def test_cors_is_off_unless_configured(model_path):
    preflight = {"Origin": "https://lab.example", "Access-Control-Request-Method": "POST"}
    for origins, allowed in (("", False), ("https://lab.example", True)):
        settings = Settings(model_path=model_path, cors_origins=origins)
        with TestClient(create_app(settings, wait=True)) as client:
            response = client.options("/v1/trajectories", headers=preflight)
            header = response.headers.get("access-control-allow-origin")
            assert (header == "https://lab.example") is allowed
