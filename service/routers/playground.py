"""The playground: a page, served by the service itself, to plan and look at a movement.

``GET /playground`` is the page (``service/playground/``: plain HTML, JavaScript and CSS, no
CDN, no build step); ``GET /`` redirects to it. The page calls the public API
(``/v1/robots``, ``/v1/trajectories``, ``/v1/trajectories/bag`` where it exists) and one helper
of its own, ``POST /v1/playground/frames``: the arm's joint positions in space along a
trajectory, for its stick figure. None of these is in the OpenAPI spec: they are for the
page, not for clients. The helper is under ``/v1``, so it needs an API key like every
computation; the page and its assets do not (the page asks for the key).
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import numpy as np
from fastapi import APIRouter, Request
from fastapi.responses import HTMLResponse, RedirectResponse, Response
from pydantic import BaseModel, ConfigDict, Field

from gesto.service.dependencies import Ready
from gesto.service.problems import ProblemError

PAGE_DIR = Path(__file__).parents[1] / "playground"
ASSETS = {"playground.js": "text/javascript; charset=utf-8",
          "playground.css": "text/css; charset=utf-8"}
# Nothing but this origin: the page works offline, and a test in a real browser proves it.
POLICY = ("default-src 'self'; script-src 'self'; style-src 'self'; img-src 'self' data: blob:; "
          "connect-src 'self'; object-src 'none'; base-uri 'none'; frame-ancestors 'none'")
HEADERS = {"Content-Security-Policy": POLICY, "Cache-Control": "no-cache",
           "X-Content-Type-Options": "nosniff"}
MAX_FRAMES = 2000  # trajectory samples per frames request (the page sends at most 400)

router = APIRouter(include_in_schema=False)


@router.get("/")
def root() -> RedirectResponse:
    return RedirectResponse("playground", status_code=307)


@router.get("/playground")
def page(request: Request) -> HTMLResponse:
    """The page; it says whether the server wants an API key (so it shows the key field)."""
    settings = request.app.state.settings
    auth = "required" if settings.api_keys else "none"
    html = (PAGE_DIR / "index.html").read_text().replace("{{auth}}", auth)
    return HTMLResponse(html, headers=HEADERS)


@router.get("/playground/{name}")
def asset(name: str) -> Response:
    media = ASSETS.get(name)
    if media is None:
        raise ProblemError(404, f"no playground file {name[:64]!r}; the page's files are "
                           f"{', '.join(ASSETS)}")
    return Response((PAGE_DIR / name).read_bytes(), media_type=media, headers=HEADERS)


class FramesRequest(BaseModel):
    model_config = ConfigDict(extra="forbid", allow_inf_nan=False, strict=True)

    robot: str = Field(max_length=64)
    positions: list[Annotated[list[float], Field(max_length=64)]] = Field(
        min_length=1, max_length=MAX_FRAMES, description="joint positions [rad], one row per "
        "sample, in the robot's joint order")


class FramesResponse(BaseModel):
    robot: str
    base_frame: str
    points: list[str] = Field(description="what each point is: the base, each joint, the hand")
    frames: list[list[list[float]]] = Field(description="per sample, each point [x, y, z] [m] "
                                                        "in the base frame")


@router.post("/v1/playground/frames", response_model=FramesResponse)
def frames(body: FramesRequest, resources: Ready) -> FramesResponse:
    """Where the base, every joint and the hand are at each sample: the arm's stick figure."""
    robot = resources.robot(body.robot)
    out = []
    for row in body.positions:
        points = np.vstack([np.zeros((1, 3)), robot.joint_origins(row)])
        out.append(np.round(points, 5).tolist())
    names = ["base", *list(robot.model.names)[1:], robot.spec.end_effector_frame]
    return FramesResponse(robot=robot.name, base_frame=robot.base_frame, points=names,
                          frames=out)
