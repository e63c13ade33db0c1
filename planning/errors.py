"""Errors of the planning package. Each message names the cause and the value."""


class PlanningError(ValueError):
    """Base of every error the planning package raises on bad input."""


class InvalidArgument(PlanningError):
    """An argument is out of its accepted range (length, control rate, profile, mode...)."""


class InvalidStart(InvalidArgument):
    """``start`` does not fit the robot: a joint it does not have, one of its joints missing,
    or a value outside that joint's range (which joints a robot has, and their ranges, are
    the robot's, not the request's schema)."""


class UnplannableGoal(InvalidArgument):
    """The goal's geometry rules it out: a point beyond the arm's reach, or a path too short
    to be a movement or longer than any arm here reaches."""


class UnreachablePath(PlanningError):
    """IK found no configuration within tolerance at some point of the path."""

    def __init__(self, robot: str, s: float, position_error: float, orientation_error: float,
                 detail: str = "", fraction: float | None = None, point=None,
                 reason: str = ""):
        self.robot = robot
        self.s = s
        self.position_error = position_error
        self.orientation_error = orientation_error
        self.fraction = fraction
        self.point = None if point is None else [float(v) for v in point]
        self.reason = reason
        extra = f" ({detail})" if detail else ""
        where = f" ({fraction:.0%} of the path)" if fraction is not None else ""
        at = (f", point [{', '.join(f'{v:.3f}' for v in self.point)}] m"
              if self.point is not None else "")
        why = f"; {reason}" if reason else ""
        super().__init__(
            f"{robot} cannot reach the path at arc length s = {s:.3f} m{where}{at}: remaining "
            f"error {position_error * 1000:.1f} mm, {orientation_error:.2f} deg{extra}{why}"
        )


class InfeasibleProfile(PlanningError):
    """The requested speed profile breaks a joint limit (``exact`` mode)."""

    def __init__(self, joint: str, time: float, quantity: str, required: float, limit: float,
                 unit: str):
        self.joint = joint
        self.time = time
        self.quantity = quantity
        self.required = required
        self.limit = limit
        super().__init__(
            f"the profile needs joint {joint} {quantity} {required:.3f} {unit} at t = "
            f"{time:.3f} s, above its limit {limit:.3f} {unit}"
        )


class RetimingFailed(PlanningError):
    """No time parametrization could be computed along the path (a solver failed, or the path
    cannot be traversed within the limits at all). The message names the solver and the cause."""
