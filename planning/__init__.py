"""From a desired end-effector speed profile to a joint trajectory within the robot's limits."""

from planning.cartesian import CartesianPath, cartesian_path
from planning.errors import (
    InfeasibleProfile,
    InvalidArgument,
    InvalidStart,
    PlanningError,
    RetimingFailed,
    UnplannableGoal,
    UnreachablePath,
)
from planning.ik import JointPath, joint_path
from planning.metrics import Distortion, distortion
from planning.plan import MODES, Plan, PlanLegibility, plan
from planning.profile import DesiredMotion, rescale
from planning.retiming import Envelope, RetimeStatus, Retiming, retime
from planning.tracking import TrackingMetrics, tracking_metrics
from planning.trajectory import JointTrajectory
from planning.validation import Validation, validate

__all__ = [
    "MODES",
    "CartesianPath",
    "DesiredMotion",
    "Distortion",
    "Envelope",
    "InfeasibleProfile",
    "InvalidArgument",
    "InvalidStart",
    "JointPath",
    "JointTrajectory",
    "Plan",
    "PlanLegibility",
    "PlanningError",
    "RetimeStatus",
    "Retiming",
    "RetimingFailed",
    "TrackingMetrics",
    "UnplannableGoal",
    "UnreachablePath",
    "Validation",
    "cartesian_path",
    "distortion",
    "joint_path",
    "plan",
    "rescale",
    "retime",
    "tracking_metrics",
    "validate",
]
