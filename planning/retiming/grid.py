"""The s-grid every retiming mode is solved on, and the desired motion expressed on it.

The grid is the union of two sets of arc lengths:

- the desired profile's own samples s_d(t_k). Between two samples the desired speed is linear in
  time, i.e. the path acceleration sddot is constant, so b = sdot^2 is linear in s
  (b_{k+1} - b_k = 2 sddot (s_{k+1} - s_k)). The b/a formulation (b on nodes, a constant on each
  interval) therefore represents the desired motion *exactly* on any grid that contains these
  samples: a feasible desired profile can come back unchanged, not merely close.
- the IK nodes of the joint path. q(s) is a cubic spline on them, so q''(s) kinks there; an
  interval that straddles a node lets the joint acceleration overshoot the value at its two
  ends by several percent. With the nodes in the grid, q'' is linear on each interval and the
  limits enforced at interval ends hold in between to a few hundredths of a percent.

Desired samples closer than ``MERGE_DISTANCE`` (a stretch where the profile is at rest) are one
node, and the time spent there is kept as that node's *dwell*. The distance, 1e-13 of the
path's length, is far below what any moving sample travels (``profile.rescale`` sets speeds
under a ten-thousandth of the peak to rest, so a moving sample covers ~1e-10 of the length or
more even at 0.1 ms over 60 s) and above round-off: only true pauses merge, and no time is lost
at the near-rest ends of a slow profile. The last stretch is the path's end exactly.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from gesto.planning.errors import InvalidArgument
from gesto.planning.ik import JointPath
from gesto.planning.profile import DesiredMotion

MERGE_DISTANCE = 1e-13  # relative to the path's length: nodes closer are one point of it
LENGTH_TOLERANCE = 1e-9  # relative: the desired motion must cover the joint path's length


@dataclass(frozen=True)
class PathGrid:
    """Arc lengths s_i [m], shape (N,), with the joint path's q'(s_i) [rad/m] and q''(s_i)
    [rad/m^2], shape (N, n), evaluated once and shared by every constraint and mode."""

    s: np.ndarray
    dq: np.ndarray
    ddq: np.ndarray

    @property
    def size(self) -> int:
        return int(self.s.size)

    @functools.cached_property
    def step(self) -> np.ndarray:
        """Interval lengths s_{i+1} - s_i [m], shape (N - 1,) (read-only; every constraint
        and check asks for it, so it is computed once)."""
        step = np.diff(self.s)
        step.setflags(write=False)
        return step

    def held(self, factors: np.ndarray) -> PathGrid:
        """This grid with q' and q'' at node i divided by ``factors[i]`` (N,): a limit enforced
        on it holds the joint velocity and acceleration at node i to ``factors[i]`` times the
        limit (both are linear in q', q''), which is how a solve tightens some nodes only.
        All ones: this grid itself."""
        factors = np.asarray(factors, dtype=float)
        if np.all(factors == 1.0):
            return self
        factors = factors[:, None]
        return PathGrid(s=self.s, dq=_frozen(self.dq / factors),
                        ddq=_frozen(self.ddq / factors))


@dataclass(frozen=True)
class DesiredOnGrid:
    """The desired motion on a ``PathGrid``: b = sdot^2 [m^2/s^2] at every node, the rest
    time [s] spent at each node before leaving it, and whether the node is one of the desired
    profile's own samples (the others are IK nodes, where b is interpolated linearly in s)."""

    b: np.ndarray  # (N,)
    dwell: np.ndarray  # (N,)
    sample: np.ndarray  # (N,) bool


def build_grid(path: JointPath, desired: DesiredMotion) -> tuple[PathGrid, DesiredOnGrid]:
    """The grid for ``path`` and ``desired`` (see the module docstring), and ``desired`` on it.

    Raises ``InvalidArgument`` when the desired motion does not cover the path's length.
    """
    lo, hi = (float(v) for v in path.path_interval)
    length = hi - lo
    if not abs(desired.length - length) <= LENGTH_TOLERANCE * max(length, 1.0):
        raise InvalidArgument(
            f"the desired motion covers {desired.length:.6f} m but the joint path is "
            f"{length:.6f} m long: rescale the profile to the path's length"
        )
    arc = np.clip(np.asarray(desired.arc_length, dtype=float), 0.0, length)
    speed = np.asarray(desired.speed, dtype=float)
    if speed[0] != 0.0 or speed[-1] != 0.0:
        raise InvalidArgument("the desired motion must start and end at rest: make it with "
                              "planning.rescale, which brings a profile to rest")
    time = np.asarray(desired.time, dtype=float)

    # Desired samples: one node per stretch of samples within MERGE_DISTANCE of each other;
    # the node keeps the last sample's speed (the one it leaves with) and the stretch's time.
    new_node = np.concatenate([[True], np.diff(arc) > MERGE_DISTANCE * length])
    first = np.flatnonzero(new_node)
    last = np.concatenate([first[1:] - 1, [arc.size - 1]])
    sample_s = arc[first]
    sample_s[-1] = length  # the profile ends at the path's end (``rescale`` makes it exact)
    sample_b = speed[last] ** 2
    sample_dwell = time[last] - time[first]
    if sample_s.size < 2:
        raise InvalidArgument("the desired motion does not move along the path")

    # IK nodes, except those that (nearly) coincide with a desired sample.
    nodes = np.asarray(path.nodes, dtype=float) - lo
    where = np.searchsorted(sample_s, nodes)
    left = np.abs(nodes - sample_s[np.clip(where - 1, 0, sample_s.size - 1)])
    right = np.abs(sample_s[np.clip(where, 0, sample_s.size - 1)] - nodes)
    extra = nodes[np.minimum(left, right) > MERGE_DISTANCE * length]

    s = np.concatenate([sample_s, extra])
    order = np.argsort(s, kind="stable")
    s = s[order]
    is_sample = np.concatenate([np.ones(sample_s.size, bool), np.zeros(extra.size, bool)])[order]
    b = np.interp(s, sample_s, sample_b)
    b[is_sample] = sample_b
    dwell = np.zeros(s.size)
    dwell[is_sample] = sample_dwell

    grid_s = s + lo
    grid = PathGrid(s=_frozen(grid_s), dq=_frozen(path(grid_s, 1)), ddq=_frozen(path(grid_s, 2)))
    return grid, DesiredOnGrid(b=_frozen(b), dwell=_frozen(dwell), sample=_frozen(is_sample))


def _frozen(values) -> np.ndarray:
    array = np.array(values)
    array.setflags(write=False)
    return array
