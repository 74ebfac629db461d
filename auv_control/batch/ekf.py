"""The error-state EKF of N runs as arrays: IMU prediction, DVL, water-track, depth and
compass-heading updates, the current states, NEES.

The batch form of :class:`~auv_control.ekf.ErrorStateEkf` as the offline
navigation drives it: inputs arrive in stamp order (IMU, then DVL, water track,
depth and heading at the same stamp), so the time-ordered log never replays and
each input is applied at once, as the log does. Nominal states are
``(layout.nominal_size, N)`` rows, covariances ``(N, n, n)`` stacks (``n =
layout.size``: 17, and the current and magnetometer-bias states the vehicle file
asks for) multiplied by ``numpy.matmul`` (one BLAS call per run, as the serial
filter's products); the equations are those of :mod:`auv_control.ekf.propagation`
and :mod:`auv_control.ekf.updates` (water track and heading models in
:mod:`.ekf_aids`), each gate decided per run.
:func:`vector_support` says whether the filter and sensors are the ones this
module knows (None) or why not; the batch then runs the serial filters.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from numpy.typing import NDArray
from scipy.special import chdtri

from auv_control.batch.ekf_aids import VectorCompass, WaterTrack
from auv_control.batch.kernels import (
    cross,
    dot,
    exp_map,
    matvec,
    multiply,
    rotation_vector,
    unit_rotation,
)
from auv_control.ekf import (
    CURRENT_SIZE,
    DBA,
    DBD,
    DBG,
    DBIASES,
    DP,
    DP_DOWN,
    DPV,
    DSF,
    DTHETA,
    DV,
    DV_DOWN,
    ERROR_STATE_SIZE,
    MAGNETOMETER_BIAS_SIZE,
    NOM_BA,
    NOM_BD,
    NOM_BG,
    NOM_BIASES,
    NOM_P,
    NOM_P_DOWN,
    NOM_PV,
    NOM_Q,
    NOM_SF,
    NOM_V,
    NOM_V_DOWN,
    NOMINAL_SIZE,
    PVA,
    EkfParams,
    ImuPropagation,
    Kind,
)
from auv_dynamics.quaternion import skew_fast
from auv_dynamics.sensors import NANOSECONDS, SENSOR_NAMES, sensor_params
from auv_dynamics.sensors.params import (
    AltimeterParams,
    DvlParams,
    ImuParams,
    MagnetometerParams,
    PositionFixParams,
    PressureParams,
    mounting_rotation,
)
from auv_dynamics.state import LINEAR_VELOCITY, POSITION, QUATERNION
from auv_dynamics.vehicle import Vehicle

FloatArray = NDArray[np.float64]

#: What the vectorised navigation was written for; anything else runs the serial filters.
_KNOWN = {
    "sensors": ("imu", "dvl", "pressure", "position_fix", "magnetometer", "altimeter"),
    "kinds": ("IMU", "DVL", "WATER_TRACK", "DEPTH", "POSITION", "HEADING", "ALTITUDE"),
    "sizes": (17, 18, 2, 3),
    ImuParams: {"rate_hz", "gyro_noise_density", "gyro_bias_std", "gyro_bias_random_walk",
                "accel_noise_density", "accel_bias_std", "accel_bias_random_walk",
                "provide_orientation", "orientation_noise_deg"},
    DvlParams: {"rate_hz", "noise_std", "scale_factor_std", "lever_arm", "mounting_rpy_deg",
                "min_altitude_m", "max_altitude_m", "seafloor_depth_m", "frame_id",
                "water_track", "water_track_noise_std"},
    PressureParams: {"rate_hz", "noise_std_pa", "installation_bias_m",
                     "bias_calibration_std_m", "lever_arm", "atmospheric_pressure_pa"},
    PositionFixParams: {"rate_hz", "horizontal_std_m", "vertical_std_m"},
    MagnetometerParams: {"enabled", "rate_hz", "noise_std_t", "hard_iron_t",
                         "hard_iron_residual_std_t", "soft_iron", "soft_iron_residual_std",
                         "thrust_interference_t_per_n", "frame_id"},
    AltimeterParams: {"enabled", "rate_hz", "noise_std_m", "field_of_view_deg", "min_range_m",
                      "max_range_m", "dropout_probability", "lever_arm", "mounting_rpy_deg",
                      "frame_id"},
    EkfParams: {
        "gyro_noise_density", "accel_noise_density", "gyro_bias_random_walk",
        "accel_bias_random_walk", "depth_bias_random_walk", "initial_position_std",
        "initial_velocity_std", "initial_attitude_std_deg", "initial_gyro_bias_std",
        "initial_accel_bias_std", "initial_depth_bias_std", "depth_bias",
        "dvl_scale_factor_std", "dvl_scale_factor_random_walk", "dvl_lever_arm",
        "dvl_mounting_rpy_deg", "pressure_lever_arm", "atmospheric_pressure_pa",
        "water_density", "gravity", "gate_probability", "max_consecutive_rejections",
        "buffer_seconds", "min_variance", "pressure_noise_std_m", "estimate_current",
        "initial_current_std", "current_random_walk", "magnetometer_hard_iron_t",
        "magnetometer_soft_iron", "estimate_magnetometer_bias", "magnetometer_bias_std_t",
        "magnetometer_bias_random_walk", "heading_noise_std_deg",
        "heading_max_consecutive_rejections", "magnetic_field_tolerance",
        "magnetic_dip_tolerance_deg", "magnetic_declination_deg", "magnetic_inclination_deg",
        "magnetic_intensity_t", "altimeter_lever_arm", "altimeter_mounting_rpy_deg",
        "altimeter_field_of_view_deg", "seabed"},
}
#: The aiding kinds this module fuses, each with its own rejection streak.
_FUSED = (Kind.DVL, Kind.WATER_TRACK, Kind.DEPTH, Kind.HEADING)


def vector_support(vehicle: Vehicle) -> str | None:
    """None when the vectorised navigation applies to ``vehicle``, else the reason."""
    if tuple(SENSOR_NAMES) != _KNOWN["sensors"]:
        return f"sensors {SENSOR_NAMES} are not the ones the batch knows"
    if tuple(k.name for k in Kind) != _KNOWN["kinds"]:
        return "the EKF's measurement kinds changed"
    if (ERROR_STATE_SIZE, NOMINAL_SIZE, CURRENT_SIZE, MAGNETOMETER_BIAS_SIZE) \
            != _KNOWN["sizes"]:
        return "the EKF's state layout changed"
    for cls in (ImuParams, DvlParams, PressureParams, PositionFixParams, MagnetometerParams,
                AltimeterParams, EkfParams):
        if {f.name for f in dataclasses.fields(cls)} != _KNOWN[cls]:
            return f"{cls.__name__} has fields the batch does not know"
    try:
        sensor_params(vehicle)
        params = EkfParams.from_vehicle(vehicle)
    except ValueError as exc:
        return str(exc)
    if params.known_seabed() is not None:
        return "the EKF fuses the altimeter over a known seabed"
    return None


def _skew(v) -> FloatArray:
    """``S(v)`` stacked ``(N, 3, 3)`` of rows ``v`` (3 arrays)."""
    z = np.zeros_like(np.asarray(v[0], dtype=float))
    return np.stack([np.stack([z, -v[2], v[1]], -1), np.stack([v[2], z, -v[0]], -1),
                     np.stack([-v[1], v[0], z], -1)], -2)


def _stack(m) -> FloatArray:
    """A :data:`~auv_control.batch.kernels.Matrix3` of rows as ``(N, 3, 3)``."""
    return np.stack([np.stack(np.broadcast_arrays(*row), -1) for row in m], -2)


def _t(a: FloatArray) -> FloatArray:
    return np.swapaxes(a, -1, -2)


class VectorEkf:
    """Error-state EKFs of N runs (module docstring); ``alive`` runs only matter."""

    def __init__(self, params: EkfParams, runs: int) -> None:
        self.params = params
        self.runs = runs
        self.layout = params.layout
        n = self.layout.size
        self._eye = np.eye(n)
        self._g = params.gravity
        self._q_noise = ImuPropagation(params)
        # chi-square quantile as GatedUpdate takes it: chdtri(k, 1 - p) = chi2.ppf(p, k)
        self._gate = {k: float(chdtri(k, 1.0 - params.gate_probability)) for k in (1, 2, 3)}
        self._limit = {kind: params.max_consecutive_rejections for kind in _FUSED}
        self._limit[Kind.HEADING] = params.heading_max_consecutive_rejections
        self._dvl_c = mounting_rotation(params.dvl_mounting_rpy_deg)
        self._dvl_r = np.array(params.dvl_lever_arm, dtype=float)
        self._prs_r = np.array(params.pressure_lever_arm, dtype=float)
        self._rho_g = params.water_density * params.gravity
        self._dvl_bg = self._dvl_c.T @ skew_fast(self._dvl_r)
        self._prs_skew = skew_fast(self._prs_r)
        self.compass = VectorCompass(params)
        self._water = WaterTrack(params)
        self.streaks = {kind: np.zeros(runs, dtype=int) for kind in _FUSED}
        self.x = np.zeros((self.layout.nominal_size, runs))
        self.P = np.zeros((runs, n, n))
        self.gyro: FloatArray | None = None
        self.accel: FloatArray | None = None
        self.t_ns = 0
        self._F = np.broadcast_to(self._eye, (runs, n, n)).copy()

    def initialize(self, t_ns: int, x: FloatArray, cov: FloatArray) -> None:
        """Start at ``t_ns`` with nominal states ``x`` (nominal size, N) and covariances
        (N, n, n)."""
        self.t_ns, self.x, self.P = t_ns, x, cov

    # ------------------------------------------------------------ prediction
    def propagate(self, t_ns: int, gyro: FloatArray, accel: FloatArray) -> None:
        """``ImuPropagation.propagate`` of every run."""
        prev_gyro, prev_accel = self.gyro, self.accel
        self.gyro, self.accel = gyro, accel
        dt = (t_ns - self.t_ns) / NANOSECONDS
        if dt <= 0.0:
            return
        if prev_gyro is not None:
            gyro, accel = 0.5 * (prev_gyro + gyro), 0.5 * (prev_accel + accel)
        x = self.x
        omega, f = gyro - x[NOM_BG], accel - x[NOM_BA]
        q = x[NOM_Q]
        rot = unit_rotation(*q)
        half = cross(0.5 * dt * omega, f)
        rot_s = _stack(rot)
        a = np.array(matvec(rot_s, [f[i] + half[i] for i in range(3)]))
        a[2] = a[2] + self._g
        v = x[NOM_V].copy()
        x[NOM_P] = x[NOM_P] + (v * dt + (0.5 * dt * dt) * a)
        x[NOM_V] = v + a * dt
        dq = exp_map(omega * dt)
        qn = multiply(q, dq)
        x[NOM_Q] = np.array(qn) / np.sqrt(dot(qn, qn))
        fm = self._F
        fm[:, DP, DV] = np.eye(3) * dt
        fm[:, DV, DTHETA] = (rot_s @ _skew(f)) * -dt
        fm[:, DV, DBA] = rot_s * -dt
        fm[:, DTHETA, DTHETA] = _t(_stack(unit_rotation(*dq)))
        fm[:, DTHETA, DBG] = np.eye(3) * -dt
        cov = fm @ self.P @ _t(fm)
        diag = np.arange(self.layout.size)
        cov[:, diag, diag] += self._q_noise.process_noise(dt)
        self.P = 0.5 * (cov + _t(cov))
        self.t_ns = t_ns

    # ------------------------------------------------------------ updates
    def update_dvl(self, velocity: FloatArray, variance: float, valid: FloatArray) -> None:
        """DVL velocities (3, N); runs without bottom lock are left as they are."""
        x = self.x
        rot = _stack(unit_rotation(*x[NOM_Q]))
        omega = self.gyro - x[NOM_BG]
        v_body = matvec(_t(rot), x[NOM_V])
        ct = self._dvl_c.T
        lever = cross(omega, self._dvl_r)
        unscaled = matvec(ct, [v_body[i] + lever[i] for i in range(3)]).T
        gain = 1.0 + x[NOM_SF]
        h = np.zeros((self.runs, 3, self.layout.size))
        h[:, :, DV] = (ct @ _t(rot)) * gain[:, None, None]
        h[:, :, DTHETA] = (ct @ _skew(v_body)) * gain[:, None, None]
        h[:, :, DBG] = self._dvl_bg[None] * gain[:, None, None]
        h[:, :, DSF] = unscaled
        y = velocity.T - gain[:, None] * unscaled
        r = np.broadcast_to(np.eye(3) * variance, (self.runs, 3, 3))
        self._gated(Kind.DVL, y, h, r, valid)

    def update_water_track(self, velocity: FloatArray, variance: float,
                           mask: FloatArray) -> None:
        """Water-track velocities (3, N) (``AidingUpdates.water_track``; needs the current)."""
        if self.layout.dc is None:
            return
        predicted, h = self._water.model(self.x, self.gyro)
        r = np.broadcast_to(np.eye(3) * variance, (self.runs, 3, 3))
        self._gated(Kind.WATER_TRACK, velocity.T - predicted, h, r, mask)

    def update_depth(self, t_ns: int, depth: FloatArray, variance: float,
                     mask: FloatArray) -> None:
        """Depth readings (N,) m of variance ``variance`` m^2."""
        x = self.x
        rot = unit_rotation(*x[NOM_Q])
        lag = (t_ns - self.t_ns) / NANOSECONDS
        r = self._prs_r
        predicted = x[NOM_P_DOWN] + lag * x[NOM_V_DOWN] + dot(rot[2], r) + x[NOM_BD]
        h = np.zeros((self.runs, 1, self.layout.size))
        h[:, 0, DP_DOWN] = 1.0
        h[:, 0, DV_DOWN] = lag
        h[:, 0, DTHETA] = -(_stack(rot) @ self._prs_skew)[:, 2, :]
        h[:, 0, DBD] = 1.0
        y = (depth - predicted)[:, None]
        self._gated(Kind.DEPTH, y, h, np.full((self.runs, 1, 1), variance), mask)

    def update_heading(self, field: FloatArray, variance: float, mask: FloatArray) -> None:
        """Raw magnetometer readings (3, N) T (``AidingUpdates.heading``): disturbed runs are
        left as they are."""
        m_c = self.compass.calibrate(field)
        y, h, r = self.compass.innovation(self.x, m_c, variance)
        self._gated(Kind.HEADING, y, h, r, mask & self.compass.undisturbed(self.x, m_c))

    def _gated(self, kind: Kind, y: FloatArray, h: FloatArray, r: FloatArray,
               mask: FloatArray) -> None:
        """``GatedUpdate.apply`` per run where ``mask`` (y (N, m), h (N, m, n), r (N, m, m))."""
        p = self.P
        ph = p @ _t(h)
        cov_y = h @ ph + r
        s_inv = 1.0 / cov_y if y.shape[1] == 1 else np.linalg.inv(cov_y)
        d2 = np.vecdot(np.vecmat(y, s_inv), y)
        streak = self.streaks[kind]
        rejected = mask & (d2 > self._gate[y.shape[1]]) & (streak < self._limit[kind])
        accepted = mask & ~rejected
        self.streaks[kind] = np.where(rejected, streak + 1, np.where(accepted, 0, streak))
        if not np.any(accepted):
            return
        k = ph @ s_inv
        ikh = self._eye - k @ h
        p_new = ikh @ p @ _t(ikh) + k @ r @ _t(k)
        dx = np.matvec(k, y).T
        self._inject(dx, accepted)
        g = np.eye(3) - _skew(0.5 * dx[DTHETA])
        p_new[:, DTHETA, :] = g @ p_new[:, DTHETA, :]
        p_new[:, :, DTHETA] = p_new[:, :, DTHETA] @ _t(g)
        self.P = np.where(accepted[:, None, None], 0.5 * (p_new + _t(p_new)), p)

    def _inject(self, dx: FloatArray, accepted: FloatArray) -> None:
        """``state.inject`` of the accepted runs (everything after the attitude additive)."""
        x = self.x.copy()
        x[NOM_PV] = x[NOM_PV] + dx[DPV]
        qn = multiply(x[NOM_Q], exp_map(dx[DTHETA]))
        x[NOM_Q] = np.array(qn) / np.sqrt(dot(qn, qn))
        x[NOM_BIASES.start:] = x[NOM_BIASES.start:] + dx[DBIASES.start:]
        self.x = np.where(accepted, x, self.x)

    # ------------------------------------------------------------ outputs
    def state(self) -> FloatArray:
        """Estimates ``[p, q, nu]`` (13, N) (``outputs.vehicle_state``)."""
        x = self.x
        rot = unit_rotation(*x[NOM_Q])
        omega = self.gyro - x[NOM_BG] if self.gyro is not None else np.zeros((3, self.runs))
        v_body = matvec(_t(_stack(rot)), x[NOM_V])
        return np.concatenate([x[NOM_P], x[NOM_Q], v_body, omega])

    def current(self) -> FloatArray | None:
        """Current estimates ``[c_n, c_e, 0]`` (3, N) (``outputs.current_estimate``), None
        without current states."""
        nom = self.layout.nom_c
        if nom is None:
            return None
        return np.concatenate([self.x[nom], np.zeros((1, self.runs))])

    def nees(self, x_true: FloatArray, current: FloatArray | None = None) -> FloatArray:
        """NEES (N,) of the estimates against true states (``outputs.nees``); with current
        states and the true ``current`` (3, N), 11 dof."""
        qt = x_true[QUATERNION]
        q_t = qt / np.sqrt(dot(qt, qt))
        x = self.x
        v_t = matvec(_stack(unit_rotation(*q_t)), x_true[LINEAR_VELOCITY])
        qw, qx, qy, qz = x[NOM_Q]
        conj = (qw, -qx, -qy, -qz)
        e = np.concatenate([x_true[POSITION] - x[NOM_P], np.array(v_t) - x[NOM_V],
                            np.array(rotation_vector(multiply(conj, q_t)))])
        dc = self.layout.dc
        if current is None or dc is None:
            p = self.P[:, PVA, PVA]
        else:
            idx = np.r_[PVA.start:PVA.stop, dc.start:dc.stop]
            p = self.P[:, idx][:, :, idx]
            e = np.concatenate([e, current[:2] - x[self.layout.nom_c]])
        rows = np.ascontiguousarray(e.T)
        solved = np.linalg.solve(p, rows[:, :, None])[:, :, 0]
        return np.vecdot(rows, solved)

    def depth_of(self, pressure: FloatArray, variance: float) -> tuple[FloatArray, float]:
        """Depth (m) and its variance of absolute pressures (``ErrorStateEkf.update_depth``)."""
        depth = (pressure - self.params.atmospheric_pressure_pa) / self._rho_g
        var = max(float(variance), self.params.min_variance) / self._rho_g ** 2
        return depth, max(var, self.params.pressure_noise_std_m ** 2)

    def variance(self, variance: float) -> float:
        """A measurement variance as the filter takes it (floored)."""
        return max(float(variance), self.params.min_variance)


__all__ = ["VectorEkf", "vector_support"]
