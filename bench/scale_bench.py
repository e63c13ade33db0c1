"""Scale-out and faults, measured in one run on this machine (issue targets in brackets):

1. throughput of validated trajectory requests with 1 and with 2 uvicorn workers
   [2 workers >= 1.7x 1 worker], with each load client (``--clients``): httpx, and the bare
   ``wire`` client, which leaves the cores this machine shares with the server to the server
   (``bench/wire.py``);
2. a 60 s run at concurrency 16 on 2 workers: errors and the server's memory growth after
   warm-up [0 errors, growth <= 10%];
3. two instances behind nginx, one killed in the middle of a load run and restarted
   [no failed request].

    .venv/bin/python -m bench.scale_bench [--duration 30] [--rounds 2] [--clients httpx wire]
        [--throughput-only]
"""

from __future__ import annotations

import argparse
import asyncio
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

from bench.load import CLIENTS, run_load
from gesto.generative.checkpoint import DEFAULT_CHECKPOINT
from tests.localserver import free_port, nginx_conf, serve, wait_ready

ROOT = Path(__file__).parents[1]


# Clients connect 0.1 s apart, as independent callers do, not in one burst (``load.run_load``).
STAGGER = 0.1  # [s]: the 16 connections are open 1.5 s into the 5 s warm-up


def throughput(model: Path, workers: int, duration: float, concurrency: int = 16,
               client: str = "httpx") -> dict:
    # At the service's default log level (access logs on), as deployed; and ready only once
    # every worker is (``serve``), or the keep-alive connections all go to the first.
    with serve(model, workers=workers, log_level="info") as (url, process):
        return asyncio.run(run_load(url, concurrency, duration, warmup=5.0, pid=process.pid,
                                    stagger=STAGGER, client=client))


def kill_one_mid_run(model: Path, duration: float) -> dict:
    nginx = shutil.which("nginx") or "/usr/sbin/nginx"
    ports = [free_port(), free_port()]
    front = free_port()
    events: list = []
    with tempfile.TemporaryDirectory() as tmp, serve(model, port=ports[0]) as (_, victim), \
            serve(model, port=ports[1]):
        conf = nginx_conf(Path(tmp), front, ports)
        proxy = subprocess.Popen([nginx, "-c", str(conf), "-p", tmp, "-g", "daemon off;"],
                                 stderr=subprocess.DEVNULL)
        url = f"http://127.0.0.1:{front}"
        wait_ready(url, timeout=20)
        timeline = {}

        def fault():
            time.sleep(duration * 0.35)
            victim.send_signal(signal.SIGKILL)
            timeline["killed_at_s"] = round(time.monotonic() - started, 1)
            time.sleep(duration * 0.2)
            env = {**os.environ, "GESTO_MODEL_PATH": str(model), "GESTO_LOG_LEVEL": "warning"}
            timeline["restarted"] = subprocess.Popen(
                [sys.executable, "-m", "gesto.cli", "serve", "--port", str(ports[0])],
                env=env, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT)
            timeline["restarted_at_s"] = round(time.monotonic() - started, 1)

        started = time.monotonic()
        thread = threading.Thread(target=fault)
        thread.start()
        try:
            result = asyncio.run(run_load(url, 8, duration, warmup=0.0, events=events))
        finally:
            thread.join()
            restarted = timeline.pop("restarted", None)
            if restarted is not None:
                restarted.terminate()
                restarted.wait(10)
            proxy.terminate()
            proxy.wait(10)
    result.update(timeline)
    return result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--duration", type=float, default=30.0, help="seconds per throughput run")
    parser.add_argument("--rounds", type=int, default=2, help="1-worker/2-worker pairs")
    parser.add_argument("--model", type=Path, default=DEFAULT_CHECKPOINT)
    parser.add_argument("--clients", nargs="+", choices=CLIENTS, default=list(CLIENTS),
                        help="load clients for the throughput rounds")
    parser.add_argument("--throughput-only", action="store_true",
                        help="the throughput rounds, without the soak and the kill")
    args = parser.parse_args()
    report: dict = {"rounds": []}
    # Interleaved rounds (1, 2, 1, 2 workers, each client in turn) so that a neighbour's load
    # on this shared machine falls on both sides of each ratio rather than on one.
    for _ in range(args.rounds):
        row = {}
        for client in args.clients:
            one = throughput(args.model, 1, args.duration, client=client)
            two = throughput(args.model, 2, args.duration, client=client)
            row[client] = {"workers_1": one, "workers_2": two,
                           "ratio": two["rps"] / one["rps"] if one["rps"] else None}
        report["rounds"].append(row)
    for client in args.clients:
        ones = sum(r[client]["workers_1"]["rps"] for r in report["rounds"])
        twos = sum(r[client]["workers_2"]["rps"] for r in report["rounds"])
        report[f"throughput_ratio_2_over_1_{client}"] = twos / ones if ones else None
    print(json.dumps(report, indent=2), flush=True)
    if args.throughput_only:
        return
    soak = throughput(args.model, 2, 60.0)
    report["soak_60s_c16_2_workers"] = soak
    print(json.dumps({"soak_60s_c16_2_workers": soak}, indent=2), flush=True)
    fault = kill_one_mid_run(args.model, 40.0)
    report["kill_one_replica"] = fault
    print(json.dumps({"kill_one_replica": fault}, indent=2), flush=True)


if __name__ == "__main__":
    main()
