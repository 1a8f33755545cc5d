"""``parafoil-sim``: the live 100 Hz backend node (node name ``parafoil_sim``).

Thin by design: parameters in, model stepped, adapters out (msg_adapters), recorder fed. The
physics lives in parafoil_sim_ros.model, the pacing in pacing.py, the toggle watchdog in
commands.py. Every topic name is relative except /clock, /diagnostics and /tf, so
``--ros-args -r __ns:=/jumper1`` runs another trainee beside the first.
"""
import os
import sys
import time

import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import PoseStamped, TwistStamped, Vector3Stamped
from nav_msgs.msg import Odometry
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import FluidPressure, Joy, Temperature
from std_msgs.msg import String
from std_srvs.srv import SetBool, Trigger

from msg_adapters.ros_messages import BadToggleMessage, StateMessages, stamp
from . import __version__
from .bags.runs import RunRecordings
from .commands import ToggleCommands
from .model.canopy import CanopyFileError
from .model.scenario import ScenarioFileError, load_scenario
from .model.simulator import SimulationDiverged
from .pacing import Pacer
from .paths import resolve_config_path

try:  # tf2_msgs ships with a full ROS 2 install, not as a PyPI wheel
    from tf2_msgs.msg import TFMessage
except ImportError:
    TFMessage = None

STATE_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
# Best effort on the subscription matches both reliable and best-effort publishers.
COMMAND_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT)
LATCHED_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
TF_QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
# How each QoS is offered, for the bag's offered_qos_profiles.
OFFERED = {id(STATE_QOS): ("reliable", "volatile", 10), id(COMMAND_QOS): ("best_effort", "volatile", 10),
           id(LATCHED_QOS): ("reliable", "transient_local", 1), id(TF_QOS): ("reliable", "volatile", 100)}
RECORD_AFTER_TOUCHDOWN_NS = 1_000_000_000  # a run's bag closes one sim second after touchdown
DIAGNOSTICS_PERIOD_S = 1.0
LOG_THROTTLE_S = 2.0


class StartupError(RuntimeError):
    """A parameter or file that stops start-up; the message names it."""


def _range(low, high):
    return FloatingPointRange(from_value=float(low), to_value=float(high), step=0.0)


PARAMETERS = [
    # name, default, description, ranges
    ("scenario", "scenarios/default.yaml", "scenario file (relative paths: the package's config/)", {}),
    ("rate_hz", 100.0, "timer rate [Hz]; the model step is the scenario's dt_s", {"floating_point_range": [_range(1, 1000)]}),
    ("real_time_factor", 1.0, "sim seconds per wall second; 0 runs as fast as possible",
     {"floating_point_range": [_range(0, 1000)]}),
    ("command_timeout_s", 0.5, "sim seconds without toggles before they ease to hands up",
     {"floating_point_range": [_range(0.01, 3600)]}),
    ("toggle_axes", [0, 1], "Joy axes indices of the left and right toggle", {}),
    ("toggle_input_range", [0.0, 1.0], "Joy axis values at [hands up, full brake]; [1.0, -1.0] for a trigger", {}),
    ("record", True, "record every run to MCAP", {}),
    ("bag_dir", "bags", "directory for recorded runs", {}),
    ("publish_clock", True, "publish /clock (turn off on all but one instance sharing a graph)", {}),
    ("max_catch_up_steps", 10, "steps one tick may run to catch up before counting an overrun",
     {"integer_range": [IntegerRange(from_value=1, to_value=1000, step=1)]}),
    ("realtime_priority", 0, "SCHED_FIFO priority for the node's threads (needs CAP_SYS_NICE); 0 = normal",
     {"integer_range": [IntegerRange(from_value=0, to_value=99, step=1)]}),
]


class ParafoilSimNode(Node):
    def __init__(self, **node_kwargs):
        super().__init__("parafoil_sim", **node_kwargs)
        for name, default, description, ranges in PARAMETERS:
            self.declare_parameter(name, default, ParameterDescriptor(description=description, **ranges))
        p = {name: self.get_parameter(name).value for name, *_ in PARAMETERS}
        self.params = p
        try:
            self.scenario = load_scenario(resolve_config_path(p["scenario"]))
            self.simulator = self.scenario.build_simulator()
            self.commands = ToggleCommands(p["toggle_axes"], p["toggle_input_range"], p["command_timeout_s"])
            self.pacer = Pacer(self.scenario.dt_s, p["real_time_factor"], p["max_catch_up_steps"])
        except (ScenarioFileError, CanopyFileError, ValueError, RuntimeError) as error:
            raise StartupError(str(error)) from None
        if p["realtime_priority"] > 0:
            if p["real_time_factor"] == 0:
                raise StartupError("realtime_priority needs real_time_factor > 0: an unpaced loop at SCHED_FIFO "
                                   "would starve the machine")
            self._use_realtime_priority(p["realtime_priority"])
        self.dt_ns = int(round(self.scenario.dt_s * 1e9))
        self.origin_enu_m = (self.scenario.east_m, self.scenario.north_m, 0.0)
        self.clock_ns = self.dt_ns  # sim time of the state about to be published; /clock is never 0
        self.paused = False
        self.diverged = None
        self.run_index = 0
        self._rate_sample = None  # (wall time, steps) at the last diagnostics, for achieved rates

        self._offered = {}

        def pub(msg_type, name, qos):
            publisher = self.create_publisher(msg_type, name, qos)
            self._offered[publisher] = OFFERED[id(qos)]
            return publisher
        self.pub_pose = pub(PoseStamped, "pose", STATE_QOS)
        self.pub_twist = pub(TwistStamped, "twist", STATE_QOS)
        self.pub_odom = pub(Odometry, "odom", STATE_QOS)
        self.pub_air_velocity = pub(Vector3Stamped, "air_data/velocity", STATE_QOS)
        self.pub_wind = pub(Vector3Stamped, "air_data/wind", STATE_QOS)
        self.pub_pressure = pub(FluidPressure, "air_data/static_pressure", STATE_QOS)
        self.pub_temperature = pub(Temperature, "air_data/temperature", STATE_QOS)
        self.pub_toggles = pub(Joy, "toggles/applied", STATE_QOS)
        self.pub_phase = pub(String, "phase", LATCHED_QOS)
        self.pub_clock = pub(Clock, "/clock", STATE_QOS) if p["publish_clock"] else None
        self.pub_diagnostics = pub(DiagnosticArray, "/diagnostics", STATE_QOS)
        self.pub_tf = pub(TFMessage, "/tf", TF_QOS) if TFMessage is not None else None
        if self.pub_tf is None:
            self.get_logger().info("tf2_msgs is not installed (PyPI wheels): /tf is not published; "
                                   "pose and odom carry the same map -> base_link transform")
        self.sub_toggles = self.create_subscription(Joy, "toggles", self._on_toggles, COMMAND_QOS)
        self.create_service(Trigger, "reset", self._on_reset)
        self.create_service(SetBool, "pause", self._on_pause)
        period_s = 1.0 / p["rate_hz"] if p["real_time_factor"] > 0 else 0.0
        self.create_timer(period_s, self._on_tick)
        self.create_timer(DIAGNOSTICS_PERIOD_S, self._publish_diagnostics)

        self._phase = None
        self._touchdown_clock_ns = None
        self.recordings = RunRecordings(p["bag_dir"], self.get_namespace(), self.get_logger()) if p["record"] else None
        if self.recordings is not None:
            self.recordings.recover_unfinished()
            self._start_run_recording()
        self._publish_state(self.simulator.observation)
        self.get_logger().info(
            f"parafoil_sim {__version__}: {self.scenario.path} ({self.scenario.canopy.name}, "
            f"{self.scenario.payload_mass_kg:g} kg, {self.scenario.altitude_m:g} m), step {self.scenario.dt_s} s, "
            f"rate {p['rate_hz']:g} Hz, real-time factor {p['real_time_factor']:g}")

    def _use_realtime_priority(self, priority):
        """Like `chrt -f`: the timer's wake-ups stop queueing behind other work (reference/ros2.md 2)."""
        try:
            os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(priority))
            self.get_logger().info(f"running SCHED_FIFO at priority {priority}")
        except (PermissionError, OSError) as error:
            self.get_logger().warning(f"realtime_priority {priority} not granted ({error}); running normally")

    # -- the loop ---------------------------------------------------------------------------
    def _on_tick(self):
        if self.paused:
            return
        start = time.monotonic()
        due = self.pacer.steps_due(start)
        steps = 0
        while (steps < due) if due is not None else self.pacer.budget_left(start, time.monotonic()):
            self._step_once()
            steps += 1
        self.pacer.done(steps, start, time.monotonic())

    def _step_once(self):
        left, right, _ = self.commands.command(self.clock_ns)
        self.clock_ns += self.dt_ns
        if self.diverged is None:
            try:
                observation = self.simulator.step(left, right)
            except SimulationDiverged as error:
                self.diverged = str(error)
                self.get_logger().error(f"{error}; holding the last state until reset")
                observation = self.simulator.observation
        else:
            observation = self.simulator.observation
        self._publish_state(observation)

    def _publish_state(self, observation):
        m = StateMessages(observation, self.clock_ns, self.origin_enu_m)
        outputs = [(self.pub_pose, m.pose), (self.pub_twist, m.twist), (self.pub_odom, m.odom),
                   (self.pub_air_velocity, m.air_velocity), (self.pub_wind, m.wind),
                   (self.pub_pressure, m.static_pressure), (self.pub_temperature, m.temperature),
                   (self.pub_toggles, m.toggles)]
        if self.pub_clock is not None:
            outputs.insert(0, (self.pub_clock, m.clock))
        if self.pub_tf is not None:
            outputs.append((self.pub_tf, TFMessage(transforms=[m.transform])))
        phase = "landed" if observation.landed else "flying"
        if phase != self._phase:
            self._phase = phase
            outputs.append((self.pub_phase, String(data=phase)))
            if observation.landed:
                td = observation.touchdown
                self._touchdown_clock_ns = self.clock_ns
                self.get_logger().info(f"touchdown at t = {td.t_s:.2f} s: vertical {td.vertical_speed_mps:.2f} m/s, "
                                       f"horizontal {td.horizontal_speed_mps:.2f} m/s")
        for publisher, msg in outputs:
            publisher.publish(msg)
        self._record(outputs)

    # -- recording --------------------------------------------------------------------------
    def _record(self, outputs):
        if self.recordings is None or not self.recordings.active:
            return
        for publisher, msg in outputs:
            self.recordings.record(publisher.topic_name, msg, self.clock_ns, self._offered[publisher])
        if self._touchdown_clock_ns is not None and self.clock_ns - self._touchdown_clock_ns >= RECORD_AFTER_TOUCHDOWN_NS:
            self.recordings.finish()  # the run (start-up to touchdown) is complete

    def _start_run_recording(self):
        self.recordings.start(self.run_index, self.scenario, self.params, self.clock_ns,
                              self.get_fully_qualified_name())

    def close(self):
        """Finish recording (SIGINT/SIGTERM): nothing queued is lost and the file is indexed."""
        if self.recordings is not None:
            self.recordings.close()

    # -- inputs -----------------------------------------------------------------------------
    def _on_toggles(self, msg):
        if self.recordings is not None:  # exactly as received, stamped with the sim time of receipt
            self.recordings.record(self.sub_toggles.topic_name, msg, self.clock_ns, OFFERED[id(COMMAND_QOS)])
        try:
            if self.commands.accept(msg, self.clock_ns):
                self.get_logger().warning("toggle value outside toggle_input_range: clamped",
                                          throttle_duration_sec=LOG_THROTTLE_S)
        except BadToggleMessage as error:
            self.get_logger().warning(f"rejected toggle message: {error} "
                                      f"({self.commands.counters.rejected} rejected so far)",
                                      throttle_duration_sec=LOG_THROTTLE_S)

    def _on_reset(self, _request, response):
        if self.recordings is not None:
            self.recordings.finish()
        self.simulator.reset()
        self.commands.reset()
        self.pacer.restart(time.monotonic())
        self.diverged = None
        self.run_index += 1
        self._phase = None
        self.clock_ns += self.dt_ns  # the new run's first state is one step later: sim time never goes back
        self._touchdown_clock_ns = None
        if self.recordings is not None:
            self._start_run_recording()
        self._publish_state(self.simulator.observation)
        response.success = True
        response.message = f"run {self.run_index} started from the scenario's initial state"
        self.get_logger().info(response.message)
        return response

    def _on_pause(self, request, response):
        self.paused = bool(request.data)
        if not self.paused:
            self.pacer.restart(time.monotonic())
        response.success = True
        response.message = "paused" if self.paused else "running"
        return response

    # -- diagnostics ------------------------------------------------------------------------
    def _publish_diagnostics(self):
        stats = self.pacer.stats
        observation = self.simulator.observation
        _, _, timed_out = self.commands.command(self.clock_ns)
        command_age = self.commands.age_s(self.clock_ns)
        values = {
            "sim_time_s": self.clock_ns / 1e9,
            "run": self.run_index,
            "paused": self.paused,
            "steps": stats.steps,
            "overruns": stats.overruns,
            "command_age_s": "none yet" if command_age is None else f"{command_age:.3f}",
            "commands_received": self.commands.counters.received,
            "commands_rejected": self.commands.counters.rejected,
            "commands_clamped": self.commands.counters.clamped,
            "command_timeouts": self.commands.counters.timeouts,
            "toggle_left": observation.toggles.left,
            "toggle_right": observation.toggles.right,
            "altitude_m": observation.height_m,
            "phase": self._phase,
            **(self.recordings.status() if self.recordings is not None else {"recorder": "off"}),
            **{k: f"{v:.3f}" for k, v in stats.summary().items()},
            **self._rate_figures(),
        }
        if observation.touchdown is not None:
            values["touchdown_vertical_mps"] = observation.touchdown.vertical_speed_mps
            values["touchdown_horizontal_mps"] = observation.touchdown.horizontal_speed_mps
        level, message = DiagnosticStatus.OK, "stepping"
        recorder_state = values["recorder"]
        if self.diverged:
            level, message = DiagnosticStatus.ERROR, self.diverged
        elif recorder_state.startswith("stopped"):
            level, message = DiagnosticStatus.WARN, f"recording {recorder_state}; simulation continues"
        elif timed_out:
            level, message = DiagnosticStatus.WARN, "no toggle command within command_timeout_s: hands up"
        elif self.paused:
            message = "paused"
        status = DiagnosticStatus(level=level, name=f"{self.get_fully_qualified_name()}: simulator",
                                  hardware_id=self.scenario.canopy.name, message=message,
                                  values=[KeyValue(key=k, value=str(v)) for k, v in values.items()])
        array = DiagnosticArray(status=[status])
        array.header.stamp = stamp(self.clock_ns)
        self.pub_diagnostics.publish(array)
        if self.recordings is not None:
            self.recordings.record(self.pub_diagnostics.topic_name, array, self.clock_ns,
                                   self._offered[self.pub_diagnostics])

    def _rate_figures(self):
        now = time.monotonic()
        steps, previous = self.pacer.stats.steps, self._rate_sample
        self._rate_sample = (now, steps)
        if previous is None or now <= previous[0]:
            return {}
        step_rate = (steps - previous[1]) / (now - previous[0])
        return {"achieved_rate_hz": f"{step_rate:.2f}", "real_time_factor": f"{step_rate * self.scenario.dt_s:.3f}"}


def make_executor():
    """rclpy's EventsExecutor where it works (a third less CPU, reference/ros2.md 2), else single-threaded."""
    try:
        from rclpy.experimental import EventsExecutor
        return EventsExecutor()
    except Exception:  # noqa: BLE001 - any failure to build it leaves the portable executor
        return SingleThreadedExecutor()


def main(args=None):
    rclpy.init(args=args)
    try:
        node = ParafoilSimNode()
    except StartupError as error:
        print(f"parafoil-sim: cannot start: {error}", file=sys.stderr)
        rclpy.try_shutdown()
        return 2
    executor = make_executor()
    executor.add_node(node)
    try:
        # spin_once in a loop, not spin(): EventsExecutor.spin() in rclpy 9.1 ignores shutdown
        # (measured here: it kept a core busy after SIGTERM); this loop ends on SIGINT/SIGTERM.
        while rclpy.ok():
            executor.spin_once(timeout_sec=0.1)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.close()
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
