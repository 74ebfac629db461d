"""Allocator and thrusters of N runs, each run's floats those of the serial allocation.

The batch form of :class:`~auv_control.closed_loop.Actuation`. The requests of
all runs go to :meth:`~auv_thrusters.allocation.Allocator.solve_many`: the
pseudo-inverse as one stacked product where it suffices, the lexicographic
bounded solution of the saturating runs with their active-set iterations run
together, float for float the serial ``solve``. The thrusters then follow with
their exact first-order lag (:class:`~auv_thrusters.ThrusterDynamics`), element-wise.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from auv_control.batch.kernels import matvec
from auv_thrusters import ThrusterDynamics
from auv_thrusters.allocation import Allocator

FloatArray = NDArray[np.float64]
#: ``fail(run, error)``: reports the error that ends one run of the batch.
Fail = Callable[[int, BaseException], None]


class BatchActuation:
    """``apply(tau, thrust_actual, dt) -> (tau_out, thrust_actual, achieved)`` for N runs."""

    def __init__(self, allocator: Allocator | None, dynamics: ThrusterDynamics | None,
                 dt: float) -> None:
        self.allocator = allocator
        self.dynamics = dynamics
        self.thruster_count = 0 if allocator is None else len(allocator.names)
        if allocator is None:
            return
        self.matrix = allocator.matrix
        if dynamics is not None:
            d = dynamics
            self._dead_band = d.dead_band.reshape(-1, 1)
            self._t_min = d.min_thrust.reshape(-1, 1)
            self._t_max = d.max_thrust.reshape(-1, 1)
            tc = d.time_constant
            with np.errstate(divide="ignore"):
                decay = np.where(tc > 0.0, np.exp(-dt / np.where(tc > 0.0, tc, 1.0)), 0.0)
            self._decay = decay.reshape(-1, 1)

    def allocate(self, tau: FloatArray, alive: FloatArray, fail: Fail
                 ) -> tuple[FloatArray, FloatArray]:
        """Thrust commands (n, N) and achieved wrenches (6, N) of the requests ``tau`` (6, N);
        a run whose request the serial allocation refuses (not finite) is reported to
        ``fail``, and runs that ended get zero thrusts."""
        finite = np.isfinite(tau).all(axis=0)
        u = np.zeros((self.thruster_count, tau.shape[1]))
        good = np.flatnonzero(finite & alive)
        u[:, good] = self.allocator.solve_many(tau[:, good].T).T
        for i in np.flatnonzero(~finite & alive):
            try:
                self.allocator.solve(tau[:, i])
            except Exception as exc:  # noqa: BLE001 - that run fails, the others go on
                fail(int(i), exc)
        return u, matvec(self.matrix, u)

    def apply(self, tau: FloatArray, thrust_actual: FloatArray, alive: FloatArray, fail: Fail
              ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """``(wrench the thrusters give, actual thrusts, achieved wrench)`` as the serial
        ``Actuation.apply``, per run."""
        if self.allocator is None:
            return tau, thrust_actual, tau
        command, achieved = self.allocate(tau, alive, fail)
        if self.dynamics is None:
            return achieved, command, achieved
        target = np.where(np.abs(command) < self._dead_band, 0.0, command)
        target = np.clip(target, self._t_min, self._t_max)
        actual = np.clip(target + (thrust_actual - target) * self._decay, self._t_min,
                         self._t_max)
        return matvec(self.matrix, actual), actual, achieved


__all__ = ["BatchActuation", "Fail"]
