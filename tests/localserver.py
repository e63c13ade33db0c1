"""A real `gesto serve` process on a free local port: for the tests and benches that need a
live server (generated client, fuzzing, load-balanced topology, load runs)."""

from __future__ import annotations

import os
import socket
import subprocess
import sys
import tempfile
import time
from contextlib import contextmanager
from pathlib import Path

import httpx


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_ready(url: str, timeout: float = 90.0, process: subprocess.Popen | None = None):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if process is not None and process.poll() is not None:
            raise RuntimeError(f"server exited with {process.returncode}")
        try:
            if httpx.get(f"{url}/readyz", timeout=2.0).status_code == 200:
                return
        except httpx.HTTPError:
            pass
        time.sleep(0.2)
    raise TimeoutError(f"{url} not ready after {timeout} s")


@contextmanager
def serve(model_path: Path, port: int | None = None, workers: int = 1, env: dict | None = None,
          log: Path | None = None, log_level: str = "warning"):
    """``gesto serve`` in a subprocess; yields its base URL once every worker is ready, stops
    it afterwards.

    With several workers, one answering /readyz is not enough: a client that opens its
    keep-alive connections while another worker is still loading sends everything to the
    first (a load run then measures one worker). So the workers log at info level, and the
    server counts as ready when each has logged that its resources are loaded (to ``log``,
    or a temporary file)."""
    port = port or free_port()
    several = workers > 1
    if several:
        log_level = "info"
    environment = {**os.environ, "GESTO_MODEL_PATH": str(model_path),
                   "GESTO_LOG_LEVEL": log_level, **(env or {})}
    scratch = None
    if several and log is None:
        scratch = tempfile.NamedTemporaryFile("w", suffix=".log", delete=False)  # noqa: SIM115
        log = Path(scratch.name)
        scratch.close()
    output = open(log, "w") if log else subprocess.DEVNULL  # noqa: SIM115
    process = subprocess.Popen(
        [sys.executable, "-m", "gesto.cli", "serve", "--port", str(port),
         "--workers", str(workers)],
        env=environment, stdout=output, stderr=subprocess.STDOUT,
        cwd=Path(__file__).parents[1])
    url = f"http://127.0.0.1:{port}"
    try:
        wait_ready(url, process=process)
        if several:
            from gesto.service.resources import LOADED

            _wait_logged(log, LOADED, workers, process)
        yield url, process
    finally:
        process.terminate()
        try:
            process.wait(10)
        except subprocess.TimeoutExpired:
            process.kill()
        if log:
            output.close()
        if scratch is not None:
            os.unlink(scratch.name)


def _wait_logged(log: Path, text: str, count: int, process: subprocess.Popen,
                 timeout: float = 90.0) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if process.poll() is not None:
            raise RuntimeError(f"server exited with {process.returncode}")
        if log.read_text(errors="replace").count(text) >= count:
            return
        time.sleep(0.2)
    raise TimeoutError(f"fewer than {count} workers logged {text!r} after {timeout} s")


PROXY = Path(__file__).parents[1] / "deploy" / "nginx" / "gesto-proxy.conf"
SERVER = Path(__file__).parents[1] / "deploy" / "nginx" / "gesto-server.conf"


def nginx_conf(tmp: Path, listen: int, upstreams: list[int]) -> Path:
    """An nginx config balancing ``upstreams`` (local ports) behind ``listen``, with the
    deployment's own proxy settings (deploy/nginx/gesto-proxy.conf) and all files in ``tmp``."""
    servers = "\n".join(f"        server 127.0.0.1:{p} max_fails=1 fail_timeout=2s;"
                        for p in upstreams)
    user = "user root;" if os.geteuid() == 0 else ""
    conf = tmp / "nginx.conf"
    conf.write_text(f"""
{user}
worker_processes 1;
pid {tmp}/nginx.pid;
error_log {tmp}/error.log warn;
events {{ worker_connections 256; }}
http {{
    map $http_x_request_id $request_id_out {{ default $http_x_request_id; "" $request_id; }}
    log_format upstream '$request_method $uri $status $upstream_addr';
    access_log {tmp}/access.log upstream;
    limit_conn_zone $binary_remote_addr zone=per_client:1m;
    client_body_temp_path {tmp}/body;
    proxy_temp_path {tmp}/proxy;
    fastcgi_temp_path {tmp}/fastcgi;
    uwsgi_temp_path {tmp}/uwsgi;
    scgi_temp_path {tmp}/scgi;
    upstream gesto {{
{servers}
        keepalive 8;
    }}
    server {{
        listen 127.0.0.1:{listen};
        include {SERVER};
        location / {{
            proxy_pass http://gesto;
            include {PROXY};
        }}
    }}
}}
""")
    return conf
