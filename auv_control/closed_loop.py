"""Offline closed loop in one process: trajectory -> controller -> allocator -> plant.

No ROS. At a fixed control rate, step ``k`` (``t_k = k / rate``):

1. the controller sees the true state (``nav="ground_truth"``) or the EKF
   estimate (``nav="ekf"``) and the reference sampled at ``t_k``;
2. the allocator turns the commanded wrench into thrusts within their limits
   (``allocator=False``: ideal actuation, the wrench is applied as commanded);
3. the thrusters follow their commands with their first-order lag
   (``thruster_dynamics``), giving the achieved wrench ``B f``;
4. the Fossen model integrates one RK4 step with a constant NED current and
   the tether wrench (``tether``) as an external load.

Arrays are recorded at ``t_k`` before the step, so ``x[k]``, ``x_ref[k]``,
``tau[k]`` belong together. Same config, same result (the only randomness is
the seeded navigation noise).
"""

from __future__ import annotations

import importlib
import math
import time
from collections.abc import Callable, Mapping
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from auv_control.controllers import make_controller
from auv_control.metrics import compute_metrics
from auv_control.reference import Trajectory
from auv_dynamics.model import FossenModel, as_state, make_state
from auv_dynamics.vehicle import Vehicle, load_vehicle

FloatArray = NDArray[np.float64]

TETHER_MODES = ("off", "surrogate", "bvp")
NAV_MODES = ("ground_truth", "ekf")
#: Default tether anchor height above the surface (a deck), m.
DEFAULT_ANCHOR_HEIGHT = 1.0


class SimConfigError(ValueError):
    """A simulation setting is invalid (the message names the field)."""


class FeatureUnavailableError(RuntimeError):
    """An option needs a module that is not installed in this checkout."""


@dataclass(frozen=True)
class SimConfig:
    """Everything that defines one offline run.

    Attributes
    ----------
    vehicle : shipped vehicle name or YAML path (or a loaded :class:`Vehicle`).
    controller : ``nftsmc``, ``ftsmc``, ``smc`` or ``pid``.
    scenario : trajectory name (``auv_control.trajectories``) or a Trajectory object.
    duration : simulated time, s (> 0).
    rate : control and integration rate, Hz (> 0).
    seed : seed of every random source (navigation noise).
    current_ned : constant ocean current in NED, m/s.
    model_mismatch : factors on the controller's model terms, e.g. ``{"M": 1.2}``.
    allocator : allocate to thrusters with saturation; False = ideal actuation.
    thruster_dynamics : thrusters follow their command with their time constant (ignored,
        and set False, with ``allocator=False``: there are no thrusters to lag).
    tether : ``off``, ``surrogate`` (trained network) or ``bvp`` (catenary solve).
    nav : ``ground_truth`` or ``ekf`` (controller fed by the navigation filter).
    metrics_from : start of the scored window, s.
    gains : gain set name or overrides (see ``make_controller``).
    scenario_params : keyword arguments of the trajectory.
    initial_state : 13-vector ``x0``; default: the reference pose at ``t = 0``, at rest.
    tether_anchor_ned : tether anchor, NED m; default 1 m above the surface over ``x0``.
    thruster_dead_band : with ``thruster_dynamics``, apply the thrusters' dead bands.
    """

    vehicle: Any
    controller: str
    scenario: Any
    duration: float
    rate: float = 100.0
    seed: int = 0
    current_ned: tuple[float, float, float] = (0.0, 0.0, 0.0)
    model_mismatch: Mapping[str, float] | None = None
    allocator: bool = True
    thruster_dynamics: bool = True
    tether: str = "off"
    nav: str = "ground_truth"
    metrics_from: float = 0.0
    gains: Any = None
    scenario_params: Mapping[str, Any] | None = None
    initial_state: Any = None
    tether_anchor_ned: Any = None
    thruster_dead_band: bool = True

    def __post_init__(self) -> None:
        for name in ("duration", "rate"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
                raise SimConfigError(f"{name} must be a positive number, got {value!r}")
        if not (math.isfinite(self.metrics_from) and 0.0 <= self.metrics_from < self.duration):
            raise SimConfigError(f"metrics_from must be in [0, duration={self.duration}), "
                                 f"got {self.metrics_from}")
        if self.tether not in TETHER_MODES:
            raise SimConfigError(f"tether must be one of {TETHER_MODES}, got '{self.tether}'")
        if self.nav not in NAV_MODES:
            raise SimConfigError(f"nav must be one of {NAV_MODES}, got '{self.nav}'")
        current = np.asarray(self.current_ned, dtype=float).reshape(-1)
        if current.shape != (3,) or not np.all(np.isfinite(current)):
            raise SimConfigError(f"current_ned must be 3 finite numbers, got {self.current_ned}")
        if self.thruster_dynamics and not self.allocator:
            object.__setattr__(self, "thruster_dynamics", False)

    def describe(self) -> dict[str, Any]:
        """JSON-friendly summary of the settings."""
        out = asdict(self)
        for key in ("vehicle", "scenario"):
            value = getattr(self, key)
            out[key] = value if isinstance(value, str) else getattr(value, "name",
                                                                    type(value).__name__)
        if self.initial_state is not None:
            out["initial_state"] = np.asarray(self.initial_state, dtype=float).tolist()
        return out


@dataclass
class RunResult:
    """Recorded arrays of one run (``N = duration * rate`` samples) and its metrics."""

    config: SimConfig
    t: FloatArray  #: (N,) s
    x: FloatArray  #: (N, 13) true state
    x_ref: FloatArray  #: (N, 13) reference state
    tau: FloatArray  #: (N, 6) commanded wrench, body FRD
    tau_achieved: FloatArray  #: (N, 6) wrench the thrusters gave
    thrusts: FloatArray  #: (N, n) actual thrusts, N (n = 0 with ideal actuation)
    x_est: FloatArray  #: (N, 13) state the controller saw
    sliding: FloatArray  #: (N, 6) sliding variable (NaN for controllers without one)
    thruster_names: tuple[str, ...] = ()
    metrics: dict[str, Any] = field(default_factory=dict)

    def save(self, path: str | Path) -> Path:
        """Write the arrays to a compressed ``.npz`` (metrics and settings as JSON strings)."""
        import json

        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        np.savez_compressed(
            path, t=self.t, x=self.x, x_ref=self.x_ref, tau=self.tau,
            tau_achieved=self.tau_achieved, thrusts=self.thrusts, x_est=self.x_est,
            sliding=self.sliding, thruster_names=np.array(self.thruster_names, dtype=str),
            metrics=json.dumps(self.metrics), config=json.dumps(self.config.describe(),
                                                                 default=str))
        return path if path.suffix == ".npz" else path.with_suffix(path.suffix + ".npz")


def _optional(module: str, attribute: str, option: str) -> Any:
    """An attribute of a module that may not exist yet in this checkout."""
    try:
        return getattr(importlib.import_module(module), attribute)
    except (ImportError, AttributeError) as exc:
        raise FeatureUnavailableError(
            f"option {option} needs {module}.{attribute}, which is not available: {exc}"
        ) from exc


def make_scenario(scenario: Any, vehicle: Vehicle, params: Mapping[str, Any] | None
                  ) -> Trajectory:
    """A trajectory object from a name (via ``auv_control.trajectories``) or as given."""
    if isinstance(scenario, str):
        factory = _optional("auv_control.trajectories", "make_trajectory",
                            f"scenario='{scenario}'")
        return factory(scenario, vehicle, **dict(params or {}))
    if isinstance(scenario, Trajectory):
        if params:
            raise SimConfigError("scenario_params only apply to a scenario given by name")
        return scenario
    raise SimConfigError(f"scenario must be a name or a Trajectory, got {type(scenario)}")


def initial_state(trajectory: Trajectory, given: ArrayLike | None) -> FloatArray:
    """``x0``: as given, or the reference pose at ``t = 0`` at rest."""
    if given is not None:
        return as_state(given)
    first = trajectory.sample(0.0)
    return make_state(first.position, first.quaternion)


def run(config: SimConfig, *, progress: Callable[[float, float], None] | None = None
        ) -> RunResult:
    """Simulate ``config`` and score it.

    Parameters
    ----------
    config : the run's settings.
    progress : called as ``progress(fraction_done, sim_time_s)`` about every 1 %.

    Raises
    ------
    SimConfigError
        For invalid settings.
    FeatureUnavailableError
        When an option's module (thruster dynamics, tether, EKF) is missing.
    """
    vehicle = config.vehicle if isinstance(config.vehicle, Vehicle) else load_vehicle(
        config.vehicle)
    model = FossenModel(vehicle)
    trajectory = make_scenario(config.scenario, vehicle, config.scenario_params)
    controller = make_controller(config.controller, vehicle, gains=config.gains,
                                 model_mismatch=config.model_mismatch)
    x = initial_state(trajectory, config.initial_state)
    dt = 1.0 / float(config.rate)
    steps = int(round(config.duration * config.rate))
    current = np.asarray(config.current_ned, dtype=float)
    current_arg = current if np.any(current) else None

    allocator = None
    dynamics = None
    matrix = None
    n_thr = 0
    if config.allocator:
        allocator_cls = _optional("auv_thrusters.allocation", "Allocator", "allocator=True")
        allocator = allocator_cls(vehicle)
        matrix = allocator.matrix
        n_thr = len(vehicle.thrusters)
    if config.thruster_dynamics:
        dynamics_cls = _optional("auv_thrusters", "ThrusterDynamics", "thruster_dynamics=True")
        dynamics = dynamics_cls(vehicle, dead_band=config.thruster_dead_band)
    tether = None
    if config.tether != "off":
        tether_cls = _optional("auv_tether.wrench", "TetherModel", f"tether='{config.tether}'")
        anchor = (np.array([x[0], x[1], min(0.0, x[2]) - DEFAULT_ANCHOR_HEIGHT])
                  if config.tether_anchor_ned is None
                  else np.asarray(config.tether_anchor_ned, dtype=float))
        tether = tether_cls.for_vehicle(vehicle, anchor, model=config.tether,
                                        current_ned=current_arg)
    nav = None
    if config.nav == "ekf":
        nav_cls = _optional("auv_control.navigation", "NavigationPipeline", "nav='ekf'")
        nav = nav_cls(vehicle, seed=config.seed)

    t_arr = np.arange(steps) * dt
    xs = np.empty((steps, 13))
    refs = np.empty((steps, 13))
    taus = np.empty((steps, 6))
    achieved = np.empty((steps, 6))
    thrusts = np.empty((steps, n_thr))
    x_est_arr = np.empty((steps, 13))
    sliding = np.full((steps, 6), np.nan)
    thrust_actual = np.zeros(n_thr)
    nu_dot = np.zeros(6)
    report_every = max(1, steps // 100)
    start = time.perf_counter()
    for k in range(steps):
        t = float(t_arr[k])
        x_seen = x if nav is None else np.asarray(nav.update(t, x, nu_dot), dtype=float)
        ref = trajectory.sample(t)
        tau = controller.compute(t, x_seen, ref)
        if allocator is not None:
            command, tau_out = allocator.allocate(tau)
            if dynamics is not None:
                thrust_actual = np.asarray(dynamics.step(thrust_actual, command, dt), dtype=float)
                tau_out = matrix @ thrust_actual
            else:
                thrust_actual = command
        else:
            tau_out = tau
        tau_ext = None if tether is None else np.asarray(tether.wrench(x), dtype=float)
        xs[k] = x
        refs[k] = ref.state()
        taus[k] = tau
        achieved[k] = tau_out
        thrusts[k] = thrust_actual
        x_est_arr[k] = x_seen
        s = controller.sliding_variable()
        if s is not None:
            sliding[k] = s
        if nav is not None:
            nu_dot = model.derivative(x, tau_out, current_arg, tau_ext)[7:13]
        x = model.step(x, tau_out, dt, current_arg, tau_ext)
        if progress is not None and (k + 1) % report_every == 0:
            progress((k + 1) / steps, (k + 1) * dt)
    wall = time.perf_counter() - start
    metrics = compute_metrics(t_arr, xs, refs, taus, thrusts, metrics_from=config.metrics_from,
                              wall_time_s=wall)
    if nav is not None:
        nav_metrics = _optional("auv_control.navigation", "navigation_metrics", "nav='ekf'")
        nees = getattr(nav, "nees_history", None)
        metrics.update(nav_metrics(t_arr, xs, x_est_arr, nees if nees else None,
                                   metrics_from=config.metrics_from))
    return RunResult(config, t_arr, xs, refs, taus, achieved, thrusts, x_est_arr, sliding,
                     vehicle.thruster_names if n_thr else (), metrics)
