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
   by a primal active-set method (:func:`auv_thrusters.box_qp.solve_box_qp`).
   ``epsilon`` (1e-8 of the largest diagonal of ``B_{R_k}^T B_{R_k}``) makes every
   level's solution unique.
   Clipping the pseudo-inverse instead would distort the wrench and create roll and
   pitch moments nobody asked for.

Bounds are the thrusters' asymmetric ``[min_thrust, max_thrust]``, intersected
with ``previous +- rate_limit * dt`` when a rate limit is set; failed thrusters
are held at zero and the others re-allocate.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from auv_dynamics.vehicle import Vehicle
from auv_thrusters.box_qp import FreeSetSolver, box_qp, row_basis, solve_box_qp
from auv_thrusters.box_qp_many import box_qp_many
from auv_thrusters.configuration import configuration_matrix, thrust_bounds, thruster_indices

FloatArray = NDArray[np.float64]

#: Default priority rank of each axis [X, Y, Z, K, M, N]: roll and pitch, then heave, then the rest.
DEFAULT_PRIORITY = (2, 2, 1, 0, 0, 2)
_REGULARISATION = 1e-8
_EXACT_TOLERANCE = 1e-7


__all__ = ["DEFAULT_PRIORITY", "Allocation", "AllocationError", "Allocator", "shortfall",
           "solve_box_qp"]

#: Wrench axes as the diagnostics name them, with their units.
_AXIS_LABELS = (("surge", "N"), ("sway", "N"), ("heave", "N"), ("roll", "N m"),
                ("pitch", "N m"), ("yaw", "N m"))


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


def _vector(values: ArrayLike | None, size: int, what: str, *, positive: bool) -> FloatArray:
    try:
        arr = np.array(values, dtype=float).reshape(-1)
    except (TypeError, ValueError) as exc:
        raise AllocationError(f"{what} is not numeric: {values!r}") from exc
    if arr.shape != (size,):
        raise AllocationError(f"{what} needs {size} values, got {arr.shape[0]}")
    if not np.isfinite(arr).all() or (positive and (arr <= 0.0).any()):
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
            stages.append((rows, FreeSetSolver(hessian, row_basis(b[kept])), b_r.T.copy()))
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
        # (array methods rather than numpy's functions: the same reductions, less overhead
        # on a hot path; a saturating run calls this every step)
        tolerance = _EXACT_TOLERANCE * (1.0 + float(abs(request).max()))
        u = self._pinv @ request
        inside = bool((u >= lo).all() and (u <= hi).all())
        exact = float(abs(self._b @ u - request).max()) <= tolerance
        iterations = 0
        bounded = not (inside and exact)
        if bounded:
            u, first, status = self._start(request, lo, hi, tolerance)
            for rows, solver, b_r_t in self._stages[first:]:
                if float(abs(b_r_t.T @ u - request[rows]).max()) <= tolerance:
                    continue  # this level is already met: nothing to improve
                u, its, status = box_qp(solver, b_r_t @ request[rows], lo, hi, u, status,
                                         None)
                iterations += its
        thrusts = np.zeros(len(self.names))
        thrusts[active] = u
        achieved = self.matrix @ thrusts
        error = achieved - request
        if self.rate_limit is not None:
            self._previous = thrusts.copy()
        saturated = bounded and float(abs(error).max()) > tolerance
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
            if ((u >= lo).all() and (u <= hi).all()
                    and float(abs(b_p @ u - request[rows]).max()) <= tolerance):
                return u, k + 1, None
        x = np.clip(u, lo, hi)
        status = [-1 if x[i] <= lo[i] else (1 if x[i] >= hi[i] else 0) for i in range(x.size)]
        return x, 0, status

    def solve_many(self, requests: ArrayLike) -> FloatArray:
        """The thrusts (R, n) :meth:`solve` gives for each row of ``requests`` (R, 6), float
        for float, the saturating rows' active-set iterations run together
        (:mod:`auv_thrusters.box_qp_many`); many independent requests, so no rate limit.

        Raises
        ------
        AllocationError
            If ``requests`` is not (R, 6) finite numbers, or the allocator has a rate limit.
        """
        tau = np.asarray(requests, dtype=float)
        if tau.ndim != 2 or tau.shape[1] != 6:
            raise AllocationError(f"wrench requests must be (R, 6), got {tau.shape}")
        if not np.isfinite(tau).all():
            rows = np.flatnonzero(~np.isfinite(tau).all(axis=1)).tolist()
            raise AllocationError(f"wrench requests must be finite; rows {rows} are not")
        if self.rate_limit is not None:
            raise AllocationError("solve_many allocates independent requests: it has no "
                                  "rate limit (use solve)")
        lo, hi = self._lo_active, self._hi_active
        tolerance = _EXACT_TOLERANCE * (1.0 + np.abs(tau).max(axis=1))
        u = np.matvec(self._pinv, tau)
        inside = (u >= lo).all(axis=1) & (u <= hi).all(axis=1)
        exact = np.abs(np.matvec(self._b, u) - tau).max(axis=1) <= tolerance
        bounded = np.flatnonzero(~(inside & exact))
        if bounded.size:
            u[bounded] = self._bounded_many(tau[bounded], lo, hi, tolerance[bounded])
        thrusts = np.zeros((tau.shape[0], len(self.names)))
        thrusts[:, self._active] = u
        return thrusts

    def _bounded_many(self, tau: FloatArray, lo: FloatArray, hi: FloatArray,
                      tolerance: FloatArray) -> FloatArray:
        """The bounded solution of :meth:`solve` for each row of ``tau``: its start, then
        the levels in order, each row's QP where its level is not met yet."""
        u, first, status = self._start_many(tau, lo, hi, tolerance)
        for level, (rows, solver, b_r_t) in enumerate(self._stages):
            candidates = np.flatnonzero(first <= level)
            request = tau[candidates][:, rows]
            unmet = np.abs(np.matvec(b_r_t.T, u[candidates]) - request).max(axis=1) > \
                tolerance[candidates]
            todo = candidates[unmet]
            if not todo.size:
                continue
            u[todo], solved = box_qp_many(solver, np.matvec(b_r_t, request[unmet]), lo, hi,
                                          u[todo], [status[i] for i in todo])
            for i, row in zip(todo.tolist(), solved.tolist(), strict=True):
                status[i] = row
        return u

    def _start_many(self, tau: FloatArray, lo: FloatArray, hi: FloatArray,
                    tolerance: FloatArray) -> tuple[FloatArray, FloatArray, list]:
        """:meth:`_start` of each row of ``tau``: start points, first levels, working sets."""
        count = tau.shape[0]
        u = np.zeros((count, lo.shape[0]))
        first = np.zeros(count, dtype=np.int64)
        status: list[list[int] | None] = [None] * count
        open_rows = np.arange(count)
        for k in reversed(range(len(self._prefixes))):
            rows, b_p, pinv = self._prefixes[k]
            request = tau[open_rows][:, rows]
            u[open_rows] = start = np.matvec(pinv, request)
            met = ((start >= lo).all(axis=1) & (start <= hi).all(axis=1)
                   & (np.abs(np.matvec(b_p, start) - request).max(axis=1) <= tolerance[open_rows]))
            first[open_rows[met]] = k + 1
            open_rows = open_rows[~met]
        x = np.clip(u[open_rows], lo, hi)
        u[open_rows] = x
        fixed = np.where(x <= lo, -1, np.where(x >= hi, 1, 0)).tolist()
        for i, row in zip(open_rows.tolist(), fixed, strict=True):
            status[i] = row
        return u, first, status

    def clipped_pseudo_inverse(self, tau: ArrayLike) -> FloatArray:
        """Baseline for comparisons: weighted pseudo-inverse thrusts clipped to the bounds.

        Not used by :meth:`allocate`; clipping distorts the wrench direction.
        """
        thrusts = np.zeros(len(self.names))
        thrusts[self._active] = self._pinv @ _vector(tau, 6, "wrench request", positive=False)
        return np.clip(thrusts, self.lo, self.hi)


def shortfall(tau_error: ArrayLike, *, tolerance: float = 1e-6,
              ignore: Iterable[int] = ()) -> list[tuple[str, float, str]]:
    """Axes the allocator fell short on: ``(axis, |error|, unit)``, largest first.

    ``tau_error`` is :attr:`Allocation.tau_error` (achieved - requested); axes in
    ``ignore`` (a vehicle's passive axes, whose moments are left to the restoring
    forces) and errors within ``tolerance`` are left out.
    """
    error = _vector(tau_error, 6, "tau_error", positive=False)
    skip = set(ignore)
    out = [(_AXIS_LABELS[i][0], float(abs(error[i])), _AXIS_LABELS[i][1]) for i in range(6)
           if i not in skip and abs(error[i]) > tolerance]
    return sorted(out, key=lambda item: -item[1])
