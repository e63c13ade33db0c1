"""The FastAPI application: ``create_app()`` builds it (uvicorn runs it as a factory)."""

from __future__ import annotations

from contextlib import asynccontextmanager

from fastapi import Depends
from fastapi.middleware.cors import CORSMiddleware
from fastapi.routing import APIRoute
from fastapi_offline import FastAPIOffline

from gesto.service import problems
from gesto.service.dependencies import Admission
from gesto.service.middleware import RequestGate
from gesto.service.observability import Observe, configure_logging, metrics_response
from gesto.service.resources import Loader
from gesto.service.routers import health, playground, profiles, robots, trajectories
from gesto.service.schemas import LIMITS
from gesto.service.security import api_key_header, bearer
from gesto.service.settings import Settings, get_settings

DESCRIPTION = """
Human-like, style-conditioned robot arm movements. A generative model trained on human
object-transport movements (conditional flow matching by default; the paper's LSTM
autoencoder + GAN on request) samples an end-effector speed profile (careful or not); the
planner retimes it along the path to the goal (one of the paper's lines, a target point or
waypoints, from where the arm is) within the robot's joint limits; MuJoCo predicts how well
the robot follows it and which limits it would pass. Errors are RFC 9457 problem details.
"""


def operation_id(route: APIRoute) -> str:
    """Stable, readable operation ids: they become method names in generated clients."""
    return route.name


def _problem_media_types(schema: dict) -> dict:
    """Error responses are ``application/problem+json``: say so in the spec."""
    for operations in schema.get("paths", {}).values():
        for operation in operations.values():
            for response in operation.get("responses", {}).values():
                content = response.get("content", {})
                ref = content.get("application/json", {}).get("schema", {}).get("$ref", "")
                if ref.endswith("/Problem"):
                    content["application/problem+json"] = content.pop("application/json")
    return schema


def _integer_bounds(node):
    """FastAPI's spec model writes every bound as a float (9007199254740991.0); an integer's
    bounds are integers, exact in the committed spec and in generated clients."""
    if isinstance(node, dict):
        if node.get("type") == "integer":
            for key in ("minimum", "maximum", "exclusiveMinimum", "exclusiveMaximum"):
                if isinstance(node.get(key), float) and node[key].is_integer():
                    node[key] = int(node[key])
        for value in node.values():
            _integer_bounds(value)
    elif isinstance(node, list):
        for value in node:
            _integer_bounds(value)
    return node


def create_app(settings: Settings | None = None, wait: bool = False) -> FastAPIOffline:
    """The app. Resources load in the background at start-up (``wait`` blocks until done)."""
    settings = settings or get_settings()
    if settings.request_limits() != LIMITS:
        raise ValueError(
            f"request limits {settings.request_limits()} differ from the request schemas' "
            f"{LIMITS}, which are read from the environment (GESTO_MAX_*) when "
            f"service.schemas is first imported: set them there")
    configure_logging(settings.log_level)

    @asynccontextmanager
    async def lifespan(app):
        loader = Loader(settings)
        app.state.loader = loader
        loader.start()
        if wait:
            loader.wait()
        yield

    app = FastAPIOffline(
        title="gesto",
        version="0.1.0",
        description=DESCRIPTION,
        lifespan=lifespan,
        generate_unique_id_function=operation_id,
    )
    app.state.settings = settings
    app.state.admission = Admission(settings.compute_threads, settings.compute_queue)
    problems.install(app)
    app.include_router(health.router)
    app.include_router(playground.router)  # the page; not in the spec
    for router in (robots.router, profiles.router, trajectories.router):
        # Declared for the spec; enforced by RequestGate before the body is parsed.
        app.include_router(router, dependencies=[Depends(bearer), Depends(api_key_header)])

    @app.get("/metrics", include_in_schema=False)
    async def metrics():
        return metrics_response()

    # Outermost last: CORS, then the access log and metrics (so every answer, a gate's 401 or
    # 413 included, is logged), then the gate.
    app.add_middleware(RequestGate, max_bytes=settings.max_body_bytes,
                       api_keys=settings.api_keys, body_timeout=settings.body_timeout)
    app.add_middleware(Observe)
    if settings.cors_origins:
        app.add_middleware(CORSMiddleware, allow_origins=settings.cors_origins,
                           allow_methods=["GET", "POST"], allow_headers=["*"])

    default_openapi = app.openapi

    def openapi() -> dict:
        if app.openapi_schema is None:
            app.openapi_schema = _integer_bounds(_problem_media_types(default_openapi()))
        return app.openapi_schema

    app.openapi = openapi
    return app
