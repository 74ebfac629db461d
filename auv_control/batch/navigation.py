"""What N controllers see with ``nav="ekf"``: one interface, a vectorised and a per-run filter.

:class:`BatchNavigation` is the batch's view of the navigation: ``update(t, x_true,
nu_dot, alive, fail, current=, thrusts=)`` samples every run's sensors on its true
state (in its current, with its thrusts), runs its filter to ``t`` and returns the
estimates ``(13, N)``; ``nees(i)`` is run ``i``'s NEES history and
``current_history(i)`` its current estimates (None without).

* :class:`PerRunNavigation` keeps one serial
  :class:`~auv_control.navigation.NavigationPipeline` per run: whatever the sensors
  and the filter become, it is the serial navigation, at the serial cost.
* :class:`VectorNavigation` steps every run's sensors and
  error-state EKF as arrays; it knows the sensor suite and filter layout of today
  and says so (:func:`~auv_control.batch.ekf.vector_support`). :func:`make_navigation`
  takes it where it applies and falls back to the per-run pipelines otherwise.
"""

from __future__ import annotations

import contextlib
from collections.abc import Sequence
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from auv_control.batch.actuation import Fail
from auv_control.batch.ekf import VectorEkf, vector_support
from auv_control.batch.environment import BatchEnvironment
from auv_control.batch.sensors import SensorMismatch, VectorSensors
from auv_control.closed_loop import SimConfig
from auv_control.ekf import DP, DTHETA, DV, NOMINAL_SIZE, PVA, EkfParams
from auv_control.sim_world import navigation_of
from auv_dynamics import quaternion as quat
from auv_dynamics.model import make_state
from auv_dynamics.sensors import NANOSECONDS
from auv_dynamics.state import POSITION
from auv_dynamics.vehicle import Vehicle

FloatArray = NDArray[np.float64]


class BatchNavigation(Protocol):
    """The navigation of a batch (module docstring)."""

    #: short name of the implementation (for benchmarks and docs)
    kind: str

    def update(self, t: float, x_true: FloatArray, nu_dot: FloatArray, alive: FloatArray,
               fail: Fail, *, current: FloatArray | None = None,
               thrusts: FloatArray | None = None) -> FloatArray: ...

    def nees(self, i: int) -> list[float]: ...

    def current_history(self, i: int) -> FloatArray | None: ...


class PerRunNavigation:
    """One serial navigation pipeline per run (exact, whatever the filter is)."""

    kind = "per-run"

    def __init__(self, configs: Sequence[SimConfig], vehicle: Vehicle,
                 environment: BatchEnvironment) -> None:
        waves = dict(environment.waves)  # the pressure sensor feels the waves
        self.pipelines = [navigation_of(c, vehicle, waves.get(i))
                          for i, c in enumerate(configs)]

    def update(self, t: float, x_true: FloatArray, nu_dot: FloatArray, alive: FloatArray,
               fail: Fail, *, current: FloatArray | None = None,
               thrusts: FloatArray | None = None) -> FloatArray:
        """Every living run's estimate at ``t`` (a dead run's column is its true state);
        ``current`` (3, N) NED and ``thrusts`` (n, N) as the serial runner passes them."""
        out = x_true.copy()
        for i, pipeline in enumerate(self.pipelines):
            if not alive[i]:
                continue
            c = None if current is None or not np.any(current[:, i]) else current[:, i]
            f = None if thrusts is None else thrusts[:, i]
            try:
                out[:, i] = pipeline.update(t, x_true[:, i], nu_dot[:, i], current_ned=c,
                                            thrusts=f)
            except Exception as exc:  # noqa: BLE001 - that run fails, the others go on
                fail(i, exc)
        return out

    def current_history(self, i: int) -> FloatArray | None:
        """Run ``i``'s current estimate after each update (NED m/s, NaN without one)."""
        return np.array(self.pipelines[i].current_history).reshape(-1, 3)

    def nees(self, i: int) -> list[float]:
        """Run ``i``'s NEES after each update."""
        return self.pipelines[i].nees_history


class VectorNavigation:
    """Every run's sensors and EKF as arrays (:mod:`.sensors`, :mod:`.ekf`)."""

    kind = "vectorised"

    def __init__(self, configs: Sequence[SimConfig], vehicle: Vehicle,
                 environment: BatchEnvironment) -> None:
        seeds = [c.seed for c in configs]
        self.sensors = VectorSensors(vehicle, seeds)
        self.params = EkfParams.from_vehicle(vehicle)
        self.ekf = VectorEkf(self.params, len(configs))
        self._rngs = [np.random.default_rng(np.random.SeedSequence([s, 7])) for s in seeds]
        self._current_rngs = [np.random.default_rng(np.random.SeedSequence([s, 11]))
                              for s in seeds]
        self._waves = environment.waves
        self._nees: list[FloatArray] = []
        self._currents: list[FloatArray] = []
        self._columns: dict[str, FloatArray] = {}
        self._safe = make_state()[:, None]
        sensors = self.sensors.params
        self._dvl_var = self.ekf.variance(sensors.dvl.noise_std ** 2)
        self._water_var = self.ekf.variance(sensors.dvl.water_track_noise_std ** 2)
        self._mag_var = self.ekf.variance(sensors.magnetometer.noise_std_t ** 2)
        self._pressure_var = sensors.pressure.noise_std_pa ** 2

    def _initialize(self, t: float, x: FloatArray, current: FloatArray) -> None:
        """``NavigationPipeline._initialize`` of every run (the serial functions, per run)."""
        p0 = self.params.initial_covariance()
        std = np.sqrt(np.diag(p0)[PVA])
        layout = self.ekf.layout
        nominal = np.zeros((layout.nominal_size, x.shape[1]))
        for i, rng in enumerate(self._rngs):
            err = rng.standard_normal(PVA.stop - PVA.start) * std
            q = quat.multiply(x[3:7, i], quat.exp(err[DTHETA]))
            v_ned = quat.rotate(x[3:7, i], x[7:10, i]) + err[DV]
            nominal[:, i] = np.concatenate([x[0:3, i] + err[DP], v_ned, quat.normalize(q),
                                            np.zeros(6), [self.params.depth_bias, 0.0],
                                            np.zeros(layout.nominal_size - NOMINAL_SIZE)])
            if layout.dc is not None:  # NavigationPipeline._initial_current
                draw = self._current_rngs[i].standard_normal(2)
                nominal[layout.nom_c, i] = current[:2, i] + draw * np.sqrt(np.diag(p0)[layout.dc])
        cov = 0.5 * (p0 + p0.T)
        self.ekf.initialize(round(t * NANOSECONDS), nominal,
                            np.broadcast_to(cov, (x.shape[1], *cov.shape)).copy())

    def update(self, t: float, x_true: FloatArray, nu_dot: FloatArray, alive: FloatArray,
               fail: Fail, *, current: FloatArray | None = None,
               thrusts: FloatArray | None = None) -> FloatArray:
        """Every run's estimate at ``t`` (dead runs are fed a harmless state); ``current``
        (3, N) NED m/s and ``thrusts`` (n, N) as the serial runner passes them."""
        x = np.where(alive, x_true, self._safe)
        nu_dot = np.where(alive, nu_dot, 0.0)
        current = np.zeros_like(x[POSITION]) if current is None else np.where(alive, current, 0.0)
        # a run in still water is passed no current (None): its truth is zero
        current = np.where(np.any(current != 0.0, axis=0), current, 0.0)
        if not self._nees:
            self._initialize(t, x, current)
        samples = self.sensors.measure(t, x, nu_dot, current=current, thrusts=thrusts)
        ekf = self.ekf
        if samples.imu is not None:
            ekf.propagate(samples.t_ns, *samples.imu)
        if samples.dvl is not None:
            velocity, valid = samples.dvl
            ekf.update_dvl(velocity, self._dvl_var, valid & alive)
        if samples.water is not None:
            ekf.update_water_track(samples.water, self._water_var, alive.copy())
        if samples.pressure is not None:
            pressure = samples.pressure
            for i, forcing in self._waves:  # the pressure sensor feels the waves
                if alive[i]:
                    pressure[i] = max(0.0, pressure[i] + forcing.dynamic_pressure(
                        samples.t_ns / NANOSECONDS, x[:, i]))
            depth, var = ekf.depth_of(pressure, self._pressure_var)
            ekf.update_depth(samples.t_ns, depth, var, alive.copy())
        if samples.magnetometer is not None:
            ekf.update_heading(samples.magnetometer, self._mag_var, alive.copy())
        self._nees.append(ekf.nees(x, current))
        estimate = ekf.current()
        if estimate is not None:
            self._currents.append(estimate)
        return ekf.state()

    def _column(self, name: str, rows: list[FloatArray]) -> FloatArray:
        """The history ``rows`` as one array (made again only when it has grown)."""
        cached = self._columns.get(name)
        if cached is None or cached.shape[0] != len(rows):
            cached = self._columns[name] = np.array(rows)
        return cached

    def current_history(self, i: int) -> FloatArray | None:
        """Run ``i``'s current estimate after each update (NED m/s, NaN without current
        states)."""
        if not self._currents:
            return np.full((len(self._nees), 3), np.nan)
        return self._column("current", self._currents)[:, :, i].copy()

    def nees(self, i: int) -> list[float]:
        """Run ``i``'s NEES after each update."""
        return self._column("nees", self._nees)[:, i].tolist()


def make_navigation(configs: Sequence[SimConfig], vehicle: Vehicle,
                    environment: BatchEnvironment, *, vectorised: bool = True
                    ) -> BatchNavigation:
    """The vectorised navigation where it applies (and ``vectorised``), else per run."""
    if vectorised and vector_support(vehicle) is None:
        # runs whose sensors differ from one another take the per-run filters below
        with contextlib.suppress(SensorMismatch):
            return VectorNavigation(configs, vehicle, environment)
    return PerRunNavigation(configs, vehicle, environment)


__all__ = ["BatchNavigation", "PerRunNavigation", "VectorNavigation", "make_navigation"]
