"""How much of each joint limit a parametrization uses, on the grid and between its nodes, and
where the limits bind.

The limits are enforced at the grid's nodes (``constraints.py``). Between two nodes the joint
velocity |q'(s)| sdot(s) and acceleration q'(s) sddot + q''(s) sdot^2 are smooth but not
linear (q' is quadratic on the spline's pieces, sdot^2 linear), so they can pass a limit
there: by up to 3.7% on random target paths when only the nodes and three interior points of
each interval were checked. ``dense_usage`` finds their exact maximum over every interval
instead; the retiming modes hold the limits on it (tightening the limits they solve against,
or slowing the motion, when needed: see ``modes.py``).
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from gesto.planning.retiming.constraints import AccelerationRows, VelocityLimit
from gesto.planning.retiming.grid import PathGrid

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


@dataclass(frozen=True)
class DenseUsage:
    """The largest |qd| / v_max and |qdd| / a_max per joint over the whole parametrization,
    nodes and every instant between them, shape (n,) each, and where each is
    (``velocity_at``, ``acceleration_at``, (n,) [m], found when asked: only errors need it)."""

    velocity: np.ndarray
    acceleration: np.ndarray
    _locate: Callable[[], tuple[np.ndarray, np.ndarray]] = field(repr=False, compare=False)
    _per_interval: Callable[[], np.ndarray] = field(repr=False, compare=False)

    @property
    def worst(self) -> float:
        return float(max(self.velocity.max(), self.acceleration.max()))

    @functools.cached_property
    def intervals(self) -> np.ndarray:
        """The largest use of any limit by any joint over each interval, its ends included,
        shape (N - 1,) (computed when asked: only a motion over a limit needs it)."""
        return self._per_interval()

    @functools.cached_property
    def _located(self) -> tuple[np.ndarray, np.ndarray]:
        return self._locate()

    @property
    def velocity_at(self) -> np.ndarray:
        return self._located[0]

    @property
    def acceleration_at(self) -> np.ndarray:
        return self._located[1]


@dataclass(frozen=True)
class InteriorPoints:
    """The joint path's q'(s), q''(s) at the midpoint of every interval of a grid, shape
    (N - 1, n), with what ``dense_usage`` derives from them and the nodes alone (q' = d0 + c1 f
    + c2 f^2 on each interval's fraction f): they depend on the grid only, so one retiming
    computes them once for all its checks."""

    dq: np.ndarray
    ddq: np.ndarray
    c1: np.ndarray  # (N - 1, n) [rad/m]
    c2: np.ndarray
    dq2: np.ndarray  # q'^2 at the nodes, (N, n)


def interior_points(path, grid: PathGrid) -> InteriorPoints:
    s = grid.s[:-1] + 0.5 * grid.step
    dq = path(s, 1)
    d0, d1 = grid.dq[:-1], grid.dq[1:]
    return InteriorPoints(dq=dq, ddq=path(s, 2), c1=4.0 * dq - 3.0 * d0 - d1,
                          c2=2.0 * (d0 + d1) - 4.0 * dq, dq2=grid.dq**2)


def dense_usage(path, grid: PathGrid, b: np.ndarray, velocity: np.ndarray,
                acceleration: np.ndarray, inner: InteriorPoints | None = None) -> DenseUsage:
    """Limit use of the parametrization b [m^2/s^2] on ``grid`` of ``path`` (a ``JointPath``),
    its largest over every instant, against ``velocity`` [rad/s] and ``acceleration``
    [rad/s^2], shape (n,). ``inner`` is ``interior_points(path, grid)``, computed here when not
    given.

    Exact, not sampled: the grid's intervals lie inside the spline's pieces, so on an
    interval's fraction f, q' = c0 + c1 f + c2 f^2 (from its values at both ends and the
    midpoint), q'' is linear, b = b0 + db f and sddot constant. The joint acceleration is then
    a quadratic in f, largest at an end or at its vertex; qd^2 = q'^2 b is a quintic whose
    peaks inside are where 2 q'_f b + q' db = 0, a quadratic in f.
    """
    inner = inner or interior_points(path, grid)
    b = np.maximum(np.asarray(b, dtype=float), 0.0)
    s, step = grid.s, grid.step
    b0, db = b[:-1, None], np.diff(b)[:, None]
    d0, dm, d1, c1, c2 = grid.dq[:-1], inner.dq, grid.dq[1:], inner.c1, inner.c2
    with np.errstate(divide="ignore", invalid="ignore"):  # NaN and inf land in ``_inside``
        roots = _roots(5.0 * c2 * db, 3.0 * c1 * db + 4.0 * c2 * b0, 2.0 * c1 * b0 + d0 * db)
        velocity2 = np.concatenate([inner.dq2 * b[:, None]] + [
            (d0 + f * (c1 + f * c2)) ** 2 * (b0 + f * db) for f in roots])

        a = db / (2.0 * step[:, None])
        start = d0 * a + grid.ddq[:-1] * b0
        end = d1 * a + grid.ddq[1:] * b[1:, None]
        middle = dm * a + inner.ddq * (b0 + 0.5 * db)
        linear, curve = 4.0 * middle - 3.0 * start - end, 2.0 * (start + end) - 4.0 * middle
        vertex = _inside(-linear / (2.0 * curve))
        qdd = np.abs(np.concatenate([start, end, start + vertex * (linear + vertex * curve)]))

    rv, ra = velocity2.argmax(axis=0), qdd.argmax(axis=0)
    columns = np.arange(d0.shape[1])

    def locate() -> tuple[np.ndarray, np.ndarray]:
        return (_where(rv, s, step, s.size, roots), _where(ra, s, step, 0, (0.0, 1.0, vertex)))

    def per_interval() -> np.ndarray:
        # Rows: velocity2 has the N nodes, then one block of N - 1 per root; qdd one block of
        # N - 1 per point (start, end, vertex).
        nodes, inside = velocity2[:s.size], velocity2[s.size:].reshape(2, step.size, -1)
        squared = np.maximum(np.maximum(nodes[:-1], nodes[1:]), inside.max(axis=0))
        speed = np.sqrt(squared) / velocity
        return np.maximum(speed.max(axis=1),
                          (qdd.reshape(3, step.size, -1).max(axis=0) / acceleration).max(axis=1))

    return DenseUsage(velocity=np.sqrt(velocity2[rv, columns]) / velocity,
                      acceleration=qdd[ra, columns] / acceleration, _locate=locate,
                      _per_interval=per_interval)


def _inside(f: np.ndarray) -> np.ndarray:
    """``f`` clamped to the interval [0, 1], NaN to 0: a root or vertex outside the interval
    lands on one of its ends, whose value is counted there already."""
    return np.fmin(np.fmax(f, 0.0), 1.0)


def _roots(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The real roots of a f^2 + b f + c, elementwise, through ``_inside`` (the caller silences
    the warnings of a missing root). Where a is 0 the second is the linear root -c / b (q = -b
    there)."""
    root = np.sqrt(b * b - 4.0 * a * c)  # NaN where there is no real root
    q = -0.5 * (b + np.copysign(root, b))  # no cancellation between b and the root
    return _inside(q / a), _inside(c / q)


def _where(row: np.ndarray, s: np.ndarray, step: np.ndarray, head: int, fractions
           ) -> np.ndarray:
    """Where [m] each joint's chosen ``row`` is: the first ``head`` rows are at the nodes
    ``s``, then one block of N - 1 rows per interval for each of ``fractions`` (where in the
    interval: a number, or per interval and joint)."""
    columns = np.arange(row.size)
    where = s[np.minimum(row, s.size - 1)]
    block, interval = np.divmod(row - head, step.size)
    for k, fraction in enumerate(fractions):
        chosen = (row >= head) & (block == k)
        i = interval[chosen]
        f = fraction if np.isscalar(fraction) else fraction[i, columns[chosen]]
        where[chosen] = s[i] + step[i] * f
    return where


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
