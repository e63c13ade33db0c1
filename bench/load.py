"""Load a running gesto service: C concurrent clients for S seconds.

    .venv/bin/python -m bench.load --url http://127.0.0.1:8000 --concurrency 16 --duration 60

Reports requests per second, p50/p95/p99 latency and errors (any non-200 or transport
failure), over the whole run after ``--warmup`` seconds. With ``--pid`` it samples the CPU
time and resident memory of that process and its children every second and reports the
cores they used and the memory growth after warm-up.
Each request is a validated trajectory (one MuJoCo repetition) unless ``--body FILE`` says
otherwise; seeds vary so no two requests are the same.

Soak mode, ``--soak`` (10 minutes measured unless ``--duration`` says otherwise): the same
load, reported per ``--window`` seconds (default 60) as well: requests per second, p50 and p95
latency and resident memory in each window, and the drift, last window over first, of the p50
latency and of the memory.

    .venv/bin/python -m bench.load --url http://127.0.0.1:8000 --concurrency 4 --soak --pid PID
"""

from __future__ import annotations

import argparse
import asyncio
import contextlib
import json
import os
import statistics
import sys
import time
from pathlib import Path

import httpx

from bench.wire import AsyncWireClient

DEFAULT_BODY = {"robot": "baxter", "plane": "frontal", "style": "careful", "validate": True,
                "repetitions": 1}


def _process_tree(pid: int) -> list[int]:
    """``pid`` and all its descendants (Linux /proc)."""
    found, todo = [], [pid]
    while todo:
        current = todo.pop()
        try:
            children = Path(f"/proc/{current}/task/{current}/children").read_text().split()
        except (FileNotFoundError, ProcessLookupError):
            continue
        found.append(current)
        todo.extend(int(c) for c in children)
    return found


def rss_bytes(pid: int) -> int:
    """Resident memory of ``pid`` and all its descendants [bytes]."""
    total = 0
    for current in _process_tree(pid):
        try:
            status = Path(f"/proc/{current}/status").read_text()
            total += int(next(line.split()[1] for line in status.splitlines()
                              if line.startswith("VmRSS:"))) * 1024
        except (FileNotFoundError, StopIteration, ProcessLookupError):
            continue
    return total


def cpu_seconds(pid: int) -> float:
    """User plus system CPU time of ``pid`` and its live descendants [s]."""
    total = 0
    for current in _process_tree(pid):
        try:
            fields = Path(f"/proc/{current}/stat").read_text().rsplit(")", 1)[1].split()
        except (FileNotFoundError, ProcessLookupError):
            continue
        total += int(fields[11]) + int(fields[12])  # utime, stime (stat fields 14, 15)
    return total / os.sysconf("SC_CLK_TCK")


async def run_load(url: str, concurrency: int, duration: float, warmup: float = 0.0,
                   body: dict | None = None, path: str = "/v1/trajectories",
                   pid: int | None = None, headers: dict | None = None,
                   events: list | None = None, window: float | None = None,
                   stagger: float = 0.0, client: str = "httpx") -> dict:
    """The load run; ``events`` gets (time, status) of every request, for fault timelines.
    Client i opens its connection ``i * stagger`` seconds after the start (within the
    warm-up): clients that connect in one burst can all land on one worker of a server whose
    workers share a socket, as the first to wake accepts every pending connection.

    ``client``: ``httpx`` (``httpx.AsyncClient``, a real client's stack) or ``wire``
    (``wire.AsyncWireClient``: a few microseconds of Python a request, so that on a machine
    shared with the server the load generator takes little of the cores it measures)."""
    if client not in CLIENTS:
        raise ValueError(f"client: one of {CLIENTS}, got {client!r}")
    body = body or DEFAULT_BODY
    started = time.monotonic()
    cpu_started = time.process_time()
    stop = started + warmup + duration
    latencies: list[float] = []
    statuses: dict[str, int] = {}
    memory: list[tuple[float, int]] = []
    timeline: list[tuple[float, float]] = []  # (start since warm-up, latency) of each 200
    counter = 0

    async def client_loop(worker: int):
        nonlocal counter
        await asyncio.sleep(worker * stagger)
        async with _client(client, url, headers) as post:
            while time.monotonic() < stop:
                counter += 1
                request = {**body, "seed": (worker * 1_000_003 + counter) % 2**31}
                t0 = time.monotonic()
                try:
                    status = str(await post(path, request))
                except (httpx.HTTPError, OSError) as error:  # WireError is an OSError
                    status = type(error).__name__
                t1 = time.monotonic()
                if events is not None:
                    events.append((t1 - started, status))
                if t0 >= started + warmup:
                    statuses[status] = statuses.get(status, 0) + 1
                    if status == "200":
                        latencies.append(t1 - t0)
                        timeline.append((t0 - started - warmup, t1 - t0))

    server_cpu: list[tuple[float, float]] = []

    async def sample_memory():
        while time.monotonic() < stop:
            now = time.monotonic()
            memory.append((now - started, rss_bytes(pid)))
            if now >= started + warmup:
                server_cpu.append((now, cpu_seconds(pid)))
            await asyncio.sleep(1.0)

    tasks = [asyncio.create_task(client_loop(i)) for i in range(concurrency)]
    if pid is not None:
        tasks.append(asyncio.create_task(sample_memory()))
    await asyncio.gather(*tasks)
    measured = sum(statuses.values())
    errors = measured - statuses.get("200", 0)
    result = {
        "concurrency": concurrency,
        "duration_s": duration,
        "requests": measured,
        "errors": errors,
        "statuses": statuses,
        "rps": statuses.get("200", 0) / duration,
        # The load generator shares the machine with the server: the cores it used itself.
        "client_cpu_cores": (time.process_time() - cpu_started) / (time.monotonic() - started),
    }
    if latencies:
        q = statistics.quantiles(latencies, n=100, method="inclusive")
        result.update(p50_ms=1000 * statistics.median(latencies), p95_ms=1000 * q[94],
                      p99_ms=1000 * q[98])
    if len(server_cpu) >= 2:
        (t0, c0), (t1, c1) = server_cpu[0], server_cpu[-1]
        result["server_cpu_cores"] = (c1 - c0) / (t1 - t0)
    if memory:
        after = [m for t, m in memory if t >= warmup] or [m for _, m in memory]
        result.update(rss_start_mb=after[0] / 2**20, rss_end_mb=after[-1] / 2**20,
                      rss_max_mb=max(after) / 2**20,
                      rss_growth=(max(after) - after[0]) / after[0])
    if window:
        result["windows"] = windows(timeline, memory, warmup, duration, window)
        first, last = result["windows"][0], result["windows"][-1]
        if first.get("p50_ms") and last.get("p50_ms"):
            result["p50_drift"] = last["p50_ms"] / first["p50_ms"]
        if first.get("rss_mb") and last.get("rss_mb"):
            result["rss_drift"] = last["rss_mb"] / first["rss_mb"]
    return result


CLIENTS = ("httpx", "wire")


@contextlib.asynccontextmanager
async def _client(kind: str, url: str, headers: dict | None):
    """``post(path, body) -> status`` on one kept connection of the ``kind`` of client."""
    if kind == "wire":
        async with AsyncWireClient(url, headers) as wire:
            async def post(path: str, body: dict) -> int:
                return (await wire.post(path, body))[0]
            yield post
    else:
        async with httpx.AsyncClient(base_url=url, timeout=120.0, headers=headers) as http:
            async def post(path: str, body: dict) -> int:
                return (await http.post(path, json=body)).status_code
            yield post


def windows(timeline, memory, warmup: float, duration: float, window: float) -> list[dict]:
    """Per-window requests per second, p50/p95 latency [ms] and the last memory sample [MB]."""
    rows = []
    start = 0.0
    while start < duration - 1e-9:
        end = min(start + window, duration)
        taken = sorted(lat for t, lat in timeline if start <= t < end)
        row = {"from_s": start, "to_s": end, "requests": len(taken),
               "rps": len(taken) / (end - start)}
        if taken:
            row["p50_ms"] = 1000 * taken[len(taken) // 2]
            row["p95_ms"] = 1000 * taken[min(len(taken) - 1, int(0.95 * len(taken)))]
        samples = [m for t, m in memory if warmup + start <= t < warmup + end]
        if samples:
            row["rss_mb"] = samples[-1] / 2**20
        rows.append(row)
        start = end
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--url", required=True)
    parser.add_argument("--concurrency", type=int, default=16)
    parser.add_argument("--duration", type=float, default=60.0, help="measured seconds")
    parser.add_argument("--warmup", type=float, default=10.0, help="unmeasured seconds first")
    parser.add_argument("--body", type=Path, default=None, help="JSON request body")
    parser.add_argument("--path", default="/v1/trajectories")
    parser.add_argument("--pid", type=int, default=None, help="server process to watch")
    parser.add_argument("--api-key", default=None)
    parser.add_argument("--soak", action="store_true",
                        help="report per window and the drift (10 minutes unless --duration)")
    parser.add_argument("--window", type=float, default=60.0, help="soak window [s]")
    parser.add_argument("--client", choices=CLIENTS, default="httpx",
                        help="httpx, or wire: a bare client that leaves the cores to the server")
    args = parser.parse_args()
    if args.soak and "--duration" not in sys.argv:
        args.duration = 600.0
    body = json.loads(args.body.read_text()) if args.body else None
    headers = {"Authorization": f"Bearer {args.api_key}"} if args.api_key else None
    result = asyncio.run(run_load(args.url, args.concurrency, args.duration, args.warmup, body,
                                  args.path, args.pid, headers,
                                  window=args.window if args.soak else None,
                                  client=args.client))
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
