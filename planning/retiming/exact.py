"""``exact``: the desired profile as it is, or ``InfeasibleProfile`` naming the worst breach.

The check is the one every mode is held to: joint velocities and accelerations at every node
and inside every interval of the grid (``usage.dense_usage``). The desired motion starts and
ends at rest (``profile.rescale``), so there is no speed step at an end to check. Of all
breaches the error names the *worst* one (largest required value over limit), not the first in
time: that is the joint and the moment that would have to change most for the profile to
become feasible.
"""

from __future__ import annotations

import numpy as np

from gesto.planning.errors import InfeasibleProfile
from gesto.planning.retiming.grid import PathGrid
from gesto.planning.retiming.parametrization import PathParametrization
from gesto.planning.retiming.usage import DenseUsage


def check_exact(usage: DenseUsage, parametrization: PathParametrization, grid: PathGrid,
                joint_names, velocity: np.ndarray, acceleration: np.ndarray,
                feasible: float) -> None:
    """Raise ``InfeasibleProfile`` if ``usage`` exceeds ``feasible`` (1 plus the tolerance)
    anywhere; do nothing otherwise."""
    if usage.worst <= feasible:
        return
    if usage.velocity.max() >= usage.acceleration.max():
        joint = int(np.argmax(usage.velocity))
        ratio, limit, where = usage.velocity[joint], velocity[joint], usage.velocity_at[joint]
        quantity, unit = "velocity", "rad/s"
    else:
        joint = int(np.argmax(usage.acceleration))
        ratio, limit = usage.acceleration[joint], acceleration[joint]
        where, quantity, unit = usage.acceleration_at[joint], "acceleration", "rad/s^2"
    raise InfeasibleProfile(joint=joint_names[joint], time=_time_at(parametrization, grid, where),
                            quantity=quantity, required=float(ratio * limit),
                            limit=float(limit), unit=unit)


def _time_at(parametrization: PathParametrization, grid: PathGrid, s: float) -> float:
    """When the parametrization passes arc length ``s`` [m] (on its way out of a dwell)."""
    i = int(np.clip(np.searchsorted(grid.s, s, side="right") - 1, 0, grid.size - 2))
    v0 = float(np.sqrt(parametrization.b[i]))
    a = float(parametrization.acceleration[i])
    d = float(s - grid.s[i])
    if abs(a) > 1e-12:
        tau = (np.sqrt(max(v0 * v0 + 2.0 * a * d, 0.0)) - v0) / a
    else:
        tau = d / v0 if v0 > 0 else 0.0
    return float(parametrization.departure[i] + max(tau, 0.0))
