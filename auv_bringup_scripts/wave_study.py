"""The AUVDH on paper 001's step in irregular waves, a sea current and the tether (offline).

``python -m auv_bringup_scripts.wave_study [--out DIR]`` prints two tables and
writes a figure:

* control: the step of paper 001 (dive from the surface to ``depth`` and turn to
  45 deg, ``auv_control.trajectories`` ``step``), then a hold at depth, for the
  SMC and the NFTSMC at 5 m and 20 m, calm (sea state 0, the reference) and in
  sea states 3 and 4 (JONSWAP, towards 30 deg, seed 1), with a 0.5 m/s
  northward current and the surrogate tether
  anchored 20 m astern (as ``step_waves.yaml``), fed back with the ground truth.
  Scored over the hold: position RMS, max roll and pitch, thrust RMS (over all
  thrusters); the position RMS of the whole run too;
* navigation: the EKF's depth error at 5 m in sea state 4 when the pressure
  sensor feels the wave's dynamic pressure, for the filter as shipped and with
  EKF parameter overrides or a larger declared pressure noise, replayed on the
  true motion of a run of the control table (same sensors, same seed, so only the
  filter differs), and the closed loop fed by the shipped filter;
* the figure: elevation above the vehicle, heave (depth) and position error
  against time.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import sys
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from auv_control.closed_loop import RunResult, SimConfig, make_tether, run, wave_field_of
from auv_control.ekf import ErrorStateEkf
from auv_control.trajectories import make_trajectory
from auv_dynamics import quaternion as quat
from auv_dynamics.model import FossenModel
from auv_dynamics.sensors import (
    DvlMeasurement,
    ImuMeasurement,
    PositionFixMeasurement,
    PressureMeasurement,
    SensorSuite,
)
from auv_dynamics.state import LINEAR_VELOCITY, POSITION, QUATERNION
from auv_dynamics.vehicle import GRAVITY, load_vehicle
from auv_dynamics.wave_forcing import WaveForcing, WavePressureSensors
from auv_dynamics.waves import sea_state

VEHICLE = "auvdh"
CONTROLLERS = ("smc", "nftsmc")
DEPTHS = (5.0, 20.0)  #: m
SEA_STATES = (0, 3, 4)  #: 0: calm, the same run without waves
WAVE_DIRECTION_DEG = 30.0  #: deg, the waves travel towards it, clockwise from north
WAVE_SEED = 1
CURRENT_NED = (0.5, 0.0, 0.0)  #: m/s
TETHER_ANCHOR_NED = (-20.0, 0.0, 0.0)  #: m, the surface end, 20 m astern of the start
HOLD_S = 60.0  #: s at depth after the step
#: Targets of issue 17 (sea state 4): position RMS by depth, max roll and pitch, EKF depth RMS.
POSITION_RMS_TARGET_M = {5.0: 0.5, 20.0: 0.1}
ATTITUDE_TARGET_DEG = 10.0
EKF_DEPTH_TARGET_M = 0.2
#: EKF variants of the navigation table: label -> (EkfParams overrides, declared depth std m).
EKF_VARIANTS: dict[str, tuple[dict[str, float], float | None]] = {
    "shipped filter": ({}, None),
    "depth_bias_random_walk 0.03 m/sqrt(s)": ({"depth_bias_random_walk": 0.03}, None),
    "depth_bias_random_walk 0.1 m/sqrt(s)": ({"depth_bias_random_walk": 0.1}, None),
    "pressure std 0.1 m": ({}, 0.1),
    "pressure std 0.3 m (wave RMS at 5 m)": ({}, 0.3),
    "pressure std 0.5 m": ({}, 0.5),
    "pressure_noise_std_m 0.2 m": ({"pressure_noise_std_m": 0.2}, None),
    "pressure_noise_std_m 0.3 m": ({"pressure_noise_std_m": 0.3}, None),
}
#: The EKF's depth floor the wave scenarios set (``step_waves.yaml``): 5 m in sea state 4.
PRESSURE_NOISE_STD_M = 0.3

Progress = Callable[[str], None]


def _log(message: str) -> None:
    print(f"[wave-study {time.strftime('%H:%M:%S')}] {message}", file=sys.stderr, flush=True)


def wave_spec(state: int) -> str:
    """The ``--waves`` text of a sea state of the study."""
    return f"sea_state={state},direction={WAVE_DIRECTION_DEG:g},seed={WAVE_SEED}"


def step_duration(depth: float) -> float:
    """Length (s) of paper 001's step to ``depth`` (the trajectory's own timing)."""
    return float(make_trajectory("step", load_vehicle(VEHICLE), depth=depth).duration)


@dataclass(frozen=True)
class WaveCase:
    """One run of the control table."""

    controller: str
    depth: float  #: m
    sea_state: int

    def config(self, *, hold_s: float = HOLD_S, rate: float = 100.0,
               nav: str = "ground_truth", seed: int = 0) -> SimConfig:
        """The offline run: step, then ``hold_s`` at depth, scored over the hold."""
        settle = step_duration(self.depth)
        return SimConfig(vehicle=VEHICLE, controller=self.controller, scenario="step",
                         scenario_params={"depth": self.depth}, duration=settle + hold_s,
                         rate=rate, seed=seed, current_ned=CURRENT_NED, tether="surrogate",
                         tether_anchor_ned=TETHER_ANCHOR_NED, waves=wave_spec(self.sea_state),
                         nav=nav, metrics_from=settle)


@dataclass
class WaveStudy:
    """The control table's rows and runs, and the navigation table's rows."""

    rows: list[dict[str, Any]] = field(default_factory=list)
    runs: dict[WaveCase, RunResult] = field(default_factory=dict)
    ekf_rows: list[dict[str, Any]] = field(default_factory=list)


def elevation_above(result: RunResult) -> np.ndarray:
    """Surface elevation (m) above the vehicle at every sample of a run."""
    wave_field = wave_field_of(result.config)
    if wave_field is None:
        return np.zeros(len(result.t))
    return np.asarray(wave_field.elevation(result.t, result.x[:, 0], result.x[:, 1]))


def case_row(case: WaveCase, result: RunResult) -> dict[str, Any]:
    """The control table's figures of one run."""
    m = result.metrics
    window = result.t >= result.config.metrics_from
    error = np.linalg.norm(result.x[:, 0:3] - result.x_ref[:, 0:3], axis=1)
    thrusts = result.thrusts[window]
    hs, tp = sea_state(case.sea_state)
    rms_target = POSITION_RMS_TARGET_M.get(case.depth) if case.sea_state == 4 else None
    attitude = max(m["max_abs_roll_deg"], m["max_abs_pitch_deg"])
    return {
        "controller": case.controller, "depth_m": case.depth, "sea_state": case.sea_state,
        "hs_m": hs, "tp_s": tp if hs > 0.0 else None,
        "position_rms_m": m["position_rms_m"],
        "position_rms_whole_run_m": float(np.sqrt(np.mean(error ** 2))),
        "max_abs_roll_deg": m["max_abs_roll_deg"], "max_abs_pitch_deg": m["max_abs_pitch_deg"],
        "thrust_rms_n": float(np.sqrt(np.mean(thrusts ** 2))) if thrusts.size else 0.0,
        "elevation_rms_m": float(np.std(elevation_above(result)[window])),
        "position_target_m": rms_target,
        "meets_targets": None if rms_target is None else bool(
            m["position_rms_m"] < rms_target and attitude < ATTITUDE_TARGET_DEG),
    }


def run_control_table(*, controllers: Sequence[str] = CONTROLLERS,
                      depths: Sequence[float] = DEPTHS, sea_states: Sequence[int] = SEA_STATES,
                      hold_s: float = HOLD_S, rate: float = 100.0,
                      progress: Progress | None = _log) -> WaveStudy:
    """Run every case of the control table (offline, ground-truth feedback)."""
    study = WaveStudy()
    for depth in depths:
        for state in sea_states:
            for controller in controllers:
                case = WaveCase(controller, float(depth), int(state))
                if progress is not None:
                    progress(f"{controller} at {depth:g} m in sea state {state}")
                result = run(case.config(hold_s=hold_s, rate=rate))
                study.runs[case] = result
                study.rows.append(case_row(case, result))
    return study


# ----------------------------------------------------------------- navigation
def _true_accelerations(result: RunResult, forcing: WaveForcing) -> np.ndarray:
    """Body accelerations ``nu_dot`` of the recorded run (what its IMU felt), (N, 6)."""
    config = result.config
    vehicle = load_vehicle(VEHICLE)
    model = FossenModel(vehicle)
    current = np.asarray(config.current_ned, dtype=float)
    tether = make_tether(config, vehicle, result.x[0], current)
    out = np.empty((len(result.t), 6))
    for k, (t, x, tau) in enumerate(zip(result.t, result.x, result.tau_achieved, strict=True)):
        other = None if tether is None else tether.wrench(x)
        out[k] = model.derivative(x, tau, current, forcing.wrench(t, x, current, plus=other))[7:13]
    return out


def replay_depth_error(result: RunResult, *, overrides: Mapping[str, Any] | None = None,
                       pressure_std_m: float | None = None, seed: int = 0,
                       nu_dot: np.ndarray | None = None,
                       dynamic_pressure: bool = True) -> dict[str, Any]:
    """The EKF's depth error on the true motion of ``result``, its sensors in the same waves.

    The filter starts at the true state; ``overrides`` go to
    :class:`~auv_control.ekf.ErrorStateEkf`; ``pressure_std_m`` declares that
    noise (m of water) on every pressure sample instead of the sensor's own;
    ``dynamic_pressure=False`` leaves the wave out of the pressure (the same
    motion, a sensor that would not feel it). Returns the depth RMS over the
    run's scored window and the depth samples fused and rejected by the gate.
    """
    vehicle = load_vehicle(VEHICLE)
    forcing = WaveForcing(vehicle, wave_field_of(result.config))
    if nu_dot is None:
        nu_dot = _true_accelerations(result, forcing)
    suite = SensorSuite(vehicle, seed=seed)
    sensors = WavePressureSensors(suite, forcing) if dynamic_pressure else suite
    ekf = ErrorStateEkf(vehicle, **dict(overrides or {}))
    x0 = result.x[0]
    ekf.initialize(float(result.t[0]), x0[POSITION], x0[QUATERNION],
                   quat.rotate(x0[QUATERNION], x0[LINEAR_VELOCITY]))
    rho_g = vehicle.water_density * GRAVITY
    depth = np.empty(len(result.t))
    current = np.asarray(result.config.current_ned, dtype=float)
    for k, (t, x) in enumerate(zip(result.t, result.x, strict=True)):
        for m in sensors.measure(float(t), x, nu_dot[k], current_ned=current):
            if isinstance(m, ImuMeasurement):
                ekf.predict(m)
            elif isinstance(m, DvlMeasurement):
                ekf.update_dvl(m)
            elif isinstance(m, PressureMeasurement):
                if pressure_std_m is not None:
                    m = dataclasses.replace(m, variance=(pressure_std_m * rho_g) ** 2)
                ekf.update_depth(m)
            elif not isinstance(m, PositionFixMeasurement):
                ekf.fuse(m)  # compass, water track, altimeter (not fused: no seabed known)
        depth[k] = ekf.state()[2]
    window = result.t >= result.config.metrics_from
    counters = ekf.counters()
    return {"nav_depth_rms_m": float(np.sqrt(np.mean((depth - result.x[:, 2])[window] ** 2))),
            "depth_samples": counters["depth"] + counters["depth_rejected"],
            "depth_rejected": counters["depth_rejected"]}


def wave_depth_rms(result: RunResult) -> float:
    """RMS (m of water) of the dynamic pressure at the pressure port over the scored window."""
    vehicle = load_vehicle(VEHICLE)
    forcing = WaveForcing(vehicle, wave_field_of(result.config))
    window = np.flatnonzero(result.t >= result.config.metrics_from)
    p_d = [forcing.dynamic_pressure(float(result.t[k]), result.x[k]) for k in window[::5]]
    return float(np.sqrt(np.mean(np.square(p_d)))) / (vehicle.water_density * GRAVITY)


def run_ekf_table(truth: RunResult, *, variants: Mapping[str, tuple[dict[str, float],
                                                                      float | None]] = EKF_VARIANTS,
                  closed_loop: bool = True, progress: Progress | None = _log
                  ) -> list[dict[str, Any]]:
    """The navigation table on the motion of ``truth`` (a run of the control table).

    With ``closed_loop`` one more row: the same case with the controller fed by the
    shipped filter (``nav="ekf"``), scored by the offline runner.
    """
    forcing = WaveForcing(load_vehicle(VEHICLE), wave_field_of(truth.config))
    nu_dot = _true_accelerations(truth, forcing)
    rows = [{"filter": "(dynamic pressure at the port, RMS)", "nav_depth_rms_m":
             wave_depth_rms(truth), "depth_samples": None, "depth_rejected": None},
            {"filter": "shipped filter, pressure without the dynamic pressure",
             **replay_depth_error(truth, nu_dot=nu_dot, dynamic_pressure=False)}]
    for label, (overrides, std) in variants.items():
        if progress is not None:
            progress(f"EKF replay: {label}")
        rows.append({"filter": label, **replay_depth_error(truth, overrides=overrides,
                                                           pressure_std_m=std, nu_dot=nu_dot)})
    if closed_loop:
        for label, ekf in (("shipped filter, in the loop (nav=ekf)", None),
                           (f"pressure_noise_std_m {PRESSURE_NOISE_STD_M:g} m, in the loop "
                            f"(nav=ekf, the scenario's)",
                            {"pressure_noise_std_m": PRESSURE_NOISE_STD_M})):
            if progress is not None:
                progress(f"closed loop: {label}")
            result = run(dataclasses.replace(truth.config, nav="ekf", ekf=ekf))
            rows.append({"filter": label, "nav_depth_rms_m": result.metrics["nav_depth_rms_m"],
                         "depth_samples": None, "depth_rejected": None,
                         "position_rms_m": result.metrics["position_rms_m"]})
    return rows


# ----------------------------------------------------------------- output
def _cell(value: Any, digits: int = 3) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return f"{value:.{digits}f}" if digits else f"{value:g}"
    return str(value)


#: ``(key, header, decimals)`` of the tables' columns.
CONTROL_COLUMNS = (
    ("controller", "controller", 0), ("depth_m", "depth m", 0), ("sea_state", "sea state", 0),
    ("hs_m", "Hs m", 2), ("tp_s", "Tp s", 1), ("position_rms_m", "position RMS m (hold)", 3),
    ("position_rms_whole_run_m", "position RMS m (whole run)", 3),
    ("max_abs_roll_deg", "max roll deg", 1), ("max_abs_pitch_deg", "max pitch deg", 1),
    ("thrust_rms_n", "thrust RMS N", 1), ("elevation_rms_m", "elevation RMS m", 2),
    ("meets_targets", "targets met", 0))
EKF_COLUMNS = (("filter", "EKF", 0), ("nav_depth_rms_m", "depth RMS m", 3),
               ("depth_samples", "depth samples", 0),
               ("depth_rejected", "rejected by the gate", 0),
               ("position_rms_m", "position RMS m", 3))


def markdown_table(rows: Sequence[Mapping[str, Any]],
                   columns: Sequence[tuple[str, str, int]] = CONTROL_COLUMNS) -> str:
    """A Markdown table of ``rows`` with the given ``(key, header, decimals)`` columns."""
    lines = ["| " + " | ".join(c[1] for c in columns) + " |",
             "|" + "---|" * len(columns)]
    for row in rows:
        lines.append("| " + " | ".join(_cell(row.get(key), digits)
                                       for key, _, digits in columns) + " |")
    return "\n".join(lines)


def plot_study(study: WaveStudy, path: str | Path) -> Path:
    """Elevation above the vehicle, heave and position error against time, a column per depth."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    depths = sorted({c.depth for c in study.runs})
    fig, axes = plt.subplots(3, len(depths), figsize=(6 * len(depths), 7.5), sharex="col",
                             squeeze=False)
    styles = {0: "--", 3: ":", 4: "-"}
    for col, depth in enumerate(depths):
        cases = sorted((c for c in study.runs if c.depth == depth),
                       key=lambda c: (c.sea_state, c.controller))
        for case in cases:
            r = study.runs[case]
            label = f"{case.controller}, sea state {case.sea_state}"
            style = styles.get(case.sea_state, "--")
            axes[0, col].plot(r.t, elevation_above(r), style, lw=0.8, label=label)
            axes[1, col].plot(r.t, r.x[:, 2], style, lw=0.9, label=label)
            axes[2, col].plot(r.t, np.linalg.norm(r.x[:, 0:3] - r.x_ref[:, 0:3], axis=1),
                              style, lw=0.9, label=label)
        if cases:
            r = study.runs[cases[0]]
            axes[1, col].plot(r.t, r.x_ref[:, 2], "k--", lw=0.8, label="desired")
            for row in range(3):
                axes[row, col].axvline(r.config.metrics_from, color="0.6", lw=0.6)
        axes[0, col].set_title(f"step to {depth:g} m, 0.5 m/s current, tether")
        axes[0, col].set_ylabel("elevation above m")
        axes[1, col].set_ylabel("depth m")
        axes[1, col].invert_yaxis()
        axes[2, col].set_ylabel("position error m")
        axes[2, col].set_xlabel("time s (grey line: start of the hold)")
        axes[2, col].legend(fontsize=7)
    fig.suptitle("auvdh on paper 001's step in irregular waves (JONSWAP, towards 30 deg)")
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def run_study(*, hold_s: float = HOLD_S, rate: float = 100.0, ekf: bool = True,
              progress: Progress | None = _log) -> WaveStudy:
    """The control table, and the navigation table on its SMC run at 5 m in sea state 4."""
    study = run_control_table(hold_s=hold_s, rate=rate, progress=progress)
    truth = study.runs.get(WaveCase("smc", 5.0, 4))
    if ekf and truth is not None:
        study.ekf_rows = run_ekf_table(truth, progress=progress)
    return study


def main(argv: Sequence[str] | None = None) -> int:
    """Run the study, print its tables (Markdown) and write the figure."""
    parser = argparse.ArgumentParser(prog="python -m auv_bringup_scripts.wave_study",
                                     description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("runs/wave_study"),
                        help="directory of the figure (default runs/wave_study)")
    parser.add_argument("--hold", type=float, default=HOLD_S, metavar="S",
                        help=f"seconds at depth after the step (default {HOLD_S:g})")
    parser.add_argument("--no-ekf", action="store_true", help="leave out the navigation table")
    args = parser.parse_args(argv)
    if not (math.isfinite(args.hold) and args.hold > 0.0):
        parser.error(f"--hold must be a positive number of seconds, got {args.hold}")
    study = run_study(hold_s=args.hold, ekf=not args.no_ekf)
    print(markdown_table(study.rows))
    if study.ekf_rows:
        print()
        print(markdown_table(study.ekf_rows, EKF_COLUMNS))
    path = plot_study(study, args.out / "waves_step_auvdh.png")
    print(f"\nfigure: {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
