"""Bounded convex QPs of the allocator: a primal active-set method on a box with equalities.

Each level of the prioritised allocation (:mod:`auv_thrusters.allocation`) is
``min 0.5 x^T H x - g^T x`` on the thrust bounds, keeping the wrench of the
levels above it. :class:`FreeSetSolver` caches the Newton-step factorisation of
each free set, since the allocator solves the same levels again and again.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray
from scipy.linalg.lapack import dgetrf as _dgetrf
from scipy.linalg.lapack import dgetrs as _dgetrs
from scipy.linalg.lapack import dpotrf as _dpotrf
from scipy.linalg.lapack import dpotrs as _dpotrs

FloatArray = NDArray[np.float64]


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
    solver = FreeSetSolver(hessian, equality)
    x, iterations, _ = box_qp(solver, gradient, lo, hi, x0, working_set, max_iterations)
    return x, iterations


class FreeSetSolver:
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
        #: whether ``A`` on a free set has full row rank, per free set (None: not cached)
        self.rank_cache: dict[tuple[int, ...], bool] | None = {}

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

    def factorisation(self, free: list[int]) -> tuple:
        """``(index, sub, factors)`` of the free set: its variables (int array), its KKT
        matrix, and its Cholesky or LU factors (None: singular, least squares instead)."""
        key = tuple(free)
        entry = self.cache.get(key)
        if entry is None:
            entry = self._factor(free)
            if len(self.cache) < 4096:
                self.cache[key] = entry
        return entry

    def step(self, free: list[int], grad: FloatArray) -> tuple[FloatArray, FloatArray | None]:
        """Step ``p`` on ``free`` (and the multipliers of ``A``) for the gradient ``grad``."""
        index, sub, factors = self.factorisation(free)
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


def box_qp(
    solver: FreeSetSolver,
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
    status = start_status(working_set, x_l, lo_l, hi_l, a, solver.rank_cache)
    limit = max_iterations if max_iterations is not None else 4 * n + 10
    tolerance = 1e-11 * (1.0 + float(abs(g).max()) + solver.h_max * max(map(abs, x_l)))
    tiny = 1e-12 * (1.0 + max(map(abs, x_l)) + max(map(abs, lo_l)) + max(map(abs, hi_l)))
    iterations = 0
    grad_x = None  # h x - g at the current x, when known
    while iterations < limit:
        iterations += 1
        free = [i for i in range(n) if status[i] == 0]
        multiplier = None
        if free:
            step_array, multiplier = solver.step(free, h @ x - g if grad_x is None else grad_x)
            blocked = _move(x_l, status, free, step_array.tolist(), lo_l, hi_l, tiny)
            x = np.array(x_l)
            grad_x = None
            if blocked:
                continue
        if len(free) == n:
            return x, iterations, status
        grad_x = h @ x - g
        grad = grad_x if multiplier is None else grad_x - multiplier @ a
        release = _release(status, grad.tolist(), tolerance)
        if release < 0:
            return x, iterations, status
        status[release] = 0
    return x, iterations, status


def _move(x: list[float], status: list[int], free: list[int], step: list[float],
          lo: list[float], hi: list[float], tiny: float) -> bool:
    """Take the step on the free variables up to the first bound it runs into.

    Updates the working lists ``x`` and ``status`` in place (the solver's own
    state, not a caller's); returns whether a bound blocked the step (that
    variable is then fixed on it).
    """
    if max(map(abs, step)) <= tiny:
        step = [0.0] * len(free)  # no freedom left: a rounding-level step is none
    alpha = 1.0
    block = -1
    block_low = False
    for j, i in enumerate(free):
        sj = step[j]
        if sj < 0.0 and x[i] + sj < lo[i]:
            r = (lo[i] - x[i]) / sj
            if r < alpha:
                alpha, block, block_low = r, i, True
        elif sj > 0.0 and x[i] + sj > hi[i]:
            r = (hi[i] - x[i]) / sj
            if r < alpha:
                alpha, block, block_low = r, i, False
    alpha = max(alpha, 0.0)
    for j, i in enumerate(free):
        x[i] = min(max(x[i] + alpha * step[j], lo[i]), hi[i])
    if block < 0:
        return False
    x[block] = lo[block] if block_low else hi[block]
    status[block] = -1 if block_low else 1
    return True


def _release(status: list[int], grad: list[float], tolerance: float) -> int:
    """The fixed variable whose multiplier has the wrong sign the most (-1: none).

    On a lower bound the multiplier must be >= 0, on an upper bound <= 0;
    otherwise moving that variable inwards lowers the cost.
    """
    worst = tolerance
    release = -1
    for i, s in enumerate(status):
        if s and grad[i] * s > worst:
            worst = grad[i] * s
            release = i
    return release


def start_status(working_set: Sequence[int] | None, x: list[float], lo: list[float],
                  hi: list[float], a: FloatArray | None,
                  rank_cache: dict[tuple[int, ...], bool] | None = None) -> list[int]:
    """Start working set: the requested bounds that hold at ``x`` and keep ``A_F`` full rank
    (the rank of each free set's ``A_F`` looked up in ``rank_cache`` when given: it
    depends on the free set only)."""
    n = len(x)
    if working_set is None:
        return [0] * n
    status = [0] * n
    for i, s in enumerate(working_set):
        if (s < 0 and x[i] <= lo[i]) or (s > 0 and x[i] >= hi[i]):
            status[i] = -1 if s < 0 else 1
    if a is not None and any(status):
        independent_bounds(status, a, rank_cache)
    return status


def independent_bounds(status: list[int], a: FloatArray,
                       rank_cache: dict[tuple[int, ...], bool] | None = None) -> list[int]:
    """Release fixed variables of ``status`` (in place), the last first, until ``A`` on the
    free set has full row rank (``A`` alone has: it is an orthonormal basis); returns it."""
    n = len(status)
    rows = a.shape[0]
    for i in reversed(range(n)):
        free = [j for j in range(n) if status[j] == 0]
        if len(free) >= rows and _cached_rank(a, free, rank_cache):
            break
        status[i] = 0
    return status


def _cached_rank(a: FloatArray, free: list[int],
                 cache: dict[tuple[int, ...], bool] | None) -> bool:
    """:func:`_full_row_rank` of ``a[:, free]``, remembered in ``cache`` (if given)."""
    if cache is None:
        return _full_row_rank(a[:, free])
    key = tuple(free)
    known = cache.get(key)
    if known is None:
        known = cache[key] = _full_row_rank(a[:, free])
    return known


def _full_row_rank(a: FloatArray) -> bool:
    """Whether the rows of the small matrix ``a`` are independent (Cholesky of ``a a^T``)."""
    gram = a @ a.T
    factor, info = _dpotrf(gram, lower=1)
    if info != 0:
        return False
    pivots = np.diag(factor) ** 2
    return bool(pivots.min() > 1e-10 * max(float(np.max(np.diag(gram))), 1e-300))


def row_basis(a: FloatArray) -> FloatArray | None:
    """Orthonormal basis (rows) of the row space of ``a``; None if ``a`` is empty or zero."""
    if a.size == 0:
        return None
    _, s, vt = np.linalg.svd(a, full_matrices=False)
    rank = int(np.sum(s > s[0] * 1e-10)) if s.size and s[0] > 0.0 else 0
    return vt[:rank].copy() if rank else None
