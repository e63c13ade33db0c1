"""HTTP overhead: end-to-end latency of a validated trajectory request against the service's
own work for it in process (``pipeline.run`` and the document, with the same resources:
both legibility judges) [target: at most 1.2x], and the response size at 100 Hz [target: under
200 kB]. Measured in one run, interleaved seed by seed, medians.

Three clients, because on this 2-core machine the client's own Python is part of what it
times: ``wire`` (``bench/wire.py``: one kept connection, a few microseconds of Python, so the
server and the socket), ``httpx_kept`` (one ``httpx.Client`` for every request, as a batch
script or a generated client keeps one) and ``httpx_new_connection`` (a new client and
connection for every request: what this bench measured until 2026-12-18), each with the
client's own CPU time a request (``client_cpu_*_ms``).
``plan_one_judge_ms`` is ``planning.plan`` with one judge, for reference (the second judge is
work the service does, not HTTP's).

    .venv/bin/python -m bench.service_bench [--runs 30] [--model PATH]
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from pathlib import Path

import httpx

from bench.wire import WireClient
from gesto import planning, robots
from gesto.generative import CarefulnessClassifier, Sampler
from gesto.generative.checkpoint import DEFAULT_CHECKPOINT
from gesto.service import pipeline
from gesto.service.document import document
from gesto.service.resources import load_resources
from gesto.service.schemas import TrajectoryRequest
from gesto.service.settings import Settings
from tests.localserver import serve

CASES = [
    {"robot": "baxter", "plane": "frontal", "style": "careful"},
    {"robot": "icub", "plane": "oblique", "style": "not_careful"},
    {"robot": "panda", "plane": "oblique", "style": "not_careful"},
    {"robot": "ur5e", "plane": "frontal", "style": "careful"},
]


def in_process(resources, case: dict, seeds: list[int]) -> list[float]:
    """The service's own work for each request, in this process: the same resources (both
    legibility judges), ``pipeline.run`` and the document, without HTTP and JSON."""
    times = []
    for seed in seeds:
        started = time.perf_counter()
        request = TrajectoryRequest(**case, seed=seed)
        document(pipeline.run(resources, request.pipeline_request()))
        times.append(time.perf_counter() - started)
    return times


def plain_plan(model: Path, case: dict, seeds: list[int]) -> list[float]:
    """``planning.plan`` with one judge, as a Python caller would call it (for reference)."""
    sampler = Sampler.load(model)
    classify = CarefulnessClassifier.load(model).predict_proba
    robot = robots.get_robot(case["robot"])
    times = []
    for seed in seeds:
        started = time.perf_counter()
        profile = sampler.sample(case["style"], 1, seed)[0]
        planning.plan(robot, case["plane"], profile, validate=True, repetitions=1, seed=seed,
                      classifier=classify, style=profile.style)
        times.append(time.perf_counter() - started)
    return times


def timed_post(post, case: dict, seed: int, prepare=None) -> tuple[float, float, int]:
    """Seconds, this process's CPU seconds (the client's own: the server is another process)
    and response bytes of one request through ``post(path, body) -> (status, content)``,
    after ``prepare()`` if given (not timed); anything but 200 fails the bench."""
    if prepare is not None:
        prepare()
    cpu, started = time.process_time(), time.perf_counter()
    status, content = post("/v1/trajectories", {**case, "seed": seed})
    took, cpu = time.perf_counter() - started, time.process_time() - cpu
    if status != 200:
        raise RuntimeError(f"{case} seed {seed}: HTTP {status}: {content[:200]!r}")
    return took, cpu, len(content)


def httpx_post(client: httpx.Client):
    def post(path: str, body: dict) -> tuple[int, bytes]:
        response = client.post(path, json=body)
        return response.status_code, response.content
    return post


class NewConnection:
    """A new httpx client, so a new connection, for each request. The client is made in
    ``prepare``, before the timer starts (its SSL context alone takes milliseconds), as this
    bench always did; the connection is opened within the request."""

    def __init__(self, url: str):
        self.url, self.client = url, None

    def prepare(self) -> None:
        self.client = httpx.Client(base_url=self.url, timeout=60)

    def post(self, path: str, body: dict) -> tuple[int, bytes]:
        with self.client as client:
            response = client.post(path, json=body)
        return response.status_code, response.content


CLIENTS = ("wire", "httpx_kept", "httpx_new_connection")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--runs", type=int, default=30)
    parser.add_argument("--model", type=Path, default=DEFAULT_CHECKPOINT)
    args = parser.parse_args()
    seeds = list(range(args.runs))
    report = []
    resources = load_resources(Settings(model_path=args.model))
    with serve(args.model) as (url, _), WireClient(url) as wire, \
            httpx.Client(base_url=url, timeout=60) as kept:
        fresh = NewConnection(url)
        posts = {"wire": wire.post, "httpx_kept": httpx_post(kept),
                 "httpx_new_connection": fresh.post}
        prepares = {"httpx_new_connection": fresh.prepare}
        for case in CASES:
            for seed in seeds[:3]:  # warm-up: solver caches, thread pool, connections
                in_process(resources, case, [seed])
                for name in CLIENTS:
                    timed_post(posts[name], case, seed, prepares.get(name))
            # Interleaved, seed by seed, so that the machine's drift hits every column alike.
            local, sizes = [], []
            remote, client_cpu = {name: [] for name in CLIENTS}, {name: [] for name in CLIENTS}
            for seed in seeds:
                local += in_process(resources, case, [seed])
                for name in CLIENTS:
                    took, cpu, size = timed_post(posts[name], case, seed, prepares.get(name))
                    remote[name].append(took)
                    client_cpu[name].append(cpu)
                sizes.append(size)
            plain = plain_plan(args.model, case, seeds)
            row = {**case, "plan_one_judge_ms": 1000 * statistics.median(plain),
                   "in_process_ms": 1000 * statistics.median(local)}
            for name in CLIENTS:
                row[f"{name}_ms"] = 1000 * statistics.median(remote[name])
            for name in CLIENTS:
                row[f"ratio_{name}"] = statistics.median(remote[name]) / statistics.median(local)
            for name in CLIENTS:
                row[f"client_cpu_{name}_ms"] = 1000 * statistics.median(client_cpu[name])
            row.update(response_kb_median=statistics.median(sizes) / 1000,
                       response_kb_max=max(sizes) / 1000)
            report.append(row)
    print(json.dumps(report, indent=2))


if __name__ == "__main__":
    main()
