"""Robot arms: specs, Pinocchio kinematics, MuJoCo models and the tracking simulation."""

from gesto.robots.errors import (
    InvalidConfiguration,
    InvalidSpec,
    RobotError,
    UnknownPlane,
    UnknownRobot,
)
from gesto.robots.registry import ROBOTS_DIR_ENV, SpecProblem, get_robot, list_robots, spec_problems
from gesto.robots.robot import JointLimits, Plane, Robot

__all__ = [
    "ROBOTS_DIR_ENV",
    "InvalidConfiguration",
    "InvalidSpec",
    "JointLimits",
    "Plane",
    "Robot",
    "RobotError",
    "SpecProblem",
    "UnknownPlane",
    "UnknownRobot",
    "get_robot",
    "list_robots",
    "spec_problems",
]
