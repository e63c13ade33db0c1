"""Stage 1: the straight Cartesian movement of a plane, parametrized by arc length.

Paths follow toppra's ``AbstractGeometricPath`` interface (``__call__(s, order)``, ``dof``,
``path_interval``), as do joint paths and retimed trajectories, so every later stage can take
any of them.
"""

from __future__ import annotations

import numpy as np
from toppra.interpolator import AbstractGeometricPath

from planning.errors import InvalidArgument
from robots import Robot
from robots.arrays import frozen

MIN_LENGTH = 1e-3  # [m]: below this a "movement" is numerical noise
MAX_LENGTH = 5.0  # [m]: farther than any arm here reaches (and the IK grid would not fit)


class CartesianPath(AbstractGeometricPath):
    """p(s) = start + s * direction for s in [0, length], the hand orientation held fixed.

    ``__call__(s, order)`` gives the position [m] (order 0), dp/ds (order 1) or d2p/ds2
    (order 2), shape (3,) for a scalar s or (len(s), 3) for an array.
    """

    def __init__(self, start: np.ndarray, direction: np.ndarray, length: float,
                 rotation: np.ndarray, plane: str = ""):
        self.start = frozen(start)
        self.direction = frozen(direction)
        self.length = float(length)
        self.rotation = frozen(rotation)  # hand orientation in the base frame, (3, 3)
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
        """The 4x4 target pose of the hand at arc length ``s``."""
        pose = np.eye(4)
        pose[:3, :3] = self.rotation
        pose[:3, 3] = self(s)
        return pose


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
