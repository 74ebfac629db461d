"""The navigation sensors of N runs as arrays: IMU, DVL (bottom and water track), pressure
and magnetometer, each run's own noise.

The batch form of :class:`~auv_dynamics.sensors.SensorSuite` (the offline
navigation's: no position fix, the vehicle file's rates, the default seabed and
field; the altimeter is not sampled: its generator is its own and the filter fuses
it only over a seabed it is told, which a batch never is). Each run draws from the
generators its serial suite would have (``SeedSequence(seed).spawn(7)``), in the
same order: a generator's normals come out the same whether drawn one call at a
time or in blocks, so each sensor's normals are drawn ahead in blocks
(:class:`NormalStreams`) and taken in the serial order. The biases and the DVL
scale error a suite draws when it is made are checked against a serial suite of
each run (:class:`SensorMismatch` if they differ: the caller then runs the serial
suites). The measurement formulas are those of :mod:`auv_dynamics.sensors.models`
and :mod:`auv_dynamics.sensors.magnetometer`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from auv_control.batch.kernels import (
    cross,
    dot,
    matvec,
    normalized_dot,
    stack,
    transposed,
    unit_rotation,
)
from auv_dynamics.geomagnetic import GeomagneticField
from auv_dynamics.sensors import NANOSECONDS, Schedule, SensorSuite, sensor_params
from auv_dynamics.sensors.params import mounting_rotation
from auv_dynamics.state import ANGULAR_VELOCITY, LINEAR_VELOCITY, QUATERNION
from auv_dynamics.vehicle import Vehicle

FloatArray = NDArray[np.float64]
#: Samples of normals drawn ahead per generator.
BLOCK = 256


class SensorMismatch(RuntimeError):
    """The batch's draws differ from a serial suite's: the sensor models changed."""


class NormalStreams:
    """Standard normals of N generators, taken ``n`` at a time per run: ``(n, N)`` rows."""

    def __init__(self, rngs: Sequence[np.random.Generator], per_sample: int) -> None:
        self.rngs = list(rngs)
        self._block = BLOCK * per_sample
        self._buffer = np.zeros((len(self.rngs), 0))
        self._next = 0

    def take(self, n: int) -> FloatArray:
        """The next ``n`` normals of every generator, as ``n`` rows of N."""
        if self._next + n > self._buffer.shape[1]:
            rest = self._buffer[:, self._next:]
            fresh = np.array([rng.standard_normal(self._block) for rng in self.rngs])
            self._buffer = np.concatenate([rest, fresh], axis=1)
            self._next = 0
        out = self._buffer[:, self._next:self._next + n].T
        self._next += n
        return out


@dataclass
class Samples:
    """The measurements due at one time: each ``None`` when that sensor is not due."""

    t_ns: int
    imu: tuple[FloatArray, FloatArray] | None  #: gyro (3, N) rad/s, specific force (3, N)
    dvl: tuple[FloatArray, FloatArray] | None  #: velocity (3, N) m/s, valid (N,)
    pressure: FloatArray | None  #: (N,) Pa
    water: FloatArray | None = None  #: water-track velocity (3, N) m/s (always valid)
    magnetometer: FloatArray | None = None  #: raw field (3, N) T, FRD


class VectorSensors:
    """IMU, DVL and pressure of N runs with seeds ``seeds`` (module docstring)."""

    def __init__(self, vehicle: Vehicle, seeds: Sequence[int]) -> None:
        p = sensor_params(vehicle)
        self.params = p
        gens = [[np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(7)]
                for seed in seeds]
        imu, dvl, prs, mag = p.imu, p.dvl, p.pressure, p.magnetometer
        self.gyro_bias = np.array([g[0].normal(0.0, imu.gyro_bias_std, 3) for g in gens]).T
        self.accel_bias = np.array([g[0].normal(0.0, imu.accel_bias_std, 3) for g in gens]).T
        self.scale_error = np.array([float(g[1].normal(0.0, dvl.scale_factor_std))
                                     for g in gens])
        self.pressure_bias = np.array([float(prs.installation_bias_m + g[2].normal(
            0.0, prs.bias_calibration_std_m)) for g in gens])
        self._soft_iron, self._hard_iron = self._magnetometer_errors([g[4] for g in gens])
        self._check(vehicle, seeds)
        self._imu = NormalStreams([g[0] for g in gens], 15)
        self._dvl = NormalStreams([g[1] for g in gens], 3)
        self._pressure = NormalStreams([g[2] for g in gens], 1)
        self._mag = NormalStreams([g[4] for g in gens], 3)
        self._water = NormalStreams([g[6] for g in gens], 3)
        self._schedules = {n: Schedule(getattr(p, n).rate_hz)
                           for n in ("imu", "dvl", "pressure", "magnetometer")}
        self._field_ned = GeomagneticField().ned()
        self._k = np.array(mag.thrust_interference_t_per_n)
        self._last_imu_ns: int | None = None
        self._gyro_std = imu.gyro_noise_density * math.sqrt(imu.rate_hz)
        self._accel_std = imu.accel_noise_density * math.sqrt(imu.rate_hz)
        self._dvl_c = mounting_rotation(dvl.mounting_rpy_deg)
        self._dvl_r = list(dvl.lever_arm)
        self._prs_r = list(prs.lever_arm)
        self._rho_g = p.water_density * p.gravity

    def _magnetometer_errors(self, rngs: Sequence[np.random.Generator]
                             ) -> tuple[FloatArray, FloatArray]:
        """Each run's true soft-iron stack (N, 3, 3) and hard-iron rows (3, N), drawn as
        :class:`~auv_dynamics.sensors.magnetometer.MagnetometerModel` draws them."""
        mag = self.params.magnetometer
        soft, hard = [], []
        for rng in rngs:
            residual = rng.normal(0.0, mag.soft_iron_residual_std, (3, 3))
            soft.append(np.array(mag.soft_iron) + 0.5 * (residual + residual.T))
            hard.append(np.array(mag.hard_iron_t) + rng.normal(
                0.0, mag.hard_iron_residual_std_t, 3))
        return np.array(soft), np.array(hard).T

    def _check(self, vehicle: Vehicle, seeds: Sequence[int]) -> None:
        for i, seed in enumerate(seeds):
            suite = SensorSuite(vehicle, seed=seed)
            same = (np.array_equal(suite.gyro_bias, self.gyro_bias[:, i])
                    and np.array_equal(suite.accel_bias, self.accel_bias[:, i])
                    and suite.dvl_scale_error == self.scale_error[i]
                    and suite.pressure_bias_m == self.pressure_bias[i]
                    and np.array_equal(suite.magnetometer.soft_iron, self._soft_iron[i])
                    and np.array_equal(suite.magnetometer.hard_iron, self._hard_iron[:, i]))
            if not same:
                raise SensorMismatch(f"seed {seed}: the batch's sensor draws differ from the "
                                     "serial suite's")

    def measure(self, t: float, x: FloatArray, nu_dot: FloatArray, *,
                current: FloatArray | None = None,
                thrusts: FloatArray | None = None) -> Samples:
        """What is due at ``t`` for true states ``x`` (13, N) and accelerations (6, N);
        ``current`` (3, N) NED m/s (a run whose column is zero is in still water, as the
        serial runner passes it), ``thrusts`` (n, N) N for the magnetometer."""
        t_ns = round(t * NANOSECONDS)
        p = self.params
        q = normalized_dot(*x[QUATERNION])
        rot = unit_rotation(*q)
        imu = self._measure_imu(t_ns, rot, x, nu_dot) if self._schedules["imu"].due(t_ns) \
            else None
        dvl = water = None
        if self._schedules["dvl"].due(t_ns):
            dvl = self._measure_dvl(rot, x)
            if p.dvl.water_track:
                water = self._measure_water(rot, x, current)
        pressure = (self._measure_pressure(rot, x) if self._schedules["pressure"].due(t_ns)
                    else None)
        mag = None
        if self._schedules["magnetometer"].due(t_ns) and p.magnetometer.enabled:
            mag = self._measure_magnetometer(rot, thrusts)
        return Samples(t_ns, imu, dvl, pressure, water, mag)

    def _measure_imu(self, t_ns: int, rot, x: FloatArray, nu_dot: FloatArray
                     ) -> tuple[FloatArray, FloatArray]:
        imu = self.params.imu
        if self._last_imu_ns is not None:
            dt = (t_ns - self._last_imu_ns) / NANOSECONDS
            walk = self._imu.take(6)
            self.gyro_bias = self.gyro_bias + imu.gyro_bias_random_walk * math.sqrt(dt) \
                * walk[:3]
            self.accel_bias = self.accel_bias + imu.accel_bias_random_walk * math.sqrt(dt) \
                * walk[3:]
        self._last_imu_ns = t_ns
        noise = self._imu.take(9 if imu.provide_orientation else 6)
        g = self.params.gravity
        wv = cross(x[ANGULAR_VELOCITY], x[LINEAR_VELOCITY])
        force = np.array([nu_dot[i] + wv[i] - rot[2][i] * g for i in range(3)])
        gyro = x[ANGULAR_VELOCITY] + self.gyro_bias + self._gyro_std * noise[0:3]
        accel = force + self.accel_bias + self._accel_std * noise[3:6]
        return gyro, accel

    def _measure_dvl(self, rot, x: FloatArray) -> tuple[FloatArray, FloatArray]:
        dvl = self.params.dvl
        r = self._dvl_r
        z_dvl = x[2] + dot(rot[2], r)
        altitude = dvl.seafloor_depth_m - z_dvl
        valid = (dvl.min_altitude_m <= altitude) & (altitude <= dvl.max_altitude_m)
        wr = cross(x[ANGULAR_VELOCITY], r)
        body = [x[7 + i] + wr[i] for i in range(3)]
        seen = matvec(self._dvl_c.T, body)
        velocity = np.array([(1.0 + self.scale_error) * s for s in seen])
        velocity = velocity + dvl.noise_std * self._dvl.take(3)
        return np.where(valid, velocity, 0.0), valid

    def _measure_water(self, rot, x: FloatArray, current: FloatArray | None) -> FloatArray:
        """``DvlModel.measure_water``: ``(1 + s) C^T (v + omega x r - R^T v_c) + n_w``."""
        dvl = self.params.dvl
        wr = cross(x[ANGULAR_VELOCITY], self._dvl_r)
        relative = np.array([x[7 + i] + wr[i] for i in range(3)])
        if current is not None:
            still = ~np.any(current != 0.0, axis=0)
            moved = relative - matvec(transposed(stack(rot)), current)
            relative = np.where(still, relative, moved)
        seen = matvec(self._dvl_c.T, relative)
        velocity = np.array([(1.0 + self.scale_error) * s for s in seen])
        return velocity + dvl.water_track_noise_std * self._water.take(3)

    def _measure_magnetometer(self, rot, thrusts: FloatArray | None) -> FloatArray:
        """``MagnetometerModel.measure``: ``S (R^T B) + b [+ k sum |f|] + n``."""
        mag = self.params.magnetometer
        body = matvec(transposed(stack(rot)), self._field_ned[:, None])
        m = matvec(self._soft_iron, body) + self._hard_iron
        if thrusts is not None and np.any(self._k):
            # np.sum of each run's thrusts as the serial model sums them (pairwise from 8 on)
            total = np.array([float(np.sum(np.abs(f))) for f in np.asarray(thrusts).T])
            m = m + self._k[:, None] * total
        return m + mag.noise_std_t * self._mag.take(3)

    def _measure_pressure(self, rot, x: FloatArray) -> FloatArray:
        prs = self.params.pressure
        r = self._prs_r
        depth = x[2] + dot(rot[2], r) + self.pressure_bias
        value = prs.atmospheric_pressure_pa + self._rho_g * np.maximum(depth, 0.0) \
            + prs.noise_std_pa * self._pressure.take(1)[0]
        return np.maximum(value, 0.0)


__all__ = ["NormalStreams", "Samples", "SensorMismatch", "VectorSensors"]
