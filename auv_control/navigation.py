"""Navigation pipeline (sensor models + error-state EKF), navigation metrics, survey runs.

:class:`NavigationPipeline` is what the offline runner calls at every step for
``--nav ekf``: it samples the sensor models on the true state and runs the
EKF up to that time. :func:`navigation_metrics` (:mod:`auv_control.nav_metrics`)
reduces a run to the figures of the metrics JSON. :func:`simulate_survey`
integrates the Fossen model on a lawnmower survey under a small line-of-sight
guidance and PD law, navigating either on ground truth or through a pipeline;
it makes self-contained truth trajectories for tests and benchmarks.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from auv_control.ekf import DP, DTHETA, DV, PVA, ErrorStateEkf, usable_current
from auv_control.nav_metrics import (  # noqa: F401 - re-exported, their home of old
    DEPTH,
    METRIC_KEYS,
    NORTH_EAST,
    attitude_error_deg,
    navigation_metrics,
)
from auv_dynamics import quaternion as quat
from auv_dynamics.geomagnetic import GeomagneticField
from auv_dynamics.model import (
    LINEAR_VELOCITY,
    POSITION,
    QUATERNION,
    STATE_SIZE,
    VELOCITY,
    FossenModel,
    as_state,
    make_state,
)
from auv_dynamics.seabed import Seabed
from auv_dynamics.sensors import Measurement, SensorSuite
from auv_dynamics.vehicle import Vehicle

FloatArray = NDArray[np.float64]


def field_overrides(field: GeomagneticField) -> dict[str, float]:
    """The EKF parameters that tell the filter the local geomagnetic field."""
    return {"magnetic_declination_deg": field.declination_deg,
            "magnetic_inclination_deg": field.inclination_deg,
            "magnetic_intensity_t": field.intensity_t}


class NavigationPipeline:
    """Sensor models of a vehicle feeding an :class:`~auv_control.ekf.ErrorStateEkf`.

    Parameters
    ----------
    vehicle : the vehicle (its ``sensors`` mapping gives sensors and filter noise).
    seed : seed of the sensor noise and of the initial-estimate error.
    position_fix : also fuse USBL-like position fixes (0.5 Hz by default).
    initial_state : the filter's initial estimate ``[p, q, nu]``; None starts at
        the first true state plus an error drawn from the filter's initial
        covariance (position, velocity and attitude), as an alignment leaves.
    rates : optional sensor rates (Hz) overriding the vehicle file, as for
        :class:`~auv_dynamics.sensors.SensorSuite`.
    seabed, magnetic_field : the world's seabed and geomagnetic field (defaults as for
        :class:`~auv_dynamics.sensors.SensorSuite`); the filter is told the field.
    ekf : :class:`~auv_control.ekf.EkfParams` overrides of the filter.

    With current states the filter's current starts at the true current of the
    first :meth:`update` plus an error drawn from its prior, as the PVA states do.
    """

    def __init__(self, vehicle: Vehicle, *, seed: int = 0, position_fix: bool = False,
                 initial_state: ArrayLike | None = None,
                 rates: Mapping[str, float] | None = None, seabed: Seabed | None = None,
                 magnetic_field: GeomagneticField | None = None,
                 ekf: Mapping[str, Any] | None = None) -> None:
        self.sensors = SensorSuite(vehicle, seed=seed, position_fix=position_fix, rates=rates,
                                   seabed=seabed, magnetic_field=magnetic_field)
        self.ekf = ErrorStateEkf(vehicle, **{**field_overrides(self.sensors.magnetic_field),
                                             **dict(ekf or {})})
        self._initial = None if initial_state is None else as_state(initial_state)
        self._rng = np.random.default_rng(np.random.SeedSequence([seed, 7]))
        self._current_rng = np.random.default_rng(np.random.SeedSequence([seed, 11]))
        #: NEES (position, velocity, attitude; and current with current states) per update
        self.nees_history: list[float] = []
        #: the filter's current estimate (NED m/s, NaN without current states) per update
        self.current_history: list[FloatArray] = []

    @property
    def nees_dof(self) -> int:
        """Degrees of freedom of :attr:`nees_history` (9, or 11 with current states)."""
        return 9 + (2 if self.ekf.layout.current else 0)

    def update(self, t: float, x_true: ArrayLike, nu_dot_true: ArrayLike, *,
               current_ned: ArrayLike | None = None,
               thrusts: ArrayLike | None = None) -> FloatArray:
        """Sample the sensors at ``t`` on the true state, run the EKF to ``t``, return its state.

        ``current_ned`` is the true current (for the DVL's water track and the NEES),
        ``thrusts`` the actual thrusts (for the magnetometer's interference). The
        NEES of the new estimate is appended to :attr:`nees_history`, the current
        estimate to :attr:`current_history`.
        """
        x_true = as_state(x_true)
        if not self.ekf.initialized:
            self._initialize(t, x_true, current_ned)
        self.fuse(self.sensors.measure(t, x_true, nu_dot_true, current_ned=current_ned,
                                       thrusts=thrusts))
        self.record(x_true, current_ned)
        return self.ekf.state()

    def record(self, x_true: ArrayLike, current_ned: ArrayLike | None = None, *,
               nees: bool = True) -> None:
        """Append the NEES against the truth (NaN with ``nees=False``, which saves a
        quarter of a replay's time) and the current estimate (after a fuse)."""
        truth = np.zeros(3) if current_ned is None else current_ned
        self.nees_history.append(self.ekf.nees(x_true, current_ned=truth) if nees else math.nan)
        estimate = self.ekf.current_estimate()
        self.current_history.append(np.full(3, np.nan) if estimate is None else estimate[0])

    def current_estimate(self) -> FloatArray | None:
        """The filter's current now (NED m/s, down 0) for a controller: None without current
        states or while less certain than ``CURRENT_ESTIMATE_MAX_STD``."""
        estimate = self.ekf.current_estimate()
        return None if estimate is None else usable_current(*estimate)

    def fuse(self, measurements: Sequence[Measurement]) -> None:
        """Feed measurements (from :meth:`SensorSuite.measure`, possibly edited) to the EKF."""
        for m in measurements:
            self.ekf.fuse(m)

    def covariance(self) -> FloatArray:
        """The EKF's 17x17 error covariance."""
        return self.ekf.covariance()

    def nees(self, x_true: ArrayLike) -> float:
        """NEES of the current estimate against ``x_true`` (position, velocity, attitude)."""
        return self.ekf.nees(x_true)

    def _initialize(self, t: float, x_true: FloatArray, current_ned: ArrayLike | None) -> None:
        p0 = self.ekf.params.initial_covariance()
        current = self._initial_current(p0, current_ned)
        if self._initial is not None:
            x0 = self._initial
            self.ekf.initialize(t, x0[POSITION], x0[QUATERNION],
                                quat.rotate(x0[QUATERNION], x0[LINEAR_VELOCITY]), p0,
                                current_ne=current)
            return
        # an error of position, velocity and attitude, in error-state order (PVA)
        err = self._rng.standard_normal(PVA.stop - PVA.start) * np.sqrt(np.diag(p0)[PVA])
        q = quat.multiply(x_true[QUATERNION], quat.exp(err[DTHETA]))
        v_ned = quat.rotate(x_true[QUATERNION], x_true[LINEAR_VELOCITY]) + err[DV]
        self.ekf.initialize(t, x_true[POSITION] + err[DP], q, v_ned, p0, current_ne=current)

    def _initial_current(self, p0: FloatArray, current_ned: ArrayLike | None
                         ) -> FloatArray | None:
        """The true current plus a draw from the prior (None without current states)."""
        dc = self.ekf.layout.dc
        if dc is None:
            return None
        truth = np.zeros(2) if current_ned is None else np.asarray(current_ned, float)[:2]
        return truth + self._current_rng.standard_normal(2) * np.sqrt(np.diag(p0)[dc])


# ---------------------------------------------------------------- survey runs
@dataclass(frozen=True)
class SurveyPlan:
    """A lawnmower survey: parallel legs along north, stepping east by ``spacing``."""

    legs: int = 8  #: number of legs
    leg_length: float = 60.0  #: m
    spacing: float = 10.0  #: m between legs
    depth: float = 10.0  #: m
    speed: float = 0.75  #: m/s surge speed

    def waypoints(self) -> FloatArray:
        """(2 legs, 2) north-east corner points, starting at the origin heading north."""
        if self.legs < 1 or self.leg_length <= 0 or self.spacing < 0 or self.speed <= 0:
            raise ValueError(f"invalid survey plan {self}")
        points = []
        for i in range(self.legs):
            east = i * self.spacing
            ends = (0.0, self.leg_length) if i % 2 == 0 else (self.leg_length, 0.0)
            points.extend([(ends[0], east), (ends[1], east)])
        return np.array(points)


@dataclass(frozen=True)
class SurveyRun:
    """Result of :func:`simulate_survey` (arrays over N samples)."""

    t: FloatArray  #: (N,) s
    x_true: FloatArray  #: (N, 13)
    nu_dot: FloatArray  #: (N, 6) body acceleration the IMU sees at each sample
    x_nav: FloatArray  #: (N, 13) state the guidance used (estimate or truth)
    nees: FloatArray | None  #: (N,) or None on ground truth
    covariance_diag: FloatArray | None  #: (N, 17) or None on ground truth
    cross_track: FloatArray  #: (N,) true distance from the planned line, m
    depth_error: FloatArray  #: (N,) true depth - planned depth, m
    current: FloatArray | None = None  #: (N, 3) true current NED m/s (None: still water)

    @property
    def tracking_rms_m(self) -> float:
        """RMS of the true 3-D distance from the plan (cross-track and depth)."""
        return float(np.sqrt(np.mean(self.cross_track ** 2 + self.depth_error ** 2)))


def _wrap(angle: float) -> float:
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


class _SurveyGuidance:
    """Line-of-sight guidance (Fossen 2021, section 12.4) and PD/feed-forward wrench."""

    def __init__(self, vehicle: Vehicle, plan: SurveyPlan, lookahead: float = 5.0) -> None:
        self.plan = plan
        self.points = [(float(a), float(b)) for a, b in plan.waypoints()]
        self.leg = 0
        self.lookahead = lookahead
        self.m = np.diag(vehicle.M)
        self.d_lin = vehicle.D_linear
        self.d_quad = vehicle.D_quadratic
        self.net_buoyancy = vehicle.buoyancy - vehicle.weight
        self.m = [float(c) for c in self.m]
        self.d_lin = [float(c) for c in self.d_lin]
        self.d_quad = [float(c) for c in self.d_quad]
        self._lower = np.array([-140.0, -100.0, -150.0, 0.0, 0.0, -30.0])
        self._upper = np.array([140.0, 100.0, 150.0, 0.0, 0.0, 30.0])

    def cross_track(self, x: FloatArray) -> float:
        """Signed distance (m) of the state ``x`` from the current leg, positive to starboard."""
        north, east = x[NORTH_EAST]
        (ax, ay), (bx, by) = self.points[self.leg], self.points[self.leg + 1]
        length = math.hypot(bx - ax, by - ay)
        return ((bx - ax) * (east - ay) - (by - ay) * (north - ax)) / length

    def wrench(self, x: FloatArray) -> FloatArray:
        """Body wrench (FRD) for the navigation state ``x`` (plain floats: a hot path)."""
        n, e, z = x[POSITION].tolist()
        qw, qx, qy, qz = x[QUATERNION].tolist()
        u, v, w, _, _, r = x[VELOCITY].tolist()
        while self.leg < len(self.points) - 2:
            (ax, ay), (bx, by) = self.points[self.leg], self.points[self.leg + 1]
            dx, dy = bx - ax, by - ay
            if ((n - ax) * dx + (e - ay) * dy) / (dx * dx + dy * dy) < 1.0:
                break
            self.leg += 1
        (ax, ay), (bx, by) = self.points[self.leg], self.points[self.leg + 1]
        course = math.atan2(by - ay, bx - ax)
        psi_d = course - math.atan2(self.cross_track(x), self.lookahead)
        psi = math.atan2(2 * (qw * qz + qx * qy), 1 - 2 * (qy * qy + qz * qz))
        w_ned = (2 * (qx * qz - qy * qw) * u + 2 * (qy * qz + qx * qw) * v
                 + (1 - 2 * (qx * qx + qy * qy)) * w)
        u_d = self.plan.speed
        m, dl, dq = self.m, self.d_lin, self.d_quad
        e_psi = max(-0.8, min(0.8, _wrap(psi_d - psi)))
        tau = np.array([
            (dl[0] + dq[0] * u_d) * u_d + m[0] * 1.0 * (u_d - u),
            -m[1] * 1.0 * v,
            m[2] * (0.16 * (self.plan.depth - z) - 0.72 * w_ned) + self.net_buoyancy,
            0.0, 0.0,
            m[5] * (1.5 * e_psi - 2.5 * r)])
        return np.clip(tau, self._lower, self._upper)


CurrentOfTime = Callable[[float], ArrayLike]


def _current_at(current_ned: ArrayLike | CurrentOfTime | None, t: float) -> FloatArray | None:
    if current_ned is None:
        return None
    return np.asarray(current_ned(t) if callable(current_ned) else current_ned, dtype=float)


def simulate_survey(vehicle: Vehicle, plan: SurveyPlan | None = None, *, duration: float = 600.0,
                    dt: float = 0.01, navigation: NavigationPipeline | None = None,
                    current_ned: ArrayLike | CurrentOfTime | None = None) -> SurveyRun:
    """Integrate a lawnmower survey; guidance uses ``navigation``'s estimate or ground truth.

    The vehicle starts on the first leg at the plan depth and speed. Each step
    the sensors see the acceleration of the wrench applied over the previous
    step (what the IMU measured up to ``t_k``), then the guidance computes the
    wrench held over ``[t_k, t_k + dt]`` (RK4, :meth:`FossenModel.step`).
    ``current_ned`` is a constant NED current or a function of time (e.g. a
    turning :class:`~auv_dynamics.current.CurrentModel`'s ``mean_at``), held over
    each step; the DVL's water track sees it.
    """
    plan = plan or SurveyPlan()
    model = FossenModel(vehicle)
    guidance = _SurveyGuidance(vehicle, plan)
    steps = round(duration / dt)
    x = make_state(position=(0.0, 0.0, plan.depth), velocity=(plan.speed, 0, 0, 0, 0, 0))
    tau = np.zeros(6)
    tau[0] = (vehicle.D_linear[0] + vehicle.D_quadratic[0] * plan.speed) * plan.speed
    tau[2] = vehicle.buoyancy - vehicle.weight
    n = steps + 1
    t_out = np.arange(n) * dt
    xs, xn, accel = np.empty((n, STATE_SIZE)), np.empty((n, STATE_SIZE)), np.empty((n, 6))
    cross, depth_err = np.empty(n), np.empty(n)
    nees = np.empty(n) if navigation is not None else None
    cov = (np.empty((n, navigation.ekf.layout.size)) if navigation is not None else None)
    currents = np.zeros((n, 3)) if current_ned is not None else None
    for k in range(n):
        t = k * dt
        current = _current_at(current_ned, t)
        nu_dot = model.derivative(x, tau, current)[VELOCITY]
        if navigation is not None:
            x_nav = navigation.update(t, x, nu_dot, current_ned=current)
            nees[k] = navigation.nees_history[-1]
            cov[k] = np.diag(navigation.ekf.covariance())
        else:
            x_nav = x
        tau = guidance.wrench(x_nav)
        xs[k], xn[k], accel[k] = x, x_nav, nu_dot
        if currents is not None:
            currents[k] = current
        cross[k] = guidance.cross_track(x)
        depth_err[k] = x[DEPTH] - plan.depth
        if k < steps:
            x = model.step(x, tau, dt, current)
    return SurveyRun(t_out, xs, accel, xn, nees, cov, cross, depth_err, currents)


def random_walk_current(t: ArrayLike, density: float, seed: int) -> FloatArray:
    """(N, 3) NED current: a horizontal random walk from zero sampled at the times ``t``.

    ``c(t_k) = c(t_{k-1}) + density sqrt(t_k - t_{k-1}) N(0, I_2)``, down zero: a
    realisation of the EKF's process model of the current states
    (``current_random_walk``, m/s/sqrt(s)), so a Monte-Carlo NEES of the current
    states tests the filter against its own model (a constant current is not one).
    """
    times = np.asarray(t, dtype=float).reshape(-1)
    steps = np.diff(times)
    if np.any(steps < 0.0) or not (math.isfinite(density) and density >= 0.0):
        raise ValueError("random_walk_current needs increasing times and a density >= 0")
    rng = np.random.default_rng(np.random.SeedSequence([seed, 13]))
    out = np.zeros((len(times), 3))
    increments = rng.standard_normal((len(steps), 2)) * (density * np.sqrt(steps))[:, None]
    out[1:, :2] = np.cumsum(increments, axis=0)
    return out


def replay_navigation(run: SurveyRun, navigation: NavigationPipeline, *,
                      until: float | None = None,
                      edit: Callable[[float, list[Measurement]], list[Measurement]] | None = None,
                      record_nees: bool = True) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Run ``navigation`` open loop on a recorded truth; returns ``(x_est, nees, cov_diag)``.

    ``edit(t, measurements)`` may drop or alter the measurements of each step
    (sensor dropouts, injected outliers) before they reach the filter. The
    recorded current (if any) reaches the water track; the current estimates are
    in ``navigation.current_history``. ``record_nees=False`` skips the NEES after the
    first step (NaN), for runs scored on their errors only.
    """
    n = len(run.t) if until is None else int(np.searchsorted(run.t, until, side="right"))
    x_est, nees = np.empty((n, STATE_SIZE)), np.empty(n)
    cov = np.empty((n, navigation.ekf.layout.size))
    ekf = navigation.ekf
    for k in range(n):
        t, x = float(run.t[k]), run.x_true[k]
        current = None if run.current is None else run.current[k]
        if not ekf.initialized:
            navigation.update(t, x, run.nu_dot[k], current_ned=current)
        else:
            measurements = navigation.sensors.measure(t, x, run.nu_dot[k], current_ned=current)
            navigation.fuse(edit(t, measurements) if edit is not None else measurements)
            navigation.record(x, current, nees=record_nees)
        x_est[k], nees[k] = ekf.state(), navigation.nees_history[-1]
        cov[k] = np.diag(ekf.covariance())
    return x_est, nees, cov
