"""Navigation study: the AUVDH's dead reckoning over an hour and its estimate of a turning current.

Offline (no ROS), on :mod:`auv_control.navigation`:

* **lawnmower**: a one-hour survey (14 legs of 200 m, 20 m apart, 10 m deep,
  0.75 m/s) steered on ground truth, then the EKF replayed on that truth with the
  vehicle file's sensors at their rates (IMU 100 Hz, DVL, pressure, compass,
  water track; no position fix), once with the compass and once without it.
  Heading RMS and the horizontal drift as a percentage of the distance travelled
  against the targets of 1 deg and 0.2 %.
* **turning current**: a 0.5 m/s current that turns by 90 deg over 10 minutes
  while the vehicle runs the same survey steered on the EKF's estimate; the
  filter's current states (DVL water track) against the true current, scored
  after the first 60 s against 0.05 m/s RMS.

``python -m auv_bringup_scripts.navigation_study`` prints the tables and the wall
time and writes both figures; ``auv-reproduce`` runs it for ``docs/results.md``.
"""

from __future__ import annotations

import argparse
import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from auv_control.nav_metrics import NORTH_EAST, current_errors, heading_errors_deg
from auv_control.navigation import (
    NavigationPipeline,
    SurveyPlan,
    SurveyRun,
    navigation_metrics,
    replay_navigation,
    simulate_survey,
)
from auv_dynamics.current import CurrentModel
from auv_dynamics.model import QUATERNION
from auv_dynamics.sensors import MagnetometerMeasurement, Measurement
from auv_dynamics.vehicle import load_vehicle

FloatArray = NDArray[np.float64]
Progress = Callable[[str], None]

VEHICLE = "auvdh"
#: The survey: 14 legs of 200 m (about 3 km of track, more than an hour at 0.75 m/s).
PLAN = SurveyPlan(legs=14, leg_length=200.0, spacing=20.0, depth=10.0, speed=0.75)
LAWNMOWER_DURATION = 3600.0  #: s
DT = 0.01  #: s, the IMU's period (the EKF predicts at every sample)
SEED = 0
#: The turning current: 0.5 m/s from the north, turning 90 deg clockwise over 600 s.
CURRENT_NED = (0.5, 0.0, 0.0)
TURN_DEG = 90.0
TURN_DURATION = 600.0  #: s
CURRENT_DURATION = 720.0  #: s (the turn and two steady minutes)
CURRENT_SCORED_FROM = 60.0  #: s, the estimate is scored after its first minute
#: Targets of the navigation issue.
HEADING_TARGET_DEG = 1.0
DRIFT_TARGET_PCT = 0.2
CURRENT_TARGET_MPS = 0.05
#: File names of the two figures.
LAWNMOWER_FIGURE = "navigation_lawnmower_auvdh.png"
CURRENT_FIGURE = "navigation_current_auvdh.png"
#: The lawnmower's variants: label -> keep the compass.
VARIANTS = {"with compass": True, "without compass": False}

LAWNMOWER_COLUMNS = ("variant", "duration_s", "distance_m", "heading_rms_deg",
                     "final_horizontal_error_m", "drift_pct_distance", "horizontal_rms_m",
                     "nees_mean", "nees_dof", "meets_targets")
CURRENT_COLUMNS = ("case", "duration_s", "current_rms_mps", "current_max_error_mps",
                   "heading_rms_deg", "nees_mean", "nees_dof", "meets_target")


@dataclass
class NavigationStudy:
    """The study's tables, the arrays of its figures and the wall time of each part."""

    lawnmower_rows: list[dict[str, Any]]
    current_rows: list[dict[str, Any]]
    lawnmower: SurveyRun
    estimates: dict[str, FloatArray]  #: variant -> (N, 13) estimated states
    current_run: SurveyRun
    current_est: FloatArray  #: (N, 3) the filter's current, NED m/s
    wall_s: dict[str, float] = field(default_factory=dict)


def _without_compass(_t: float, measurements: list[Measurement]) -> list[Measurement]:
    return [m for m in measurements if not isinstance(m, MagnetometerMeasurement)]


def lawnmower_row(label: str, truth: SurveyRun, x_est: FloatArray, nees: FloatArray | None,
                  nees_dof: int) -> dict[str, Any]:
    """One lawnmower row: heading RMS, drift as % of the distance travelled, NEES (None
    without ``nees``)."""
    m = navigation_metrics(truth.t, truth.x_true, x_est, nees)
    distance = float(np.sum(np.linalg.norm(np.diff(truth.x_true[:, NORTH_EAST], axis=0),
                                           axis=1)))
    final = float(np.linalg.norm(x_est[-1, NORTH_EAST] - truth.x_true[-1, NORTH_EAST]))
    heading, drift = m["nav_heading_rms_deg"], m["nav_horizontal_error_pct_distance"]
    return {"variant": label, "duration_s": float(truth.t[-1]), "distance_m": distance,
            "heading_rms_deg": heading, "final_horizontal_error_m": final,
            "drift_pct_distance": drift, "horizontal_rms_m": m["nav_horizontal_rms_m"],
            "nees_mean": m["nav_nees_mean"], "nees_dof": nees_dof,
            "meets_targets": bool(heading < HEADING_TARGET_DEG and drift < DRIFT_TARGET_PCT)}


def run_lawnmower(*, duration: float = LAWNMOWER_DURATION, seed: int = SEED,
                  variants: Mapping[str, bool] = VARIANTS, progress: Progress | None = None,
                  nees: bool = True
                  ) -> tuple[SurveyRun, dict[str, FloatArray], list[dict[str, Any]], float]:
    """The survey on ground truth and the EKF replayed on it per variant; (truth, estimates,
    rows, wall seconds). ``nees=False`` leaves the NEES out (a quarter of a replay's time;
    the heading and drift figures are the same)."""
    vehicle = load_vehicle(VEHICLE)
    start = time.perf_counter()
    truth = simulate_survey(vehicle, PLAN, duration=duration, dt=DT)
    estimates, rows = {}, []
    for label, compass in variants.items():
        if progress is not None:
            progress(f"lawnmower {duration:g} s, {label}")
        nav = NavigationPipeline(vehicle, seed=seed)
        x_est, nees_values, _ = replay_navigation(
            truth, nav, edit=None if compass else _without_compass, record_nees=nees)
        estimates[label] = x_est
        rows.append(lawnmower_row(label, truth, x_est, nees_values if nees else None,
                                  nav.nees_dof))
    return truth, estimates, rows, time.perf_counter() - start


def turning_current(speed_ned: Sequence[float] = CURRENT_NED) -> CurrentModel:
    """The study's current: ``speed_ned`` turning by :data:`TURN_DEG` over the turn's time."""
    return CurrentModel(mean_ned=np.asarray(speed_ned, dtype=float), turn_deg=TURN_DEG,
                        turn_duration=TURN_DURATION)


def run_current(*, duration: float = CURRENT_DURATION, seed: int = SEED,
                scored_from: float = CURRENT_SCORED_FROM, progress: Progress | None = None
                ) -> tuple[SurveyRun, FloatArray, dict[str, Any], float]:
    """The survey steered on the EKF in the turning current; (run, current estimates, row,
    wall seconds)."""
    if progress is not None:
        progress(f"turning current {duration:g} s")
    vehicle = load_vehicle(VEHICLE)
    start = time.perf_counter()
    nav = NavigationPipeline(vehicle, seed=seed)
    run = simulate_survey(vehicle, PLAN, duration=duration, dt=DT, navigation=nav,
                          current_ned=turning_current().mean_at)
    current_est = np.array(nav.current_history)
    window = run.t >= scored_from
    errors = current_errors(run.current, current_est)[window]
    m = navigation_metrics(run.t, run.x_true, run.x_nav, run.nees, metrics_from=scored_from,
                           current_true=run.current, current_est=current_est)
    rms = m["current_estimate_rms_mps"]
    row = {"case": f"{np.linalg.norm(CURRENT_NED):g} m/s turning {TURN_DEG:g} deg in "
                   f"{TURN_DURATION:g} s", "duration_s": float(run.t[-1]),
           "current_rms_mps": rms, "current_max_error_mps": float(np.max(errors)),
           "heading_rms_deg": m["nav_heading_rms_deg"], "nees_mean": m["nav_nees_mean"],
           "nees_dof": nav.nees_dof, "meets_target": bool(rms < CURRENT_TARGET_MPS)}
    return run, current_est, row, time.perf_counter() - start


def run_study(*, lawnmower_duration: float = LAWNMOWER_DURATION,
              current_duration: float = CURRENT_DURATION, seed: int = SEED,
              progress: Progress | None = None) -> NavigationStudy:
    """Both parts of the study (module docstring)."""
    truth, estimates, rows, wall_a = run_lawnmower(duration=lawnmower_duration, seed=seed,
                                                   progress=progress)
    run, current_est, row, wall_b = run_current(duration=current_duration, seed=seed,
                                                scored_from=min(CURRENT_SCORED_FROM,
                                                                0.5 * current_duration),
                                                progress=progress)
    return NavigationStudy(rows, [row], truth, estimates, run, current_est,
                           {"lawnmower": wall_a, "current": wall_b})


# ------------------------------------------------------------------ output
def _cell(value: Any) -> str:
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return f"{value:.4g}" if math.isfinite(value) else "-"
    return "-" if value is None else str(value)


def markdown_table(rows: Sequence[Mapping[str, Any]], columns: Sequence[str]) -> str:
    """A markdown table of ``rows`` with ``columns``."""
    lines = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    lines += ["| " + " | ".join(_cell(r.get(c)) for c in columns) + " |" for r in rows]
    return "\n".join(lines)


def plot_lawnmower(study: NavigationStudy, path: str | Path) -> Path:
    """Track, heading error and horizontal error against time, per variant."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    truth = study.lawnmower
    t_min = truth.t / 60.0
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.5))
    axes[0].plot(truth.x_true[:, 1], truth.x_true[:, 0], color="0.3", lw=2.0, label="true")
    for label, x_est in study.estimates.items():
        axes[0].plot(x_est[:, 1], x_est[:, 0], lw=0.8, label=label)
        heading = heading_errors_deg(truth.x_true[:, QUATERNION], x_est[:, QUATERNION])
        axes[1].plot(t_min, heading, lw=0.8, label=label)
        error = np.linalg.norm(x_est[:, NORTH_EAST] - truth.x_true[:, NORTH_EAST], axis=1)
        axes[2].plot(t_min, error, lw=0.8, label=label)
    axes[0].set(xlabel="east [m]", ylabel="north [m]", title="lawnmower, no position fix")
    axes[0].set_aspect("equal", adjustable="datalim")
    axes[1].set(xlabel="time [min]", ylabel="heading error [deg]", title="heading")
    axes[2].set(xlabel="time [min]", ylabel="horizontal error [m]", title="horizontal drift")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8, loc="upper left")
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def plot_current(study: NavigationStudy, path: str | Path) -> Path:
    """True and estimated current (north, east) and the estimate's error against time."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    run, est = study.current_run, study.current_est
    t = run.t / 60.0
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.5))
    for j, name in enumerate(("north", "east")):
        axes[0].plot(t, run.current[:, j], color="0.6", lw=3.0, label=f"true {name}")
        axes[0].plot(t, est[:, j], lw=0.8, label=f"EKF {name}")
    axes[0].set(xlabel="time [min]", ylabel="current [m/s]",
                title="current turning 90 deg over 10 min")
    axes[1].plot(t, current_errors(run.current, est), lw=0.8)
    axes[1].axhline(CURRENT_TARGET_MPS, color="r", lw=0.8, ls=":", label="0.05 m/s")
    axes[1].set(xlabel="time [min]", ylabel="|error| [m/s]", title="current estimate error",
                yscale="log")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8, loc="upper right")
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def main(argv: Sequence[str] | None = None) -> int:
    """Run the study, print its tables and wall time, write its figures."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--lawnmower-duration", type=float, default=LAWNMOWER_DURATION)
    parser.add_argument("--current-duration", type=float, default=CURRENT_DURATION)
    parser.add_argument("--seed", type=int, default=SEED)
    parser.add_argument("--figures", type=Path, default=Path("."))
    args = parser.parse_args(argv)
    study = run_study(lawnmower_duration=args.lawnmower_duration,
                      current_duration=args.current_duration, seed=args.seed,
                      progress=lambda text: print(text, flush=True))
    print(markdown_table(study.lawnmower_rows, LAWNMOWER_COLUMNS))
    print(markdown_table(study.current_rows, CURRENT_COLUMNS))
    print("wall time: " + ", ".join(f"{k} {v:.1f} s" for k, v in study.wall_s.items()))
    args.figures.mkdir(parents=True, exist_ok=True)
    plot_lawnmower(study, args.figures / LAWNMOWER_FIGURE)
    plot_current(study, args.figures / CURRENT_FIGURE)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
