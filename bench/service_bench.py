"""HTTP overhead: end-to-end latency of a validated trajectory request against the service's
own work for it in process (``compose.run`` and the response object, with the same resources:
both legibility judges) [target: at most 1.2x], and the response size at 100 Hz [target: under
200 kB]. Measured in one run, sequentially, medians; ``plan_one_judge_ms`` is
``planning.plan`` with one judge, what this bench compared against before (the second judge
is work the service does, not HTTP's).

    .venv/bin/python bench/service_bench.py [--runs 30] [--model PATH]
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from pathlib import Path

import httpx

import planning
import robots
from generative import CarefulnessClassifier, Sampler
from generative.checkpoint import DEFAULT_CHECKPOINT
from service import compose
from service.localserver import serve
from service.resources import load_resources
from service.schemas import TrajectoryRequest
from service.settings import Settings

CASES = [
    {"robot": "baxter", "plane": "frontal", "style": "careful"},
    {"robot": "icub", "plane": "oblique", "style": "not_careful"},
    {"robot": "panda", "plane": "oblique", "style": "not_careful"},
    {"robot": "ur5e", "plane": "frontal", "style": "careful"},
]


def in_process(resources, case: dict, seeds: list[int]) -> list[float]:
    """The service's own work for each request, in this process: the same resources (both
    legibility judges), ``compose.run`` and the response object, without HTTP and JSON."""
    times = []
    for seed in seeds:
        started = time.perf_counter()
        request = TrajectoryRequest(**case, seed=seed)
        outcome = compose.run(resources, request)
        compose.response_body(outcome, request, resources.robots[request.robot].base_frame)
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


def over_http(url: str, case: dict, seeds: list[int]) -> tuple[list[float], list[int]]:
    times, sizes = [], []
    with httpx.Client(base_url=url, timeout=60) as client:
        for seed in seeds:
            started = time.perf_counter()
            response = client.post("/v1/trajectories", json={**case, "seed": seed})
            response.raise_for_status()
            times.append(time.perf_counter() - started)
            sizes.append(len(response.content))
    return times, sizes


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--runs", type=int, default=30)
    parser.add_argument("--model", type=Path, default=DEFAULT_CHECKPOINT)
    args = parser.parse_args()
    seeds = list(range(args.runs))
    report = []
    resources = load_resources(Settings(model_path=args.model))
    with serve(args.model) as (url, _):
        for case in CASES:
            over_http(url, case, seeds[:3])  # warm-up: solver caches, thread pool
            in_process(resources, case, seeds[:3])
            # Interleaved, seed by seed, so that the machine's drift hits both alike.
            local, remote, sizes = [], [], []
            for seed in seeds:
                local += in_process(resources, case, [seed])
                took, size = over_http(url, case, [seed])
                remote += took
                sizes += size
            plain = plain_plan(args.model, case, seeds)
            report.append({
                **case,
                "plan_one_judge_ms": 1000 * statistics.median(plain),
                "in_process_ms": 1000 * statistics.median(local),
                "http_ms": 1000 * statistics.median(remote),
                "ratio": statistics.median(remote) / statistics.median(local),
                "response_kb_median": statistics.median(sizes) / 1000,
                "response_kb_max": max(sizes) / 1000,
            })
    print(json.dumps(report, indent=2))


if __name__ == "__main__":
    main()
