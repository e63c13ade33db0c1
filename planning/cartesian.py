"""Stage 1: where the hand goes, as a Cartesian path parametrized by arc length.

Three kinds of goal, one interface: a plane's straight line (``cartesian_path``, or
``plane_from`` to start it at the hand), a straight line to a target point (``line_to``), and a
smooth curve through waypoints (``through``: ``CurvePath``, a natural cubic spline, continuous
in tangent and curvature). Every path carries the hand orientation to hold along it, or None
when only the position matters (``orientation="free"``).

Paths follow toppra's ``AbstractGeometricPath`` interface (``__call__(s, order)``, ``dof``,
``path_interval``), as do joint paths and retimed trajectories, so every later stage can take
any of them.
"""

from __future__ import annotations

import numpy as np
from scipy.interpolate import CubicSpline
from toppra.interpolator import AbstractGeometricPath

from gesto.planning.errors import InvalidArgument, UnplannableGoal
from gesto.robots import Robot
from gesto.robots.arrays import frozen

MIN_LENGTH = 1e-3  # [m]: below this a "movement" is numerical noise
MAX_LENGTH = 5.0  # [m]: farther than any arm here reaches (and the IK grid would not fit)


ORIENTATIONS = ("hold", "free")


class CartesianPath(AbstractGeometricPath):
    """p(s) = start + s * direction for s in [0, length], the hand orientation held fixed
    (``rotation``, or None when it is free).

    ``__call__(s, order)`` gives the position [m] (order 0), dp/ds (order 1) or d2p/ds2
    (order 2), shape (3,) for a scalar s or (len(s), 3) for an array.
    """

    def __init__(self, start: np.ndarray, direction: np.ndarray, length: float,
                 rotation: np.ndarray | None, plane: str = ""):
        self.start = frozen(start)
        self.direction = frozen(direction)
        self.length = float(length)
        # hand orientation in the base frame, (3, 3); None: free
        self.rotation = None if rotation is None else frozen(rotation)
        self.plane = plane

    def __call__(self, path_positions, order: int = 0) -> np.ndarray:
        s = np.asarray(path_positions, dtype=float)
        if order == 0:
            out = self.start + s[..., None] * self.direction
        elif order == 1:
            out = np.broadcast_to(self.direction, (*s.shape, 3)).copy()
        else:
            out = np.zeros((*s.shape, 3))
        return out

    @property
    def dof(self) -> int:
        return 3

    @property
    def path_interval(self) -> np.ndarray:
        return np.array([0.0, self.length])

    @property
    def end(self) -> np.ndarray:
        return self.start + self.length * self.direction

    def pose(self, s: float) -> np.ndarray:
        """The 4x4 target pose of the hand at arc length ``s`` (identity rotation if free)."""
        pose = np.eye(4)
        if self.rotation is not None:
            pose[:3, :3] = self.rotation
        pose[:3, 3] = self(s)
        return pose


class CurvePath(CartesianPath):
    """A smooth path through ``points`` (k, 3) [m]: the natural cubic spline through them on
    chord-length knots (C2: continuous tangent and curvature, zero curvature at both ends),
    reparametrized by arc length.

    Arc length is integrated by 8-point Gauss-Legendre quadrature on a fine grid of the spline
    parameter u; ``__call__`` maps s to u (interpolation, then Newton steps on s(u) - s), and
    the derivatives in s follow from those in u: p' = p_u / |p_u|, p'' = (p_uu - (p_uu . p')
    p') / |p_u|^2.
    """

    SAMPLES_PER_SPAN = 64

    def __init__(self, points: np.ndarray, rotation: np.ndarray | None, plane: str = ""):
        points = np.asarray(points, dtype=float)
        chords = np.linalg.norm(np.diff(points, axis=0), axis=1)
        knots = np.concatenate([[0.0], np.cumsum(chords)])
        self._spline = CubicSpline(knots, points, bc_type="natural")
        self._velocity = self._spline.derivative(1)
        self._acceleration = self._spline.derivative(2)
        u = np.linspace(0.0, knots[-1], self.SAMPLES_PER_SPAN * (points.shape[0] - 1) + 1)
        self._u = u
        self._s = np.concatenate([[0.0], np.cumsum(self._arc(u[:-1], u[1:]))])
        self.points = frozen(points)
        length = float(self._s[-1])
        chord = points[-1] - points[0]
        super().__init__(points[0], chord / max(np.linalg.norm(chord), 1e-12), length,
                         rotation, plane)

    def _arc(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        x, w = np.polynomial.legendre.leggauss(8)
        mid, half = 0.5 * (a + b), 0.5 * (b - a)
        u = mid[:, None] + half[:, None] * x[None, :]
        speed = np.linalg.norm(self._velocity(u), axis=-1)
        return half * (speed @ w)

    def parameter(self, s) -> np.ndarray:
        """The spline parameter u at arc lengths ``s``."""
        s = np.clip(np.asarray(s, dtype=float), 0.0, self.length)
        u = np.interp(s, self._s, self._u)
        base = np.clip(np.searchsorted(self._u, u, side="right") - 1, 0, self._u.size - 2)
        for _ in range(3):
            arc = self._s[base] + self._arc(np.atleast_1d(self._u[base]),
                                            np.atleast_1d(u)).reshape(np.shape(u))
            speed = np.linalg.norm(self._velocity(u), axis=-1)
            u = u - (arc - s) / np.maximum(speed, 1e-12)
        return u

    def __call__(self, path_positions, order: int = 0) -> np.ndarray:
        u = self.parameter(path_positions)
        if order == 0:
            return self._spline(u)
        velocity = self._velocity(u)
        norm = np.linalg.norm(velocity, axis=-1, keepdims=True)
        tangent = velocity / norm
        if order == 1:
            return tangent
        acceleration = self._acceleration(u)
        along = np.sum(acceleration * tangent, axis=-1, keepdims=True)
        return (acceleration - along * tangent) / norm**2

    @property
    def end(self) -> np.ndarray:
        return np.array(self.points[-1])


def cartesian_path(robot: Robot, plane: str, length: float | None = None) -> CartesianPath:
    """The straight movement of ``plane``: from ``center - length/2*direction`` to
    ``center + length/2*direction`` [m], with the hand orientation of the start configuration.

    ``length`` defaults to the plane's own. Raises ``UnknownPlane`` for a plane the robot does
    not define and ``InvalidArgument`` for a length that is not a positive finite number.
    """
    spec = robot.plane(plane)
    if length is None:
        length = spec.length
    if isinstance(length, bool) or not isinstance(length, int | float) \
            or not np.isfinite(length) or not MIN_LENGTH <= length <= MAX_LENGTH:
        raise InvalidArgument(f"length must be a finite number from {MIN_LENGTH} to "
                              f"{MAX_LENGTH:g} m, got {length!r}")
    rotation = robot.fk(robot.start_configuration)[:3, :3]
    start = spec.center - 0.5 * float(length) * spec.direction
    return CartesianPath(start, spec.direction, float(length), rotation, plane=plane)


def check_orientation(orientation) -> str:
    if orientation not in ORIENTATIONS:
        raise InvalidArgument(f"orientation must be 'hold' or 'free', got {orientation!r}")
    return orientation


def check_point(point, name: str) -> np.ndarray:
    """``point`` as a finite (3,) array [m], or ``InvalidArgument`` naming ``name``."""
    try:
        value = np.asarray(point, dtype=float)
    except (TypeError, ValueError):
        raise InvalidArgument(f"{name} must be three numbers [x, y, z] in metres, got "
                              f"{point!r}") from None
    if value.shape != (3,) or not np.all(np.isfinite(value)):
        raise InvalidArgument(f"{name} must be three finite numbers [x, y, z] in metres, got "
                              f"{point!r}")
    return value


def _check_length(length: float, what: str) -> None:
    if length < MIN_LENGTH:
        raise UnplannableGoal(f"{what} is {length * 1000:.3f} mm long: under "
                              f"{MIN_LENGTH * 1000:g} mm there is no movement to plan")
    if length > MAX_LENGTH:
        raise UnplannableGoal(f"{what} is {length:.2f} m long, more than {MAX_LENGTH:g} m, "
                              f"farther than any arm here reaches")


def _rotation(robot: Robot, start: np.ndarray, orientation: str) -> np.ndarray | None:
    return robot.pose(start)[:3, :3] if check_orientation(orientation) == "hold" else None


def plane_from(robot: Robot, plane: str, start: np.ndarray, length: float | None = None,
               orientation: str = "hold") -> CartesianPath:
    """The plane's straight line starting at the hand at configuration ``start``."""
    line = cartesian_path(robot, plane, length)
    hand = robot.pose(start)[:3, 3]
    return CartesianPath(hand, line.direction, line.length, _rotation(robot, start, orientation),
                         plane=plane)


def line_to(robot: Robot, start: np.ndarray, target, orientation: str = "hold"
            ) -> CartesianPath:
    """The straight line from the hand at ``start`` to ``target`` [m]."""
    target = check_point(target, "target")
    hand = robot.pose(start)[:3, 3]
    length = float(np.linalg.norm(target - hand))
    _check_length(length, "the path from the hand to the target")
    return CartesianPath(hand, (target - hand) / length, length,
                         _rotation(robot, start, orientation), plane="target")


def through(robot: Robot, start: np.ndarray, waypoints, orientation: str = "hold"
            ) -> CurvePath:
    """The smooth path from the hand at ``start`` through ``waypoints`` (two or more) [m]."""
    if isinstance(waypoints, str | bytes) or not hasattr(waypoints, "__len__") \
            or len(waypoints) < 2:
        raise InvalidArgument("waypoints must be a list of two or more points [x, y, z]")
    points = [robot.pose(start)[:3, 3]]
    for i, point in enumerate(waypoints):
        points.append(check_point(point, f"waypoints[{i}]"))
        gap = float(np.linalg.norm(points[-1] - points[-2]))
        if gap < MIN_LENGTH:
            before = "the hand at start" if i == 0 else f"waypoints[{i - 1}]"
            raise UnplannableGoal(f"waypoints[{i}] is {gap * 1000:.3f} mm from {before}: "
                                  f"consecutive points must be at least "
                                  f"{MIN_LENGTH * 1000:g} mm apart")
    chord = float(np.linalg.norm(np.diff(points, axis=0), axis=1).sum())
    _check_length(chord, "the path through the waypoints")
    return CurvePath(np.array(points), _rotation(robot, start, orientation), plane="waypoints")
