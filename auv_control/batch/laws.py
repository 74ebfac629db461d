"""The four control laws of N runs: NFTSMC, FTSMC, SMC and PID on ``(6, N)`` rows.

Each law reads its gains from the serial controller the batch was built from (one
controller of the batch's gain set: the gains are shared, the model terms are each
run's, :class:`~auv_control.batch.terms.BatchTerms`), and computes what that
controller's ``_compute`` does, line for line (see the serial modules for the
equations: :mod:`auv_control.controllers.nftsmc`, ``ftsmc``, ``smc``, ``pid``).
``sliding`` is the last sliding variable (None for the PID).
"""

from __future__ import annotations

import abc

import numpy as np
from numpy.typing import NDArray

from auv_control.batch.kinematics import (
    BatchReference,
    EulerKinematics,
    QuaternionErrors,
    desired_euler,
    sig,
    wrap_angle,
)
from auv_control.batch.terms import BatchTerms
from auv_control.controllers import Controller
from auv_dynamics.state import POSITION, QUATERNION, VELOCITY

FloatArray = NDArray[np.float64]


def _column(values: FloatArray) -> FloatArray:
    return np.asarray(values, dtype=float).reshape(-1, 1)


class Law(abc.ABC):
    """A control law on rows: ``compute(t, x, ref, current) -> tau (6, N)``."""

    def __init__(self, terms: BatchTerms) -> None:
        self.terms = terms
        self.sliding: FloatArray | None = None
        #: axes the allocator cut short at the last step (only the PID reads it)
        self.saturated: FloatArray | None = None

    def compensated_bias(self, x: FloatArray, current) -> FloatArray:
        """The part of ``n(x)`` the law cancels: the whole model for model-based laws."""
        return self.terms.bias(x[QUATERNION], x[VELOCITY], current)

    @abc.abstractmethod
    def compute(self, t: float, x: FloatArray, ref: BatchReference, current) -> FloatArray:
        """The wrench of every run, (6, N) body FRD."""


class NftsmcLaw(Law):
    """Nonsingular fast terminal SMC (paper 000, eqs. 14-16)."""

    def __init__(self, terms: BatchTerms, c: Controller) -> None:
        super().__init__(terms)
        self.A, self.B = _column(c.A), _column(c.B)
        self.gamma1, self.gamma2, self.rho = _column(c.gamma1), _column(c.gamma2), _column(c.rho)
        self.K1, self.K2, self.rate_band = _column(c.K1), _column(c.K2), _column(c.rate_band)
        self._a_gamma1 = self.A * self.gamma1
        self._inv_b_gamma2 = 1.0 / (self.B * self.gamma2)
        self._gamma1_m1 = self.gamma1 - 1.0
        self._two_m_gamma2 = 2.0 - self.gamma2
        band = np.where(self.rate_band > 0.0, self.rate_band, 1.0)
        self._band_slope = np.where(self.rate_band > 0.0, band ** (1.0 - self.gamma2), 0.0)

    def compute(self, t: float, x: FloatArray, ref: BatchReference, current) -> FloatArray:
        err = QuaternionErrors(x, ref)
        e, e_dot = err.e, err.e_dot
        s = e + self.A * sig(e, self.gamma1) + self.B * sig(e_dot, self.gamma2)
        self.sliding = s
        reach = self.K1 * s + self.K2 * sig(s, self.rho)
        power = sig(e_dot, self._two_m_gamma2)
        rate = np.where(np.abs(e_dot) < self.rate_band, self._band_slope * e_dot, power)
        equivalent = (self._inv_b_gamma2 * (1.0 + self._a_gamma1 * np.abs(e) ** self._gamma1_m1)
                      * rate)
        nu_dot = err.body_acceleration(-reach - equivalent)
        return self.terms.inverse_dynamics(x[QUATERNION], x[VELOCITY], nu_dot, current)


def _euler_errors(kin: EulerKinematics, ref: BatchReference, wrap: bool
                  ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    eta_d, eta_d_dot, eta_d_ddot = desired_euler(ref)
    e = kin.eta - eta_d
    if wrap:
        e[3:] = wrap_angle(e[3:])
    return e, kin.eta_dot - eta_d_dot, eta_d_dot, eta_d_ddot


class FtsmcLaw(Law):
    """Fast terminal SMC on Euler angles (paper 000, eqs. 20-22)."""

    def __init__(self, terms: BatchTerms, c: Controller) -> None:
        super().__init__(terms)
        self.A, self.B, self.rho = _column(c.A), _column(c.B), _column(c.rho)
        self.wrap = bool(c.wrap_angles)
        self._rho_b = self.rho * self.B
        self._rho_m1 = self.rho - 1.0

    def compute(self, t: float, x: FloatArray, ref: BatchReference, current) -> FloatArray:
        kin = EulerKinematics(x[POSITION], x[QUATERNION], x[VELOCITY])
        e, e_dot, _, eta_d_ddot = _euler_errors(kin, ref, self.wrap)
        s = e_dot + self.A * e + self.B * sig(e, self.rho)
        self.sliding = s
        v = (-self.A * (e_dot + s) - self._rho_b * np.abs(e) ** self._rho_m1 * e_dot
             - self.B * np.sign(s))
        nu_dot = kin.to_body(eta_d_ddot + v - kin.J_dot_nu)
        return self.terms.inverse_dynamics(x[QUATERNION], x[VELOCITY], nu_dot, current)


class SmcLaw(Law):
    """Sliding mode control with a boundary layer (paper 001, eq. 23)."""

    def __init__(self, terms: BatchTerms, c: Controller) -> None:
        super().__init__(terms)
        self.lam, self.phi = _column(c.lam), _column(c.phi)
        self.k_s, self.k_sv, self.k_sd = _column(c.k_s), _column(c.k_sv), _column(c.k_sd)
        self.wrap = bool(c.wrap_angles)

    def compute(self, t: float, x: FloatArray, ref: BatchReference, current) -> FloatArray:
        q, nu = x[QUATERNION], x[VELOCITY]
        kin = EulerKinematics(x[POSITION], q, nu)
        e, e_dot, eta_d_dot, eta_d_ddot = _euler_errors(kin, ref, self.wrap)
        s = e_dot + self.lam * e
        self.sliding = s
        switching = self.k_s * np.clip(s / self.phi, -1.0, 1.0) + self.k_sv * s
        nu_d = kin.to_body(eta_d_dot)
        feedforward = self.terms.mass_times(kin.to_body(eta_d_ddot - kin.J_dot_nu))
        return (self.terms.bias(q, nu, current) + feedforward - kin.to_body(switching)
                - self.k_sd * (nu - nu_d))


class PidLaw(Law):
    """Body-frame PID with restoring compensation and conditional integration."""

    def __init__(self, terms: BatchTerms, c: Controller, runs: int) -> None:
        super().__init__(terms)
        self.kp, self.ki, self.kd = _column(c.kp), _column(c.ki), _column(c.kd)
        self.integral_limit, self.tau_max = _column(c.integral_limit), _column(c.tau_max)
        self.integral = np.zeros((6, runs))
        self._t_prev: float | None = None

    def compensated_bias(self, x: FloatArray, current) -> FloatArray:
        """Only the restoring forces (the PID's observer takes the rest as disturbance)."""
        return np.array(self.terms.restoring(x[QUATERNION]))

    def compute(self, t: float, x: FloatArray, ref: BatchReference, current) -> FloatArray:
        e, e_dot = QuaternionErrors(x, ref).body_error()
        dt = 0.0 if self._t_prev is None else max(0.0, t - self._t_prev)
        self._t_prev = t
        unclamped = -self.kp * e - self.ki * self.integral - self.kd * e_dot
        raw = np.array(self.terms.restoring(x[QUATERNION])) + unclamped
        tau = np.clip(raw, -self.tau_max, self.tau_max)
        pushing = np.sign(-self.ki * e)
        saturated = (raw != tau) & (np.sign(raw - tau) == pushing)
        if self.saturated is not None:
            saturated |= self.saturated
        step = np.where(saturated, 0.0, e * dt)
        self.integral = np.clip(self.integral + step, -self.integral_limit,
                                self.integral_limit)
        return tau


def make_law(controller: Controller, terms: BatchTerms, runs: int) -> Law:
    """The batch law of a serial controller (by its registry name)."""
    name = controller.name
    if name == "pid":
        return PidLaw(terms, controller, runs)
    laws = {"nftsmc": NftsmcLaw, "ftsmc": FtsmcLaw, "smc": SmcLaw}
    return laws[name](terms, controller)


__all__ = ["FtsmcLaw", "Law", "NftsmcLaw", "PidLaw", "SmcLaw", "make_law"]
