"""Deployment: the compose file's structure, and the same topology from local processes (two
`gesto serve` instances behind Debian's nginx), surviving the loss of one instance."""

import os
import shutil
import signal
import subprocess
import time
from pathlib import Path

import httpx
import pytest
import yaml

from tests.localserver import free_port, nginx_conf, serve, wait_ready

ROOT = Path(__file__).parents[2]
PROXY = ROOT / "deploy" / "nginx" / "gesto-proxy.conf"
REQUEST = {"robot": "baxter", "plane": "frontal", "style": "careful", "validate": False}


def test_compose_file_structure():
    compose = yaml.safe_load((ROOT / "docker-compose.yml").read_text())
    api, lb = compose["services"]["api"], compose["services"]["lb"]
    assert api["build"] == "." and api["deploy"]["replicas"] >= 2
    assert api["restart"] == "unless-stopped" and lb["restart"] == "unless-stopped"
    assert "/readyz" in " ".join(api["healthcheck"]["test"])
    assert lb["depends_on"]["api"]["condition"] == "service_healthy"
    assert "/healthz" in " ".join(lb["healthcheck"]["test"])
    mounts = {v.split(":")[0] for v in lb["volumes"]}
    assert mounts == {"./deploy/nginx/nginx.conf", "./deploy/nginx/gesto-proxy.conf",
                      "./deploy/nginx/gesto-server.conf"}
    for mount in mounts:
        assert (ROOT / mount).is_file()
    nginx = (ROOT / "deploy" / "nginx" / "nginx.conf").read_text()
    assert "server api:8000 resolve" in nginx and "resolver 127.0.0.11" in nginx
    assert "include /etc/nginx/gesto-proxy.conf" in nginx
    assert "include /etc/nginx/gesto-server.conf" in nginx
    # Retries only what no replica computed: never a timeout or a 504 (issue 13, item 3).
    retry = next(line for line in PROXY.read_text().splitlines()
                 if line.startswith("proxy_next_upstream "))
    assert retry.split()[1:] == ["error", "http_502", "http_503", "non_idempotent;"]
    # API keys are required by the compose deployment (issue 13, item 10).
    assert ":?" in api["environment"]["GESTO_API_KEYS"]
    dockerfile = (ROOT / "Dockerfile").read_text()
    assert "USER gesto" in dockerfile and "HEALTHCHECK" in dockerfile
    assert "--require-hashes --no-deps -r requirements-serve.lock" in dockerfile
    assert "--extra-index-url https://download.pytorch.org/whl/cpu" in dockerfile
    if shutil.which("docker") and subprocess.run(["docker", "compose", "version"],
                                                 capture_output=True).returncode == 0:
        subprocess.run(["docker", "compose", "config", "--quiet"], cwd=ROOT, check=True,
                       env={**os.environ, "GESTO_API_KEYS": "test-key"})


@pytest.mark.skipif(shutil.which("nginx") is None and not Path("/usr/sbin/nginx").exists(),
                    reason="nginx is not installed (make test installs Debian's package)")
def test_local_topology_survives_killing_one_instance(model_path, tmp_path):
    nginx = shutil.which("nginx") or "/usr/sbin/nginx"
    ports = [free_port(), free_port()]
    front = free_port()
    with serve(model_path, port=ports[0]) as (_, first), \
            serve(model_path, port=ports[1]) as (second_url, second):
        conf = nginx_conf(tmp_path, front, ports)
        proxy = subprocess.Popen([nginx, "-c", str(conf), "-p", str(tmp_path), "-g",
                                  "daemon off;"], stderr=subprocess.PIPE)
        url = f"http://127.0.0.1:{front}"
        try:
            wait_ready(url, timeout=20)
            log = tmp_path / "access.log"
            with httpx.Client(base_url=url, timeout=60) as client:
                for _ in range(6):
                    response = client.post("/v1/trajectories", json=REQUEST,
                                           headers={"X-Request-ID": "topo"})
                    assert response.status_code == 200, response.text
                    assert response.headers["x-request-id"] == "topo"
                # Round robin: both instances answered.
                assert all(f":{p}" in log.read_text() for p in ports)
                # One replica dies; every request still succeeds, retried on the other.
                first.send_signal(signal.SIGKILL)
                first.wait(10)
                for _ in range(6):
                    assert client.post("/v1/trajectories", json=REQUEST).status_code == 200
                # It comes back and takes requests again.
                with serve(model_path, port=ports[0]):
                    time.sleep(2.5)  # past fail_timeout: nginx tries the restarted one again
                    seen = len(log.read_text().splitlines())
                    for _ in range(6):
                        assert client.post("/v1/trajectories", json=REQUEST).status_code == 200
                    after = log.read_text().splitlines()[seen:]
                    assert any(f"200 127.0.0.1:{ports[0]}" in line for line in after), after
            lines = log.read_text().splitlines()
            assert sum(" /v1/trajectories 200 " in line for line in lines) >= 18
            assert second.poll() is None and second_url
        finally:
            proxy.terminate()
            proxy.wait(10)


HEAVY = {"robot": "baxter", "plane": "frontal", "style": "careful", "validate": True,
         "repetitions": 20}
NGINX = shutil.which("nginx") or "/usr/sbin/nginx"
needs_nginx = pytest.mark.skipif(not Path(NGINX).exists(),
                                 reason="nginx is not installed (make test installs it)")


def _balanced(tmp_path, ports):
    front = free_port()
    conf = nginx_conf(tmp_path, front, ports)
    proxy = subprocess.Popen([NGINX, "-c", str(conf), "-p", str(tmp_path), "-g",
                              "daemon off;"], stderr=subprocess.PIPE)
    url = f"http://127.0.0.1:{front}"
    wait_ready(url, timeout=20)
    return proxy, url


def _in_parallel(url, bodies, timeout=90.0):
    from concurrent.futures import ThreadPoolExecutor

    def post(body):
        with httpx.Client(base_url=url, timeout=timeout) as client:
            started = time.monotonic()
            response = client.post("/v1/trajectories", json=body)
            return response, time.monotonic() - started

    with ThreadPoolExecutor(len(bodies)) as pool:
        return list(pool.map(post, bodies))


def _wait_computing(replica, timeout=20.0):
    """Returns once the replica handles a request besides the /metrics call asking it."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        metrics = httpx.get(f"{replica}/metrics", timeout=5).text
        line = next(line for line in metrics.splitlines()
                    if line.startswith("gesto_in_flight_requests"))
        if float(line.split()[-1]) > 1:
            return
        time.sleep(0.005)
    raise AssertionError(f"{replica} took no request in {timeout} s")


@needs_nginx
def test_killing_a_replica_mid_request_fails_no_request(model_path, tmp_path):
    """Requests in flight on a replica that dies are retried on the other (nginx `error`)."""
    ports = [free_port(), free_port()]
    with serve(model_path, port=ports[0]) as (_, first), serve(model_path, port=ports[1]):
        proxy, url = _balanced(tmp_path, ports)
        try:
            from concurrent.futures import ThreadPoolExecutor

            # The balancer keeps the operations' endpoints off its public side.
            assert httpx.get(f"{url}/metrics", timeout=10).status_code == 404
            assert httpx.get(f"{url}/docs", timeout=10).status_code == 404
            assert httpx.get(f"{url}/openapi.json", timeout=10).status_code == 200
            with ThreadPoolExecutor(1) as pool:
                answers = pool.submit(_in_parallel, url, [HEAVY] * 6)
                # Killed while it computes, before any of its answers can have begun (one
                # takes 0.27 s alone): a response already being sent cannot be retried by any
                # balancer, since the client has its headers. A fixed sleep once hit that.
                _wait_computing(f"http://127.0.0.1:{ports[0]}")
                first.send_signal(signal.SIGKILL)
                results = answers.result()
            assert [r.status_code for r, _ in results] == [200] * 6
            log = (tmp_path / "access.log").read_text()
            assert f":{ports[0]}" in log  # the dead replica had taken requests
        finally:
            proxy.terminate()
            proxy.wait(10)


@needs_nginx
def test_a_saturated_replica_answers_503_and_recovers(model_path, tmp_path):
    """One computation running and one queued per replica: the rest get 503 with Retry-After
    at once (never another 5xx, never a hang), and latency is back to normal within 5 s."""
    ports = [free_port(), free_port()]
    env = {"GESTO_COMPUTE_THREADS": "1", "GESTO_COMPUTE_QUEUE": "1"}
    with serve(model_path, port=ports[0], env=env), serve(model_path, port=ports[1], env=env):
        proxy, url = _balanced(tmp_path, ports)
        try:
            light = {**HEAVY, "validate": False}
            with httpx.Client(base_url=url, timeout=30) as client:
                client.post("/v1/trajectories", json=light)
                started = time.monotonic()
                assert client.post("/v1/trajectories", json=light).status_code == 200
                baseline = time.monotonic() - started
            results = _in_parallel(url, [HEAVY] * 12)
            statuses = [r.status_code for r, _ in results]
            assert set(statuses) <= {200, 503}, statuses
            assert statuses.count(503) >= 4 and statuses.count(200) >= 2, statuses
            for response, seconds in results:
                if response.status_code == 503:
                    assert response.headers["retry-after"] == "1"
                    assert response.json()["type"] == "urn:gesto:problem:busy"
                    assert seconds < 5.0, f"a 503 took {seconds:.1f} s"
            time.sleep(2.5)  # past the test balancer's fail_timeout (2 s)
            with httpx.Client(base_url=url, timeout=30) as client:
                deadline = time.monotonic() + 5.0
                while True:
                    started = time.monotonic()
                    response = client.post("/v1/trajectories", json=light)
                    seconds = time.monotonic() - started
                    if response.status_code == 200 and seconds <= 3 * baseline + 0.1:
                        break
                    assert time.monotonic() < deadline, \
                        f"still {seconds:.2f} s (baseline {baseline:.2f} s) after 5 s"
        finally:
            proxy.terminate()
            proxy.wait(10)


@pytest.mark.parametrize("path", ["/healthz", "/openapi.json"])
def test_a_responses_head_and_body_leave_in_one_event_loop_step(settings, path):
    """A replica killed between writing a response's head and its body leaves nginx with a
    started response it cannot retry: the client's connection is cut (most likely what failed
    one request of 1875 in `bench/scale_bench.py`'s kill run, 2026-12-18). So nothing may run on
    the event loop between the two sends: a callback scheduled at the head must not have run
    when the body comes. (Starlette's BaseHTTPMiddleware streams the body through a task and
    yielded there.)"""
    import asyncio

    from gesto.service.app import create_app

    app = create_app(settings)
    order: list[str] = []

    async def main():
        loop = asyncio.get_running_loop()

        async def receive():
            return {"type": "http.request", "body": b"", "more_body": False}

        async def send(message):
            if message["type"] == "http.response.start":
                order.append("head")
                loop.call_soon(order.append, "loop ran")
            elif message["type"] == "http.response.body":
                order.append("body")

        scope = {"type": "http", "asgi": {"version": "3.0"}, "http_version": "1.1",
                 "method": "GET", "scheme": "http", "path": path, "raw_path": path.encode(),
                 "query_string": b"", "root_path": "", "headers": [(b"host", b"test")],
                 "client": ("127.0.0.1", 1), "server": ("127.0.0.1", 80), "state": {}}
        await app(scope, receive, send)
        await asyncio.sleep(0)

    asyncio.run(main())
    assert order[:2] == ["head", "body"], order


def _written(settings, *chunks: bytes) -> list[bytes]:
    """What the service's HTTP protocol writes to its transport for the request ``chunks``
    (received one after the other), empty writes left out."""
    import asyncio

    from uvicorn.config import Config
    from uvicorn.server import ServerState

    from gesto.service.app import create_app
    from gesto.service.protocol import GestoH11Protocol

    class Transport(asyncio.Transport):
        def __init__(self):
            super().__init__()
            self.writes, self.closing = [], False

        def write(self, data):
            self.writes.append(bytes(data))

        def is_closing(self):
            return self.closing

        def close(self):
            self.closing = True

        def get_extra_info(self, name, default=None):
            return {"peername": ("127.0.0.1", 5), "sockname": ("127.0.0.1", 80)}.get(name,
                                                                                       default)

        def pause_reading(self):
            pass

        def resume_reading(self):
            pass

    async def main():
        config = Config(app=create_app(settings), http=GestoH11Protocol, lifespan="off")
        config.load()
        protocol = GestoH11Protocol(config=config, server_state=ServerState(),
                                            app_state={})
        transport = Transport()
        protocol.connection_made(transport)
        for chunk in chunks:
            protocol.data_received(chunk)
            for _ in range(200):  # until the app has answered what it has
                await asyncio.sleep(0.005)
                if protocol.cycle is None or protocol.cycle.response_complete \
                        or transport.writes:
                    break
        for _ in range(200):
            if protocol.cycle is None or protocol.cycle.response_complete:
                break
            await asyncio.sleep(0.005)
        return [w for w in transport.writes if w]

    return asyncio.run(main())


def test_a_response_leaves_in_one_write(settings):
    """Head and body in one write: a replica killed between the two would hand nginx a started
    response it cannot retry (``service.protocol.OneWritePerResponse``)."""
    writes = _written(settings, b"GET /healthz HTTP/1.1\r\nHost: test\r\n\r\n")
    assert len(writes) == 1, writes
    assert writes[0].startswith(b"HTTP/1.1 200 ") and writes[0].endswith(b'{"status":"ok"}')


def test_100_continue_is_not_held_back(settings):
    """An interim 100 Continue goes out at once (the client sends its body only then), and
    the final answer still leaves in one write."""
    head = (b"POST /healthz HTTP/1.1\r\nHost: test\r\nContent-Type: application/json\r\n"
            b"Content-Length: 2\r\nExpect: 100-continue\r\n\r\n")
    writes = _written(settings, head, b"{}")
    assert writes[0] == b"HTTP/1.1 100 Continue\r\n\r\n", writes
    assert len(writes) == 2 and writes[1].startswith(b"HTTP/1.1 405 "), writes
    assert writes[1].endswith(b"}")
