"""The water-track and compass-heading models of N runs: predictions, Jacobians, gates.

The batch forms of ``MeasurementModels.water_track`` (:mod:`auv_control.ekf.updates`)
and :class:`~auv_control.ekf.CompassHeading` (:mod:`auv_control.ekf.heading`), with
the serial equations and their operation order (the products as stacked
``numpy.matmul``, ``atan2``, ``asin`` and the angle wrap of the :mod:`math` module
run by run, see :mod:`.kernels`), for the nominal states ``x`` (nominal size, N) of
:class:`~auv_control.batch.ekf.VectorEkf`.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from auv_control.batch.kernels import cross, libm, matvec, stack, transposed, unit_rotation
from auv_control.ekf import (
    DBG,
    DSF,
    DTHETA,
    DV,
    NOM_BG,
    NOM_Q,
    NOM_SF,
    NOM_V,
    CompassHeading,
    EkfParams,
    StateLayout,
    wrap_angle,
)
from auv_dynamics.quaternion import skew_fast
from auv_dynamics.sensors import mounting_rotation

FloatArray = NDArray[np.float64]


def _skew(v) -> FloatArray:
    """``S(v)`` stacked ``(N, 3, 3)`` of rows ``v`` (3 arrays)."""
    z = np.zeros_like(np.asarray(v[0], dtype=float))
    return np.stack([np.stack([z, -v[2], v[1]], -1), np.stack([v[2], z, -v[0]], -1),
                     np.stack([-v[1], v[0], z], -1)], -2)


class WaterTrack:
    """``MeasurementModels.water_track`` of N runs: ``h = (1 + s) C^T (R^T (v - c) +
    omega x r_dvl)`` and its Jacobian (``H_c = -(1 + s) C^T R^T[:, :2]``)."""

    def __init__(self, params: EkfParams) -> None:
        self.layout: StateLayout = params.layout
        self._c = mounting_rotation(params.dvl_mounting_rpy_deg)
        self._r = np.array(params.dvl_lever_arm, dtype=float)
        self._r_skew = skew_fast(self._r)

    def model(self, x: FloatArray, gyro: FloatArray | None) -> tuple[FloatArray, FloatArray]:
        """Predicted velocities (N, 3) and Jacobians (N, 3, n) of nominal states ``x``."""
        layout = self.layout
        runs = x.shape[1]
        rot = stack(unit_rotation(*x[NOM_Q]))
        gyro = np.zeros((3, runs)) if gyro is None else gyro
        omega = gyro - x[NOM_BG]
        relative = x[NOM_V].copy()
        relative[:2] = relative[:2] - x[layout.nom_c]
        v_body = matvec(transposed(rot), relative)
        ct = self._c.T
        lever = cross(omega, self._r)
        unscaled = matvec(ct, [v_body[i] + lever[i] for i in range(3)]).T
        gain = (1.0 + x[NOM_SF])[:, None, None]
        h = np.zeros((runs, 3, layout.size))
        ct_rt = (ct @ transposed(rot)) * gain
        h[:, :, DV] = ct_rt
        h[:, :, layout.dc] = -ct_rt[:, :, :2]
        h[:, :, DTHETA] = (ct @ _skew(v_body)) * gain
        h[:, :, DBG] = (ct @ self._r_skew)[None] * gain
        h[:, :, DSF] = unscaled
        return gain[:, :, 0] * unscaled, h


class VectorCompass:
    """:class:`~auv_control.ekf.CompassHeading` of N runs (its constants taken from it)."""

    def __init__(self, params: EkfParams) -> None:
        # the serial update's constants (field, declination, calibration, gates), formed
        # by its own constructor so that both filters hold the same bits
        vars(self).update(vars(CompassHeading(params)))

    def calibrate(self, field: FloatArray) -> FloatArray:
        """``m_c = S^-1 (m - b)`` of raw readings (3, N) T."""
        return matvec(self._soft_inverse, field - self._hard[:, None])

    def undisturbed(self, x: FloatArray, m_c: FloatArray) -> FloatArray:
        """(N,) True where ``CompassHeading.disturbance`` finds the reading the model's."""
        corrected = self._corrected(x, m_c)
        rows = np.ascontiguousarray(corrected.T)
        norm = np.sqrt(np.vecdot(rows, rows))
        ok = np.ones(x.shape[1], dtype=bool)
        if self._tolerance > 0.0:
            ok &= ~(np.abs(norm - self._norm) > self._tolerance * self._norm)
        if self._dip_tolerance > 0.0:
            u = matvec(stack(unit_rotation(*x[NOM_Q])), corrected)
            with np.errstate(divide="ignore", invalid="ignore"):
                sine = np.maximum(-1.0, np.minimum(1.0, u[2] / norm))
            checked = ok & (norm > 0.0)
            dip = libm(math.asin, np.where(checked, sine, 0.0))
            ok &= ~(checked & (np.abs(dip - self._dip) > self._dip_tolerance))
        return ok

    def innovation(self, x: FloatArray, m_c: FloatArray, variance: float
                   ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """``(y (N, 1), H (N, 1, n), r (N, 1, 1))`` of calibrated readings (3, N)."""
        runs = x.shape[1]
        rot = stack(unit_rotation(*x[NOM_Q]))
        u = matvec(rot, self._corrected(x, m_c))
        y = libm(wrap_angle, libm(math.atan2, u[1], u[0]) - self._declination)
        h = np.zeros((runs, 1, self.layout.size))
        h[:, :, DTHETA] = np.broadcast_to(self._g_bx, (runs, 1, 3)) @ rot
        g_rot = np.broadcast_to(self._g, (runs, 1, 3)) @ rot
        if self.layout.dbm is not None:
            h[:, :, self.layout.dbm] = g_rot
        spread = (g_rot @ self._soft_inverse)[:, 0, :]
        r = np.maximum(variance * np.vecdot(spread, spread), self._floor)
        return y[:, None], h, r[:, None, None]

    def _corrected(self, x: FloatArray, m_c: FloatArray) -> FloatArray:
        nom = self.layout.nom_bm
        return m_c if nom is None else m_c - x[nom]


__all__ = ["VectorCompass", "WaterTrack"]
