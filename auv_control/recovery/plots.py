"""Plots of one recovery run: the top view (both tracks, the hoop, the detection range) and
the supervisor's timeline (phase, hoop, range)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from auv_control.recovery.offline import PHASES, RecoveryResult
from auv_dynamics import quaternion as quat
from auv_dynamics.hoop import HoopGeometry
from auv_dynamics.state import POSITION, QUATERNION

#: Resolution of the written plots.
DPI = 90


def _pyplot() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _hoop_segment(result: RecoveryResult, geometry: HoopGeometry, k: int) -> np.ndarray:
    """The hoop's horizontal diameter (2, 2: [north, east] ends) at sample ``k``."""
    x = result.auvdh_x[k]
    rot = quat.rotation_matrix(x[QUATERNION])
    centre = x[POSITION] + rot @ np.asarray(geometry.centre)
    n = rot @ np.asarray(geometry.entry_direction)
    across = np.array([-n[1], n[0]]) / max(1e-9, math.hypot(n[0], n[1]))
    return np.array([centre[:2] - geometry.radius_m * across,
                     centre[:2] + geometry.radius_m * across])


def _passage_index(result: RecoveryResult) -> int:
    chosen = next((p for p in result.passages if p.captured),
                  result.passages[-1] if result.passages else None)
    if chosen is None:
        return len(result.t) - 1
    return min(len(result.t) - 1, int(np.searchsorted(result.t, chosen.time)))


def _tracks(ax: Any, result: RecoveryResult, geometry: HoopGeometry, k: int) -> None:
    host, est, auv = result.auvdh_x, result.auvdh_est, result.auv_x
    ax.plot(host[:, 1], host[:, 0], "C0", label="AUVDH")
    ax.plot(est[:, 1], est[:, 0], "C0:", label="AUVDH EKF")
    ax.plot(auv[:, 1], auv[:, 0], "C1", label="AUV")
    if len(result.fixes_ned):
        ax.plot(result.fixes_ned[:, 2], result.fixes_ned[:, 1], ".", color="C2", ms=3,
                label="USBL fixes (NED)")
    seg = _hoop_segment(result, geometry, k)
    ax.plot(seg[:, 1], seg[:, 0], "k-", lw=3, label=f"hoop at t = {result.t[k]:.1f} s")
    for p in result.passages:
        j = min(len(result.t) - 1, int(np.searchsorted(result.t, p.time)))
        ax.plot(auv[j, 1], auv[j, 0], "g*" if p.captured else "rx", ms=10)


def top_view(result: RecoveryResult, geometry: HoopGeometry, path: Path) -> Path:
    """Top view (east right, north up): tracks, fixes, the hoop, the detection range."""
    plt = _pyplot()
    fig, (ax, zoom) = plt.subplots(1, 2, figsize=(13, 6))
    k = _passage_index(result)
    _tracks(ax, result, geometry, k)
    detection = result.metrics.get("detection_range_m", math.nan)
    confirm = next((tr.time for tr in result.timeline if tr.target.value == "align"), None)
    if confirm is not None and math.isfinite(detection):
        j = int(np.searchsorted(result.t, confirm))
        a = np.linspace(0.0, 2 * math.pi, 200)
        c = result.auvdh_x[j, 0:2]
        ax.plot(c[1] + detection * np.sin(a), c[0] + detection * np.cos(a), "C7--", lw=0.8,
                label=f"detection range {detection:.0f} m")
    ax.set_aspect("equal")
    ax.set_xlabel("east [m]")
    ax.set_ylabel("north [m]")
    ax.legend(fontsize=8, loc="best")
    verdict = "captured" if result.metrics.get("captured") else result.metrics.get("failure", "")
    ax.set_title(f"{result.drawn.case.name}, current {result.drawn.case.current_speed:.1f} m/s: "
                 f"{verdict}")
    _tracks(zoom, result, geometry, k)
    centre = _hoop_segment(result, geometry, k).mean(axis=0)
    zoom.set_xlim(centre[1] - 4, centre[1] + 4)
    zoom.set_ylim(centre[0] - 4, centre[0] + 4)
    zoom.set_aspect("equal")
    zoom.set_xlabel("east [m]")
    zoom.set_title("at the hoop")
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    return path


def timeline(result: RecoveryResult, geometry: HoopGeometry, path: Path) -> Path:
    """The supervisor's phase, the hoop's deploy fraction and the AUV's range over time."""
    plt = _pyplot()
    fig, axes = plt.subplots(3, 1, figsize=(10, 7), sharex=True)
    axes[0].step(result.t, result.phase, where="post")
    axes[0].set_yticks(range(len(PHASES)), [p.value for p in PHASES], fontsize=8)
    axes[0].set_ylabel("phase")
    axes[1].plot(result.t, result.hoop_fraction)
    axes[1].set_ylabel("hoop deployed")
    rot = np.array([quat.rotation_matrix(q) for q in result.auvdh_x[:, 3:7]])
    centre = result.auvdh_x[:, 0:3] + rot @ np.asarray(geometry.centre)
    axes[2].plot(result.t, np.linalg.norm(result.auv_x[:, 0:3] - centre, axis=1))
    axes[2].set_yscale("log")
    axes[2].set_ylabel("AUV to hoop [m]")
    axes[2].set_xlabel("t [s]")
    for tr in result.timeline:
        for ax in axes:
            ax.axvline(tr.time, color="C7", lw=0.6, ls="--")
        axes[0].annotate(tr.target.value, (tr.time, PHASES.index(tr.target)), fontsize=7,
                         xytext=(3, 3), textcoords="offset points")
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    return path


def write_plots(result: RecoveryResult, geometry: HoopGeometry, directory: Path
                ) -> list[Path]:
    """Both plots as PNG files in ``directory``."""
    directory.mkdir(parents=True, exist_ok=True)
    return [top_view(result, geometry, directory / "top_view.png"),
            timeline(result, geometry, directory / "timeline.png")]
