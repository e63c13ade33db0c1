"""Stage 4, retiming: a time parametrization of a joint path within the joint limits.

``retime`` is the entry point; the modules below it are one concern each: the shared grid, the
limits as constraints on b = sdot^2, the mapping to time, and one module per mode.
"""

from gesto.planning.retiming.closest import (
    JERK_WEIGHT,
    ClosestProblem,
    build_closest,
    solve_closest,
)
from gesto.planning.retiming.constraints import AccelerationLimit, AccelerationRows, VelocityLimit
from gesto.planning.retiming.grid import DesiredOnGrid, PathGrid, build_grid
from gesto.planning.retiming.modes import (
    GRID_MODES,
    LIMIT_TOLERANCE,
    MODES,
    TRAJECTORY_TOLERANCE,
    Closest,
    Exact,
    Problem,
    RetimeStatus,
    Retiming,
    Scaled,
    Solution,
    TimeOptimal,
    check_mode,
    grid_mode,
    retime,
)
from gesto.planning.retiming.parametrization import PathParametrization, parametrize
from gesto.planning.retiming.time_optimal import Envelope, time_optimal, toppra_instance
from gesto.planning.retiming.usage import (
    Binding,
    DenseUsage,
    LimitUsage,
    bindings,
    dense_usage,
    limit_usage,
)

__all__ = [
    "GRID_MODES",
    "JERK_WEIGHT",
    "LIMIT_TOLERANCE",
    "MODES",
    "TRAJECTORY_TOLERANCE",
    "AccelerationLimit",
    "AccelerationRows",
    "Binding",
    "Closest",
    "ClosestProblem",
    "DenseUsage",
    "DesiredOnGrid",
    "Envelope",
    "Exact",
    "LimitUsage",
    "PathGrid",
    "PathParametrization",
    "Problem",
    "RetimeStatus",
    "Retiming",
    "Scaled",
    "Solution",
    "TimeOptimal",
    "VelocityLimit",
    "bindings",
    "build_closest",
    "build_grid",
    "check_mode",
    "dense_usage",
    "grid_mode",
    "limit_usage",
    "parametrize",
    "retime",
    "solve_closest",
    "time_optimal",
    "toppra_instance",
]
