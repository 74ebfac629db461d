"""Navigation figures of one run: drift, position, depth, attitude, heading, current, NEES."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.special import chdtri

from auv_dynamics import quaternion as quat
from auv_dynamics.model import POSITION, QUATERNION, STATE_SIZE

FloatArray = NDArray[np.float64]

#: Horizontal (north, east) position and depth in the vehicle state.
NORTH_EAST = slice(POSITION.start, POSITION.start + 2)
DEPTH = POSITION.start + 2

METRIC_KEYS = ("nav_horizontal_error_pct_distance", "nav_horizontal_rms_m", "nav_depth_rms_m",
               "nav_attitude_rms_deg", "nav_heading_rms_deg", "nav_nees_mean",
               "current_estimate_rms_mps")


def attitude_error_deg(q_true: ArrayLike, q_est: ArrayLike) -> float:
    """Angle (deg) of the rotation between two attitudes."""
    return math.degrees(float(np.linalg.norm(quat.attitude_error(q_true, q_est))))


def attitude_errors_deg(q_true: ArrayLike, q_est: ArrayLike) -> FloatArray:
    """:func:`attitude_error_deg` of (N, 4) attitude pairs, the same floats, as arrays.

    The serial steps of :func:`auv_dynamics.quaternion.attitude_error` on columns:
    ``q_e = q_t* (x) q`` (the product written in its order), ``-q_e`` where
    ``Re(q_e) < 0``, normalised by ``sqrt(q_e . q_e)``, ``2 atan2(|v|, w) / |v| v``
    (``2 v`` for ``|v| < 1e-12``), its norm in degrees; the dot products as stacked
    ``vecdot`` (numpy's 1-D product), ``atan2`` and ``degrees`` of :mod:`math`. Pairs
    the serial function refuses (non-finite, zero) go through it, so it raises alike.
    """
    qt = np.asarray(q_true, dtype=float).reshape(-1, 4)
    qe = np.asarray(q_est, dtype=float).reshape(-1, 4)
    if not (np.all(np.isfinite(qt)) and np.all(np.isfinite(qe))):
        return np.array([attitude_error_deg(a, b) for a, b in zip(qt, qe, strict=True)])
    pw, px, py, pz = qt.T[0], -qt.T[1], -qt.T[2], -qt.T[3]
    qw, qx, qy, qz = qe.T
    e = np.stack([pw * qw - px * qx - py * qy - pz * qz,
                  pw * qx + px * qw + py * qz - pz * qy,
                  pw * qy - px * qz + py * qw + pz * qx,
                  pw * qz + px * qy - py * qx + pz * qw], axis=1)
    e = np.where(e[:, :1] < 0.0, -e, e)
    norm = np.sqrt(np.vecdot(e, e))
    if np.any(norm < 1e-12):
        return np.array([attitude_error_deg(a, b) for a, b in zip(qt, qe, strict=True)])
    e = e / norm[:, None]
    vec = np.ascontiguousarray(e[:, 1:])
    sin_half = np.sqrt(np.vecdot(vec, vec))
    small = sin_half < 1e-12
    half = np.array(list(map(math.atan2, np.where(small, 1.0, sin_half).tolist(),
                             e[:, 0].tolist())))
    scale = np.where(small, 2.0, 2.0 * half / np.where(small, 1.0, sin_half))
    rot = np.ascontiguousarray(scale[:, None] * vec)
    return np.array(list(map(math.degrees, np.sqrt(np.vecdot(rot, rot)).tolist())))


def headings(q: ArrayLike) -> FloatArray:
    """Heading (yaw of ZYX Euler angles, rad, from true north) of (N, 4) attitudes ``[w,x,y,z]``."""
    q = np.asarray(q, dtype=float).reshape(-1, 4)
    w, x, y, z = q.T
    return np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def heading_errors_deg(q_true: ArrayLike, q_est: ArrayLike) -> FloatArray:
    """Estimated minus true heading, wrapped to [-180, 180) deg, per sample."""
    diff = headings(q_est) - headings(q_true)
    return np.degrees((diff + math.pi) % (2.0 * math.pi) - math.pi)


def current_errors(current_true: ArrayLike, current_est: ArrayLike) -> FloatArray:
    """Horizontal magnitude (m/s) of the current estimate's error, per sample ((N, 3) NED)."""
    ct = np.asarray(current_true, dtype=float).reshape(-1, 3)
    ce = np.asarray(current_est, dtype=float).reshape(-1, 3)
    return np.linalg.norm(ce[:, :2] - ct[:, :2], axis=1)


def navigation_metrics(t: ArrayLike, x_true: ArrayLike, x_est: ArrayLike,
                       nees: ArrayLike | None = None, *, metrics_from: float = 0.0,
                       current_true: ArrayLike | None = None,
                       current_est: ArrayLike | None = None) -> dict[str, float | None]:
    """Navigation figures of one run (keys :data:`METRIC_KEYS`).

    Parameters
    ----------
    t : (N,) times, s.
    x_true, x_est : (N, 13) true and estimated states.
    nees : optional (N,) NEES values (:attr:`NavigationPipeline.nees_history`).
    metrics_from : start (s) of the window of the RMS and NEES figures; the
        drift figure always covers the whole run (navigation starts at t[0]).
    current_true, current_est : optional (N, 3) true and estimated currents (NED m/s);
        an estimate of NaN means none (a filter without current states).

    Returns
    -------
    dict, JSON-serialisable, ``None`` where undefined:
    ``nav_horizontal_error_pct_distance`` (final horizontal error / horizontal
    distance travelled x 100; None if the vehicle did not move),
    ``nav_horizontal_rms_m``, ``nav_depth_rms_m``, ``nav_attitude_rms_deg``,
    ``nav_heading_rms_deg``, ``nav_nees_mean`` (None without ``nees``) and
    ``current_estimate_rms_mps`` (horizontal error RMS; None without an estimate).
    """
    t = np.asarray(t, dtype=float).reshape(-1)
    xt = np.asarray(x_true, dtype=float)
    xe = np.asarray(x_est, dtype=float)
    shape = (len(t), STATE_SIZE)
    if len(t) == 0 or xt.shape != shape or xe.shape != shape:
        raise ValueError(f"x_true and x_est must be ({len(t)}, 13), got {xt.shape} and {xe.shape}")
    window = t >= metrics_from
    if not np.any(window):
        raise ValueError(f"metrics_from={metrics_from} s is after the last sample {t[-1]} s")
    horizontal = np.linalg.norm(xe[:, NORTH_EAST] - xt[:, NORTH_EAST], axis=1)
    distance = float(np.sum(np.linalg.norm(np.diff(xt[:, NORTH_EAST], axis=0), axis=1)))
    attitude = attitude_errors_deg(xt[window, QUATERNION], xe[window, QUATERNION])
    heading = heading_errors_deg(xt[window, QUATERNION], xe[window, QUATERNION])
    nees_mean = None
    if nees is not None:
        values = np.asarray(nees, dtype=float).reshape(-1)
        if values.shape != t.shape:
            raise ValueError(f"nees must have {len(t)} values, got {values.shape}")
        nees_mean = float(np.mean(values[window]))
    return {
        "nav_horizontal_error_pct_distance":
            100.0 * float(horizontal[-1]) / distance if distance > 0.0 else None,
        "nav_horizontal_rms_m": float(np.sqrt(np.mean(horizontal[window] ** 2))),
        "nav_depth_rms_m": float(np.sqrt(np.mean((xe[window, DEPTH] - xt[window, DEPTH]) ** 2))),
        "nav_attitude_rms_deg": float(np.sqrt(np.mean(attitude ** 2))),
        "nav_heading_rms_deg": float(np.sqrt(np.mean(heading ** 2))),
        "nav_nees_mean": nees_mean,
        "current_estimate_rms_mps": _current_rms(t, window, current_true, current_est),
    }


def _current_rms(t: FloatArray, window: NDArray[np.bool_], current_true: ArrayLike | None,
                 current_est: ArrayLike | None) -> float | None:
    """RMS of the current estimate's horizontal error over the window (None without one)."""
    if current_true is None or current_est is None:
        return None
    errors = current_errors(current_true, current_est)
    if errors.shape != t.shape:
        raise ValueError(f"current_true and current_est must be ({len(t)}, 3)")
    values = errors[window]
    if np.all(np.isnan(values)):
        return None
    if np.any(np.isnan(values)):
        raise ValueError("current_est is NaN at some samples of the window and not at others")
    return float(np.sqrt(np.mean(values ** 2)))


def monte_carlo_nees(nees_runs: ArrayLike, dof: int,
                     probability: float = 0.95) -> dict[str, float]:
    """Monte-Carlo NEES of ``M`` runs and its two-sided chi-square interval.

    ``nees_runs`` (M, N): the NEES of each run at each epoch. The average over
    the runs at one epoch of a consistent filter is ``chi2(M dof) / M``, so it lies
    in ``[chi2_ppf((1 - p) / 2, M dof), chi2_ppf((1 + p) / 2, M dof)] / M`` at a
    fraction ``p`` of the epochs (Bar-Shalom, Li & Kirubarajan 2001, section 5.4.2).
    Returns ``mean`` (of the averaged NEES over the epochs), ``lower``, ``upper``
    and the fractions of the epochs ``inside``, ``above`` and ``below``.
    """
    runs = np.asarray(nees_runs, dtype=float)
    if runs.ndim != 2 or runs.shape[0] < 1 or runs.shape[1] < 1:
        raise ValueError(f"nees_runs must be (runs, epochs), got shape {runs.shape}")
    if not 0.0 < probability < 1.0 or dof < 1:
        raise ValueError(f"need 0 < probability < 1 and dof >= 1, got {probability}, {dof}")
    m = runs.shape[0]
    average = runs.mean(axis=0)
    tail = 0.5 * (1.0 - probability)
    # chdtri(k, q) is the chi-square quantile of upper tail q
    lower = float(chdtri(m * dof, 1.0 - tail)) / m
    upper = float(chdtri(m * dof, tail)) / m
    return {"mean": float(np.mean(average)), "lower": lower, "upper": upper,
            "inside": float(np.mean((average >= lower) & (average <= upper))),
            "above": float(np.mean(average > upper)), "below": float(np.mean(average < lower))}


__all__ = ["DEPTH", "METRIC_KEYS", "NORTH_EAST", "attitude_error_deg", "current_errors",
           "heading_errors_deg", "headings", "monte_carlo_nees", "navigation_metrics"]
