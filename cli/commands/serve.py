"""``gesto serve`` (the HTTP service) and ``gesto openapi`` (its spec, for the repository)."""

from __future__ import annotations

import argparse
import json
from pathlib import Path


def register(subparsers) -> None:
    serve = subparsers.add_parser("serve", help="start the HTTP service (uvicorn)")
    serve.add_argument("--host", default=None, help="default: GESTO_HOST or 127.0.0.1")
    serve.add_argument("--port", type=int, default=None, help="default: GESTO_PORT or 8000")
    serve.add_argument("--workers", type=int, default=None,
                       help="worker processes (default: GESTO_WORKERS or 1)")
    serve.set_defaults(func=run_serve)

    spec = subparsers.add_parser("openapi", help="write the OpenAPI spec of the service")
    spec.add_argument("--out", type=Path, default=None, help="file (default: stdout)")
    spec.set_defaults(func=run_openapi)


def run_serve(args: argparse.Namespace) -> int:
    import os

    import uvicorn

    from gesto.service.protocol import GestoH11Protocol
    from gesto.service.settings import Settings

    overrides = {k: v for k, v in (("host", args.host), ("port", args.port),
                                   ("workers", args.workers)) if v is not None}
    settings = Settings(**overrides)
    # Worker processes build their own app from the environment: pass the overrides on.
    for key, value in overrides.items():
        os.environ[f"GESTO_{key.upper()}"] = str(value)
    if settings.workers > 1 and not os.environ.get("PROMETHEUS_MULTIPROC_DIR"):
        # /metrics then adds up every worker, not just the one that answers.
        import tempfile

        created = tempfile.mkdtemp(prefix="gesto-metrics-")
        os.environ["PROMETHEUS_MULTIPROC_DIR"] = created
    else:
        created = None
    try:
        uvicorn.run("gesto.service.app:create_app", factory=True, host=settings.host,
                    port=settings.port, workers=settings.workers, log_level=settings.log_level,
                    access_log=False, limit_concurrency=settings.max_connections,
                    timeout_keep_alive=settings.keep_alive, http=GestoH11Protocol)
    finally:
        if created is not None:  # the metrics files are this run's: nothing is left behind
            import shutil

            shutil.rmtree(created, ignore_errors=True)
    return 0


def openapi_text() -> str:
    from gesto.service.app import create_app

    return json.dumps(create_app().openapi(), indent=2, sort_keys=True) + "\n"


def run_openapi(args: argparse.Namespace) -> int:
    text = openapi_text()
    if args.out is None:
        print(text, end="")
    else:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(text)
        print(f"wrote {args.out}")
    return 0
