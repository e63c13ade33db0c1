"""How much of each joint limit a parametrization uses, on the grid and between its nodes, and
where the limits bind.

The limits are enforced at the grid's nodes (``constraints.py``). Between two nodes the joint
velocity |q'(s)| sdot(s) and acceleration q'(s) sddot + q''(s) sdot^2 are smooth but not
linear (q' is quadratic on the spline's pieces, sdot^2 linear), so they can pass a limit by a
few hundredths of a percent there. ``dense_usage`` evaluates them at ``INTERIOR`` points inside
every interval as well: the retiming modes hold the limits on these points (tightening the
limits they solve against when needed, see ``modes.py``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planning.retiming.constraints import AccelerationRows, VelocityLimit
from planning.retiming.grid import PathGrid

BINDING = 1.0 - 1e-4  # a limit used at least this much is binding


@dataclass(frozen=True)
class LimitUsage:
    """|qd| / v_max at the nodes, shape (N, n), and |qdd| / a_max at both ends of every
    interval, shape (N - 1, 2, n), for one parametrization b on one grid."""

    velocity: np.ndarray
    acceleration: np.ndarray

    @property
    def worst(self) -> float:
        return float(max(self.velocity.max(), self.acceleration.max()))


def limit_usage(grid: PathGrid, b: np.ndarray, velocity: VelocityLimit,
                rows: AccelerationRows) -> LimitUsage:
    return LimitUsage(velocity=velocity.values(grid, b) / velocity.velocity,
                      acceleration=rows.usage(b))


INTERIOR = (0.25, 0.5, 0.75)  # fractions of each interval where ``dense_usage`` also looks


@dataclass(frozen=True)
class DenseUsage:
    """The largest |qd| / v_max and |qdd| / a_max per joint over the nodes and ``INTERIOR``
    points of every interval, shape (n,) each, and where the worst of each is [m]."""

    velocity: np.ndarray
    acceleration: np.ndarray
    velocity_at: np.ndarray  # (n,) arc length of each joint's largest velocity use
    acceleration_at: np.ndarray

    @property
    def worst(self) -> float:
        return float(max(self.velocity.max(), self.acceleration.max()))


@dataclass(frozen=True)
class InteriorPoints:
    """The ``INTERIOR`` points of every interval of a grid [m] and the joint path's q'(s),
    q''(s) there, shape (N - 1) * len(INTERIOR) (by n): they depend on the grid only, so one
    retiming evaluates the spline there once for all its checks."""

    s: np.ndarray
    dq: np.ndarray
    ddq: np.ndarray


def interior_points(path, grid: PathGrid) -> InteriorPoints:
    s = (grid.s[:-1, None] + grid.step[:, None] * np.asarray(INTERIOR)).ravel()
    return InteriorPoints(s=s, dq=path(s, 1), ddq=path(s, 2))


def dense_usage(path, grid: PathGrid, b: np.ndarray, velocity: np.ndarray,
                acceleration: np.ndarray, inner: InteriorPoints | None = None) -> DenseUsage:
    """Limit use of the parametrization b [m^2/s^2] on ``grid`` of ``path`` (a ``JointPath``)
    at the nodes and inside every interval, against ``velocity`` [rad/s] and
    ``acceleration`` [rad/s^2], shape (n,). ``inner`` is ``interior_points(path, grid)``,
    computed here when not given."""
    inner = inner or interior_points(path, grid)
    b = np.maximum(np.asarray(b, dtype=float), 0.0)
    a = (b[1:] - b[:-1]) / (2.0 * grid.step)
    frac = np.asarray(INTERIOR)
    s_in, ddq_in = inner.s, inner.ddq
    b_in = (b[:-1, None] + (b[1:] - b[:-1])[:, None] * frac).ravel()
    a_in = np.repeat(a, frac.size)
    s_all = np.concatenate([grid.s, s_in])
    b_all = np.concatenate([b, b_in])
    dq = np.concatenate([grid.dq, inner.dq])
    qd = np.abs(dq) * np.sqrt(b_all)[:, None] / velocity
    # Each node on both sides, with the acceleration of the interval before and after it.
    qdd = np.concatenate([
        grid.dq[:-1] * a[:, None] + grid.ddq[:-1] * b[:-1, None],
        grid.dq[1:] * a[:, None] + grid.ddq[1:] * b[1:, None],
        dq[grid.size:] * a_in[:, None] + ddq_in * b_in[:, None],
    ])
    s_acc = np.concatenate([grid.s[:-1], grid.s[1:], s_in])
    qdd = np.abs(qdd) / acceleration
    iv, ia = qd.argmax(axis=0), qdd.argmax(axis=0)
    columns = np.arange(qd.shape[1])
    return DenseUsage(velocity=qd[iv, columns], acceleration=qdd[ia, columns],
                      velocity_at=s_all[iv], acceleration_at=s_acc[ia])


@dataclass(frozen=True)
class Binding:
    """A joint limit the parametrization runs at, from ``start`` to ``end`` [s]."""

    joint: str
    quantity: str  # "velocity" or "acceleration"
    start: float
    end: float


def bindings(usage: LimitUsage, node_time: np.ndarray, joint_names) -> tuple[Binding, ...]:
    """Spans of consecutive nodes where a joint runs at a limit, ordered by start time.

    ``node_time`` [s], shape (N,), is when the parametrization passes each node; an
    acceleration row at the end e of interval i belongs to node i + e.
    """
    n_nodes = node_time.size
    acc_nodes = np.zeros((n_nodes, usage.acceleration.shape[2]), dtype=bool)
    hot = usage.acceleration >= BINDING
    acc_nodes[:-1] |= hot[:, 0]
    acc_nodes[1:] |= hot[:, 1]
    found = []
    for quantity, at_limit in (("velocity", usage.velocity >= BINDING), ("acceleration",
                                                                          acc_nodes)):
        # Every joint at once: +1 where a span starts, -1 one past where it ends. Scanned
        # joint by joint (the transpose), starts and ends come in the same order, so they pair.
        padded = np.zeros((at_limit.shape[1], n_nodes + 2), dtype=np.int8)
        padded[:, 1:-1] = at_limit.T
        edges = np.diff(padded, axis=1)
        joints, starts = np.nonzero(edges == 1)
        _, stops = np.nonzero(edges == -1)
        found.extend(
            Binding(joint=joint_names[j], quantity=quantity, start=float(node_time[start]),
                    end=float(node_time[stop - 1]))
            for j, start, stop in zip(joints.tolist(), starts.tolist(), stops.tolist(),
                                      strict=True)
        )
    return tuple(sorted(found, key=lambda x: (x.start, x.joint, x.quantity)))
