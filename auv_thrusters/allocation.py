"""Thrust allocation: weighted pseudo-inverse, then prioritised bounded least squares.

A body wrench request ``tau`` (FRD, N and N m) is mapped to thrusts ``u`` (N) with
the configuration matrix ``B`` (:func:`auv_thrusters.configuration_matrix`,
``tau = B u``, paper 001 eq. 6, paper 000 eq. 7):

1. **Feasible request**: the weighted minimum-norm solution (the generalised inverse
   of unconstrained control allocation, Fossen 2021, chapter on thrust allocation)

   .. math:: u = W^{-1} B^T (B W^{-1} B^T)^{-1} \\tau = W^{-1/2} (B W^{-1/2})^+ \\tau

   is used when it realises ``tau`` exactly and every thrust is inside its bounds.
2. **Otherwise** (saturation, or too few working thrusters) the wrench error is
   minimised level by level (lexicographic, or "prioritised", least squares). The
   axes ``[X Y Z K M N]`` are grouped by their ``priority`` value (lower first;
   default: roll and pitch moments, then heave, then surge, sway and yaw). Level
   ``k`` with axis set ``R_k`` solves

   .. math:: \\min_u \\; \\lVert B_{R_k} u - \\tau_{R_k} \\rVert^2 + \\epsilon\\, u^T W u
             \\quad \\text{s.t.} \\quad B_{R_j} u = B_{R_j} u_{k-1} \\;(j < k),
             \\quad lo_i \\le u_i \\le hi_i

   so a lower level can never spend what a higher one achieved: a saturated surge
   request never costs roll or pitch. Each level is a small convex QP solved exactly
   by a primal active-set method (:func:`solve_box_qp`). ``epsilon`` (1e-8 of the
   largest diagonal of ``B_{R_k}^T B_{R_k}``) makes every level's solution unique.
   Clipping the pseudo-inverse instead would distort the wrench and create roll and
   pitch moments nobody asked for.

Bounds are the thrusters' asymmetric ``[min_thrust, max_thrust]``, intersected
with ``previous +- rate_limit * dt`` when a rate limit is set; failed thrusters
are held at zero and the others re-allocate.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.linalg.lapack import dgetrf as _dgetrf
from scipy.linalg.lapack import dgetrs as _dgetrs
from scipy.linalg.lapack import dpotrf as _dpotrf
from scipy.linalg.lapack import dpotrs as _dpotrs

from auv_dynamics.vehicle import Vehicle
from auv_thrusters.configuration import configuration_matrix, thrust_bounds, thruster_indices

FloatArray = NDArray[np.float64]

#: Default priority rank of each axis [X, Y, Z, K, M, N]: roll and pitch, then heave, then the rest.
DEFAULT_PRIORITY = (2, 2, 1, 0, 0, 2)
_REGULARISATION = 1e-8
_EXACT_TOLERANCE = 1e-7


class AllocationError(ValueError):
    """An allocator argument or wrench request is invalid (the message names it)."""


@dataclass(frozen=True)
class Allocation:
    """Result of one allocation, all arrays new."""

    thrusts: FloatArray  #: (n,) N, vehicle-file order, failed thrusters 0
    tau_achieved: FloatArray  #: (6,) body FRD wrench ``B u`` actually produced
    tau_error: FloatArray  #: (6,) ``tau_achieved - tau_requested``
    bounded: bool  #: True when the bounded solver was needed (pseudo-inverse out of bounds)
    saturated: bool  #: True when the request could not be realised exactly
    iterations: int  #: active-set iterations over all levels (0 for the pseudo-inverse)


def solve_box_qp(
    hessian: FloatArray,
    gradient: FloatArray,
    lo: FloatArray,
    hi: FloatArray,
    x0: FloatArray,
    *,
    equality: FloatArray | None = None,
    working_set: Sequence[int] | None = None,
    max_iterations: int | None = None,
) -> tuple[FloatArray, int]:
    """Minimise ``0.5 x^T H x - g^T x`` on the box ``lo <= x <= hi``, keeping ``A x = A x0``.

    Primal active-set method (Nocedal & Wright 2006, algorithm 16.3) for bounds
    plus optional equality constraints ``A`` that hold at the start point: on the
    current free set take the equality-constrained Newton step (its KKT system);
    if it leaves the box, stop at the first bound and fix that variable; otherwise
    release the fixed variable whose Lagrange multiplier has the wrong sign, until
    the KKT conditions hold.

    Parameters
    ----------
    hessian, gradient
        ``H`` (n x n, symmetric positive definite) and ``g`` (n,).
    lo, hi
        Bounds (n,), ``lo <= hi``.
    x0
        Start point, clipped into the box.
    equality
        ``A`` (k x n, independent rows) or None: the values ``A x0`` (``x0`` after
        clipping) are kept; dependent rows fall back to least-squares steps.
    working_set
        Optional start working set, one entry per variable: -1 fixed on its lower
        bound, +1 on its upper bound, 0 free (a warm start, e.g. the previous
        solution's). Entries that do not sit on their bound, or that would make the
        working set linearly dependent with ``A``, start free. Default: all free.
    max_iterations
        Safeguard (default ``4 n + 10``); the last feasible iterate is returned.

    Returns
    -------
    tuple
        ``(x, iterations)``, ``x`` a new array inside the box.
    """
    solver = _FreeSetSolver(hessian, equality)
    x, iterations, _ = _box_qp(solver, gradient, lo, hi, x0, working_set, max_iterations)
    return x, iterations


class _FreeSetSolver:
    """Newton steps of one QP ``(H, A)`` on a free set, factorisations cached per free set.

    The KKT matrix of a free set ``F`` does not depend on the gradient, so an allocator
    that solves the same level again and again factorises each free set only once.
    """

    def __init__(self, hessian: FloatArray, equality: FloatArray | None) -> None:
        self.h = np.array(hessian, dtype=float)
        self.h_max = float(np.max(np.abs(self.h))) if self.h.size else 0.0
        n = self.h.shape[0]
        k = 0 if equality is None else int(np.shape(equality)[0])
        self.a = np.array(equality, dtype=float) if k else None
        self.k = k
        if self.a is not None:
            # Full KKT matrix [[H, A^T], [A, 0]]; a free set takes its rows and columns.
            self.kkt = np.zeros((n + k, n + k))
            self.kkt[:n, :n] = self.h
            self.kkt[:n, n:] = self.a.T
            self.kkt[n:, :n] = self.a
            self.tail = list(range(n, n + k))
        self.cache: dict[tuple[int, ...], tuple] = {}

    def _factor(self, free: list[int]) -> tuple:
        if self.a is None:
            index = np.array(free, dtype=np.intp)
            sub = self.h.take(index, 0).take(index, 1)
            factor, info = _dpotrf(sub)
            return index, sub, (factor,) if info == 0 else None
        index = np.array(free + self.tail, dtype=np.intp)
        sub = self.kkt.take(index, 0).take(index, 1)
        lu, piv, info = _dgetrf(sub)
        pivots = np.abs(np.diag(lu))
        good = info == 0 and pivots.min() > 1e-13 * max(float(pivots.max()), 1e-300)
        return index[: len(free)], sub, (lu, piv) if good else None

    def step(self, free: list[int], grad: FloatArray) -> tuple[FloatArray, FloatArray | None]:
        """Step ``p`` on ``free`` (and the multipliers of ``A``) for the gradient ``grad``."""
        key = tuple(free)
        entry = self.cache.get(key)
        if entry is None:
            entry = self._factor(free)
            if len(self.cache) < 4096:
                self.cache[key] = entry
        index, sub, factors = entry
        m = index.size
        if self.a is None:
            rhs = -grad[index]
            if factors is not None:
                return _dpotrs(factors[0], rhs)[0], None
            return np.linalg.lstsq(sub, rhs, rcond=1e-12)[0], None
        rhs = np.zeros(m + self.k)
        rhs[:m] = -grad[index]
        if factors is not None:
            solution = _dgetrs(factors[0], factors[1], rhs)[0]
        else:  # dependent constraints: minimum-norm least squares
            solution = np.linalg.lstsq(sub, rhs, rcond=1e-12)[0]
        return solution[:m], -solution[m:]


def _box_qp(
    solver: _FreeSetSolver,
    gradient: FloatArray,
    lo: FloatArray,
    hi: FloatArray,
    x0: FloatArray,
    working_set: Sequence[int] | None,
    max_iterations: int | None,
) -> tuple[FloatArray, int, list[int]]:
    """:func:`solve_box_qp` on a prepared solver; also returns the final working set."""
    h = solver.h
    a = solver.a
    g = np.asarray(gradient, dtype=float)
    n = g.shape[0]
    x = np.clip(np.array(x0, dtype=float), lo, hi)
    # The bookkeeping runs on Python lists (n is a handful of thrusters); numpy does
    # the matrix-vector products and LAPACK the solves.
    lo_l = np.asarray(lo, dtype=float).tolist()
    hi_l = np.asarray(hi, dtype=float).tolist()
    x_l = x.tolist()
    # status: -1 fixed on the lower bound, +1 fixed on the upper bound, 0 free. All
    # start free; a bound joins the working set only when a step runs into it, which
    # keeps the working set (with A) linearly independent and the multipliers unique.
    status = _start_status(working_set, x_l, lo_l, hi_l, a)
    limit = max_iterations if max_iterations is not None else 4 * n + 10
    tolerance = 1e-11 * (1.0 + float(abs(g).max()) + solver.h_max * max(map(abs, x_l)))
    tiny = 1e-12 * (1.0 + max(map(abs, x_l)) + max(map(abs, lo_l)) + max(map(abs, hi_l)))
    iterations = 0
    grad_x = None  # h x - g at the current x, when known
    while iterations < limit:
        iterations += 1
        free = [i for i in range(n) if status[i] == 0]
        m = len(free)
        multiplier = None
        if m:
            step_array, multiplier = solver.step(free, h @ x - g if grad_x is None else grad_x)
            step = step_array.tolist()
            if max(map(abs, step)) <= tiny:
                step = [0.0] * m  # no freedom left: a rounding-level step is none
            alpha = 1.0
            block = -1
            block_low = False
            for j, i in enumerate(free):
                sj = step[j]
                if sj < 0.0 and x_l[i] + sj < lo_l[i]:
                    r = (lo_l[i] - x_l[i]) / sj
                    if r < alpha:
                        alpha, block, block_low = r, i, True
                elif sj > 0.0 and x_l[i] + sj > hi_l[i]:
                    r = (hi_l[i] - x_l[i]) / sj
                    if r < alpha:
                        alpha, block, block_low = r, i, False
            alpha = max(alpha, 0.0)
            for j, i in enumerate(free):
                x_l[i] = min(max(x_l[i] + alpha * step[j], lo_l[i]), hi_l[i])
            if block >= 0:
                x_l[block] = lo_l[block] if block_low else hi_l[block]
                status[block] = -1 if block_low else 1
            x = np.array(x_l)
            grad_x = None
            if block >= 0:
                continue
        if m == n:
            return x, iterations, status
        grad_x = h @ x - g
        grad = grad_x if multiplier is None else grad_x - multiplier @ a
        grad_l = grad.tolist()
        # On a lower bound the multiplier must be >= 0, on an upper bound <= 0;
        # otherwise moving that variable inwards lowers the cost.
        worst = tolerance
        release = -1
        for i in range(n):
            if status[i] and grad_l[i] * status[i] > worst:
                worst = grad_l[i] * status[i]
                release = i
        if release < 0:
            return x, iterations, status
        status[release] = 0
    return x, iterations, status


def _start_status(working_set: Sequence[int] | None, x: list[float], lo: list[float],
                  hi: list[float], a: FloatArray | None) -> list[int]:
    """Start working set: the requested bounds that hold at ``x`` and keep ``A_F`` full rank."""
    n = len(x)
    if working_set is None:
        return [0] * n
    status = [0] * n
    for i, s in enumerate(working_set):
        if (s < 0 and x[i] <= lo[i]) or (s > 0 and x[i] >= hi[i]):
            status[i] = -1 if s < 0 else 1
    if a is not None and any(status):  # A alone has full row rank (an orthonormal basis)
        rows = a.shape[0]
        for i in reversed(range(n)):
            free = [j for j in range(n) if status[j] == 0]
            if len(free) >= rows and _full_row_rank(a[:, free]):
                break
            status[i] = 0
    return status


def _full_row_rank(a: FloatArray) -> bool:
    """Whether the rows of the small matrix ``a`` are independent (Cholesky of ``a a^T``)."""
    gram = a @ a.T
    factor, info = _dpotrf(gram, lower=1)
    if info != 0:
        return False
    pivots = np.diag(factor) ** 2
    return bool(pivots.min() > 1e-10 * max(float(np.max(np.diag(gram))), 1e-300))


def _row_basis(a: FloatArray) -> FloatArray | None:
    """Orthonormal basis (rows) of the row space of ``a``; None if ``a`` is empty or zero."""
    if a.size == 0:
        return None
    _, s, vt = np.linalg.svd(a, full_matrices=False)
    rank = int(np.sum(s > s[0] * 1e-10)) if s.size and s[0] > 0.0 else 0
    return vt[:rank].copy() if rank else None


def _vector(values: ArrayLike | None, size: int, what: str, *, positive: bool) -> FloatArray:
    try:
        arr = np.array(values, dtype=float).reshape(-1)
    except (TypeError, ValueError) as exc:
        raise AllocationError(f"{what} is not numeric: {values!r}") from exc
    if arr.shape != (size,):
        raise AllocationError(f"{what} needs {size} values, got {arr.shape[0]}")
    if not np.all(np.isfinite(arr)) or (positive and np.any(arr <= 0.0)):
        kind = "finite and positive" if positive else "finite"
        raise AllocationError(f"{what} must be {kind}, got {arr.tolist()}")
    return arr


class Allocator:
    """Saturation-aware, prioritised thrust allocation for one vehicle.

    Parameters
    ----------
    vehicle
        Vehicle (configuration matrix and thrust bounds come from its file).
    weights
        Per-thruster cost weights ``W`` (n, positive; default all 1). A larger
        weight makes a thruster less used by the pseudo-inverse; in the bounded
        solution they only choose among equally good thrust vectors.
    priority
        Rank of each wrench axis ``[X Y Z K M N]`` when the request saturates
        (6 numbers, lower first, equal ranks share a level); default
        the vehicle file's ``allocation.axis_priority`` if it has one, else
        :data:`DEFAULT_PRIORITY` = roll and pitch, then heave, then the rest.
    rate_limit
        Largest thrust change, N/s (None: off). Applied when ``allocate`` gets ``dt``.
    failed
        Names of failed thrusters (held at zero, the others re-allocate).

    Raises
    ------
    AllocationError
        For weights, priority or rate limit of the wrong size or sign.
    UnknownThrusterError
        For a failed-thruster name the vehicle does not have.

    Notes
    -----
    With a rate limit the allocator remembers the previous thrusts (start:
    zero); :meth:`reset` sets them. Without one every call is independent.
    """

    def __init__(
        self,
        vehicle: Vehicle,
        *,
        weights: ArrayLike | None = None,
        priority: ArrayLike | None = None,
        rate_limit: float | None = None,
        failed: Iterable[str] = (),
    ) -> None:
        self.vehicle = vehicle
        self.names = vehicle.thruster_names
        self.matrix = configuration_matrix(vehicle)
        self.lo, self.hi = thrust_bounds(vehicle)
        n = len(self.names)
        self.weights = (np.ones(n) if weights is None
                        else _vector(weights, n, "weights", positive=True))
        if priority is None:
            priority = vehicle.allocation.get("axis_priority", DEFAULT_PRIORITY)
        self.priority = _vector(priority, 6, "priority", positive=False)
        ranks = sorted(set(self.priority.tolist()))
        self.levels = tuple(np.flatnonzero(self.priority == r) for r in ranks)
        if rate_limit is not None and not (np.isfinite(rate_limit) and rate_limit > 0.0):
            raise AllocationError(f"rate_limit must be positive (N/s) or None, got {rate_limit}")
        self.rate_limit = None if rate_limit is None else float(rate_limit)
        self._previous = np.zeros(n)
        self._failed: tuple[int, ...] = ()
        self.set_failed(failed)

    @property
    def failed(self) -> tuple[str, ...]:
        """Names of the thrusters currently marked failed (file order)."""
        return tuple(self.names[i] for i in self._failed)

    def set_failed(self, names: Iterable[str]) -> None:
        """Mark exactly these thrusters failed (empty: all working) and re-plan.

        Raises
        ------
        UnknownThrusterError
            If a name is not a thruster of the vehicle (nothing is changed then).
        """
        failed = thruster_indices(self.vehicle, list(names))
        active = np.array([i not in failed for i in range(len(self.names))])
        b = self.matrix[:, active]
        w = self.weights[active]
        inv_sqrt_w = 1.0 / np.sqrt(w)
        pinv = inv_sqrt_w[:, None] * np.linalg.pinv(b * inv_sqrt_w[None, :])
        # Weighted minimum-norm solution of each prefix of levels (all but the last):
        # when it is inside the bounds those levels are met exactly and the bounded
        # solution starts at the first level after them.
        prefixes = []
        for k in range(len(self.levels) - 1):
            rows = np.concatenate(self.levels[: k + 1])
            b_p = b[rows]
            prefixes.append((rows, b_p, inv_sqrt_w[:, None] * np.linalg.pinv(
                b_p * inv_sqrt_w[None, :])))
        stages = []
        for k, rows in enumerate(self.levels):
            b_r = b[rows]
            hessian = b_r.T @ b_r
            scale = float(np.max(np.diag(hessian))) if hessian.size else 0.0
            hessian = hessian + _REGULARISATION * (scale if scale > 0.0 else 1.0) * np.diag(w)
            kept = np.concatenate([np.asarray(r, dtype=np.intp) for r in self.levels[:k]]
                                  or [np.zeros(0, dtype=np.intp)])
            stages.append((rows, _FreeSetSolver(hessian, _row_basis(b[kept])), b_r.T.copy()))
        self._failed = failed
        self._active = active
        self._lo_active = self.lo[active]
        self._hi_active = self.hi[active]
        self._b = b
        self._pinv = pinv
        self._stages = tuple(stages)
        self._prefixes = tuple(prefixes)
        self._previous[~active] = 0.0

    def reset(self, thrusts: ArrayLike | None = None) -> None:
        """Set the rate limiter's previous thrusts (default zero, as at start)."""
        n = len(self.names)
        prev = np.zeros(n) if thrusts is None else _vector(thrusts, n, "reset thrusts",
                                                           positive=False)
        self._previous = np.clip(prev, self.lo, self.hi)
        self._previous[~self._active] = 0.0

    def allocate(self, tau: ArrayLike, *, dt: float | None = None
                 ) -> tuple[FloatArray, FloatArray]:
        """Thrusts (n,) N and the achieved wrench (6,) for a body FRD wrench request.

        ``dt`` (s since the previous call) enables the rate limit, if one is set.
        """
        result = self.solve(tau, dt=dt)
        return result.thrusts, result.tau_achieved

    def solve(self, tau: ArrayLike, *, dt: float | None = None) -> Allocation:
        """Full :class:`Allocation` (thrusts, achieved wrench, error, saturation flags).

        Raises
        ------
        AllocationError
            If ``tau`` is not 6 finite numbers or ``dt`` is not positive.
        """
        request = _vector(tau, 6, "wrench request", positive=False)
        active = self._active
        lo = self._lo_active
        hi = self._hi_active
        if self.rate_limit is not None and dt is not None:
            if not (np.isfinite(dt) and dt > 0.0):
                raise AllocationError(f"dt must be positive, got {dt}")
            prev = self._previous[active]
            lo = np.maximum(lo, prev - self.rate_limit * dt)
            hi = np.minimum(hi, prev + self.rate_limit * dt)
        tolerance = _EXACT_TOLERANCE * (1.0 + float(np.max(np.abs(request))))
        u = self._pinv @ request
        inside = bool(np.all(u >= lo) and np.all(u <= hi))
        exact = float(np.max(np.abs(self._b @ u - request))) <= tolerance
        iterations = 0
        bounded = not (inside and exact)
        if bounded:
            u, first, status = self._start(request, lo, hi, tolerance)
            for rows, solver, b_r_t in self._stages[first:]:
                if float(np.max(np.abs(b_r_t.T @ u - request[rows]))) <= tolerance:
                    continue  # this level is already met: nothing to improve
                u, its, status = _box_qp(solver, b_r_t @ request[rows], lo, hi, u, status,
                                         None)
                iterations += its
        thrusts = np.zeros(len(self.names))
        thrusts[active] = u
        achieved = self.matrix @ thrusts
        error = achieved - request
        if self.rate_limit is not None:
            self._previous = thrusts.copy()
        saturated = bounded and float(np.max(np.abs(error))) > tolerance
        return Allocation(thrusts, achieved, error, bounded, saturated, iterations)

    def _start(self, request: FloatArray, lo: FloatArray, hi: FloatArray, tolerance: float
               ) -> tuple[FloatArray, int, list[int] | None]:
        """Start point, first level and start working set of the bounded solution.

        The longest prefix of levels whose weighted minimum-norm solution lies inside
        the bounds is met exactly by it (error zero, so optimal for those levels) and
        the solution starts at the next level. Otherwise level 0 starts from the first
        level's minimum-norm solution clipped into the bounds, with the clipped
        thrusters as its working set (bounds alone are always independent).
        """
        u = np.zeros(lo.shape[0])
        for k in reversed(range(len(self._prefixes))):
            rows, b_p, pinv = self._prefixes[k]
            u = pinv @ request[rows]
            if (np.all(u >= lo) and np.all(u <= hi)
                    and float(np.max(np.abs(b_p @ u - request[rows]))) <= tolerance):
                return u, k + 1, None
        x = np.clip(u, lo, hi)
        status = [-1 if x[i] <= lo[i] else (1 if x[i] >= hi[i] else 0) for i in range(x.size)]
        return x, 0, status

    def clipped_pseudo_inverse(self, tau: ArrayLike) -> FloatArray:
        """Baseline for comparisons: weighted pseudo-inverse thrusts clipped to the bounds.

        Not used by :meth:`allocate`; clipping distorts the wrench direction.
        """
        thrusts = np.zeros(len(self.names))
        thrusts[self._active] = self._pinv @ _vector(tau, 6, "wrench request", positive=False)
        return np.clip(thrusts, self.lo, self.hi)
