"""Joint velocity and acceleration limits as constraints on b = sdot^2 over a ``PathGrid``.

On the grid the unknowns are b_i = sdot(s_i)^2 [m^2/s^2], and the path acceleration is constant
on each interval, a_i = (b_{i+1} - b_i) / (2 ds_i) [m/s^2]. Then

- joint velocity, q'(s) sdot: |q'_j(s_i)| sqrt(b_i) <= v_j, a bound b_i <= v_j^2 / q'_j(s_i)^2;
- joint acceleration, q'(s) a + q''(s) b: linear in (b_i, b_{i+1}). It is enforced at both ends
  of each interval with that interval's a (toppra's "interpolation" discretization), so the
  joint acceleration on either side of every node is within the limit.

Each limit returns its constraint data (bounds, or rows with coefficients and limits) so the
solvers and the checks share one definition, and tests can inspect it without solving.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gesto.planning.retiming.grid import PathGrid

TINY_SLOPE = 1e-12  # [rad/m]: below this a joint does not move along the path


@dataclass(frozen=True)
class VelocityLimit:
    """|qd_j| <= velocity_j [rad/s], shape (n,)."""

    velocity: np.ndarray

    def bounds(self, grid: PathGrid) -> np.ndarray:
        """Largest b_i the limits allow at each node [m^2/s^2], shape (N,)."""
        slope2 = np.maximum(grid.dq**2, TINY_SLOPE**2)
        return np.min(self.velocity**2 / slope2, axis=1)

    def values(self, grid: PathGrid, b: np.ndarray) -> np.ndarray:
        """|qd| [rad/s] at each node for the squared path speeds ``b``, shape (N, n)."""
        return np.abs(grid.dq) * np.sqrt(np.maximum(b, 0.0))[:, None]


@dataclass(frozen=True)
class AccelerationRows:
    """Joint accelerations at the two ends of every interval as linear functions of b.

    For interval i, end e (0: at s_i, 1: at s_{i+1}) and joint j the joint acceleration is
    ``lower[i, e, j] * b_i + upper[i, e, j] * b_{i+1}`` [rad/s^2] and must stay within
    ``[-limit[j], limit[j]]``. Arrays have shape (N - 1, 2, n).
    """

    lower: np.ndarray
    upper: np.ndarray
    limit: np.ndarray  # [rad/s^2], (n,)

    def values(self, b: np.ndarray) -> np.ndarray:
        """Joint accelerations [rad/s^2] for squared path speeds ``b``, shape (N - 1, 2, n)."""
        return self.lower * b[:-1, None, None] + self.upper * b[1:, None, None]

    def usage(self, b: np.ndarray) -> np.ndarray:
        """|joint acceleration| as a fraction of its limit, shape (N - 1, 2, n)."""
        return np.abs(self.values(b)) / self.limit


@dataclass(frozen=True)
class AccelerationLimit:
    """|qdd_j| <= acceleration_j [rad/s^2], shape (n,)."""

    acceleration: np.ndarray

    def rows(self, grid: PathGrid) -> AccelerationRows:
        half = (0.5 / grid.step)[:, None]  # d a_i / d b_{i+1} = -d a_i / d b_i
        dq, ddq = grid.dq, grid.ddq
        lower = np.stack([-dq[:-1] * half + ddq[:-1], -dq[1:] * half], axis=1)
        upper = np.stack([dq[:-1] * half, dq[1:] * half + ddq[1:]], axis=1)
        return AccelerationRows(lower=lower, upper=upper, limit=np.asarray(self.acceleration))
