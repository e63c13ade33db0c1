"""Every resource a request can reach has a limit: a real ``gesto serve`` process against the
reproductions of issue 36. Each gets a small, fast problem+json answer, /healthz answers
within a second throughout, the server's memory stays within 200 MB of idle, and a normal
client beside an attack gets at least 95 % of its requests answered 200."""

from __future__ import annotations

import concurrent.futures
import json
import os
import socket
import threading
import time
from pathlib import Path

import httpx
import pytest

from tests.localserver import serve

pytestmark = pytest.mark.slow
BODY_TIMEOUT = 2.0
CLIENT_CAP = 16
ENV = {"GESTO_BODY_TIMEOUT": str(BODY_TIMEOUT), "GESTO_MAX_CLIENT_CONNECTIONS": str(CLIENT_CAP),
       "GESTO_MAX_CONNECTIONS": "96", "GESTO_REQUEST_TIMEOUT": "20"}
NORMAL = {"robot": "ur5e", "plane": "frontal", "validate": False,
          "profile": {"dt": 0.1, "speed": [0.0, 0.2, 0.3, 0.2, 0.0]}}
JSON = {"content-type": "application/json"}


def rss_mb(pid: int) -> float:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    raise RuntimeError("no VmRSS")


@pytest.fixture(scope="module")
def server(model_path):
    with serve(model_path, env=ENV) as (url, process):
        with httpx.Client(base_url=url, timeout=30) as client:
            assert client.post("/v1/trajectories", json=NORMAL).status_code == 200  # warm
        yield url, process


class Watch:
    """/healthz and a normal client, polled from beside an attack: the slowest health answer,
    the normal client's share of 200s, and the server's largest memory."""

    def __init__(self, url: str, process, source: str = "127.0.0.1"):
        self.url, self.pid, self.source = url, process.pid, source
        self.health, self.statuses, self.memory = [], [], [rss_mb(process.pid)]
        self.idle = self.memory[0]
        self._stop = threading.Event()

    def __enter__(self):
        self._threads = [threading.Thread(target=self._health), threading.Thread(
            target=self._normal)]
        for thread in self._threads:
            thread.start()
        return self

    def __exit__(self, *_):
        deadline = time.monotonic() + 10  # a fast attack: let both have a look at least once
        while (not self.health or not self.statuses) and time.monotonic() < deadline:
            time.sleep(0.05)
        self._stop.set()
        for thread in self._threads:
            thread.join()

    def _health(self):
        with httpx.Client(base_url=self.url, timeout=10) as client:
            while not self._stop.is_set():
                started = time.perf_counter()
                try:
                    client.get("/healthz")
                    self.health.append(time.perf_counter() - started)
                except httpx.HTTPError:
                    self.health.append(float("inf"))
                self.memory.append(rss_mb(self.pid))
                time.sleep(0.1)

    def _normal(self):
        """A new connection for each request, as a client without keep-alive makes."""
        while not self._stop.is_set():
            try:
                self.statuses.append(httpx.post(self.url + "/v1/trajectories", json=NORMAL,
                                                timeout=30).status_code)
            except httpx.HTTPError:
                self.statuses.append(0)
            time.sleep(0.05)

    def check(self):
        assert self.health and max(self.health) < 1.0, max(self.health)
        assert max(self.memory) - self.idle < 200, (self.idle, max(self.memory))
        ok = sum(s == 200 for s in self.statuses) / max(len(self.statuses), 1)
        assert self.statuses and ok >= 0.95, (ok, sorted(set(self.statuses)))


def _post(url: str, body: bytes, path: str = "/v1/trajectories", **headers):
    started = time.perf_counter()
    answer = httpx.post(url + path, content=body, headers={**JSON, **headers}, timeout=60)
    return answer, time.perf_counter() - started


def _small_problem(answer, took: float, status: int, limit: int = 10_000):
    assert answer.status_code == status, answer.text[:300]
    assert answer.headers["content-type"].startswith("application/problem+json")
    assert len(answer.content) < limit and took < 2.0, (len(answer.content), took)
    answer.content.decode("utf-8")  # strict UTF-8
    return answer.json()


def test_a_body_of_many_bad_values_gets_a_short_problem(server):
    url, process = server
    with Watch(url, process) as watch:
        for count in (9_000, 660_000):
            body = ('{"robot":"baxter","plane":"frontal","profile":{"dt":0.01,"speed":['
                    + ",".join(['""'] * count) + "]}}").encode()
            problem = _small_problem(*_post(url, body), 422)
            assert len(problem["errors"]) <= 20
        rows = json.dumps({"robot": "baxter", "positions": [[""]] * 60_000}).encode()
        _small_problem(*_post(url, rows, "/v1/playground/frames"), 422)
    watch.check()


def test_an_answer_too_large_is_refused_before_it_is_computed(server):
    url, process = server
    item = {**NORMAL, "control_rate": 1000, "format": "ros2",
            "profile": {"dt": 1.0, "speed": [0] + [0.1] * 9 + [0]}}
    with Watch(url, process) as watch:
        answer, took = _post(url, json.dumps({"items": [item] * 50}).encode(),
                             "/v1/trajectories/batch")
        problem = _small_problem(answer, took, 422)
        assert problem["type"] == "urn:gesto:problem:answer-too-large"
    watch.check()


def _trickle(url: str, source: str, stop: threading.Event):
    """Connections from ``source``, one after the other until ``stop``: each declares a 1 MB
    body and sends a byte of it every 0.5 s, and is opened again as soon as the server cuts
    it."""
    host, port = url.removeprefix("http://").split(":")
    while not stop.is_set():
        s = socket.socket()
        s.bind((source, 0))
        s.settimeout(5)
        try:
            s.connect((host, int(port)))
            s.sendall(b"POST /v1/trajectories HTTP/1.1\r\nHost: x\r\nContent-Type: "
                      b"application/json\r\nContent-Length: 1000000\r\n\r\n")
            while not stop.is_set():
                s.sendall(b" ")
                stop.wait(0.5)
        except OSError:
            stop.wait(0.05)  # cut by the server, as it should: at it again
        finally:
            s.close()


def test_slow_bodies_from_one_address_do_not_lock_out_another(server):
    """As many connections from one address as the server takes in all but the two of the
    watch (the issue's 255 of 256), opened one after the other, trickling bodies and
    reconnecting whenever cut: that address gets GESTO_MAX_CLIENT_CONNECTIONS of them, and a
    normal client at another address is served throughout (without the cap, every one of its
    requests meets the cap, and gets a 503)."""
    url, process = server
    stop, answers = threading.Event(), []
    with Watch(url, process) as watch:
        attackers = [threading.Thread(target=_trickle, args=(url, "127.0.0.2", stop))
                     for _ in range(int(ENV["GESTO_MAX_CONNECTIONS"]) - 2)]
        for thread in attackers:
            thread.start()
            time.sleep(0.01)
        time.sleep(0.5)
        # The attacker's own requests, past its cap: answered 503 at once, as problems.
        host, port = url.removeprefix("http://").split(":")
        for _ in range(3):
            s = socket.create_connection((host, int(port)), source_address=("127.0.0.2", 0))
            s.sendall(b"GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n")
            answers.append(s.recv(4096))
            s.close()
        time.sleep(2 * BODY_TIMEOUT + 2)
        stop.set()
        for thread in attackers:
            thread.join()
    watch.check()
    assert all(a.startswith(b"HTTP/1.1 503") and b"application/problem+json" in a
               and b"retry-after: 1" in a.lower() and b"GESTO_MAX_CLIENT_CONNECTIONS" in a
               for a in answers), answers


def test_a_trickled_body_is_answered_408_within_the_body_timeout(server):
    url, _ = server
    host, port = url.removeprefix("http://").split(":")
    s = socket.create_connection((host, int(port)), source_address=("127.0.0.3", 0))
    s.settimeout(BODY_TIMEOUT + 5)
    started = time.perf_counter()
    s.sendall(b"POST /v1/trajectories HTTP/1.1\r\nHost: x\r\nContent-Type: application/json"
              b"\r\nContent-Length: 100\r\n\r\n{")
    answer = s.recv(65536)
    took = time.perf_counter() - started
    s.close()
    assert answer.startswith(b"HTTP/1.1 408") and b"GESTO_BODY_TIMEOUT" in answer
    assert BODY_TIMEOUT - 0.5 < took < BODY_TIMEOUT + 2


def test_the_connection_cap_answers_a_problem_with_retry_after(model_path):
    env = {**ENV, "GESTO_MAX_CONNECTIONS": "8", "GESTO_MAX_CLIENT_CONNECTIONS": "0"}
    with serve(model_path, env=env) as (url, _):
        host, port = url.removeprefix("http://").split(":")
        held = [socket.create_connection((host, int(port))) for _ in range(8)]
        try:
            s = socket.create_connection((host, int(port)))
            s.sendall(b"GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n")
            answer = s.recv(4096)
            s.close()
        finally:
            for h in held:
                h.close()
    assert answer.startswith(b"HTTP/1.1 503"), answer
    assert b"application/problem+json" in answer and b"retry-after: 1" in answer.lower()
    assert b"GESTO_MAX_CONNECTIONS" in answer


@pytest.mark.parametrize("text", [
    '{"robot": "ba\\ud800xter", "plane": "frontal", "style": "careful"}',
    '{"robot": "baxter", "plane": "frontal", "style": "careful", "\\udfff": 1}',
])
def test_a_lone_surrogate_is_a_422_in_valid_utf8_and_the_connection_lives(server, text):
    url, _ = server
    with httpx.Client(base_url=url, timeout=30) as client:
        answer = client.post("/v1/trajectories", content=text.encode(), headers=JSON)
        assert answer.status_code in (404, 422), answer.text
        assert "\\ud800" in answer.content.decode("utf-8") or \
            "\\udfff" in answer.content.decode("utf-8")
        # The same kept-alive connection answers the next request.
        assert client.post("/v1/trajectories", json=NORMAL).status_code == 200


def test_request_methods_do_not_make_metric_series(server):
    url, _ = server

    def series():
        text = httpx.get(url + "/metrics").text
        return sum(line.startswith("gesto_requests_total{") for line in text.splitlines())

    before = series()
    for i in range(200):
        httpx.request(f"QQ{i}", url + "/x")
    assert series() - before <= 2


@pytest.mark.parametrize(("body", "words"), [
    ('{"robot": "baxter", "seed": ' + "9" * 5000 + "}", "line 1, column 29 (character 28): "
                                                       "an integer of 5000 digits"),
    ('{"robot": ' + "[" * 100_000 + "]" * 100_000 + "}", "nested"),
])
def test_json_python_cannot_read_is_placed(server, body, words):
    problem = _small_problem(*_post(server[0], body.encode()), 400)
    assert words in problem["detail"], problem["detail"]


@pytest.mark.parametrize("field", [{"seed": "7"}, {"validate": "yes"}, {"repetitions": True},
                                   {"control_rate": "100"}])
def test_values_of_another_type_than_the_spec_says_are_refused(server, field):
    answer, took = _post(server[0], json.dumps({**NORMAL, **field}).encode())
    problem = _small_problem(answer, took, 422)
    assert next(iter(field)) in problem["detail"]


def test_a_repeated_api_key_header_is_refused(model_path):
    with serve(model_path, env={"GESTO_API_KEYS": "k1,k2"}) as (url, _):
        headers = [("X-API-Key", "k1"), ("X-API-Key", "k2")]
        answer = httpx.get(url + "/v1/robots", headers=headers)
        assert answer.status_code == 401 and "one x-api-key header" in answer.json()["detail"]
        assert httpx.get(url + "/v1/robots", headers={"X-API-Key": "k2"}).status_code == 200


def test_one_bad_robot_file_leaves_every_other_robot_served(model_path, tmp_path):
    folder = tmp_path / "robots"
    folder.mkdir()
    (folder / "latin.yaml").write_bytes(b"name: caf\xe9\n")
    os.symlink(folder / "loop.yaml", folder / "loop.yaml")
    (folder / "dir.yaml").mkdir()
    os.mkfifo(folder / "fifo.yaml")
    os.symlink("/dev/zero", folder / "zero.yaml")
    bomb = ['a0: &a0 ["x", "x", "x", "x", "x", "x", "x", "x", "x"]'] + [
        f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 9) + "]" for i in range(1, 10)]
    (folder / "bomb.yaml").write_text("\n".join(bomb) + "\n")
    started = time.perf_counter()
    with serve(model_path, env={"GESTO_ROBOTS_DIR": str(folder)}) as (url, process):
        ready = httpx.get(url + "/readyz").json()
        took = time.perf_counter() - started
        memory = rss_mb(process.pid)
    assert ready["status"] == "ready" and ready["robots"] == ["baxter", "icub", "panda", "ur5e"]
    listed = {Path(p["file"]).name for p in ready["spec_problems"]}
    assert listed == {"latin.yaml", "loop.yaml", "dir.yaml", "fifo.yaml", "zero.yaml",
                      "bomb.yaml"}
    assert took < 60 and memory < 1500


def test_a_batch_of_slow_clients_is_bounded_too(server):
    """Many normal clients at once are answered or refused quickly, never hung."""
    url, _ = server

    def one(_):
        try:
            return httpx.post(url + "/v1/trajectories", json=NORMAL, timeout=30).status_code
        except httpx.HTTPError:
            return 0

    with concurrent.futures.ThreadPoolExecutor(12) as pool:
        statuses = list(pool.map(one, range(48)))
    assert set(statuses) <= {200, 503} and statuses.count(200) >= 24, statuses
