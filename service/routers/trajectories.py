"""POST /v1/trajectories, its batch form, its plot and its ROS 2 bag."""

from __future__ import annotations

import io
from typing import Annotated

from fastapi import APIRouter, Query, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import Response
from pydantic import ValidationError

from gesto import cancellation, robots
from gesto.service import pipeline
from gesto.service.dependencies import Ready, compute
from gesto.service.document import document
from gesto.service.errors import domain_error_types
from gesto.service.observability import observe_stages
from gesto.service.problems import ProblemError, domain_problem, problem_body, refusal_problem
from gesto.service.schemas import (
    BagStorage,
    BatchItem,
    BatchRequest,
    BatchResponse,
    Problem,
    TrajectoryBagQuery,
    TrajectoryRequest,
    TrajectoryResponse,
    problem_responses,
)

router = APIRouter(prefix="/v1/trajectories", tags=["trajectories"])

ERRORS = problem_responses(400, 401, 404, 413, 422, 503, 504)


def _answer(resources, body: TrajectoryRequest, answer_limit: int | None = None
            ) -> tuple[TrajectoryResponse, int]:
    """The document answering ``body`` (refused past ``answer_limit`` bytes:
    ``pipeline.run``), and its size's estimate."""
    request = body.pipeline_request()
    outcome = pipeline.run(resources, request, answer_limit)
    observe_stages(outcome.timings)
    size = pipeline.answer_bytes(request, len(outcome.plan.trajectory.joint_names),
                                 outcome.plan.duration)
    return document(outcome), size


def _json(model) -> Response:
    """``model`` as a JSON answer, serialized here, in the computation's thread and within its
    deadline, rather than on the event loop afterwards."""
    return Response(model.model_dump_json(), media_type="application/json")


def _answer_json(resources, request: TrajectoryRequest) -> Response:
    return _json(_answer(resources, request)[0])


@router.post("", response_model=TrajectoryResponse, name="plan_trajectory", responses=ERRORS)
async def plan_trajectory(request: TrajectoryRequest, resources: Ready,
                          http: Request) -> TrajectoryResponse:
    """Plan one movement: the profile, the joint trajectory, desired/planned/executed speeds,
    distortion and tracking metrics, warnings and the time each stage took."""
    return await compute(http, resources, _answer_json, resources, request)


@router.post("/batch", response_model=BatchResponse, name="plan_trajectories_batch",
             responses=problem_responses(400, 401, 413, 422, 503, 504))
async def plan_trajectories_batch(batch: BatchRequest, resources: Ready,
                                  http: Request) -> BatchResponse:
    """Up to GESTO_MAX_BATCH requests (50 unless set) in one call, answered in order; a
    failing item is reported in its place (as a problem) and does not fail the others."""
    pipeline.check_answer_size(_batch_estimate(resources, batch),
                               resources.limits.max_answer_bytes, "the batch's answer")
    return await compute(http, resources, _batch, resources, batch)


def _batch_estimate(resources, batch: BatchRequest) -> int:
    """The batch's answer size, estimated before any item is computed: each item's at the
    longest its profile can be (an item of an unknown robot fails in its place)."""
    total = 0
    for item in batch.items:
        try:
            joints = resources.robot(item.robot).dof
        except robots.UnknownRobot:
            continue
        request = item.pipeline_request()
        total += pipeline.answer_bytes(request, joints,
                                       pipeline.longest_duration(resources, request))
    return total


def _batch(resources, batch: BatchRequest) -> Response:
    results = []
    budget = resources.limits.max_answer_bytes  # what the items' answers may still take
    for index, item in enumerate(batch.items):
        cancellation.check()  # a batch stops between items once its request is given up
        try:
            answer, size = _answer(resources, item, budget)
            budget -= size
            results.append(BatchItem(index=index, ok=True, result=answer))
        except ProblemError as error:
            results.append(BatchItem(index=index, ok=False, problem=Problem(
                **problem_body(error.status, error.detail, error.type))))
        except pipeline.RequestRefused as error:
            results.append(BatchItem(index=index, ok=False,
                                     problem=Problem(**refusal_problem(error))))
        except domain_error_types() as error:
            results.append(BatchItem(index=index, ok=False,
                                     problem=Problem(**domain_problem(error))))
    return _json(BatchResponse(results=results))


# The PNG's bytes as binary content, so generated clients return them: image/png, and
# application/octet-stream for generators that know no image types (openapi-python-client
# reads only JSON, text and octet-stream bodies), answered as such when Accept asks for it.
PNG = {"schema": {"type": "string", "format": "binary"}}


@router.post("/plot", name="plot_trajectory", response_class=Response, responses={
    200: {"content": {"image/png": PNG, "application/octet-stream": PNG},
          "description": "a PNG of desired, planned, executed speed"},
    **ERRORS})
async def plot_trajectory(request: TrajectoryRequest, resources: Ready,
                          http: Request) -> Response:
    """The same request, answered with a PNG of desired, planned and executed hand speed."""
    png = await compute(http, resources, _plot, resources, request)
    return Response(png, media_type=_png_media_type(http.headers.get("accept", "")))


def _png_media_type(accept: str) -> str:
    """image/png, unless the client accepts application/octet-stream and not image/png."""
    types = {part.split(";")[0].strip().lower() for part in accept.split(",")}
    if "application/octet-stream" in types and not types & {"image/png", "image/*"}:
        return "application/octet-stream"
    return "image/png"


def _plot(resources, request: TrajectoryRequest) -> bytes:
    from gesto.planning.figures import plot_speeds

    outcome = pipeline.run(resources, request.pipeline_request())
    observe_stages(outcome.timings)
    buffer = io.BytesIO()
    plot_speeds(outcome.plan, buffer)
    return buffer.getvalue()


BAG_RESPONSES = {
    200: {"content": {"application/octet-stream": {"schema": {"type": "string",
                                                               "format": "binary"}}},
          "description": "a ROS 2 bag, one file: MCAP or SQLite 3 (.db3)",
          "headers": {"Content-Disposition": {
              "description": "attachment; filename=\"gesto-{robot}-{goal}-{style}-{seed}"
                             ".mcap\" (or .db3)", "schema": {"type": "string"}}}},
    **ERRORS}


@router.post("/bag", name="plan_trajectory_bag", response_class=Response,
             responses=BAG_RESPONSES)
async def plan_trajectory_bag(request: TrajectoryRequest, resources: Ready, http: Request,
                              storage: Annotated[BagStorage, Query(
                                  description="mcap (one .mcap file) or sqlite3 (one .db3 "
                                              "file)")] = "mcap") -> Response:
    """The same request, answered with a ROS 2 bag: the trajectory as one
    trajectory_msgs/msg/JointTrajectory on /gesto/joint_trajectory and, when validated, the
    simulated execution (first repetition) as sensor_msgs/msg/JointState on
    /gesto/joint_states (position, effort = actuator torque). The request's format is not
    used: a bag holds ROS 2 messages."""
    return await _bag_response(http, resources, request, storage)


@router.get("/bag", name="get_trajectory_bag", response_class=Response,
            responses=BAG_RESPONSES)
async def get_trajectory_bag(query: Annotated[TrajectoryBagQuery, Query()], resources: Ready,
                             http: Request) -> Response:
    """POST /v1/trajectories/bag for a plane's line, its fields as query parameters (start,
    target, waypoints, a profile of your own and min_legibility need the POST form); the
    style is careful unless given, and carefulness, if given, decides it; checked as the POST
    body is, with the same errors."""
    values = query.model_dump(by_alias=True, exclude={"storage"})
    if values["carefulness"] is not None:  # it decides the style (the parameter says so)
        values["style"] = None
    try:
        request = TrajectoryRequest.model_validate(values)
    except ValidationError as error:
        raise RequestValidationError([{**e, "loc": ("query", *e["loc"])}
                                      for e in error.errors()]) from None
    return await _bag_response(http, resources, request, query.storage)


async def _bag_response(http: Request, resources, request: TrajectoryRequest,
                        storage: str) -> Response:
    from gesto.service import bags

    content = await compute(http, resources, _bag, resources, request, storage)
    name = bags.filename(request, storage)
    return Response(content, media_type=bags.MEDIA_TYPE,
                    headers={"Content-Disposition": f'attachment; filename="{name}"'})


def _bag(resources, request: TrajectoryRequest, storage: str) -> bytes:
    from gesto.service import bags

    outcome = pipeline.run(resources, request.pipeline_request())
    observe_stages(outcome.timings)
    trajectory = bags.plan_trajectory(outcome.plan, outcome.frame)
    return bags.bag_bytes(trajectory, bags.plan_states(outcome.plan), storage)
