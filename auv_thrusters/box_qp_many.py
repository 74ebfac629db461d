"""The box QP of :mod:`auv_thrusters.box_qp` for many problems of one solver at once.

A batch of simulations whose thrusters saturate solves, at each step, one QP per
run with the same ``(H, A)`` and different gradients and start points. Running
the primal active-set iterations of all of them together, as array operations,
takes the bookkeeping out of the per-run Python loop; each problem still takes
its own Newton step through the serial :meth:`FreeSetSolver.step` (its cached
factorisation and its LAPACK call), since a many-right-hand-side solve rounds
differently. Every other operation is written as the serial one is: numpy's
stacked ``matvec``/``vecmat`` give each problem the serial ``H @ x`` and
``m @ A`` bit for bit, the ratio test and the release rule pick the first of
equal candidates as the serial loops do, and Python's ``min``/``max`` are
written as the comparisons they are. So each problem's solution, iterate by
iterate, is the float-for-float result of :func:`~auv_thrusters.box_qp.box_qp`.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray
from scipy.linalg.lapack import dgetrs, dpotrs

from auv_thrusters.box_qp import FreeSetSolver, independent_bounds

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]


def box_qp_many(solver: FreeSetSolver, gradient: FloatArray, lo: FloatArray, hi: FloatArray,
                x0: FloatArray, working_sets: Sequence[Sequence[int] | None]
                ) -> tuple[FloatArray, IntArray]:
    """:func:`~auv_thrusters.box_qp.box_qp` of problem ``r`` for every row ``r``.

    ``gradient`` and ``x0`` are ``(R, n)``, ``lo``/``hi`` ``(n,)`` shared, and
    ``working_sets`` one start working set (or None) per problem. Returns the
    solutions ``(R, n)`` and final working sets ``(R, n)`` (-1, 0, +1).
    """
    g = np.asarray(gradient, dtype=float)
    count, n = g.shape
    x = np.clip(np.asarray(x0, dtype=float), lo, hi)
    status = _start_status(solver, working_sets, x, lo, hi)
    limit = 4 * n + 10
    abs_x = np.abs(x).max(axis=1)
    tolerance = 1e-11 * (1.0 + np.abs(g).max(axis=1) + solver.h_max * abs_x)
    tiny = 1e-12 * (1.0 + abs_x + float(np.abs(lo).max()) + float(np.abs(hi).max()))
    iterations = 0
    running = np.arange(count)
    while running.size and iterations < limit:
        iterations += 1  # every running problem has had the same number of iterations
        rows = running
        free = status[rows] == 0
        grad_x = np.matvec(solver.h, x[rows]) - g[rows]
        step, multipliers = _newton_steps(solver, free, grad_x)
        blocked = _move(x, status, rows, free, step, lo, hi, tiny[rows])
        # A blocked step goes on to the next iteration; every other problem checks
        # its multipliers (all free: it is optimal).
        check = ~blocked & ~free.all(axis=1)
        done = ~blocked & free.all(axis=1)
        checked = rows[check]
        if checked.size:
            released = _release(solver, x[checked], g[checked], status[checked],
                                [multipliers[j] for j in np.flatnonzero(check)],
                                tolerance[checked])
            status[checked[released >= 0], released[released >= 0]] = 0
            done[np.flatnonzero(check)[released < 0]] = True
        running = rows[~done]
    return x, status


def _start_status(solver: FreeSetSolver, working_sets: Sequence[Sequence[int] | None],
                  x: FloatArray, lo: FloatArray, hi: FloatArray) -> IntArray:
    """The serial start working set of each problem: its requested bounds that hold at its
    ``x``, then the bounds released until ``A`` keeps full rank (once per pattern)."""
    count, n = x.shape
    requested = np.array([[0] * n if w is None else list(w) for w in working_sets],
                         dtype=np.int64).reshape(count, n)
    status = np.where(((requested < 0) & (x <= lo)) | ((requested > 0) & (x >= hi)),
                      np.sign(requested), 0)
    if solver.a is None:
        return status
    codes = (status + 1) @ (3 ** np.arange(n))  # one number per pattern of -1, 0, +1
    fixed = np.flatnonzero((status != 0).any(axis=1))
    patterns, first, inverse = np.unique(codes[fixed], return_index=True, return_inverse=True)
    released = np.array([independent_bounds(status[fixed[i]].tolist(), solver.a,
                                            solver.rank_cache) for i in first],
                        dtype=np.int64).reshape(patterns.size, n)
    status[fixed] = released[inverse]
    return status


def _newton_steps(solver: FreeSetSolver, free: NDArray[np.bool_], grad_x: FloatArray
                  ) -> tuple[FloatArray, list[FloatArray | None]]:
    """Each problem's step on its free set (zero elsewhere) and its equality multipliers
    (None where nothing is free): the serial :meth:`FreeSetSolver.step`'s right-hand side
    and one-column LAPACK solve per problem, the factorisation looked up once per free set."""
    step = np.zeros(grad_x.shape)
    multipliers: list[FloatArray | None] = [None] * grad_x.shape[0]
    stepping = np.flatnonzero(free.any(axis=1))
    if not stepping.size:
        return step, multipliers
    codes = free[stepping] @ (1 << np.arange(free.shape[1]))
    order = np.argsort(codes, kind="stable")
    bounds = np.flatnonzero(np.diff(codes[order])) + 1
    for members in np.split(stepping[order], bounds):
        index, sub, factors = solver.factorisation(np.flatnonzero(free[members[0]]).tolist())
        m = index.size
        if factors is None:  # dependent constraints: the serial least-squares step
            for j in members.tolist():
                step[j, index], multipliers[j] = solver.step(index.tolist(), grad_x[j])
            continue
        rhs = np.zeros((members.size, m + solver.k))
        rhs[:, :m] = -grad_x[members][:, index]
        if solver.a is None:
            solved = [dpotrs(factors[0], row)[0] for row in rhs]
        else:
            solved = [dgetrs(factors[0], factors[1], row)[0] for row in rhs]
            for j, solution in zip(members.tolist(), solved, strict=True):
                multipliers[j] = -solution[m:]
        step[np.ix_(members, index)] = np.array(solved)[:, :m]
    return step, multipliers


def _move(x: FloatArray, status: IntArray, rows: IntArray, free: NDArray[np.bool_],
          step: FloatArray, lo: FloatArray, hi: FloatArray, tiny: FloatArray
          ) -> NDArray[np.bool_]:
    """The serial ``_move`` of every problem in ``rows`` (``x``/``status`` updated in place):
    the step up to the first bound it runs into; returns which problems were blocked."""
    xs = x[rows]
    has_free = free.any(axis=1)
    step = np.where((np.abs(step).max(axis=1) <= tiny)[:, None], 0.0, step)
    low = free & (step < 0.0) & (xs + step < lo)
    high = free & (step > 0.0) & (xs + step > hi) & ~low
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(low, (lo - xs) / step, np.where(high, (hi - xs) / step, np.inf))
    ratio = np.where(ratio < 1.0, ratio, np.inf)  # a bound blocks only a shortened step
    block = np.argmin(ratio, axis=1)  # the first of equal ratios, as the serial loop
    first = ratio[np.arange(rows.size), block]
    blocked = np.isfinite(first) & has_free
    alpha = np.where(blocked, first, 1.0)
    alpha = np.where(0.0 > alpha, 0.0, alpha)[:, None]  # Python's max(alpha, 0.0)
    moved = xs + alpha * step
    moved = np.where(lo > moved, lo, moved)  # max(v, lo)
    moved = np.where(hi < moved, hi, moved)  # min(., hi)
    xs = np.where(free, moved, xs)
    b = np.flatnonzero(blocked)
    at = block[b]
    on_low = low[b, at]
    xs[b, at] = np.where(on_low, lo[at], hi[at])
    x[rows] = xs
    status[rows[b], at] = np.where(on_low, -1, 1)
    return blocked


def _release(solver: FreeSetSolver, x: FloatArray, g: FloatArray, status: IntArray,
             multipliers: Sequence[FloatArray | None], tolerance: FloatArray) -> IntArray:
    """The serial ``_release`` of each problem: the fixed variable whose multiplier has the
    wrong sign the most, -1 where none has."""
    grad = np.matvec(solver.h, x) - g
    with_multipliers = [j for j, m in enumerate(multipliers) if m is not None]
    if with_multipliers:
        stacked = np.array([multipliers[j] for j in with_multipliers])
        grad[with_multipliers] = grad[with_multipliers] - np.vecmat(stacked, solver.a)
    score = np.where(status != 0, grad * status, -np.inf)
    worst = np.argmax(score, axis=1)  # the first of equal scores, as the serial loop
    found = score[np.arange(worst.size), worst] > tolerance
    return np.where(found, worst, -1)


__all__ = ["box_qp_many"]
