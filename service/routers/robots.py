"""GET /v1/robots and /v1/robots/{name}."""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Path

import robots
from service.commands.robots import describe
from service.dependencies import Ready
from service.schemas import (
    NAME_LENGTH,
    RobotDetail,
    RobotList,
    RobotSummary,
    problem_responses,
)

router = APIRouter(prefix="/v1/robots", tags=["robots"])


@router.get("", response_model=RobotList, name="list_robots",
            responses=problem_responses(401, 503))
def list_robots(resources: Ready) -> RobotList:
    """The robots this service plans for."""
    return RobotList(robots=[
        RobotSummary(name=r.name, description=r.spec.description, joints=r.dof)
        for r in (resources.robots[n] for n in sorted(resources.robots))
    ])


@router.get("/{name}", response_model=RobotDetail, name="get_robot",
            responses=problem_responses(401, 404, 422, 503))
def get_robot(name: Annotated[str, Path(max_length=NAME_LENGTH)],
              resources: Ready) -> RobotDetail:
    """One robot: joints with their limits, start configuration, planes, controller."""
    robot = resources.robots.get(name)
    if robot is None:
        raise robots.UnknownRobot(name, sorted(resources.robots))
    return RobotDetail(**describe(robot))
