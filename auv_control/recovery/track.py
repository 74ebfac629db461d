"""Track of the incoming AUV from USBL fixes in NED: a constant-velocity Kalman filter.

State ``[p(3), v(3)]`` (NED, m and m/s), white-acceleration model
(Bar-Shalom, Li & Kirubarajan 2001, section 6.2.2): over ``dt``

    F = [[I, dt I], [0, I]],   Q = q [[dt^3/3 I, dt^2/2 I], [dt^2/2 I, dt I]]

with ``q`` the acceleration's power spectral density (m^2/s^3). A fix ``z``
(the AUV's NED position, covariance ``R``) updates ``p``; its innovation is
gated by the squared Mahalanobis distance ``d^2 = y^T S^-1 y`` against a
chi-square bound (3 degrees of freedom). Rejected fixes (outside the gate, not
finite, older than the track) leave the track as it was; after
``max_rejections`` rejections in a row, or a gap longer than ``max_gap_s``
without an accepted fix, the next fix starts a new track (the old one was wrong
or is stale). Every accepted fix of the track also goes into its straight-line fit
(:class:`auv_control.recovery.line.LineFit`, ``line``), which a new track restarts.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from auv_control.recovery.line import LineFit

FloatArray = NDArray[np.float64]


class TrackConfigError(ValueError):
    """A track estimator parameter is invalid (the message names it)."""


@dataclass(frozen=True)
class TrackParams:
    """Noise model, gate and restart rules of the track estimator."""

    accel_psd: float = 0.002  #: m^2/s^3, white-acceleration spectral density q
    initial_speed_std: float = 1.5  #: m/s per axis, velocity sigma of a new track
    gate_chi2: float = 16.27  #: chi-square bound, 3 DOF at 99.9 %
    max_rejections: int = 4  #: rejections in a row before a restart
    max_gap_s: float = 20.0  #: s without an accepted fix before a restart
    confirm_fixes: int = 3  #: accepted fixes before the track counts as confirmed

    def __post_init__(self) -> None:
        for key in ("accel_psd", "initial_speed_std", "gate_chi2", "max_gap_s"):
            value = getattr(self, key)
            if not (math.isfinite(value) and value > 0.0):
                raise TrackConfigError(f"track.{key} must be positive, got {value}")
        for key in ("max_rejections", "confirm_fixes"):
            if getattr(self, key) < 1:
                raise TrackConfigError(f"track.{key} must be >= 1, got {getattr(self, key)}")


@dataclass(frozen=True)
class FixVerdict:
    """What the estimator did with a fix."""

    accepted: bool
    reason: str  #: "accepted", "new track", or why it was rejected
    distance2: float = math.nan  #: squared Mahalanobis distance of the innovation


@dataclass(frozen=True)
class TrackState:
    """The track predicted to a time: position, velocity (NED) and their covariance (6, 6)."""

    time: float
    position: FloatArray
    velocity: FloatArray
    covariance: FloatArray


class TrackEstimator:
    """Constant-velocity Kalman filter of the AUV's NED track, fed one fix at a time."""

    def __init__(self, params: TrackParams | None = None) -> None:
        self.params = params or TrackParams()
        self.x: FloatArray | None = None
        self.P = np.zeros((6, 6))
        self.time = math.nan  #: s, time of the state
        self.last_accepted = -math.inf  #: s
        self.accepted = 0  #: accepted fixes of the current track
        self.rejections = 0  #: rejections in a row
        self.line = LineFit()  #: the straight path through the accepted fixes

    def _propagated(self, t: float) -> tuple[FloatArray, FloatArray]:
        dt = t - self.time
        f = np.eye(6)
        f[0:3, 3:6] = dt * np.eye(3)
        q = self.params.accel_psd
        eye = np.eye(3)
        qm = q * np.block([[dt**3 / 3 * eye, dt**2 / 2 * eye], [dt**2 / 2 * eye, dt * eye]])
        assert self.x is not None
        return f @ self.x, f @ self.P @ f.T + qm

    def _start(self, t: float, z: FloatArray, r: FloatArray) -> FixVerdict:
        self.x = np.concatenate([z, np.zeros(3)])
        self.P = np.zeros((6, 6))
        self.P[0:3, 0:3] = r
        self.P[3:6, 3:6] = self.params.initial_speed_std**2 * np.eye(3)
        self.time, self.last_accepted, self.accepted, self.rejections = t, t, 1, 0
        self.line.reset()
        self.line.add(z, r)
        return FixVerdict(True, "new track")

    def update(self, t: float, z_ned: ArrayLike, covariance: ArrayLike) -> FixVerdict:
        """Fold in the fix ``z_ned`` (m) of time ``t`` (s) with its covariance (3, 3, m^2)."""
        z = np.asarray(z_ned, dtype=float).reshape(-1)
        r = np.asarray(covariance, dtype=float)
        if (z.shape != (3,) or r.shape != (3, 3) or not math.isfinite(t)
                or not np.all(np.isfinite(z)) or not np.all(np.isfinite(r))):
            return self._reject("not finite (or wrong shape)")
        if self.x is None or (t - self.last_accepted > self.params.max_gap_s
                              or self.rejections >= self.params.max_rejections):
            return self._start(t, z, r)
        if t < self.time:
            return self._reject("older than the track")
        x, p = self._propagated(t)
        s = p[0:3, 0:3] + r
        y = z - x[0:3]
        try:
            s_inv = np.linalg.inv(s)
        except np.linalg.LinAlgError:
            return self._reject("singular innovation covariance")
        d2 = float(y @ s_inv @ y)
        if d2 > self.params.gate_chi2:
            return self._reject("outside the gate", d2)
        gain = p[:, 0:3] @ s_inv
        self.x = x + gain @ y
        ikh = np.eye(6)
        ikh[:, 0:3] -= gain
        self.P = ikh @ p @ ikh.T + gain @ r @ gain.T  # Joseph form
        self.time, self.last_accepted = t, t
        self.accepted += 1
        self.rejections = 0
        self.line.add(z, r)
        return FixVerdict(True, "accepted", d2)

    def _reject(self, reason: str, d2: float = math.nan) -> FixVerdict:
        self.rejections += 1
        return FixVerdict(False, reason, d2)

    def confirmed(self, t: float) -> bool:
        """Enough accepted fixes and the last one recent enough (``max_gap_s``)."""
        return (self.x is not None and self.accepted >= self.params.confirm_fixes
                and t - self.last_accepted <= self.params.max_gap_s)

    def predict(self, t: float) -> TrackState | None:
        """The track at ``t`` (``None`` before the first fix); extrapolated, not updated."""
        if self.x is None:
            return None
        x, p = self._propagated(max(t, self.time))
        return TrackState(max(t, self.time), x[0:3].copy(), x[3:6].copy(), p)
