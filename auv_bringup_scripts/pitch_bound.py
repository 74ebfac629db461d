"""How little the AUVDH can pitch in a sea state, whatever its controller does (offline).

``python -m auv_bringup_scripts.pitch_bound [--sea-state 4] [--depth 5] [--bg 0.15 0.3 ...]``

A lower bound on the largest pitch, from the linearised pitch equation
(Fossen 2021, eq. 7.16 restricted to pitch, small angles)::

    J theta'' + d theta' + K theta = M_w(t) + M_c(t),   |M_c| <= M_max

``J = I_yy + M_A[q, q]`` (rigid-body inertia about the body origin plus added
inertia), ``K = W BG`` (the restoring stiffness ``W (z_g - z_b)``, weight W),
``d`` the linear pitch damping plus the quadratic one at the largest pitch rate
of the run (so the model is at least as damped as the vehicle over the run), and
``M_max`` the largest pitch moment the thrusters give (``sum |B_pitch,i|
f_max,i``, the allocator's capacity). ``M_w`` is the wave pitch moment
(:mod:`auv_dynamics.wave_loads`: Froude-Krylov, added mass on the fluid
acceleration, the Munk and damping moments of the relative velocity) along the
path of a closed-loop run of the wave study, evaluated level (roll, pitch and
their rates zeroed): what the waves push on a vehicle that holds its attitude.

With ``h`` the impulse response of the left-hand side, the pitch is ``h * M_w +
h * M_c`` and ``|h * M_c| <= M_max ||h||_1`` (Young's inequality), so every
controller within the thrusters' reach leaves at least::

    max_t |theta(t)| >= max_t |(h * M_w)(t)| - M_max ||h||_1

The bound is printed for the shipped metacentric height and for others (a
design change: ballast lower in the frame), so one sees what the vehicle would
need to keep its pitch under the target.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import sys
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy import signal

from auv_bringup_scripts.wave_study import CURRENT_NED, HOLD_S, WaveCase
from auv_control.closed_loop import RunResult, run, wave_field_of
from auv_dynamics import quaternion as quat
from auv_dynamics.state import QUATERNION
from auv_dynamics.vehicle import Vehicle, load_vehicle
from auv_dynamics.wave_forcing import WaveForcing
from auv_thrusters.configuration import configuration_matrix

PITCH = 4  #: index of pitch (M, q) in a body wrench / velocity
TARGET_DEG = 10.0  #: issue target: max roll and pitch in sea state 4


@dataclass(frozen=True)
class PitchModel:
    """The linearised pitch equation of a vehicle and what its thrusters can oppose."""

    inertia: float  #: J, kg m^2
    damping: float  #: d, N m s/rad
    stiffness: float  #: K = W BG, N m/rad
    max_moment: float  #: M_max, N m

    def impulse_response(self, dt: float, duration: float) -> np.ndarray:
        """``h`` sampled every ``dt`` s (rad per N m s) over ``duration`` s."""
        system = signal.lti([1.0], [self.inertia, self.damping, self.stiffness])
        t = np.arange(0.0, duration, dt)
        return signal.impulse(system, T=t)[1]

    def pitch_bound(self, moment: np.ndarray, dt: float) -> tuple[float, float]:
        """``(max |h * M_w|, lower bound on max |theta|)``, rad, for a moment sampled at dt."""
        poles = np.roots([self.inertia, self.damping, self.stiffness])
        settle = 10.0 / max(float(np.min(-poles.real)), 1e-3)  # e^-10 of the slowest mode
        h = self.impulse_response(dt, min(settle, len(moment) * dt))
        free = np.convolve(moment, h)[: len(moment)] * dt
        reach = self.max_moment * float(np.sum(np.abs(h)) * dt)
        worst = float(np.max(np.abs(free)))
        return worst, max(worst - reach, 0.0)


def metacentric_height(vehicle: Vehicle) -> float:
    """BG, m: how far the centre of buoyancy is above the centre of gravity (FRD z)."""
    return float(vehicle.r_g[2] - vehicle.r_b[2])


def max_pitch_moment(vehicle: Vehicle) -> float:
    """The largest pitch moment the thrusters give, N m: every thruster at its larger limit
    in size, whatever the sign (at least what either direction reaches)."""
    b = configuration_matrix(vehicle)
    limits = np.array([max(abs(t.min_thrust), abs(t.max_thrust)) for t in vehicle.thrusters])
    return float(np.sum(np.abs(b[PITCH]) * limits))


def pitch_model(vehicle: Vehicle, bg: float, largest_rate: float) -> PitchModel:
    """The pitch equation of ``vehicle`` with metacentric height ``bg`` (m)."""
    inertia = float(vehicle.M_RB[PITCH, PITCH] + vehicle.M_A[PITCH, PITCH])
    damping = float(vehicle.D_linear[PITCH] + vehicle.D_quadratic[PITCH] * largest_rate)
    return PitchModel(inertia=inertia, damping=damping, stiffness=vehicle.weight * bg,
                      max_moment=max_pitch_moment(vehicle))


def wave_pitch_moment(result: RunResult, vehicle: Vehicle, *, hold_from: float) -> np.ndarray:
    """The wave pitch moment (N m) along the run after ``hold_from`` s, the vehicle level."""
    forcing = WaveForcing(vehicle, wave_field_of(result.config))
    keep = result.t >= hold_from
    out = []
    for t, x in zip(result.t[keep], result.x[keep], strict=True):
        level = np.array(x, dtype=float)
        _, _, yaw = quat.to_euler(level[QUATERNION])
        level[QUATERNION] = quat.from_euler(0.0, 0.0, yaw)
        level[10:12] = 0.0  # p and q: only the yaw rate kept
        out.append(forcing.wrench(float(t), level, CURRENT_NED)[PITCH])
    return np.array(out)


def study(*, sea_state: int, depth: float, bgs: Sequence[float], controller: str = "smc",
          rate: float = 50.0, hold_s: float = HOLD_S) -> list[dict[str, float]]:
    """One closed-loop run of the wave study, then the bound for each metacentric height
    (the run's own largest pitch in each row: it has the shipped one)."""
    case = WaveCase(controller=controller, depth=depth, sea_state=sea_state)
    config = case.config(rate=rate, hold_s=hold_s)
    result = run(config)
    vehicle = load_vehicle(config.vehicle)
    hold_from = float(config.metrics_from)
    moment = wave_pitch_moment(result, vehicle, hold_from=hold_from)
    keep = result.t >= hold_from
    largest_rate = float(np.max(np.abs(result.x[keep, 11])))
    pitch = np.array([quat.to_euler(q)[1] for q in result.x[keep][:, QUATERNION]])
    rows = []
    for bg in bgs:
        model = pitch_model(vehicle, bg, largest_rate)
        free, bound = model.pitch_bound(moment, 1.0 / rate)
        rows.append({"bg_m": bg, "stiffness_nm_per_rad": model.stiffness,
                     "wave_moment_max_nm": float(np.max(np.abs(moment))),
                     "max_moment_nm": model.max_moment,
                     "uncontrolled_pitch_deg": math.degrees(free),
                     "pitch_bound_deg": math.degrees(bound),
                     "run_max_pitch_deg": math.degrees(float(np.max(np.abs(pitch))))})
    return rows


def active_attitude(vehicle: Vehicle) -> Vehicle:
    """The vehicle with roll and pitch controlled like heading (no passive axes, the
    allocator ranking roll, pitch and yaw together after depth): the other way to
    keep the pitch down, at the cost of the surge and sway that T3/T4 give."""
    priority = list(vehicle.allocation["axis_priority"])
    priority[3] = priority[4] = priority[5]
    return dataclasses.replace(vehicle, passive_axes=(),
                               allocation={**vehicle.allocation, "axis_priority": tuple(priority)})


def closed_loop_attitude(*, sea_state: int, depth: float, controller: str, active: bool,
                         rate: float = 50.0, hold_s: float = HOLD_S) -> dict[str, float]:
    """Position RMS (m) and largest roll and pitch (deg) over the hold of a wave-study run,
    with roll and pitch passive (the shipped vehicle) or controlled (:func:`active_attitude`)."""
    config = WaveCase(controller=controller, depth=depth, sea_state=sea_state).config(
        rate=rate, hold_s=hold_s)
    vehicle = load_vehicle(config.vehicle)
    config = dataclasses.replace(config, vehicle=active_attitude(vehicle) if active else vehicle)
    result = run(config)
    keep = result.t >= config.metrics_from
    euler = np.array([quat.to_euler(q) for q in result.x[keep][:, QUATERNION]])
    error = result.x[keep, 0:3] - result.x_ref[keep, 0:3]
    return {"position_rms_m": float(np.sqrt(np.mean(np.sum(error**2, axis=1)))),
            "max_roll_deg": math.degrees(float(np.max(np.abs(euler[:, 0])))),
            "max_pitch_deg": math.degrees(float(np.max(np.abs(euler[:, 1]))))}


def main(argv: Sequence[str] | None = None) -> int:
    """Print the bound table."""
    parser = argparse.ArgumentParser(prog="python -m auv_bringup_scripts.pitch_bound",
                                     description=__doc__.splitlines()[0])
    parser.add_argument("--sea-state", type=int, default=4)
    parser.add_argument("--depth", type=float, default=5.0)
    parser.add_argument("--controller", default="smc")
    parser.add_argument("--bg", type=float, nargs="+", default=None,
                        help="metacentric heights to try, m (default: the shipped one and more)")
    parser.add_argument("--active", action="store_true",
                        help="also run the closed loop with roll and pitch controlled")
    args = parser.parse_args(argv)
    shipped = metacentric_height(load_vehicle("auvdh"))
    bgs = args.bg or [shipped, 0.3, 0.45, 0.6]
    print(f"auvdh, sea state {args.sea_state}, {args.depth:g} m deep, {args.controller} run; "
          f"shipped BG {shipped:.3f} m", file=sys.stderr)
    rows = study(sea_state=args.sea_state, depth=args.depth, bgs=bgs, controller=args.controller)
    print("| BG m | W BG N m/rad | wave moment max N m | thruster pitch moment N m "
          "| pitch without control deg | pitch lower bound deg | the run's max pitch deg |")
    print("|---|---|---|---|---|---|---|")
    for r in rows:
        run_pitch = f"{r['run_max_pitch_deg']:.1f}" if r["bg_m"] == shipped else ""
        print(f"| {r['bg_m']:.3f} | {r['stiffness_nm_per_rad']:.0f} "
              f"| {r['wave_moment_max_nm']:.1f} | {r['max_moment_nm']:.1f} "
              f"| {r['uncontrolled_pitch_deg']:.1f} | {r['pitch_bound_deg']:.1f} "
              f"| {run_pitch} |")
    if args.active:
        print("\n| roll and pitch | controller | position RMS m | max roll deg | max pitch deg |")
        print("|---|---|---|---|---|")
        for active in (False, True):
            for controller in ("smc", "nftsmc"):
                r = closed_loop_attitude(sea_state=args.sea_state, depth=args.depth,
                                         controller=controller, active=active)
                print(f"| {'controlled' if active else 'passive (shipped)'} | {controller} "
                      f"| {r['position_rms_m']:.2f} | {r['max_roll_deg']:.1f} "
                      f"| {r['max_pitch_deg']:.1f} |", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
