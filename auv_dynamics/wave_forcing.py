"""Waves acting on one simulated vehicle: wrench per RK4 stage, IMU load, pressure port.

Joins a :class:`~auv_dynamics.waves.WaveField` (the water's kinematics) and
:class:`~auv_dynamics.wave_loads.WaveLoads` (the small-body wrench to add to the
current-only model, docs/waves.md) for an integrator stepping ``x_k -> x_{k+1}``
over ``[t_k, t_k + dt]``:

* the wave velocity and acceleration are evaluated once per step, at the body
  origin of ``x_k`` (the CG in the shipped vehicle files) and the mid-time
  ``t_k + dt/2``, and held over the step. Holding the forcing at the midpoint
  is the midpoint rule, with a relative error of about ``(omega dt)^2 / 24``
  (2e-5 at 100 Hz for the highest component, ``3 omega_p = 2.1`` rad/s at
  Tp = 8.8 s); the vehicle moves a few mm per step against a shortest
  wavelength of 13 m;
* the wrench itself is evaluated at every RK4 stage with that stage's attitude
  and body velocity (:meth:`WaveForcing.stage_wrench`, passed to
  :meth:`FossenModel.step <auv_dynamics.model.FossenModel.step>`): the damping
  is quadratic in the velocity relative to the water, so it must see the stage's
  own velocity;
* the body acceleration an IMU feels at ``t_k`` includes the wave wrench at
  ``(t_k, x_k)`` (:meth:`WaveForcing.wrench`);
* a pressure sensor at the port ``r_p`` (FRD, from the body origin) reads the
  hydrostatic pressure of its depth plus the wave's linear dynamic pressure there,
  ``p = p_atm + rho g z_p + p_d(t, p + R r_p)`` (DNV-RP-C205 sec. 3.2.2; Faltinsen
  1990 ch. 2): :meth:`WaveForcing.add_dynamic_pressure` adds ``p_d`` to the
  samples a sensor suite returns.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from auv_dynamics.model import StageWrench
from auv_dynamics.sensors import PressureMeasurement, sensor_params
from auv_dynamics.state import POSITION, QUATERNION, VELOCITY
from auv_dynamics.vehicle import Vehicle
from auv_dynamics.wave_loads import WaveLoads
from auv_dynamics.waves import WaveField, WaveKinematics

FloatArray = NDArray[np.float64]


def _rotate(q: Sequence[float], r: Sequence[float]) -> tuple[float, float, float]:
    """``R(q) r`` (body -> NED) on floats, ``q = [w, x, y, z]`` taken as unit."""
    w, x, y, z = q
    rx, ry, rz = r
    return ((1 - 2 * (y * y + z * z)) * rx + 2 * (x * y - z * w) * ry + 2 * (x * z + y * w) * rz,
            2 * (x * y + z * w) * rx + (1 - 2 * (x * x + z * z)) * ry + 2 * (y * z - x * w) * rz,
            2 * (x * z - y * w) * rx + 2 * (y * z + x * w) * ry + (1 - 2 * (x * x + y * y)) * rz)


class WaveForcing:
    """A wave field acting on one vehicle; holds constants only, every method is pure.

    Parameters
    ----------
    vehicle : the vehicle (mass matrices, damping, buoyancy, water density).
    field : the wave field.
    pressure_port_body : pressure sensor point, FRD m from the body origin; default the
        vehicle file's ``sensors.pressure.lever_arm``.
    """

    def __init__(self, vehicle: Vehicle, field: WaveField, *,
                 pressure_port_body: ArrayLike | None = None) -> None:
        self.vehicle = vehicle
        self.field = field
        self.loads = WaveLoads(vehicle)
        self.rho = float(vehicle.water_density)
        port = (sensor_params(vehicle).pressure.lever_arm if pressure_port_body is None
                else pressure_port_body)
        port = np.asarray(port, dtype=float).reshape(-1)
        if port.shape != (3,) or not np.all(np.isfinite(port)):
            raise ValueError(f"pressure_port_body must be 3 finite numbers, got {port}")
        self.pressure_port_body: tuple[float, float, float] = tuple(port.tolist())
        # elevation: psi = kn north + ke east - omega t + phase (the field's own components)
        self._kn = field.wave_number * np.cos(field.heading)
        self._ke = field.wave_number * np.sin(field.heading)

    def kinematics(self, t: float, x: ArrayLike) -> WaveKinematics:
        """Wave velocity and acceleration (NED) at the body origin of state ``x``, time ``t``."""
        return self.field.kinematics(t, np.asarray(x, dtype=float)[POSITION])

    def stage_wrench(self, t: float, dt: float, x: ArrayLike,
                     current_ned: ArrayLike | None = None) -> StageWrench:
        """The ``stage_wrench`` of the step ``[t, t + dt]`` from state ``x``.

        The kinematics at ``t + dt/2`` and the position of ``x`` are held; the
        returned callable gives the wave wrench of each stage's attitude and velocity.
        """
        kin = self.field.kinematics(t + 0.5 * dt, np.asarray(x, dtype=float)[POSITION])
        v, a = kin.velocity.tolist(), kin.acceleration.tolist()
        c = None if current_ned is None else np.asarray(current_ned, dtype=float).tolist()
        wrench = self.loads.wrench

        def stage(_offset: float, s: list[float]) -> tuple[float, ...]:
            return wrench(s[QUATERNION], s[VELOCITY], v, a, c)

        return stage

    def wrench(self, t: float, x: ArrayLike, current_ned: ArrayLike | None = None, *,
               plus: ArrayLike | None = None) -> FloatArray:
        """Wave wrench (6,) FRD on state ``x`` at time ``t``, plus ``plus`` if given.

        For the body acceleration at ``t`` (what an IMU feels): pass the other
        external wrench as ``plus`` and the sum as the model's ``tau_ext``.
        """
        s = np.asarray(x, dtype=float).tolist()
        kin = self.field.kinematics(t, s[POSITION])
        c = None if current_ned is None else np.asarray(current_ned, dtype=float).tolist()
        out = np.array(self.loads.wrench(s[QUATERNION], s[VELOCITY], kin.velocity.tolist(),
                                         kin.acceleration.tolist(), c))
        return out if plus is None else out + np.asarray(plus, dtype=float)

    def elevation(self, t: float, x: ArrayLike) -> float:
        """Surface elevation (m, up) above the body origin of ``x`` at time ``t``.

        ``sum a cos(psi)`` of the field's components at one point, as
        ``WaveField.elevation`` (which serves whole grids of points and times).
        """
        north, east = float(x[0]), float(x[1])
        f = self.field
        psi = self._kn * north + self._ke * east - f.omega * float(t) + f.phase
        return float(np.cos(psi) @ f.amplitude)

    def port_position(self, x: ArrayLike) -> list[float]:
        """NED position of the pressure port, ``p + R(q) r_p`` (m)."""
        s = np.asarray(x, dtype=float).tolist()
        w, qx, qy, qz = s[QUATERNION]
        norm = math.sqrt(w * w + qx * qx + qy * qy + qz * qz)
        r = _rotate((w / norm, qx / norm, qy / norm, qz / norm), self.pressure_port_body)
        return [s[0] + r[0], s[1] + r[1], s[2] + r[2]]

    def dynamic_pressure(self, t: float, x: ArrayLike) -> float:
        """The wave's dynamic pressure (Pa) at the pressure port of state ``x``, time ``t``."""
        return self.field.dynamic_pressure(t, self.port_position(x), rho=self.rho)

    def add_dynamic_pressure(self, x: ArrayLike, measurements: Sequence[Any]) -> list[Any]:
        """The measurements with each pressure sample raised by ``p_d`` at its time and port.

        ``x`` is the true state at the samples' time (they come from one
        ``measure(t, x, nu_dot)`` call); other measurements pass unchanged.
        """
        out = []
        for m in measurements:
            if isinstance(m, PressureMeasurement):
                m = dataclasses.replace(
                    m, pressure_pa=max(0.0, m.pressure_pa + self.dynamic_pressure(m.t, x)))
            out.append(m)
        return out


class WavePressureSensors:
    """A sensor suite whose pressure samples carry the wave's dynamic pressure.

    Wraps anything with ``measure(t, x, nu_dot)`` (an
    :class:`~auv_dynamics.sensors.SensorSuite`, kept as :attr:`suite`), for a
    consumer that calls ``measure`` only (the offline navigation pipeline).
    """

    def __init__(self, suite: Any, forcing: WaveForcing) -> None:
        self.suite = suite
        self.forcing = forcing

    def measure(self, t: float, x: ArrayLike, nu_dot: ArrayLike, **inputs: Any) -> list[Any]:
        """The suite's measurements at ``t``, pressure plus ``p_d`` at the port (``inputs``:
        the suite's keyword inputs, e.g. ``current_ned``)."""
        return self.forcing.add_dynamic_pressure(x, self.suite.measure(t, x, nu_dot, **inputs))

    def __getattr__(self, name: str) -> Any:
        """The wrapped suite's other attributes (its models, parameters and truths)."""
        if name in ("suite", "forcing"):
            raise AttributeError(name)
        return getattr(self.suite, name)
