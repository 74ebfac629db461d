"""Thruster dynamics for the plant: first-order lag, asymmetric saturation, dead band, maps.

Paper 001 writes the thrust ``u = F_T(u_c)`` of each thruster as a function of its
voltage command, read from a 2D lookup table (section 3.1); paper 000 applies the
thrust directly; neither gives the thrust response in time. The plant here uses
the usual reduced model, a first-order lag per thruster ``i`` with the vehicle
file's time constant ``T_i``:

.. math:: T_i \\dot f_i = \\mathrm{sat}_i(\\mathrm{db}_i(f_{c,i})) - f_i

where ``sat_i`` clips to ``[min_thrust, max_thrust]`` (asymmetric) and ``db_i``
zeroes a commanded thrust smaller in magnitude than the dead band. With the command
held over a step ``dt`` the exact solution is used,

.. math:: f_i(t + dt) = f^*_i + (f_i(t) - f^*_i)\\, e^{-dt / T_i},

so the result does not depend on how a time interval is split into steps.

Thrust/command maps: the square law ``f = k n |n|`` (``thrust_coefficient``) or,
when the vehicle file gives one, a lookup table of ``[command, thrust N]`` rows
interpolated linearly (paper 001's table); the table wins when both are given.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from auv_dynamics.vehicle import Thruster, Vehicle

FloatArray = NDArray[np.float64]


class ThrusterDynamicsError(ValueError):
    """A thrust vector, command vector or time step is invalid (the message names it)."""


class ThrusterMapError(ValueError):
    """A thruster has no usable thrust/command map (the message names the thruster)."""


class _SquareLaw:
    """``f = k n |n|`` and its inverse ``n = sign(f) sqrt(|f| / k)``."""

    def __init__(self, k: float) -> None:
        self.k = k

    def thrust(self, command: float) -> float:
        return self.k * command * abs(command)

    def command(self, thrust: float) -> float:
        return math.copysign(math.sqrt(abs(thrust) / self.k), thrust)


class _Table:
    """Linear interpolation in a ``[command, thrust]`` table (clamped at its ends)."""

    def __init__(self, table: FloatArray) -> None:
        self.commands = np.array(table[:, 0], dtype=float)
        self.thrusts = np.array(table[:, 1], dtype=float)

    def thrust(self, command: float) -> float:
        return float(np.interp(command, self.commands, self.thrusts))

    def command(self, thrust: float) -> float:
        return float(np.interp(thrust, self.thrusts, self.commands))


def _thrust_map(thruster: Thruster, source: str) -> _SquareLaw | _Table | None:
    if thruster.lookup_table is not None:
        table = np.asarray(thruster.lookup_table, dtype=float)
        if not np.all(np.diff(table[:, 1]) > 0.0):
            raise ThrusterMapError(
                f"{source}: thruster '{thruster.name}' lookup_table thrust column must be "
                "strictly increasing to be invertible")
        return _Table(table)
    if thruster.thrust_coefficient > 0.0:
        return _SquareLaw(thruster.thrust_coefficient)
    return None


class ThrusterDynamics:
    """First-order thrust response of every thruster of a vehicle (pure math).

    Parameters
    ----------
    vehicle
        Vehicle whose thrusters give limits, time constants, dead bands and maps.
    dead_band
        Apply each thruster's dead band (False: ignore it).

    Raises
    ------
    ThrusterMapError
        If a lookup table cannot be inverted (thrust column not increasing).
    """

    def __init__(self, vehicle: Vehicle, *, dead_band: bool = True) -> None:
        self.names = vehicle.thruster_names
        thrusters = vehicle.thrusters
        self.min_thrust = np.array([t.min_thrust for t in thrusters], dtype=float)
        self.max_thrust = np.array([t.max_thrust for t in thrusters], dtype=float)
        self.time_constant = np.array([t.time_constant for t in thrusters], dtype=float)
        self.dead_band = (np.array([t.dead_band for t in thrusters], dtype=float) if dead_band
                          else np.zeros(len(thrusters)))
        self._maps = tuple(_thrust_map(t, vehicle.source or vehicle.name) for t in thrusters)

    def _vector(self, values: ArrayLike, what: str) -> FloatArray:
        try:
            arr = np.array(values, dtype=float).reshape(-1)
        except (TypeError, ValueError) as exc:
            raise ThrusterDynamicsError(f"{what} is not numeric: {values!r}") from exc
        if arr.shape != (len(self.names),):
            raise ThrusterDynamicsError(
                f"{what} needs {len(self.names)} values (thrusters {', '.join(self.names)}), "
                f"got {arr.shape[0]}")
        if not np.all(np.isfinite(arr)):
            raise ThrusterDynamicsError(f"{what} contains NaN or inf")
        return arr

    def saturate(self, thrust: ArrayLike) -> FloatArray:
        """Thrust clipped to each thruster's ``[min_thrust, max_thrust]`` (N)."""
        return np.clip(self._vector(thrust, "thrust"), self.min_thrust, self.max_thrust)

    def steady_state(self, thrust_command: ArrayLike) -> FloatArray:
        """Thrust a held command settles to: dead band applied, then saturation (N)."""
        command = self._vector(thrust_command, "thrust_command")
        command = np.where(np.abs(command) < self.dead_band, 0.0, command)
        return np.clip(command, self.min_thrust, self.max_thrust)

    def step(self, thrust_actual: ArrayLike, thrust_command: ArrayLike, dt: float
             ) -> FloatArray:
        """Actual thrust after ``dt`` seconds with the command held (exact first-order lag).

        Parameters
        ----------
        thrust_actual
            Current thrust of each thruster (N), vehicle-file order.
        thrust_command
            Commanded thrust (N), held over the step.
        dt
            Step length (s, >= 0).

        Returns
        -------
        numpy.ndarray
            New thrust ``f* + (f - f*) exp(-dt / T_i)`` (a new array), saturated; a
            zero time constant responds at once.
        """
        if not (math.isfinite(dt) and dt >= 0.0):
            raise ThrusterDynamicsError(f"dt must be finite and >= 0, got {dt}")
        actual = self._vector(thrust_actual, "thrust_actual")
        target = self.steady_state(thrust_command)
        with np.errstate(divide="ignore"):
            decay = np.where(self.time_constant > 0.0,
                             np.exp(-dt / np.where(self.time_constant > 0.0,
                                                   self.time_constant, 1.0)),
                             0.0)
        return np.clip(target + (actual - target) * decay, self.min_thrust, self.max_thrust)

    def _map(self, index: int):
        thrust_map = self._maps[index]
        if thrust_map is None:
            raise ThrusterMapError(
                f"thruster '{self.names[index]}' has neither thrust_coefficient nor "
                "lookup_table in its vehicle file")
        return thrust_map

    def command_to_thrust(self, command: ArrayLike) -> FloatArray:
        """Thrust (N) of each thruster's command (square law or lookup table), saturated."""
        values = self._vector(command, "command")
        out = np.array([self._map(i).thrust(float(c)) for i, c in enumerate(values)])
        return np.clip(out, self.min_thrust, self.max_thrust)

    def thrust_to_command(self, thrust: ArrayLike) -> FloatArray:
        """Command giving each thrust (inverse map); the thrust is saturated first."""
        values = self.saturate(thrust)
        return np.array([self._map(i).command(float(f)) for i, f in enumerate(values)])
