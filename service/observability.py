"""Prometheus metrics, request ids and structured logs.

Logs: every ``gesto.*`` logger writes one JSON object per line to standard output
(``configure_logging``, called by ``create_app``): the access log one line per request
(``gesto.access``: method, path, route, status, duration, request id, client, and the API key's
identity, its position in ``GESTO_API_KEYS``, never the key), the service's own events
(``gesto.service``: resources loaded, unhandled errors with their traceback).

Metrics: request counts by route, method and status; request latency per route; the time of
each computation stage (sampling, IK, retiming, simulation); requests in flight. With several
worker processes, prometheus_client's multiprocess mode (``PROMETHEUS_MULTIPROC_DIR``, set by
``gesto serve``) makes /metrics add up all workers.
"""

from __future__ import annotations

import datetime
import json
import logging
import os
import sys
import time
import uuid

from prometheus_client import (
    CONTENT_TYPE_LATEST,
    CollectorRegistry,
    Counter,
    Gauge,
    Histogram,
    generate_latest,
    multiprocess,
)
from starlette.datastructures import Headers, MutableHeaders
from starlette.responses import Response

REQUEST_ID = "X-Request-ID"
access_log = logging.getLogger("gesto.access")

REQUESTS = Counter("gesto_requests_total", "HTTP requests", ["route", "method", "status"])
LATENCY = Histogram("gesto_request_seconds", "HTTP request latency [s]", ["route"],
                    buckets=(0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1, 2.5, 5, 10, 30))
STAGES = Histogram("gesto_stage_seconds", "computation time per stage [s]", ["stage"],
                   buckets=(0.0005, 0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5,
                            1, 2.5))
IN_FLIGHT = Gauge("gesto_in_flight_requests", "requests being handled",
                  multiprocess_mode="livesum")
STAGE_NAMES = ("sampling", "ik", "retime", "trajectory_sampling", "simulation")


class JsonLines(logging.Formatter):
    """One JSON object per record: time, level, logger, message, and the record's ``fields``."""

    def format(self, record: logging.LogRecord) -> str:
        line = {"time": datetime.datetime.fromtimestamp(record.created, datetime.UTC)
                .isoformat(timespec="milliseconds"),
                "level": record.levelname.lower(), "logger": record.name,
                "message": record.getMessage(), **getattr(record, "fields", {})}
        if record.exc_info:
            line["traceback"] = self.formatException(record.exc_info)
        return json.dumps(line, default=str)


def configure_logging(level: str = "info") -> None:
    """``gesto.*`` loggers to standard output as JSON lines, at ``level``; idempotent."""
    logger = logging.getLogger("gesto")
    logger.setLevel(level.upper())
    if not any(getattr(h, "_gesto", False) for h in logger.handlers):
        handler = logging.StreamHandler(sys.stdout)
        handler.setFormatter(JsonLines())
        handler._gesto = True  # marks ours, so a second app adds no second one
        logger.addHandler(handler)
    logger.propagate = False  # one line per event, whatever the root logger does


def observe_stages(timings: dict[str, float]) -> None:
    for stage in STAGE_NAMES:
        if stage in timings:
            STAGES.labels(stage).observe(timings[stage])


def metrics_response() -> Response:
    if os.environ.get("PROMETHEUS_MULTIPROC_DIR"):
        registry = CollectorRegistry()
        multiprocess.MultiProcessCollector(registry)
        data = generate_latest(registry)
    else:
        data = generate_latest()
    return Response(data, media_type=CONTENT_TYPE_LATEST)


# A label's values must not come from the request: any other method is counted as "other"
# (a request's path is already its route's template, or "unmatched").
METHODS = frozenset({"GET", "HEAD", "POST", "PUT", "PATCH", "DELETE", "OPTIONS"})


def _method_of(scope) -> str:
    method = scope.get("method", "")
    return method if method in METHODS else "other"


def _route_of(scope) -> str:
    route = scope.get("route")
    return getattr(route, "path", None) or "unmatched"


class Observe:
    """ASGI middleware: request id in and out, metrics, one JSON access-log line per request.

    Plain ASGI, not Starlette's ``BaseHTTPMiddleware``: that one streams the response body
    through a task of its own, so the event loop ran other work between writing a response's
    head and its body. A replica killed in that gap leaves nginx with a started response that
    it cannot send to another replica, and the client's connection is cut. Here the head and
    the body are passed on as the app sends them, with nothing run in between, and the
    protocol writes them in one call (``service.protocol.OneWritePerResponse``)."""

    def __init__(self, app) -> None:
        self.app = app

    async def __call__(self, scope, receive, send) -> None:
        if scope["type"] != "http":
            return await self.app(scope, receive, send)
        request_id = Headers(scope=scope).get(REQUEST_ID) or uuid.uuid4().hex
        if len(request_id) > 128 or not request_id.isprintable():
            request_id = uuid.uuid4().hex
        state = scope.setdefault("state", {})  # RequestGate puts the API key's identity there
        started = time.perf_counter()
        status = 500

        async def send_with_id(message) -> None:
            nonlocal status
            if message["type"] == "http.response.start":
                status = message["status"]
                MutableHeaders(scope=message)[REQUEST_ID] = request_id
            await send(message)

        IN_FLIGHT.inc()
        try:
            await self.app(scope, receive, send_with_id)
        finally:
            IN_FLIGHT.dec()
            seconds = time.perf_counter() - started
            route = _route_of(scope)
            REQUESTS.labels(route, _method_of(scope), str(status)).inc()
            LATENCY.labels(route).observe(seconds)
            client = scope.get("client")
            access_log.info("request", extra={"fields": {
                "request_id": request_id, "method": scope["method"], "path": scope["path"],
                "route": route, "status": status, "ms": round(seconds * 1000, 2),
                "client": client[0] if client else None, "key": state.get("key_id"),
            }})
