"""A path parametrization s(t) given by b = sdot^2 on the nodes of a grid, and its timing.

Between two nodes the path acceleration is constant, a_i = (b_{i+1} - b_i) / (2 ds_i), so the
time to cross the interval is exact, tau_i = 2 ds_i / (sdot_i + sdot_{i+1}) (the mean speed
of a constant-acceleration segment is the mean of its end speeds). That stays finite where
sdot = 0 at one end, as at the start and end of a rest-to-rest motion, where integrating
ds / sdot numerically would not. A node may also hold a *dwell*: time spent at rest there.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gesto.planning.errors import RetimingFailed
from gesto.robots.arrays import frozen


@dataclass(frozen=True)
class PathParametrization:
    """s(t), sdot(t) and sddot(t) for ``b`` [m^2/s^2] on the nodes ``s`` [m], both (N,).

    ``arrival[i]`` is when the path reaches node i and ``departure[i] = arrival[i] +
    dwell[i]`` when it leaves [s]; ``acceleration[i]`` is sddot on interval i [m/s^2].
    """

    s: np.ndarray
    b: np.ndarray
    dwell: np.ndarray
    arrival: np.ndarray
    departure: np.ndarray
    acceleration: np.ndarray

    @property
    def sdot(self) -> np.ndarray:
        """Path speed at the nodes [m/s], shape (N,)."""
        return np.sqrt(self.b)

    @property
    def duration(self) -> float:
        return float(self.departure[-1])

    def _locate(self, t):
        t = np.asarray(t, dtype=float)
        # Interval i is crossed during [departure[i], arrival[i + 1]].
        i = np.clip(np.searchsorted(self.departure, t, side="right") - 1, 0, self.s.size - 2)
        tau = np.clip(t - self.departure[i], 0.0, None)
        tau = np.minimum(tau, self.arrival[i + 1] - self.departure[i])
        return i, tau

    def position(self, t) -> np.ndarray:
        """s(t) [m]; before the start the path is at s_0, after the end at s_{N-1}."""
        i, tau = self._locate(t)
        v0 = np.sqrt(self.b[i])
        s = self.s[i] + v0 * tau + 0.5 * self.acceleration[i] * tau**2
        return np.clip(s, self.s[i], self.s[i + 1])

    def velocity(self, t) -> np.ndarray:
        """sdot(t) [m/s]."""
        i, tau = self._locate(t)
        v = np.sqrt(self.b[i]) + self.acceleration[i] * tau
        # Round-off can take a decelerating segment a hair below zero at its end.
        return np.clip(v, 0.0, np.sqrt(np.maximum(self.b[i], self.b[i + 1])))

    def acceleration_at(self, t) -> np.ndarray:
        """sddot(t) [m/s^2]; zero while dwelling at a node."""
        t = np.asarray(t, dtype=float)
        i, _ = self._locate(t)
        dwelling = (t < self.departure[i]) | (t > self.arrival[i + 1])
        return np.where(dwelling, 0.0, self.acceleration[i])


def parametrize(s: np.ndarray, b: np.ndarray, dwell: np.ndarray | None = None
                ) -> PathParametrization:
    """Timing of the squared path speeds ``b`` [m^2/s^2] on nodes ``s`` [m].

    Negative round-off in ``b`` is clipped to zero; a tiny positive b is a real (slow)
    speed, kept as it is. Dwell is kept only at nodes where the path is at rest (b = 0).
    Raises ``RetimingFailed`` if an interval would take forever (zero speed at both of its
    ends).
    """
    s = np.asarray(s, dtype=float)
    b = np.maximum(np.asarray(b, dtype=float), 0.0)
    dwell = np.zeros(s.size) if dwell is None else np.where(b == 0.0, dwell, 0.0)
    ds = np.diff(s)
    v = np.sqrt(b)
    mean = v[:-1] + v[1:]
    stuck = np.flatnonzero(mean <= 0.0)
    if stuck.size:
        i = int(stuck[0])
        raise RetimingFailed(f"the path speed is zero on both sides of s = {s[i]:.4f} .. "
                             f"{s[i + 1]:.4f} m: that stretch would take forever")
    tau = 2.0 * ds / mean
    acceleration = (b[1:] - b[:-1]) / (2.0 * ds)
    arrival = np.zeros(s.size)
    arrival[1:] = np.cumsum(dwell[:-1] + tau)
    departure = arrival + dwell
    return PathParametrization(
        s=frozen(s), b=frozen(b), dwell=frozen(dwell), arrival=frozen(arrival),
        departure=frozen(departure), acceleration=frozen(acceleration),
    )
