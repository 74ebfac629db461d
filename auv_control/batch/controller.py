"""What every controller adds around its law, for N runs: observer, current, governor, axes.

The batch form of :class:`~auv_control.controllers.base.Controller.compute`: the
disturbance observer (:class:`~auv_control.observer.DisturbanceObserver`), the
current estimated from its drag residual
(:class:`~auv_control.observer.CurrentFromDrag`), the tilt governor and the leash
(``Controller._govern``: horizontal position given up before attitude) and the
passive axes, in the serial order, around a law of :mod:`auv_control.batch.laws`.
Parameters come from the serial controller of the batch's gains; the model terms
from each run's own (its mismatch).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from auv_control.batch.kernels import dense, libm, matvec, rotation, stack, transposed
from auv_control.batch.kinematics import BatchReference
from auv_control.batch.laws import make_law
from auv_control.batch.terms import BatchTerms
from auv_control.controllers import Controller
from auv_control.reference import ReferenceSample
from auv_dynamics.state import LINEAR_VELOCITY, QUATERNION, VELOCITY

FloatArray = NDArray[np.float64]


class BatchController:
    """``compute(t, x, reference, applied, current) -> tau (6, N)`` of one gain set."""

    def __init__(self, controller: Controller, terms: BatchTerms, runs: int) -> None:
        self.name = controller.name
        self.terms = terms
        self.law = make_law(controller, terms, runs)
        self.active = controller.active.reshape(6, 1)
        vehicle = controller.vehicle
        self.passive = bool(vehicle.passive_axes)
        self.tilt_bound = float(vehicle.tilt_bound)
        self.leash = float(vehicle.leash)
        observer = controller.observer
        self.bandwidth = None if observer is None else observer.bandwidth.reshape(6, 1)
        estimator = controller.current_estimator
        self.drag = (None if estimator is None else
                     (estimator.linear.reshape(3, 1), estimator.quadratic.reshape(3, 1),
                      estimator.rate))
        self.estimate = np.zeros((6, runs))
        self.current_estimate = np.zeros((3, runs))
        self._previous: tuple[float, FloatArray, FloatArray] | None = None
        self._current_t: float | None = None
        self._last_tau: FloatArray | None = None

    def compute(self, t: float, x: FloatArray, sample: ReferenceSample,
                applied: FloatArray | None, known_current: FloatArray | None) -> FloatArray:
        """The wrench of every run (``Controller.compute``, step by step)."""
        current = known_current if known_current is not None else (
            None if self.drag is None else self.current_estimate)
        applied = self._applied(applied)
        disturbance = self._observe(t, x, applied, current)
        if known_current is None and self.drag is not None:
            self._estimate_current(t, x, disturbance)
        reference = BatchReference.of(sample)
        authority = self._authority(x)
        governed = (authority < 1.0) | self._off_leash(x, reference)
        if np.any(governed):
            reference, disturbance = self._govern(x, reference, disturbance, authority,
                                                  governed, current)
        tau = (self.law.compute(t, x, reference, current) - disturbance) * self.active
        self._last_tau = tau
        return tau

    @property
    def sliding(self) -> FloatArray | None:
        """The law's last sliding variable (6, N), None for a law without one."""
        return self.law.sliding

    def _applied(self, applied: FloatArray | None) -> FloatArray | None:
        if applied is None:
            self.law.saturated = np.zeros(self.estimate.shape, dtype=bool)
            return self._last_tau
        last = self._last_tau
        if last is not None:
            self.law.saturated = np.abs(applied - last) > 1e-6 * (1.0 + np.abs(last))
        return applied

    def _observe(self, t: float, x: FloatArray, applied: FloatArray | None,
                 current: FloatArray | None) -> FloatArray:
        if self.bandwidth is None:
            return np.zeros(self.estimate.shape)
        nu = x[VELOCITY]
        bias = self.law.compensated_bias(x, current)
        previous, self._previous = self._previous, (t, nu, bias)
        if previous is None:
            return self.estimate
        t0, nu0, bias0 = previous
        dt = t - t0
        if not (dt > 0.0 and math.isfinite(dt)):
            self._previous = previous
            return self.estimate
        applied = 0.0 if applied is None else applied
        measured = self.terms.mass_times(nu - nu0) / dt + 0.5 * (bias + bias0) - applied
        a = np.exp(-self.bandwidth * dt)
        self.estimate = np.where(self.bandwidth > 0.0, a * self.estimate + (1.0 - a) * measured,
                                 0.0)
        return self.estimate

    def _estimate_current(self, t: float, x: FloatArray, disturbance: FloatArray) -> None:
        linear, quadratic, rate = self.drag
        r = stack(rotation(*x[QUATERNION]))
        cur = self.current_estimate
        seen = matvec(transposed(r), cur)
        nu_r = dense([x[7 + i] - seen[i] for i in range(3)])
        t0, self._current_t = self._current_t, t
        if t0 is None or not t > t0:
            return
        slope = linear + 2.0 * quadratic * np.abs(nu_r)
        push = np.array(matvec(r, disturbance[:3] / np.maximum(slope, 1e-9)))
        push[2] = 0.0
        self.current_estimate = cur + rate * (t - t0) * dense(push)

    def _authority(self, x: FloatArray) -> FloatArray:
        """Horizontal authority per run (``Controller.horizontal_authority``)."""
        if not self.passive or self.tilt_bound <= 0.0:
            return np.ones(x.shape[1])
        qx, qy = x[4], x[5]
        tilt = libm(math.acos, np.clip(1.0 - 2.0 * (qx * qx + qy * qy), -1.0, 1.0))
        return np.minimum(1.0, np.maximum(0.0, 2.0 - tilt / self.tilt_bound))

    def _off_leash(self, x: FloatArray, reference: BatchReference) -> FloatArray:
        if self.leash <= 0.0:
            return np.zeros(x.shape[1], dtype=bool)
        p = reference.position
        return libm(math.hypot, p[0] - x[0], p[1] - x[1]) > self.leash

    def _govern(self, x: FloatArray, reference: BatchReference, disturbance: FloatArray,
                authority: FloatArray, governed: FloatArray, current: FloatArray | None
                ) -> tuple[BatchReference, FloatArray]:
        """``Controller._govern`` on every run, kept where ``governed``."""
        r, r_d = stack(rotation(*x[QUATERNION])), stack(rotation(*reference.quaternion))
        v_ned = matvec(r, x[LINEAR_VELOCITY])
        ref_p = np.broadcast_to(reference.position, (3, x.shape[1]))
        offset = [authority * (ref_p[i] - x[i]) for i in range(2)]
        distance = libm(math.hypot, offset[0], offset[1])
        if self.leash > 0.0:
            far = distance > self.leash
            ratio = self.leash / np.where(far, distance, 1.0)
            offset = [np.where(far, o * ratio, o) for o in offset]
        position = dense([x[0] + offset[0], x[1] + offset[1], ref_p[2]])
        v_d = matvec(r_d, reference.velocity[:3])
        v_d = [v_ned[i] + authority * (v_d[i] - v_ned[i]) for i in range(2)] + [v_d[2]]
        a_d = matvec(r_d, reference.acceleration[:3])
        a_d = [a_d[0] * authority, a_d[1] * authority, a_d[2]]
        force = matvec(r, disturbance[:3])
        force = [force[0] * authority, force[1] * authority, force[2]]
        if current is not None:
            q, nu = x[QUATERNION], x[VELOCITY]
            drag = self.terms.bias(q, nu, current) - self.terms.bias(q, nu, None)
            drag_ned = matvec(r, drag[:3])
            force = [force[i] + (1.0 - authority) * drag_ned[i] for i in range(2)] + [force[2]]
        keep = governed[None, :]
        out = BatchReference(
            np.where(keep, position, reference.position), reference.quaternion,
            np.where(keep, dense([*matvec(transposed(r_d), v_d), *reference.velocity[3:]]),
                     reference.velocity),
            np.where(keep, dense([*matvec(transposed(r_d), a_d),
                                  *reference.acceleration[3:]]), reference.acceleration))
        governed_d = dense([*matvec(transposed(r), force), *disturbance[3:]])
        return out, np.where(keep, governed_d, disturbance)


__all__ = ["BatchController"]
