"""From a desired end-effector speed profile to a joint trajectory within the robot's limits."""

from gesto.planning.cartesian import CartesianPath, cartesian_path
from gesto.planning.errors import (
    InfeasibleProfile,
    InvalidArgument,
    InvalidStart,
    PlanningError,
    RetimingFailed,
    UnplannableGoal,
    UnreachablePath,
)
from gesto.planning.ik import JointPath, joint_path
from gesto.planning.metrics import Distortion, distortion
from gesto.planning.plan import MODES, Plan, PlanLegibility, plan
from gesto.planning.profile import DesiredMotion, rescale
from gesto.planning.retiming import Envelope, RetimeStatus, Retiming, retime
from gesto.planning.tracking import TrackingMetrics, tracking_metrics
from gesto.planning.trajectory import JointTrajectory
from gesto.planning.validation import Validation, validate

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
