"""The world around N runs: each run's current, tether, disturbance step and waves.

* the tether (``closed_loop.make_tether``) is each run's own model, evaluated per
  run (its surrogate or catenary solve works on one vehicle);
* the external wrench step is a column per run, acting from its own start time;
* the waves: each run's :class:`~auv_dynamics.wave_forcing.WaveForcing` gives the
  water's kinematics at its vehicle (per run, the field's own evaluation), and the
  wave wrench at every RK4 stage is :class:`~auv_dynamics.wave_loads.WaveLoads`
  on the rows of every run at once (its scalar code is element-wise). A calm run's
  kinematics are zero, which gives it a wave wrench of exactly zero.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from auv_control.batch.actuation import Fail
from auv_control.closed_loop import SimConfig, make_tether, wave_field_of
from auv_dynamics.state import QUATERNION, VELOCITY
from auv_dynamics.vehicle import Vehicle
from auv_dynamics.wave_forcing import WaveForcing
from auv_dynamics.wave_loads import WaveLoads
from auv_tether import TetherModel

FloatArray = NDArray[np.float64]


class BatchEnvironment:
    """Currents (3, N), tethers, external wrenches and waves of the runs of a batch."""

    def __init__(self, configs: Sequence[SimConfig], vehicle: Vehicle, x0: FloatArray) -> None:
        runs = len(configs)
        self.current = np.array([np.asarray(c.current_ned, dtype=float) for c in configs]).T
        self.any_current = bool(np.any(self.current))
        self.tethers: list[tuple[int, TetherModel]] = []
        for i, config in enumerate(configs):
            current = self.current[:, i]
            tether = make_tether(config, vehicle, x0[:, i],
                                 current.copy() if np.any(current) else None)
            if tether is not None:
                self.tethers.append((i, tether))
        self.external = np.zeros((6, runs))
        self.external_from = np.full(runs, np.inf)
        for i, config in enumerate(configs):
            if config.external_wrench is not None:
                self.external[:, i] = np.asarray(config.external_wrench, dtype=float)
                self.external_from[i] = config.external_wrench_from
        self.waves: list[tuple[int, WaveForcing]] = []
        for i, config in enumerate(configs):
            field = wave_field_of(config)
            if field is not None:
                self.waves.append((i, WaveForcing(vehicle, field)))
        self.loads = WaveLoads(vehicle) if self.waves else None
        self.forcing = dict(self.waves)
        self.runs = runs

    def load(self, t: float, x: FloatArray, alive: FloatArray, fail: Fail) -> FloatArray:
        """External body wrench (6, N) at ``t``: tether plus the active disturbance step."""
        ext = np.zeros((6, self.runs))
        for i, tether in self.tethers:
            if alive[i]:
                try:
                    ext[:, i] = tether.wrench(x[:, i])
                except Exception as exc:  # noqa: BLE001 - that run fails, the others go on
                    fail(i, exc)
        active = t >= self.external_from
        if np.any(active):
            ext = ext + np.where(active, self.external, 0.0)
        return ext

    def _kinematics(self, t: float, x: FloatArray, alive: FloatArray, fail: Fail
                    ) -> tuple[FloatArray, FloatArray]:
        v = np.zeros((3, self.runs))
        a = np.zeros((3, self.runs))
        for i, forcing in self.waves:
            if alive[i]:
                try:
                    kin = forcing.kinematics(t, x[:, i])
                except Exception as exc:  # noqa: BLE001 - that run fails, the others go on
                    fail(i, exc)
                    continue
                v[:, i], a[:, i] = kin.velocity, kin.acceleration
        return v, a

    def stage_wrench(self, t: float, dt: float, x: FloatArray, alive: FloatArray, fail: Fail):
        """The waves' per-stage wrench of the step ``[t, t + dt]`` (None when every run is
        calm), as ``WaveForcing.stage_wrench`` per run."""
        if self.loads is None:
            return None
        v, a = self._kinematics(t + 0.5 * dt, x, alive, fail)
        wrench, current = self.loads.wrench, list(self.current)

        def stage(_offset: float, s: list) -> tuple:
            return wrench(s[QUATERNION], s[VELOCITY], v, a, current)

        return stage

    def wave_wrench(self, t: float, x: FloatArray, alive: FloatArray, fail: Fail
                    ) -> FloatArray | None:
        """The wave wrench (6, N) on the states at ``t`` (what the IMU feels), None if calm."""
        if self.loads is None:
            return None
        v, a = self._kinematics(t, x, alive, fail)
        return np.array(self.loads.wrench(list(x[QUATERNION]), list(x[VELOCITY]), v, a,
                                          list(self.current)))


__all__ = ["BatchEnvironment"]
