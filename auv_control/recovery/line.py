"""The incoming AUV's path as a straight line fitted to its USBL fixes (horizontal plane).

The mission has the AUV run a straight path towards the recovery point (paper 001,
Fig. 12: a yaw angle, a sway offset, or both). Those two numbers are constants
of an approach, so they are estimated as constants: a weighted least-squares
line through every accepted fix of the approach. A constant-velocity filter
(:mod:`auv_control.recovery.track`) instead carries them in its velocity, which
it lets wander (its white acceleration); extrapolated tens of metres to the
hoop, a few degrees of that wander move the predicted crossing by metres
(measured: +-2-6 m at 40 m, against 0.1-0.2 m for the fit over the same fixes).

Fit (Montgomery, Peck & Vining, *Introduction to Linear Regression Analysis*,
5th ed., 2012, sections 2.2 and 5.5, weighted least squares): in a provisional
frame (unit ``u0`` along the chord from the first fix to the latest, ``n0``
across it, origin at the weighted mean), the cross offsets ``c_i`` against the
along positions ``s_i`` are fitted as ``c = a + b s`` with weights
``w_i = 1 / (n0^T R_i n0)``, the fix's variance across the line. The parameter
covariance is ``(A^T W A)^-1``, scaled by the reduced chi-square when that
exceeds 1 (the AUV's own weave about its line is then in it too).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]

#: Fewest fixes of a fit (two points define a line; a third gives it a residual).
MIN_FIXES = 3


@dataclass(frozen=True)
class LineEstimate:
    """A fitted horizontal line: a point on it, its unit direction and their uncertainty."""

    point: FloatArray  #: (2,) NE, m: the foot of the weighted mean of the fixes
    direction: FloatArray  #: (2,) unit NE, along the chord first -> latest fix
    covariance: FloatArray  #: (2, 2) of (cross offset at ``point`` m, slope rad)
    count: int

    def cross_std_at(self, position: ArrayLike) -> float:
        """Standard deviation (m) of the line's cross position at the foot of ``position``."""
        s = float((np.asarray(position, dtype=float)[:2] - self.point) @ self.direction)
        h = np.array([1.0, s])
        return math.sqrt(max(float(h @ self.covariance @ h), 0.0))

    @property
    def heading_std(self) -> float:
        """Standard deviation (rad) of the line's direction."""
        return math.sqrt(max(float(self.covariance[1, 1]), 0.0))

    def foot(self, position: ArrayLike) -> FloatArray:
        """The foot (2,) of the perpendicular from ``position`` onto the line."""
        d = np.asarray(position, dtype=float)[:2] - self.point
        return self.point + self.direction * float(d @ self.direction)


class LineFit:
    """Accumulates fixes (NED with covariance) and fits the horizontal line through them."""

    def __init__(self) -> None:
        self._points: list[FloatArray] = []
        self._covariances: list[FloatArray] = []

    def __len__(self) -> int:
        return len(self._points)

    def reset(self) -> None:
        """Forget the fixes (a new track, or a new approach)."""
        self._points.clear()
        self._covariances.clear()

    def add(self, z_ned: ArrayLike, covariance: ArrayLike) -> None:
        """One accepted fix: NED position (m) and its (3, 3) covariance (m^2)."""
        self._points.append(np.asarray(z_ned, dtype=float)[:2].copy())
        self._covariances.append(np.asarray(covariance, dtype=float)[:2, :2].copy())

    def solve(self) -> LineEstimate | None:
        """The weighted least-squares line, or ``None`` (too few fixes, or no spread)."""
        if len(self._points) < MIN_FIXES:
            return None
        p = np.array(self._points)
        chord = p[-1] - p[0]
        length = float(np.linalg.norm(chord))
        if length < 1e-6:
            return None
        u0 = chord / length
        n0 = np.array([-u0[1], u0[0]])
        var = np.array([float(n0 @ r @ n0) for r in self._covariances])
        w = 1.0 / np.maximum(var, 1e-12)
        mean = (w[:, None] * p).sum(axis=0) / w.sum()
        s, c = (p - mean) @ u0, (p - mean) @ n0
        a_mat = np.column_stack([np.ones_like(s), s])
        normal = a_mat.T @ (w[:, None] * a_mat)
        if abs(float(np.linalg.det(normal))) < 1e-12:
            return None
        cov = np.linalg.inv(normal)
        a, b = cov @ (a_mat.T @ (w * c))
        dof = len(p) - 2
        if dof > 0:
            chi2 = float(w @ (c - a - b * s) ** 2) / dof
            cov = cov * max(1.0, chi2)
        direction = (u0 + b * n0) / math.hypot(1.0, b)
        point = mean + a * n0
        return LineEstimate(point, direction, cov, len(p))
