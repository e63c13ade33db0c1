"""POST /v1/trajectories, its batch form and its plot."""

from __future__ import annotations

import io

from fastapi import APIRouter, Request
from fastapi.responses import Response

from robots import cancellation
from service import compose
from service.dependencies import Ready, compute
from service.errors import domain_error_types
from service.observability import observe_stages
from service.problems import ProblemError, domain_problem, problem_body
from service.schemas import (
    BatchItem,
    BatchRequest,
    BatchResponse,
    Problem,
    TrajectoryRequest,
    TrajectoryResponse,
    problem_responses,
)

router = APIRouter(prefix="/v1/trajectories", tags=["trajectories"])

ERRORS = problem_responses(400, 401, 404, 413, 422, 503, 504)


def _frame(resources, name: str) -> str:
    return resources.robots[name].base_frame


def _answer(resources, request: TrajectoryRequest) -> TrajectoryResponse:
    outcome = compose.run(resources, request)
    observe_stages(outcome.timings)
    return compose.response_body(outcome, request, _frame(resources, request.robot))


@router.post("", response_model=TrajectoryResponse, name="plan_trajectory", responses=ERRORS)
async def plan_trajectory(request: TrajectoryRequest, resources: Ready,
                          http: Request) -> TrajectoryResponse:
    """Plan one movement: the profile, the joint trajectory, desired/planned/executed speeds,
    distortion and tracking metrics, warnings and the time each stage took."""
    return await compute(http, resources, _answer, resources, request)


@router.post("/batch", response_model=BatchResponse, name="plan_trajectories_batch",
             responses=problem_responses(400, 401, 413, 422, 503, 504))
async def plan_trajectories_batch(batch: BatchRequest, resources: Ready,
                                  http: Request) -> BatchResponse:
    """Up to 50 requests in one call, answered in order; a failing item is reported in its
    place (as a problem) and does not fail the others."""
    limit = resources.settings.max_batch
    if len(batch.items) > limit:
        raise ProblemError(422, f"items: at most {limit} per batch (got {len(batch.items)})")
    return await compute(http, resources, _batch, resources, batch)


def _batch(resources, batch: BatchRequest) -> BatchResponse:
    results = []
    for index, item in enumerate(batch.items):
        cancellation.check()  # a batch stops between items once its request is given up
        try:
            results.append(BatchItem(index=index, ok=True, result=_answer(resources, item)))
        except ProblemError as error:
            results.append(BatchItem(index=index, ok=False, problem=Problem(
                **problem_body(error.status, error.detail, error.type))))
        except domain_error_types() as error:
            results.append(BatchItem(index=index, ok=False,
                                     problem=Problem(**domain_problem(error))))
    return BatchResponse(results=results)


@router.post("/plot", name="plot_trajectory", response_class=Response, responses={
    200: {"content": {"image/png": {}}, "description": "desired, planned, executed speed"},
    **ERRORS})
async def plot_trajectory(request: TrajectoryRequest, resources: Ready,
                          http: Request) -> Response:
    """The same request, answered with a PNG of desired, planned and executed hand speed."""
    png = await compute(http, resources, _plot, resources, request)
    return Response(png, media_type="image/png")


def _plot(resources, request: TrajectoryRequest) -> bytes:
    from planning.figures import plot_speeds

    outcome = compose.run(resources, request)
    observe_stages(outcome.timings)
    buffer = io.BytesIO()
    plot_speeds(outcome.plan, buffer)
    return buffer.getvalue()
