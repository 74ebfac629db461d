"""ROS 2 node ``plant``: the simulated vehicle, stepped in lockstep with the graph or in real time.

A thin adapter around :class:`auv_dynamics.plant.Plant`: parameters -> plant,
``thrusters/command`` / ``current`` messages -> arrays -> plant, plant ->
sensor, ground-truth, thruster-state, tether and ``/clock`` messages.

Clocks (docs/architecture.md, "Event-driven chain and lockstep"):

* ``lockstep``: the plant owns ``/clock``. At step ``k`` it publishes
  ``/clock = t_k`` (``t_k = k dt_ns`` exactly), the sensors and the ground truth
  stamped ``t_k``, waits (wall clock, ``step_timeout``) for a
  ``thrusters/command`` stamped ``t_k`` and integrates to ``t_{k+1}``. A
  missing command gives a WARN diagnostic naming the first link of the chain
  without a publisher, and the step goes on with the last command.
* ``real``: the plant steps at ``rate`` on the wall clock (absolute deadlines,
  so periods do not drift), stamps with the wall clock and holds the latest
  command (zero-order hold). It does not publish ``/clock``.

In lockstep the plant is event driven, all on the executor's thread: the
command stamped ``t_k`` arrives, its callback integrates to ``t_{k+1}`` and
publishes the next step, and a steady-clock timer (restarted every step)
handles a missing command. No thread hand-over sits on the control chain.
In real time the stepping runs on its own thread (absolute deadlines); the
executor thread only receives messages and hands commands over under a lock.

With ``nav: ground_truth`` the controller and trajectory nodes subscribe
``ground_truth/odometry`` by remapping (``-r odometry:=ground_truth/odometry``);
the plant never publishes on ``odometry`` itself, so a real navigation source
can never be confused with the simulator's truth.
"""

from __future__ import annotations

import math
import sys
import threading
import time
from collections import deque
from typing import Any

import numpy as np
from geometry_msgs.msg import (
    PoseWithCovarianceStamped,
    TwistWithCovarianceStamped,
    Vector3Stamped,
    WrenchStamped,
)
from nav_msgs.msg import Odometry
from rcl_interfaces.msg import ParameterDescriptor
from rclpy.clock import Clock as RosClock
from rclpy.clock import ClockType
from rclpy.exceptions import InvalidParameterTypeException, ParameterException
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import FluidPressure, Imu, JointState

from auv_dynamics import quaternion as quat
from auv_dynamics.current import CurrentModel
from auv_dynamics.model import make_state
from auv_dynamics.plant import NANOSECONDS_PER_SECOND, Plant
from auv_dynamics.ros import cdr, convert
from auv_dynamics.ros.diagnostics import ERROR, OK, WARN, Diagnostics, make_status
from auv_dynamics.ros.node_main import run_node
from auv_dynamics.ros.parameters import descriptor as _descriptor
from auv_dynamics.ros.qos import COMMAND_QOS, SENSOR_PUBLISHER_QOS
from auv_dynamics.vehicle import load_vehicle

CLOCK_MODES = ("lockstep", "real")
TETHER_MODELS = ("off", "surrogate", "bvp")
#: Links of the event-driven chain, nearest to the plant first, for naming the missing one
#: on a timeout (with ``nav: ground_truth`` nothing publishes ``odometry``, so it comes last).
CHAIN = (("thrusters/command", "allocator"), ("wrench/command", "controller"),
         ("odometry", "ekf (or navigation)"))


class PlantConfigError(ValueError):
    """A plant parameter is invalid or an optional part it names is not installed."""


def _thruster_parts(vehicle, enabled: bool, dead_band: bool) -> tuple[Any, Any]:
    try:
        from auv_thrusters.configuration import configuration_matrix
    except ImportError as exc:
        raise PlantConfigError(f"auv_thrusters.configuration is not installed ({exc})") from exc
    dynamics = None
    if enabled:
        try:
            from auv_thrusters.dynamics import ThrusterDynamics
        except ImportError as exc:
            raise PlantConfigError(
                "parameter thruster_dynamics is true but auv_thrusters.dynamics is not "
                f"installed ({exc}); set thruster_dynamics:=false for ideal thrusters") from exc
        dynamics = ThrusterDynamics(vehicle, dead_band=dead_band)
    return configuration_matrix(vehicle), dynamics


def _tether(model: str, anchor_ned: list[float], vehicle) -> Any:
    if model not in TETHER_MODELS:
        raise PlantConfigError(f"parameter tether_model is '{model}', expected one of "
                               f"{TETHER_MODELS}")
    if model == "off":
        return None
    try:
        from auv_tether import TetherModel
    except ImportError as exc:
        raise PlantConfigError(f"parameter tether_model is '{model}' but auv_tether.TetherModel "
                               f"is not available ({exc})") from exc
    return TetherModel(np.asarray(anchor_ned, dtype=float), model=model,
                       attachment_body=np.asarray(vehicle.tether_attachment, dtype=float))


def _sensors(vehicle, enabled: bool, seed: int, rate: float, rates: dict[str, float],
             position_fix: bool) -> Any:
    if not enabled:
        return None
    try:
        from auv_dynamics.sensors import SensorSuite
    except ImportError as exc:
        raise PlantConfigError(f"parameter sensors is true but auv_dynamics.sensors is not "
                               f"available ({exc})") from exc
    # the IMU samples every step: the EKF emits one odometry per imu/data message
    return SensorSuite(vehicle, seed=seed, rates={"imu": rate, **rates},
                       position_fix=position_fix)


def _percentiles(values: deque) -> tuple[float, float]:
    if not values:
        return math.nan, math.nan
    arr = np.asarray(values)
    return float(np.percentile(arr, 50)), float(np.percentile(arr, 99))


class PlantNode(Node):
    """Simulated vehicle publishing sensors, ground truth and ``/clock``."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__("plant", **kwargs)
        p = self._declare_parameters()
        if p["clock_mode"] not in CLOCK_MODES:
            raise PlantConfigError(f"parameter clock_mode is '{p['clock_mode']}', expected "
                                   f"one of {CLOCK_MODES}")
        self.lockstep = p["clock_mode"] == "lockstep"
        if self.lockstep and self.get_parameter("use_sim_time").value:
            raise PlantConfigError("the plant owns /clock in lockstep: use_sim_time must be false")
        vehicle = load_vehicle(p["vehicle"])
        configuration, dynamics = _thruster_parts(vehicle, p["thruster_dynamics"],
                                                 p["thruster_dead_band"])
        rates = {name: p[f"{name}_rate"] for name in ("dvl", "pressure", "position_fix")
                 if p[f"{name}_rate"] > 0.0}
        rpy = np.radians(p["initial_rpy_deg"])
        x0 = make_state(p["initial_position_ned"], quat.from_euler(*rpy))
        current = CurrentModel(mean_ned=np.asarray(p["current_ned"], dtype=float),
                               sigma=p["current_sigma"],
                               time_constant=p["current_time_constant"],
                               max_speed=p["current_max_speed"] or math.inf)
        self.plant = Plant(
            vehicle, rate_hz=p["rate"], x0=x0, configuration=configuration,
            thruster_dynamics=dynamics, current=current,
            tether=_tether(p["tether_model"], p["tether_anchor_ned"], vehicle),
            sensors=_sensors(vehicle, p["sensors"], p["seed"], p["rate"], rates,
                             p["position_fix"]),
            seed=p["seed"])
        self.names = list(self.plant.thruster_names)
        self.step_timeout = p["step_timeout"]
        self.startup_timeout = p["startup_timeout"]
        self.startup_settle = p["startup_settle"]
        self.clock_every = p["clock_every"]
        self.first_step_timeout = max(p["first_step_timeout"], self.step_timeout)
        self.duration_ns = round(p["duration"] * NANOSECONDS_PER_SECOND)
        self.dvl_frame = getattr(self.plant.sensors, "dvl_frame_id", convert.BODY_FRAME)
        self.failed = False

        self.diag = Diagnostics(self)
        self.pub_clock = self.create_publisher(Clock, "/clock", 10) if self.lockstep else None
        self.pub_imu = self.create_publisher(Imu, "imu/data", SENSOR_PUBLISHER_QOS)
        self.pub_dvl = self.create_publisher(TwistWithCovarianceStamped, "dvl/twist",
                                             SENSOR_PUBLISHER_QOS)
        self.pub_pressure = self.create_publisher(FluidPressure, "pressure", SENSOR_PUBLISHER_QOS)
        self.pub_fix = self.create_publisher(PoseWithCovarianceStamped, "position_fix",
                                             SENSOR_PUBLISHER_QOS)
        self.pub_truth = self.create_publisher(Odometry, "ground_truth/odometry",
                                               SENSOR_PUBLISHER_QOS)
        self.pub_thrust = self.create_publisher(JointState, "thrusters/state", COMMAND_QOS)
        self.pub_tether = (self.create_publisher(WrenchStamped, "tether/wrench", COMMAND_QOS)
                           if self.plant.tether is not None else None)
        # raw: the command's bytes are read without building a JointState (cdr module)
        self.sub_command = self.create_subscription(JointState, "thrusters/command",
                                                    self._on_command, COMMAND_QOS, raw=True)
        self._aiding_publishers = {"DvlMeasurement": self.pub_dvl,
                                   "PressureMeasurement": self.pub_pressure,
                                   "PositionFixMeasurement": self.pub_fix}
        self._publishers_by_topic = {
            "imu/data": self.pub_imu, "dvl/twist": self.pub_dvl, "pressure": self.pub_pressure,
            "position_fix": self.pub_fix, "ground_truth/odometry": self.pub_truth,
            "thrusters/state": self.pub_thrust}
        self.wait_for_subscribers = list(p["wait_for_subscribers"])
        unknown = [t for t in self.wait_for_subscribers if t not in self._publishers_by_topic]
        if unknown:
            raise PlantConfigError(f"parameter wait_for_subscribers: {unknown} are not topics "
                                   f"of the plant ({sorted(self._publishers_by_topic)})")
        self.create_subscription(Vector3Stamped, "current", self._on_current, COMMAND_QOS)

        # guards what the executor thread hands the real-time stepping thread
        self._lock = threading.Lock()
        self._latest: tuple[int, np.ndarray] | None = None  # (stamp_ns, thrusts)
        self._pending_current: np.ndarray | None = None
        self._published_ns: int | None = None  # wall time the step's sensors went out
        self._stop = threading.Event()
        self.stats = {"timeouts": 0, "rejected": 0, "steps": 0}
        self._latency = deque(maxlen=5000)
        self._period_error = deque(maxlen=5000)
        self._wall_start = time.monotonic()
        self._last_report = time.monotonic()
        self._startup_deadline = time.monotonic() + self.startup_timeout
        self._stable_since: float | None = None
        self._thread: threading.Thread | None = None
        self._step_timer = None
        # wall-clock (steady) timers: the lockstep timeouts must not depend on simulated time
        self._steady = RosClock(clock_type=ClockType.STEADY_TIME)
        if self.lockstep:
            self._startup_timer = self.create_timer(0.05, self._check_startup,
                                                    clock=self._steady)
        else:
            self._thread = threading.Thread(target=self._run, name="plant_step", daemon=True)
            self._thread.start()
        self.get_logger().info(
            f"plant: vehicle {vehicle.name}, {p['clock_mode']} at {p['rate']} Hz, "
            f"seed {p['seed']}, tether {p['tether_model']}, duration {p['duration']} s")

    # ------------------------------------------------------------ parameters
    def _declare_parameters(self) -> dict[str, Any]:
        spec: list[tuple[str, Any, ParameterDescriptor]] = [
            ("vehicle", "auvdh", _descriptor("vehicle name (shipped) or YAML path")),
            ("rate", 100.0, _descriptor("step rate = control rate, Hz", low=1.0, high=2000.0)),
            ("clock_mode", "lockstep", _descriptor("lockstep (plant owns /clock) or real")),
            ("step_timeout", 2.0, _descriptor(
                "lockstep: wall-clock wait for thrusters/command per step, s", low=0.001,
                high=3600.0)),
            ("clock_every", 1, _descriptor(
                "lockstep: publish /clock every this many steps (1 = every step, the contract; "
                "more saves the graph CPU, node clocks then lag the stamps by < that many steps)",
                low=1, high=1000, integer=True)),
            ("first_step_timeout", 10.0, _descriptor(
                "lockstep: wall-clock wait for the command of step 0 (discovery may still be "
                "settling), s", low=0.001, high=3600.0)),
            ("startup_timeout", 10.0, _descriptor(
                "wall-clock wait for a thrusters/command publisher before step 0, s (0: none)",
                low=0.0, high=3600.0)),
            ("startup_settle", 3.0, _descriptor(
                "wall-clock time the graph must look ready before step 0, s", low=0.0,
                high=60.0)),
            ("wait_for_subscribers", ["ground_truth/odometry"], _descriptor(
                "topics whose readers must be matched before step 0 (e.g. imu/data with the "
                "EKF)")),
            ("seed", 0, _descriptor("seed of the sensor noise and current", low=0,
                                    high=2**31 - 1, integer=True)),
            ("initial_position_ned", [0.0, 0.0, 0.0], _descriptor(
                "initial CG position, NED m (depth positive down)")),
            ("initial_rpy_deg", [0.0, 0.0, 0.0], _descriptor(
                "initial roll, pitch, yaw (NED/FRD, ZYX), deg")),
            ("current_ned", [0.0, 0.0, 0.0], _descriptor("mean current, NED m/s")),
            ("current_sigma", 0.0, _descriptor(
                "std of the slowly varying (Gauss-Markov) current per axis, m/s", low=0.0,
                high=10.0)),
            ("current_time_constant", 300.0, _descriptor(
                "correlation time of the slowly varying current, s", low=0.01, high=1e6)),
            ("current_max_speed", 0.0, _descriptor(
                "bound of the total current speed, m/s (0: none)", low=0.0, high=100.0)),
            ("tether_model", "off", _descriptor("tether: off, surrogate or bvp")),
            ("tether_anchor_ned", [0.0, 0.0, 0.0], _descriptor(
                "tether anchor (surface end), NED m")),
            ("thruster_dynamics", True, _descriptor(
                "simulate thruster lag and limits (false: ideal, clipped thrusters)")),
            ("thruster_dead_band", True, _descriptor(
                "with thruster_dynamics: apply each thruster's dead band from the vehicle file")),
            ("sensors", True, _descriptor("publish IMU, DVL, pressure (and position fix)")),
            ("position_fix", False, _descriptor("publish USBL-like position fixes")),
            ("dvl_rate", 0.0, _descriptor("DVL rate, Hz (0: vehicle file)", low=0.0,
                                          high=1000.0)),
            ("pressure_rate", 0.0, _descriptor("pressure rate, Hz (0: vehicle file)", low=0.0,
                                               high=1000.0)),
            ("position_fix_rate", 0.0, _descriptor("position fix rate, Hz (0: vehicle file)",
                                                   low=0.0, high=1000.0)),
            ("duration", 0.0, _descriptor(
                "simulated seconds to run, then stop stepping and log 'done' (0: forever)",
                low=0.0, high=1e9)),
        ]
        out = {}
        for name, default, descriptor in spec:
            try:
                out[name] = self.declare_parameter(name, default, descriptor).value
            except (ParameterException, InvalidParameterTypeException) as exc:
                raise PlantConfigError(f"parameter {name}: {exc}") from exc
        for key in ("initial_position_ned", "initial_rpy_deg", "current_ned",
                    "tether_anchor_ned"):
            value = list(out[key])
            if len(value) != 3 or not all(math.isfinite(v) for v in value):
                raise PlantConfigError(f"parameter {key} must be 3 finite numbers, got {value}")
            out[key] = [float(v) for v in value]
        return out

    # ------------------------------------------------------------ callbacks
    def _on_command(self, data: bytes) -> None:
        try:
            stamp_ns, thrusts = convert.thrusts_from_cdr(data, self.names)
        except convert.MessageError as exc:
            self.stats["rejected"] += 1
            self._report(WARN, f"thrusters/command rejected, previous command held: {exc}",
                             {"rejected": self.stats["rejected"]})
            return
        with self._lock:
            self._latest = (stamp_ns, thrusts)
            due = self._published_ns is not None and stamp_ns == self._expected_ns
            if due:
                self._latency.append((time.perf_counter_ns() - self._published_ns) * 1e-9)
        if self.lockstep and due:
            self._guarded(self._finish_step, thrusts)

    def _on_current(self, msg: Vector3Stamped) -> None:
        try:
            _, current = convert.current_from_msg(msg)
        except convert.MessageError as exc:
            self._report(WARN, f"current rejected: {exc}")
            return
        with self._lock:
            self._pending_current = current
        self.get_logger().info(f"current set to {current.round(3).tolist()} m/s NED")

    # ------------------------------------------------------------ stepping
    _expected_ns = -1

    def _run(self) -> None:
        """Real-time stepping thread."""
        try:
            self._wait_for_graph()
            self._wall_start = time.monotonic()
            self._run_real()
        except Exception as exc:  # noqa: BLE001 - a failed step must be reported, not hidden
            self._fail(exc)

    def _fail(self, exc: Exception) -> None:
        if self._stop.is_set() or not self.context.ok():
            return  # shutting down (Ctrl-C): publishers go away under the stepping
        self.failed = True
        self.get_logger().error(f"plant stopped: {type(exc).__name__}: {exc}")
        self._report(ERROR, f"plant stopped: {exc}")
        self.context.try_shutdown()

    def _guarded(self, step, *args: Any) -> None:
        """Run a lockstep action; a failure stops the plant with a clear error."""
        try:
            step(*args)
        except Exception as exc:  # noqa: BLE001 - a failed step must be reported, not hidden
            self._fail(exc)

    def _graph_ready(self) -> bool:
        in_graph = self.count_publishers("thrusters/command")
        if in_graph == 0 or self.sub_command.get_publisher_count() < in_graph:
            return False
        for topic in self.wait_for_subscribers:
            in_graph = self.count_subscribers(topic)
            matched = self._publishers_by_topic[topic].get_subscription_count()
            if in_graph == 0 or matched < in_graph:
                return False
        return True

    def _startup_done(self, now: float) -> bool:
        """Whether step 0 may start: command publishers and every listed topic's readers
        matched, and stable for ``startup_settle`` s (or ``startup_timeout`` passed).

        Lockstep only works if the first sensor messages reach their readers, so
        the plant waits until the readers it sees in the graph are matched by its
        publishers and the picture has been stable for a moment.
        """
        if self.startup_timeout <= 0.0:
            return True
        if self._graph_ready():
            self._stable_since = self._stable_since or now
            if now - self._stable_since >= self.startup_settle:
                return True
        else:
            self._stable_since = None
        if now > self._startup_deadline:
            self.get_logger().warning(
                f"graph not ready after {self.startup_timeout} s (a thrusters/command "
                f"publisher and readers of {self.wait_for_subscribers}); stepping anyway")
            return True
        return False

    def _wait_for_graph(self) -> None:
        self._startup_deadline = time.monotonic() + self.startup_timeout
        while not self._stop.is_set() and not self._startup_done(time.monotonic()):
            time.sleep(0.05)

    def _apply_pending(self) -> None:
        with self._lock:
            current, self._pending_current = self._pending_current, None
        if current is not None:
            self.plant.set_current_mean(current)

    # lockstep: start -> (begin step k -> command k or timeout -> finish step k) ...
    def _check_startup(self) -> None:
        if not self._startup_done(time.monotonic()):
            return
        self.destroy_timer(self._startup_timer)
        self._wall_start = self._last_report = time.monotonic()
        self._step_timer = self.create_timer(self.first_step_timeout, self._on_step_timeout,
                                             clock=self._steady)
        self._guarded(self._begin_step)

    def _begin_step(self) -> None:
        """Publish the step's messages stamped ``t_k`` and ``/clock``; wait for its command."""
        plant = self.plant
        t_ns = plant.time_ns
        if self.duration_ns and t_ns >= self.duration_ns:
            self.pub_clock.publish(cdr.write_clock(t_ns))
            self.destroy_timer(self._step_timer)
            self._done()
            return
        self._apply_pending()
        with self._lock:
            self._expected_ns = t_ns
            self._published_ns = time.perf_counter_ns()
        self._publish_step(t_ns, clock=plant.step_index % self.clock_every == 0)
        self._step_timer.reset()

    def _finish_step(self, command: np.ndarray | None) -> None:
        """Integrate to ``t_{k+1}`` with the command (None: hold the last one), go on."""
        with self._lock:
            self._expected_ns = -1
        plant = self.plant
        if command is not None:
            plant.set_command(command)
        if plant.step_index == 0:  # after step 0 the regular timeout applies
            self.destroy_timer(self._step_timer)
            self._step_timer = self.create_timer(self.step_timeout, self._on_step_timeout,
                                                 clock=self._steady)
        plant.advance()
        self.stats["steps"] += 1
        now = time.monotonic()
        if now - self._last_report > 1.0:
            self._last_report = now
            self._report_status()
        self._begin_step()

    def _on_step_timeout(self) -> None:
        if self._expected_ns < 0:
            return  # the command came in the same wake-up; the step already moved on
        self._report_timeout(self._expected_ns, self._latest)
        self._guarded(self._finish_step, None)

    def _run_real(self) -> None:
        # a waiting executor thread must hand the GIL over quickly at a deadline
        # (the default switch interval is 5 ms, more than the jitter budget)
        sys.setswitchinterval(0.0002)
        plant = self.plant
        period_ns = plant.dt_ns
        start = time.perf_counter_ns()
        last_step = None
        last_report = time.monotonic()
        k = 0
        while not self._stop.is_set():
            if self.duration_ns and plant.time_ns >= self.duration_ns:
                self._done()
                return
            target = start + k * period_ns
            delay = target - time.perf_counter_ns()
            if delay > 0:
                self._stop.wait(delay * 1e-9)
            now = time.perf_counter_ns()
            if last_step is not None:
                self._period_error.append(abs((now - last_step) - period_ns) * 1e-9)
            last_step = now
            self._apply_pending()
            with self._lock:
                latest = self._latest
            if latest is not None:
                plant.set_command(latest[1])
            t_ns = self.get_clock().now().nanoseconds
            with self._lock:
                self._expected_ns = t_ns
                self._published_ns = time.perf_counter_ns()
            self._publish_step(t_ns)
            plant.advance()
            self.stats["steps"] += 1
            k += 1
            if k * period_ns < time.perf_counter_ns() - start - 5 * period_ns:
                k = (time.perf_counter_ns() - start) // period_ns + 1  # overrun: skip, not burst
            if time.monotonic() - last_report > 1.0:
                last_report = time.monotonic()
                self._report_status()

    def _publish_step(self, t_ns: int, clock: bool = False) -> None:
        """Publish ground truth, the sensors due at this step, ``/clock`` (if ``clock``),
        thruster state and tether.

        The message that starts the control chain goes first: the IMU when
        something reads it (it triggers the EKF's odometry), else the ground
        truth (feedback with ``nav: ground_truth``), sent before the sensors
        are even simulated; then the other of the two and the aiding sensors.
        ``/clock`` and the rest follow while the chain runs: ``/clock`` wakes
        every node, and published first it kept both cores busy while the
        chain's first message waited. No node reads the step's time from its
        clock: each carries the message stamps. The EKF's odometry stamped t
        holds the aiding stamped before t only, whatever the order of arrival,
        so two runs with the same seed match bit for bit. A topic nobody reads
        is not converted (``_wanted``); the sensor noise is drawn either way,
        so the random sequence does not depend on who listens.
        """
        plant = self.plant
        imu_read, truth_read = self._wanted(self.pub_imu), self._wanted(self.pub_truth)
        if truth_read and not imu_read:  # ground-truth feedback: no need to wait for the sensors
            self.pub_truth.publish(convert.odometry_to_cdr(plant.state, t_ns))
        measurements = plant.measure()
        aiding = []
        for m in measurements:
            if type(m).__name__ != "ImuMeasurement":
                aiding.append(m)
            elif imu_read:
                self.pub_imu.publish(convert.imu_to_cdr(
                    t_ns, m.q_ned_frd, m.gyro_frd, m.specific_force_frd,
                    orientation_variance=m.orientation_variance,
                    gyro_variance=m.gyro_variance, accel_variance=m.accel_variance))
        if truth_read and imu_read:
            self.pub_truth.publish(convert.odometry_to_cdr(plant.state, t_ns))
        stamp = convert.stamp_from_nanoseconds(t_ns)  # for the typed messages that follow
        self._publish_aiding(stamp, aiding)
        if clock:
            self.pub_clock.publish(cdr.write_clock(t_ns))
        if self._wanted(self.pub_thrust):
            self.pub_thrust.publish(convert.thrusts_to_joint_state(stamp, self.names,
                                                                   plant.thrust_actual))
        if self.pub_tether is not None and self._wanted(self.pub_tether):
            self.pub_tether.publish(convert.wrench_stamped_to_msg(stamp, plant.tether_wrench))

    @staticmethod
    def _wanted(publisher) -> bool:
        """Whether any reader is matched (building and sending a message costs ~50 us)."""
        return publisher.get_subscription_count() > 0

    def _publish_aiding(self, stamp, measurements: list[Any]) -> None:
        for m in measurements:
            kind = type(m).__name__
            if kind not in self._aiding_publishers:
                raise PlantConfigError(f"unknown measurement type {kind}")
            if not self._wanted(self._aiding_publishers[kind]):
                continue
            if kind == "DvlMeasurement":
                if m.valid:  # a DVL without bottom lock sends nothing
                    self.pub_dvl.publish(convert.dvl_to_msg(stamp, m.velocity_frd, m.variance,
                                                            self.dvl_frame))
            elif kind == "PressureMeasurement":
                self.pub_pressure.publish(convert.pressure_to_msg(stamp, m.pressure_pa,
                                                                  m.variance))
            else:
                self.pub_fix.publish(convert.position_fix_to_msg(stamp, m.p_ned,
                                                                 m.covariance_ned))

    def _report_timeout(self, t_ns: int, latest: tuple[int, np.ndarray] | None) -> None:
        self.stats["timeouts"] += 1
        missing = next((f"{node} (no publisher on {topic})" for topic, node in CHAIN
                        if self.count_publishers(topic) == 0
                        and (topic != "odometry" or self.count_subscribers(topic) > 0)), None)
        last = "none" if latest is None else f"{latest[0] * 1e-9:.3f} s"
        link = missing or "a node of the chain (all links have publishers)"
        self._report(
            WARN,
            f"no thrusters/command stamped {t_ns * 1e-9:.3f} s within "
            f"{self.step_timeout if t_ns else self.first_step_timeout} s; "
            f"missing link: {link}; stepping with the last command (stamped {last})",
            {"timeouts": self.stats["timeouts"], "step": self.plant.step_index})

    def _report_status(self) -> None:
        lat50, lat99 = _percentiles(self._latency)
        jit50, jit99 = _percentiles(self._period_error)
        wall = time.monotonic() - self._wall_start
        self._report(OK, "stepping", {
            "sim_time_s": f"{self.plant.time:.3f}", "steps": self.stats["steps"],
            "real_time_factor": f"{self.plant.time / wall:.2f}" if wall > 0 else "nan",
            "timeouts": self.stats["timeouts"], "rejected_commands": self.stats["rejected"],
            "latency_p50_ms": f"{lat50 * 1e3:.3f}", "latency_p99_ms": f"{lat99 * 1e3:.3f}",
            "period_jitter_p50_ms": f"{jit50 * 1e3:.3f}",
            "period_jitter_p99_ms": f"{jit99 * 1e3:.3f}"})

    def _done(self) -> None:
        # Log the figures before the "done" diagnostic: bringup stops the graph on it.
        lat50, lat99 = _percentiles(self._latency)
        jit50, jit99 = _percentiles(self._period_error)
        wall = time.monotonic() - self._wall_start
        self.get_logger().info(
            f"done: {self.plant.time:.3f} s simulated in {self.stats['steps']} steps, "
            f"{self.stats['timeouts']} timeouts, {wall:.2f} s wall; "
            f"latency sensor->command p50 {lat50 * 1e3:.3f} ms p99 {lat99 * 1e3:.3f} ms; "
            f"period jitter p50 {jit50 * 1e3:.3f} ms p99 {jit99 * 1e3:.3f} ms")
        self._report_status()
        self._report(OK, "done", {"sim_time_s": f"{self.plant.time:.3f}"})

    def _report(self, level: int, message: str, values: dict[str, Any] | None = None) -> None:
        """Publish one diagnostic status of this node and log warnings and errors."""
        status = make_status(f"{self.get_namespace().rstrip('/')}/{self.get_name()}", 0,
                             message, values)
        status.level = bytes([level])
        self.diag.publish(status)
        if level == WARN:
            self.get_logger().warning(message)
        elif level == ERROR:
            self.get_logger().error(message)

    def destroy_node(self) -> None:
        """Stop the stepping thread, then destroy the node."""
        self._stop.set()
        if self._thread is not None and self._thread.is_alive():
            self._thread.join(timeout=5.0)
        super().destroy_node()


def main(args: list[str] | None = None) -> int:
    """Console script ``auv-plant``."""
    holder: dict[str, PlantNode] = {}

    def factory() -> PlantNode:
        holder["node"] = PlantNode()
        return holder["node"]

    code = run_node(factory, args)
    if code == 0 and "node" in holder and holder["node"].failed:
        code = 1
    return code


if __name__ == "__main__":
    raise SystemExit(main())
