"""GET /v1/robots and /v1/robots/{name}."""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Path

from gesto.service.dependencies import Ready
from gesto.service.robot_info import describe
from gesto.service.schemas import (
    NAME_LENGTH,
    ForwardKinematicsRequest,
    HandPose,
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
    robot = resources.robot(name)
    return RobotDetail(**describe(robot))


@router.post("/{name}/fk", response_model=HandPose, name="forward_kinematics",
             responses=problem_responses(400, 401, 404, 413, 422, 503))
def forward_kinematics(name: Annotated[str, Path(max_length=NAME_LENGTH)],
                       body: ForwardKinematicsRequest, resources: Ready) -> HandPose:
    """Where the hand is at the joint positions ``start`` (the same object a trajectory
    request's ``start`` takes): position and rotation in the base frame."""
    from gesto.planning.goals import check_start
    from gesto.service.robot_info import hand_pose

    robot = resources.robot(name)
    return HandPose(**hand_pose(robot, check_start(robot, body.start)))
