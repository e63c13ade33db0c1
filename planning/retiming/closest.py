"""``closest``: the feasible parametrization nearest the desired one, a CasADi QP in b = sdot^2.

What "close" means. The unknowns are b_i = sdot(s_i)^2 on the grid nodes, with the path
acceleration a_i = (b_{i+1} - b_i) / (2 ds_i) constant on each interval. The planned and the
desired motion are compared *at the same point of the path*, in relative terms:

    T(b) = sum_i w_i ((b_i - bd_i) / (bd_i + f bref))^2 / L       w_i: trapezoid weights in s
    J(a) = jerk_weight * sum_i w_i ((a_i - a_{i-1}) - (ad_i - ad_{i-1}))^2 / (L aref^2)

subject to the joint limits, rest at both ends, and **b_i <= bd_i**: the arm is never faster
than the person at the same point of the path. bd, ad are the desired b and a on the grid,
bref = max(bd), aref = bref / L, f = ``RELATIVE_FLOOR``. T is the mean squared relative error
in b along the path (a slow phase counts as much as a fast one); J penalizes changes of path
acceleration at the nodes (the grid's jerk) only where they *differ from the desired
profile's own*, so a jerky human profile is not smoothed for its own sake. Consequences:

- a feasible desired profile is the unique minimizer (T = J = 0) and comes back unchanged;
  the grid contains the desired samples, so it is unchanged in time too, not only at nodes;
- an infeasible one is cut where the limits bite and is the desired one everywhere else: the
  limits do not reach it there, and the cap forbids racing ahead of it before a cut or
  catching up after one. After a cut the arm resumes the human's speed at the same place
  along the path, so the rest of the movement keeps the human shape, delayed by the time the
  cut cost; the planned movement never ends sooner than the desired one, nor sooner than the
  time-optimal one. Tracking in time instead (same speed at the same instant) would chase the
  human's clock, but t(s) = int ds / sdot is not linear in b: that objective is not a QP.
- without J (``jerk_weight`` = 0, the default) the feasible set under the cap has a largest
  element, pointwise (as in TOPP-RA), and it minimizes T whatever the weights: the answer is
  "the human profile clipped by the limits", which TOPP-RA with the extra bound
  sdot(s) <= v_d(s) also gives: ``retime`` computes it that way, in time linear in the grid,
  and the tests check that this QP without J agrees. J > 0 trades a little speed for
  gentler entries into and exits from the cuts. The smoothed answer is kept at or above
  ``JERK_FLOOR`` times the unsmoothed b (two solves), so smoothing costs at most ~30% of the
  speed anywhere and never stalls the arm near rest, where the grid is dense and J's
  coefficients are large; ``jerk_weight`` is accepted up to ``MAX_JERK_WEIGHT``.

Solver. The problem is a chain: b_{i+1} = b_i + 2 ds_i a_i, every row local to one interval,
i.e. an optimal control problem with one state (b, plus the previous a when J is on) and one
control (a) per interval. CasADi's ``hpipm`` conic (an interior-point method with a Riccati
recursion, bundled with CasADi) solves it in time linear in N, on variables scaled node by node
so that the tiny b near rest keep their relative accuracy (time there goes as 1/sqrt(b)), with
all 2n acceleration rows of every interval (a working set of the few rows that can bind saves
little per iteration and costs whole extra solves when it misses one). Nodes the solution leaves
a hair under their cap b <= bd are then put at it when that keeps every row within its limit
(an interior-point answer stays inside its bounds, which matters in time only near rest).

The CasADi function is built once per size bucket (64 to 1024 intervals, powers of two) and
cached: building it costs time quadratic in its size, up to a few seconds at 1024, far more than
a solve. HPIPM keeps no state between calls, so a cached function answers exactly as a fresh
one. Without the jerk term (the default, and the service's only setting) ``closest`` needs no
QP at all: it is TOPP-RA under the desired speed (``time_optimal.py``), linear in the grid.
(qpOASES, by contrast, hot-starts each call from the previous call's active set, so its
timings and answers depend on the call history, and a cold qpOASES solve of this problem costs
5 to 40 times HPIPM's.)
"""

from __future__ import annotations

import threading
from dataclasses import dataclass, replace

import numpy as np

from gesto.planning.errors import InvalidArgument, RetimingFailed
from gesto.planning.retiming.constraints import AccelerationRows
from gesto.planning.retiming.grid import PathGrid

JERK_WEIGHT = 0.0  # default weight of J relative to T
MAX_JERK_WEIGHT = 1.0
JERK_FLOOR = 0.5  # with J on, b stays above this fraction of the answer without J
RELATIVE_FLOOR = 1e-3  # T's errors are relative to bd + this fraction of max(bd)
SOLVER = "hpipm"
FEASIBILITY_TOLERANCE = 1e-6  # relative: what the interior-point solution may exceed a row by
SNAP = 1e-3  # relative: a solution this close under the desired b is put at it
SNAP_ABSOLUTE = 1e-5  # ... or this close, as a fraction of max(bd)
# HPIPM residual tolerances on the scaled problem, tightest first: a few ill-conditioned
# problems (a profile far steeper than the arm near rest) stall at the tightest, and are
# solved again looser rather than failed.
_TOLERANCES = (1e-7, 1e-5)
SCALE_RATIO = 3.0  # the most two neighbouring nodes' variable scales differ by
_REGULARIZATION = 1e-10  # on a when J is off: keeps HPIPM's Riccati recursion definite


@dataclass(frozen=True)
class ClosestProblem:
    """The ``closest`` QP on one grid, solver-independent (tests inspect it without solving).

    Minimize ``sum_i tracking_i (b_i - desired_i)^2 + jerk sum_i (a_i - a_{i-1} - jump_i)^2``
    (``jump`` is ``desired_jump``) over b with a_i = (b_{i+1} - b_i) / (2 step_i), subject to
    ``lower <= b <= upper`` and, for every interval i and row r,
    ``-1 <= rows_lower[i, r] b_i + rows_upper[i, r] b_{i+1} <= 1`` (joint accelerations over
    their limits). The minimum, 0, is at b = desired when that is feasible.
    """

    step: np.ndarray  # (N - 1,) [m]
    tracking: np.ndarray  # (N,) weights of (b - bd)^2
    desired: np.ndarray  # bd (N,) [m^2/s^2]
    jerk: np.ndarray  # (N - 2,): weights of the squared acceleration jumps at interior nodes
    desired_jump: np.ndarray  # (N - 2,): ad_i - ad_{i-1} at the interior nodes [m/s^2]
    lower: np.ndarray  # (N,)
    upper: np.ndarray  # (N,)
    rows_lower: np.ndarray  # (N - 1, 2n): normalized coefficient of b_i in interval i's rows
    rows_upper: np.ndarray  # (N - 1, 2n): coefficient of b_{i+1}

    @property
    def size(self) -> int:
        return int(self.desired.size)

    def accelerations(self, b: np.ndarray) -> np.ndarray:
        return (b[1:] - b[:-1]) / (2.0 * self.step)

    def objective(self, b: np.ndarray) -> float:
        b = np.asarray(b, dtype=float)
        value = float(self.tracking @ (b - self.desired) ** 2)
        if b.size > 2:
            jumps = np.diff(self.accelerations(b)) - self.desired_jump
            value += float(self.jerk @ jumps**2)
        return value

    def usage(self, b: np.ndarray) -> np.ndarray:
        """|joint acceleration| / limit for every row, shape (N - 1, 2n)."""
        return np.abs(self.rows_lower * b[:-1, None] + self.rows_upper * b[1:, None])

    def violation(self, b: np.ndarray) -> float:
        """Largest excess over a row (a fraction of the limit) or a bound (in m^2/s^2)."""
        bounds = np.maximum(self.lower - b, b - self.upper)
        return float(max(0.0, bounds.max(), self.usage(b).max() - 1.0))


def build_closest(grid: PathGrid, desired_b: np.ndarray, velocity_bound: np.ndarray,
                  rows: AccelerationRows, jerk_weight: float = JERK_WEIGHT) -> ClosestProblem:
    """The ``closest`` QP for the desired b [m^2/s^2] on ``grid`` (see the module docstring).

    Raises ``InvalidArgument`` for a grid of more than ``MAX_QP_INTERVALS`` intervals.
    """
    n_nodes = grid.size
    if n_nodes - 1 > MAX_QP_INTERVALS:
        raise InvalidArgument(
            f"jerk_weight > 0 solves a QP on at most {MAX_QP_INTERVALS} grid intervals, and this "
            f"profile on this path needs {n_nodes - 1}: use jerk_weight 0 (the default) or a "
            f"profile of fewer samples")
    ds = grid.step
    length = float(grid.s[-1] - grid.s[0])
    bd = np.asarray(desired_b, dtype=float)
    bref = max(float(bd.max()), 1e-12)
    weights = np.zeros(n_nodes)
    weights[:-1] += 0.5 * ds
    weights[1:] += 0.5 * ds
    ad = (bd[1:] - bd[:-1]) / (2.0 * ds)
    aref = bref / length
    jerk = float(jerk_weight) * weights[1:-1] / (length * aref**2)
    relative = (bd + RELATIVE_FLOOR * bref) ** 2
    # Never faster than the desired motion at the same point of the path (see the module
    # docstring), within the velocity limits, and at rest at both ends.
    upper = np.minimum(np.asarray(velocity_bound, dtype=float), bd)
    upper[[0, -1]] = 0.0
    limit2 = np.tile(rows.limit, 2)
    return ClosestProblem(
        step=ds, tracking=weights / (length * relative), desired=bd, jerk=jerk,
        desired_jump=np.diff(ad), lower=np.zeros(n_nodes), upper=upper,
        rows_lower=rows.lower.reshape(n_nodes - 1, -1) / limit2,
        rows_upper=rows.upper.reshape(n_nodes - 1, -1) / limit2,
    )


@dataclass(frozen=True)
class ClosestSolution:
    b: np.ndarray  # (N,)
    objective: float
    rounds: int  # QP solves: 1, or 2 with the jerk term
    iterations: int  # interior-point iterations, all solves
    solver: str


def solve_closest(problem: ClosestProblem, envelope_b: np.ndarray) -> ClosestSolution:
    """Solve ``problem`` with CasADi's HPIPM; the TOPP-RA envelope ``envelope_b`` [m^2/s^2]
    (N,) scales the variables. Raises ``RetimingFailed`` if the solver fails.

    With the jerk term on, the problem without it is solved first and its answer b* bounds
    the smoothed one from below, b >= ``JERK_FLOOR`` b*: smoothing may slow the cut profile,
    but never stall it (near rest, where the grid is dense, J could otherwise buy smoothness
    with speeds near zero, i.e. with unbounded time).
    """
    if not np.any(problem.jerk > 0):
        return _solve_once(problem, envelope_b)
    plain = _solve_once(replace(problem, jerk=np.zeros_like(problem.jerk)), envelope_b)
    floor = np.minimum(JERK_FLOOR * plain.b, problem.upper)
    guarded = replace(problem, lower=np.maximum(problem.lower, floor))
    smooth = _solve_once(guarded, envelope_b)
    return replace(smooth, rounds=plain.rounds + smooth.rounds,
                   iterations=plain.iterations + smooth.iterations)


def _solve_once(problem: ClosestProblem, envelope_b: np.ndarray) -> ClosestSolution:
    cap = 10.0 * max(float(np.max(envelope_b)), float(np.max(problem.desired)), 1e-12)
    # Each node's b in units of the most it can be, so tiny values near rest keep their
    # relative accuracy (see _Pattern.fill).
    node_scale = np.maximum(np.minimum(problem.upper, envelope_b), 1e-9 * cap)
    # Nodes at or near b = 0 (the ends, a pause of the desired profile) get no finer scale
    # than a third of their neighbours': scales that differ more between two linked nodes ruin
    # the conditioning of the dynamics row between them (HPIPM stalled on pauses and on the
    # ramps to rest with ratios of 10 and more).
    node_scale = _graded(node_scale, SCALE_RATIO)
    b, iterations = _solve(problem, cap, node_scale)
    excess = problem.violation(b)
    if excess > FEASIBILITY_TOLERANCE:
        raise RetimingFailed(f"the closest-profile QP answer exceeds a limit by {excess:.1e} "
                             f"of it ({SOLVER} after {iterations} iterations)")
    b = _snap_to_desired(problem, b)
    return ClosestSolution(b=b, objective=problem.objective(b), rounds=1,
                           iterations=iterations, solver=SOLVER)


def _graded(scale: np.ndarray, ratio: float) -> np.ndarray:
    """The smallest values >= ``scale`` whose neighbours differ by at most ``ratio``."""
    step = np.log(ratio) * np.arange(scale.size)
    log = np.log(scale)
    log = np.maximum.accumulate(log + step) - step  # at least the left neighbour / ratio
    log = (np.maximum.accumulate((log - step)[::-1]) + step[::-1])[::-1]  # ... and the right
    return np.exp(log)


def _snap_to_desired(problem: ClosestProblem, b: np.ndarray) -> np.ndarray:
    """Put nodes that the solution leaves a hair under their cap b <= bd exactly at bd.

    An interior-point solution stays a little inside its bounds, by an amount that is small
    next to max(bd) but not next to a tiny bd near rest, where the time spent, ds / sqrt(b), is
    sensitive to it. Snapping is kept only where every row stays within its limit.
    """
    gap = problem.desired - b
    tolerance = SNAP * problem.desired + SNAP_ABSOLUTE * float(problem.desired.max())
    near = (gap > 0) & (gap <= tolerance)
    snapped = np.where(near, problem.desired, b)
    for _ in range(problem.size):
        bad = problem.usage(snapped).max(axis=1) > 1.0 + FEASIBILITY_TOLERANCE  # (N - 1,)
        if not bad.any():
            return snapped
        revert = np.zeros(problem.size, dtype=bool)
        revert[:-1] |= bad
        revert[1:] |= bad
        snapped = np.where(revert & near, b, snapped)
        near &= ~revert
    return b


def _solve(problem: ClosestProblem, cap: float, node_scale: np.ndarray) -> tuple[np.ndarray, int]:
    """One HPIPM solve with every row; returns b and the iteration count."""
    n_int = problem.size - 1
    jerk = problem.size > 2 and bool(np.any(problem.jerk > 0))
    shape = (_bucket(n_int, _STAGE_BUCKETS), 2 if jerk else 1, problem.rows_lower.shape[1])
    for tolerance in _TOLERANCES:
        pattern = _pattern(*shape, tolerance)
        try:
            return pattern.solve(pattern.fill(problem, cap, node_scale), n_int)
        except RetimingFailed:
            if tolerance == _TOLERANCES[-1]:
                raise
    raise AssertionError("unreachable")


# Building a pattern costs time quadratic in its stages (CasADi's HPIPM interface): 0.06 s at
# 64, 0.3 s at 256, 2.3-3.5 s at 1024 on the development machine. Powers of two bound the
# builds to five per process; larger problems are refused (``build_closest``).
_STAGE_BUCKETS = (64, 128, 256, 512, 1024)
MAX_QP_INTERVALS = _STAGE_BUCKETS[-1]


def _bucket(value: int, sizes: tuple[int, ...]) -> int:
    return next(size for size in sizes if size >= value)


class _Pattern:
    """The sparsity of the ``closest`` QP as an optimal control problem, and its CasADi HPIPM
    function, for ``stages`` intervals, ``nx`` states and ``slots`` rows per interval.

    Variables, stage by stage: x_k = b_k, or (b_k, p_k) with p_k = a_{k-1} when the jerk term is
    on; u_k = a_k; then the final x. Rows per stage: the dynamics b_{k+1} = b_k + 2 ds_k a_k
    (and p_{k+1} = a_k), then ``slots`` = 2n acceleration rows written in (b_k, a_k). A problem
    with fewer intervals is padded: extra stages are pinned at zero with zero rows, so one
    function serves every problem up to its size. Building the function takes
    ~0.1 ms per stage, a solve a few ms in all: patterns are cached. HPIPM keeps no state
    between calls (no warm start), so a cached function answers exactly as a fresh one.
    """

    def __init__(self, stages: int, nx: int, slots: int, tolerance: float):
        import casadi

        self._casadi = casadi
        self.stages, self.nx, self.slots = stages, nx, slots
        width = nx + 1
        self.ib = np.arange(stages + 1) * width  # b_0 .. b_S
        self.ia = np.arange(stages) * width + nx  # a_0 .. a_{S-1}
        self.ip = self.ib + 1 if nx == 2 else None  # p_0 .. p_S
        self.n_var = stages * width + nx
        per = nx + slots
        self.row_b = np.arange(stages) * per
        self.row_slot = (self.row_b + nx)[:, None] + np.arange(slots)  # (S, slots)
        self.n_con = stages * per
        slot_b = np.broadcast_to(self.ib[:-1, None], self.row_slot.shape)
        slot_a = np.broadcast_to(self.ia[:, None], self.row_slot.shape)
        a_blocks = {
            "dyn_b": (self.row_b, self.ib[:-1]), "dyn_a": (self.row_b, self.ia),
            "dyn_next": (self.row_b, self.ib[1:]),
            "slot_b": (self.row_slot, slot_b), "slot_a": (self.row_slot, slot_a),
        }
        h_blocks = {"bb": (self.ib, self.ib), "aa": (self.ia, self.ia)}
        if nx == 2:
            a_blocks["p_a"] = (self.row_b + 1, self.ia)
            a_blocks["p_next"] = (self.row_b + 1, self.ip[1:])
            h_blocks["pp"] = (self.ip, self.ip)
            h_blocks["ap"] = (self.ia, self.ip[:-1])
            h_blocks["pa"] = (self.ip[:-1], self.ia)
        self.a_sparsity, self.a_pos = _pattern_of(self.n_con, self.n_var, a_blocks, casadi)
        self.h_sparsity, self.h_pos = _pattern_of(self.n_var, self.n_var, h_blocks, casadi)
        options = {
            "N": stages, "nx": [nx] * (stages + 1), "nu": [1] * stages + [0],
            "ng": [slots] * stages + [0], "error_on_fail": False,
            "hpipm": {"mode": "robust", "iter_max": 200, "res_g_max": tolerance,
                      "res_b_max": tolerance, "res_d_max": tolerance,
                      "res_m_max": tolerance},
        }
        self.function = casadi.conic("closest", SOLVER,
                                     {"h": self.h_sparsity, "a": self.a_sparsity}, options)
        self.lock = threading.Lock()

    def fill(self, problem: ClosestProblem, cap: float, node_scale: np.ndarray) -> dict:
        """The solver's inputs for ``problem``.

        Variables are scaled node by node: x_k = b_k / c_k with c_k = ``node_scale``, and
        u_k = a_k / e_k with e_k = c_{k+1} / (2 ds_k), the acceleration that takes b from 0 to
        c_{k+1} over the interval (p_k, the previous control, likewise). Near the ends of a
        rest-to-rest motion b is tiny; an interior-point solution is accurate in absolute
        terms, while the time spent there, ds / sqrt(b), needs b to a relative accuracy.
        """
        n_int = problem.size - 1
        real = slice(0, n_int)
        nodes = self.ib[: n_int + 1]
        c = np.ones(self.stages + 1)
        c[: n_int + 1] = node_scale
        ds = np.ones(self.stages)
        ds[real] = problem.step
        e = c[1:] / (2.0 * ds)  # (S,)
        bb = np.ones(self.stages + 1)  # pinned padding: any positive curvature
        bb[: n_int + 1] = 2.0 * problem.tracking * node_scale**2
        scale = 1.0 / float(bb[: n_int + 1].max())  # the barrier wants unit curvature
        bb[: n_int + 1] *= scale
        h = np.zeros(self.h_sparsity.nnz())
        g = np.zeros(self.n_var)
        h[self.h_pos["bb"]] = bb
        g[nodes] = -2.0 * scale * problem.tracking * node_scale * problem.desired
        aa = np.full(self.stages, 2.0 * _REGULARIZATION)
        if self.nx == 2:
            # (e_k u_k - e_{k-1} p_k - jump_k)^2 at the interior nodes k = 1 .. N-2.
            w = 2.0 * problem.jerk * scale  # (N - 2,)
            pp = np.full(self.stages + 1, 2.0 * _REGULARIZATION)
            ap = np.zeros(self.stages)
            k = np.arange(1, n_int)
            aa[k] += w * e[k] ** 2
            pp[k] += w * e[k - 1] ** 2
            ap[k] = -w * e[k] * e[k - 1]
            h[self.h_pos["pp"]] = pp
            h[self.h_pos["ap"]] = ap
            h[self.h_pos["pa"]] = ap
            g[self.ia[k]] += -w * e[k] * problem.desired_jump
            g[self.ip[k]] += w * e[k - 1] * problem.desired_jump
        h[self.h_pos["aa"]] = aa

        # Dynamics c_k x_k + 2 ds_k e_k u_k = c_{k+1} x_{k+1}, divided by c_{k+1}.
        a = np.zeros(self.a_sparsity.nnz())
        a[self.a_pos["dyn_b"]] = c[:-1] / c[1:]
        a[self.a_pos["dyn_a"]] = 1.0
        a[self.a_pos["dyn_next"]] = -1.0
        if self.nx == 2:
            a[self.a_pos["p_a"]] = 1.0
            a[self.a_pos["p_next"]] = -1.0
        slot_b = np.zeros((self.stages, self.slots))
        slot_a = np.zeros((self.stages, self.slots))
        lo, hi = problem.rows_lower, problem.rows_upper
        # lo b_k + hi b_{k+1} = (lo + hi) c_k x_k + hi c_{k+1} u_k; padded stages: zero rows.
        slot_b[real] = (lo + hi) * node_scale[:-1, None]
        slot_a[real] = hi * node_scale[1:, None]
        a[self.a_pos["slot_b"]] = slot_b
        a[self.a_pos["slot_a"]] = slot_a
        lba = np.zeros(self.n_con)
        uba = np.zeros(self.n_con)
        lba[self.row_slot] = -1.0
        uba[self.row_slot] = 1.0

        # Finite bounds far outside anything feasible: HPIPM replaces infinities by 1e8, which
        # would ruin the scaling of its barrier. Padding is pinned at zero.
        lbx = np.zeros(self.n_var)
        ubx = np.zeros(self.n_var)
        lbx[nodes] = problem.lower / node_scale
        ubx[nodes] = np.minimum(problem.upper, cap) / node_scale
        # u_k = x_{k+1} - (c_k / c_{k+1}) x_k, so the x bounds bound it too (plus a margin).
        top = ubx[nodes]
        u_cap = 2.0 * (top[1:] + node_scale[:-1] / node_scale[1:] * top[:-1]) + 1.0
        lbx[self.ia[real]], ubx[self.ia[real]] = -u_cap, u_cap
        if self.nx == 2:
            inner = self.ip[1 : n_int + 1]  # p_0 = 0: no acceleration before the start
            lbx[inner], ubx[inner] = -u_cap, u_cap
        return {"h": h, "g": g, "a": a, "lba": lba, "uba": uba, "lbx": lbx, "ubx": ubx,
                "scale": node_scale}

    def solve(self, data: dict, n_int: int) -> tuple[np.ndarray, int]:
        ca = self._casadi
        with self.lock:  # one function's memory serves one call at a time
            out = self.function(h=ca.DM(self.h_sparsity, data["h"]), g=data["g"],
                                a=ca.DM(self.a_sparsity, data["a"]), lba=data["lba"],
                                uba=data["uba"], lbx=data["lbx"], ubx=data["ubx"])
            stats = self.function.stats()
        if not stats.get("success", False):
            raise RetimingFailed(f"the closest-profile QP failed in {SOLVER} after "
                                 f"{stats.get('iter_count', '?')} iterations "
                                 f"(status {stats.get('return_status', 'unknown')})")
        z = np.array(out["x"]).ravel()
        nodes = self.ib[: n_int + 1]
        x = np.clip(z[nodes], data["lbx"][nodes], data["ubx"][nodes])
        return x * data["scale"], int(stats.get("iter_count", 0))


def _pattern_of(n_rows: int, n_cols: int, blocks: dict, casadi):
    """A CasADi sparsity holding the (row, col) index blocks, and where each block's entries
    sit among its nonzeros (column-major), keyed like ``blocks``."""
    rows = np.concatenate([np.ravel(r) for r, _ in blocks.values()]).astype(np.int64)
    cols = np.concatenate([np.ravel(c) for _, c in blocks.values()]).astype(np.int64)
    key = cols * n_rows + rows
    order = np.argsort(key, kind="stable")
    if np.any(np.diff(key[order]) == 0):
        raise AssertionError("duplicate entries in a QP pattern")
    position = np.empty(key.size, dtype=np.int64)
    position[order] = np.arange(key.size)
    colind = np.concatenate([[0], np.cumsum(np.bincount(cols, minlength=n_cols))])
    sparsity = casadi.Sparsity(n_rows, n_cols, colind.tolist(), rows[order].tolist())
    positions, start = {}, 0
    for name, (r, _) in blocks.items():
        size = np.size(r)
        positions[name] = position[start : start + size].reshape(np.shape(r))
        start += size
    return sparsity, positions


_PATTERNS: dict[tuple[int, int, int, float], _Pattern] = {}
_PATTERNS_LOCK = threading.Lock()
_MAX_PATTERNS = 64


def _pattern(stages: int, nx: int, slots: int, tolerance: float) -> _Pattern:
    key = (stages, nx, slots, tolerance)
    with _PATTERNS_LOCK:
        pattern = _PATTERNS.get(key)
        if pattern is None:
            if len(_PATTERNS) >= _MAX_PATTERNS:
                _PATTERNS.pop(next(iter(_PATTERNS)))
            pattern = _PATTERNS[key] = _Pattern(stages, nx, slots, tolerance)
        return pattern
