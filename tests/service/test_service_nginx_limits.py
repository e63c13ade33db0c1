"""Each limit holds through the deployment's nginx (deploy/nginx/*.conf, the local topology of
service.localserver): a real `gesto serve` replica behind a real nginx, one fault per limit.
Every refusal is a problem (nginx's own included), and the replica stays healthy for the
next client."""

from __future__ import annotations

import shutil
import socket
import subprocess
import threading
import time
from pathlib import Path

import httpx
import pytest

from tests.localserver import free_port, nginx_conf, serve, wait_ready

NGINX = shutil.which("nginx") or "/usr/sbin/nginx"
pytestmark = [pytest.mark.slow, pytest.mark.skipif(
    not Path(NGINX).exists(), reason="nginx is not installed (make test installs Debian's)")]
NORMAL = {"robot": "ur5e", "plane": "frontal", "validate": False,
          "profile": {"dt": 0.1, "speed": [0.0, 0.2, 0.3, 0.2, 0.0]}}
PROBLEM = "application/problem+json"


@pytest.fixture(scope="module")
def front(model_path, tmp_path_factory):
    tmp = tmp_path_factory.mktemp("nginx")
    port, listen = free_port(), free_port()
    with serve(model_path, port=port, env={"GESTO_MAX_CLIENT_CONNECTIONS": "0"}) as (replica, _):
        conf = nginx_conf(tmp, listen, [port])
        proxy = subprocess.Popen([NGINX, "-c", str(conf), "-p", str(tmp), "-g", "daemon off;"],
                                 stderr=subprocess.PIPE)
        url = f"http://127.0.0.1:{listen}"
        try:
            wait_ready(url, timeout=30)
            yield url, listen, replica
        finally:
            proxy.terminate()
            proxy.wait(10)


def _still_serving(url: str) -> None:
    assert httpx.post(url + "/v1/trajectories", json=NORMAL, timeout=30).status_code == 200


def _problem(answer, status: int) -> dict:
    assert answer.status_code == status, answer.text[:300]
    assert answer.headers["content-type"].startswith(PROBLEM), answer.headers
    return answer.json()


def test_a_body_over_the_limit_is_a_413_problem_from_nginx(front):
    url, *_ = front
    answer = httpx.post(url + "/v1/trajectories", content=b"{" + b" " * 3_000_000 + b"}",
                        headers={"content-type": "application/json"}, timeout=30)
    assert _problem(answer, 413)["type"] == "urn:gesto:problem:body-too-large"
    _still_serving(url)


def test_many_bad_values_get_a_short_problem_through_nginx(front):
    url, *_ = front
    body = ('{"robot":"baxter","plane":"frontal","profile":{"dt":0.01,"speed":['
            + ",".join(['""'] * 9000) + "]}}").encode()
    answer = httpx.post(url + "/v1/trajectories", content=body,
                        headers={"content-type": "application/json"}, timeout=30)
    problem = _problem(answer, 422)
    assert len(answer.content) < 10_000 and problem["errors_omitted"] > 0
    _still_serving(url)


def test_an_answer_too_large_is_refused_through_nginx(front):
    url, *_ = front
    item = {**NORMAL, "control_rate": 1000, "format": "ros2",
            "profile": {"dt": 1.0, "speed": [0] + [0.1] * 9 + [0]}}
    answer = httpx.post(url + "/v1/trajectories/batch", json={"items": [item] * 50},
                        timeout=30)
    assert _problem(answer, 422)["type"] == "urn:gesto:problem:answer-too-large"
    _still_serving(url)


def test_a_trickled_body_is_cut_by_nginx_with_a_problem(front):
    url, port, _ = front
    s = socket.create_connection(("127.0.0.1", port))
    s.settimeout(30)
    started = time.perf_counter()
    s.sendall(b"POST /v1/trajectories HTTP/1.1\r\nHost: x\r\nContent-Type: application/json"
              b"\r\nContent-Length: 100\r\n\r\n{")
    answer = b""
    try:
        while chunk := s.recv(65536):
            answer += chunk
    except OSError:
        pass
    took = time.perf_counter() - started
    s.close()
    assert 9 < took < 20, took  # client_body_timeout 10s
    if answer:  # nginx answers 408, or just closes: either way the connection is cut
        assert answer.startswith(b"HTTP/1.1 408") and b"body-timeout" in answer, answer[:300]
    _still_serving(url)


def test_connections_past_the_per_client_cap_get_a_429_problem(front):
    url, port, _ = front
    held = []
    try:
        for _ in range(32):
            s = socket.create_connection(("127.0.0.1", port))
            s.sendall(b"POST /v1/trajectories HTTP/1.1\r\nHost: x\r\nContent-Type: "
                      b"application/json\r\nContent-Length: 100\r\n\r\n{")
            held.append(s)
        time.sleep(0.3)
        answer = httpx.get(url + "/healthz", timeout=10)
        assert _problem(answer, 429)["type"] == "urn:gesto:problem:too-many-connections"
        assert answer.headers["retry-after"] == "1"
    finally:
        for s in held:
            s.close()
    time.sleep(0.3)
    _still_serving(url)


def test_lone_surrogates_do_not_break_the_replica_for_others(front):
    """The issue's: one client sending a lone surrogate every 0.1 s cut another's success to
    6.7 % (each reset marked the replica failed)."""
    url, *_ = front
    stop, statuses = threading.Event(), []

    def other():
        with httpx.Client(base_url=url, timeout=30) as client:
            while not stop.is_set():
                statuses.append(client.post("/v1/trajectories", json=NORMAL).status_code)

    thread = threading.Thread(target=other)
    thread.start()
    text = '{"robot": "ba\\ud800xter", "plane": "frontal", "style": "careful"}'
    try:
        with httpx.Client(base_url=url, timeout=30) as client:
            for _ in range(20):
                answer = client.post("/v1/trajectories", content=text.encode(),
                                     headers={"content-type": "application/json"})
                assert answer.status_code == 422 and "\\ud800" in answer.text
                time.sleep(0.1)
    finally:
        stop.set()
        thread.join()
    assert statuses and statuses.count(200) / len(statuses) >= 0.95, statuses


def test_a_replica_redirect_keeps_the_published_port(front):
    url, port, _ = front
    answer = httpx.get(url + "/v1/robots/", follow_redirects=False, timeout=10)
    assert answer.status_code in (301, 307, 308), answer.status_code
    assert f":{port}/v1/robots" in answer.headers["location"], answer.headers["location"]


def test_metrics_are_not_public_and_method_labels_are_bounded(front):
    url, _, replica = front

    def series():
        text = httpx.get(replica + "/metrics", timeout=10).text
        return sum(line.startswith("gesto_requests_total{") for line in text.splitlines())

    before = series()
    for i in range(50):
        httpx.request(f"QQ{i}", url + "/x", timeout=10)
    assert httpx.get(url + "/metrics", timeout=10).status_code == 404
    assert series() - before <= 2
