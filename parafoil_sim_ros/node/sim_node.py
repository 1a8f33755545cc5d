"""``parafoil-sim [--ros-args ...]``: the live 100 Hz backend node (node name ``parafoil_sim``).

ROS wiring only. The run core (core/session.py) holds the commands, the sim clock, the steps and the
events; pacing.py decides how many fixed steps a timer tick owes; frame_outputs.py forms each frame's
messages once, which the node publishes, records into the run's bag (bags/runs.py) and relays to the
live view. Parameters (parameters.py) apply live (the node's own through NODE_PARAMETER_EFFECTS) or are
refused with a reason. Every topic name is relative except /clock, /diagnostics, /tf and
/parameter_events, so ``--ros-args -r __ns:=/jumper1`` runs another trainee beside the first.
"""
import array
import json
import os
import sys
import time
from pathlib import Path

import numpy as np
import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import PoseStamped, TwistStamped, Vector3Stamped
from nav_msgs.msg import Odometry
from rcl_interfaces.msg import ParameterEvent, SetParametersResult
from rclpy.exceptions import ParameterException
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter as RosParameter
from rclpy.duration import Duration
from rclpy.qos import DurabilityPolicy, LivelinessPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import FluidPressure, Joy, Temperature
from std_msgs.msg import String
from std_srvs.srv import SetBool, Trigger
from tf2_msgs.msg import TFMessage  # built from its definition at set-up (interfaces/)
from visualization_msgs.msg import MarkerArray

from msg_adapters.cdr import to_cdr
from msg_adapters.markers import SceneMarkers
from msg_adapters.state import stamp

from .. import __version__
from ..bags.bag_files import PARAMETER_EVENTS_TOPIC
from ..bags.branch import Branch
from ..bags.runs import RunRecordings
from ..common.cli import StopRequest, split_ros_args, start_rclpy
from ..common.paths import resolve_config_path
from ..core.conditions import CONDITION_PARAMETERS, Conditions, scenario_conditions
from ..core.frames import canopy_offset_flu, enu_state
from ..core.commands import DeadMan
from ..core.inputs import CommandLost, JumpAction, ParameterChange, Toggles
from ..core.session import RUN_PARAMETERS, Session
from ..model import ACTIONS as JUMP_ACTIONS, CanopyFileError, ScenarioFileError, load_scenario
from .call_limits import COMMAND_CALLS_PER_S, serve_limited
from .diagnostics import simulator_status
from .frame_outputs import LATCHED_WORDS, FrameOutputs
from .log_limits import CauseLog
from .pacing import Pacer
from .parameters import PARAMETERS, SIM_TIME_REFUSAL, refusal
from .sim_control import JUMPER, SimulationControl

STATE_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
# Best effort on the subscription matches both reliable and best-effort publishers.
COMMAND_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT)
LATCHED_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)
TF_QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)
PARAMETER_EVENTS_QOS = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)  # rclpy's own
DIAGNOSTICS_PERIOD_S = 1.0
# sim_status's period [s of wall time], published by the tick (paused or not; the state topics stop
# while paused): a front-end that hears nothing for a few of them knows its picture is frozen. The
# tick rather than a timer of its own, which at a real-time factor the CPU cannot give queued its
# events behind the tick's until calls waited seconds.
STATUS_PERIOD_S = 0.1
# sim_status offers a deadline of two and a half periods (a late tick is not a missed one) and a
# liveliness that only its own messages assert, so a DDS front-end that requests them (a deadline or
# lease at least these) is told by its middleware when the node stops, hung or gone
STATUS_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE,
                        deadline=Duration(seconds=2.5 * STATUS_PERIOD_S),
                        liveliness=LivelinessPolicy.MANUAL_BY_TOPIC,
                        liveliness_lease_duration=Duration(seconds=5 * STATUS_PERIOD_S))
BRANCHING = "refused: re-flying the recorded run to its branch point; the run is live in a moment"
UNPACED_MAX_BACKLOG = 5_000  # messages (about 5 sim seconds): at real_time_factor 0 the writer sets the pace
UNPACED_ACTION_STEPS = 100   # a simulate_steps goal's steps a tick at real_time_factor 0 (1 s of sim time)
LEVELS = {"OK": DiagnosticStatus.OK, "WARN": DiagnosticStatus.WARN, "ERROR": DiagnosticStatus.ERROR}

RESET = "reset"  # the service that starts a new run (also offered to viewers that may steer)
# What a live change of each of the node's own parameters does: a method of the node, called once the
# change is in self.params. The run's own parameters (the toggle mapping, the watchdog, the conditions)
# are the session's (Session.take); any other parameter is fixed_because (parameters.py).
NODE_PARAMETER_EFFECTS = {"real_time_factor": "_retime", "rate_hz": "_retime", "max_catch_up_steps": "_set_catch_up",
                          "foxglove_client_publish": "_set_client_publish", "bag_dir_max_mb": "_set_bag_dir_max_mb",
                          "record": "_set_record"}


def offered(qos):
    """A QoS profile's policies as bag_files.qos_profiles takes them (the bag's offered_qos_profiles):
    reliability, durability, depth, deadline and lease in ns (0 for rclpy's default, infinite),
    liveliness. rosbag2 records what the graph reports of a publisher, where the middleware has
    resolved a system-default liveliness to Fast DDS's automatic."""
    liveliness = qos.liveliness.name.lower()
    return (qos.reliability.name.lower(), qos.durability.name.lower(), qos.depth, qos.deadline.nanoseconds,
            "automatic" if liveliness == "system_default" else liveliness, qos.liveliness_lease_duration.nanoseconds)


def parameter_value(value):
    """A parameter value as plain Python (rclpy gives arrays as array.array), so it stores as JSON."""
    return list(value) if isinstance(value, (array.array, tuple)) else value


def target_in_map(target, origin_enu_m):
    """A scenario's landing target ({east_m, north_m, radius_m}, world ENU) as (east, north, radius) in
    the map frame whose origin is origin_enu_m (Session.origin_enu_m), or None."""
    if target is None:
        return None
    return target["east_m"] - origin_enu_m[0], target["north_m"] - origin_enu_m[1], target["radius_m"]


class StartupError(RuntimeError):
    """A parameter or file that stops start-up; the message names it."""


class ParafoilSimNode(Node):
    def __init__(self, **node_kwargs):
        super().__init__("parafoil_sim", **node_kwargs)
        self.log = self.get_logger()
        p = self.params = self._declare_parameters([q for q in PARAMETERS if q.default is not None])
        if self.get_parameter("use_sim_time").value:
            raise StartupError(SIM_TIME_REFUSAL)
        try:
            self.branch = (Branch(Path(p["branch_from"]).expanduser(), p["branch_bookmark"], p["branch_at_s"])
                           if p["branch_from"] else None)
            scenario = self.branch.scenario if self.branch else load_scenario(resolve_config_path(p["scenario"]))
            # the conditions' parameters default to the scenario's own (a branch's: its recorded run's)
            p.update(self._declare_parameters([q for q in PARAMETERS if q.default is None],
                                              {**scenario_conditions(scenario), **self._recorded_run_parameters()}))
            if self.branch:
                self._take_recorded_run_parameters()
            self.session = Session(scenario, p)
            self.pacer = Pacer(scenario.dt_s, p["real_time_factor"], p["max_catch_up_steps"],
                               tick_period_s=1.0 / p["rate_hz"])
        except (ScenarioFileError, CanopyFileError, ValueError, RuntimeError) as error:
            raise StartupError(str(error)) from None
        except OSError as error:  # a branch's bag that cannot be read
            raise StartupError(f"branch_from: cannot read {error.filename or p['branch_from']}: "
                               f"{error.strerror or error}") from None
        if (reason := refusal("real_time_factor", p["real_time_factor"], p)) is not None:
            raise StartupError(reason)  # the same rule as a live change
        self.recordings = RunRecordings(p["bag_dir"], self.get_namespace(), self.log, p["bag_dir_max_mb"])
        if p["record"] and (reason := self.recordings.cannot_record()) is not None:
            raise StartupError(f"{reason} (or start with -p record:=false)")
        if p["realtime_priority"] > 0:
            self._use_realtime_priority(p["realtime_priority"])
        self._rate_sample = None  # (wall time, steps) at the last diagnostics, for achieved rates

        self._offered = {}
        self._publisher_by_name = {}  # by the name each was created with (frame_outputs.py names them so)
        for msg_type, name in ((PoseStamped, "pose"), (TwistStamped, "twist"), (Odometry, "odom"),
                               (Vector3Stamped, "air_data/velocity"), (Vector3Stamped, "air_data/wind"),
                               (FluidPressure, "air_data/static_pressure"), (Temperature, "air_data/temperature"),
                               (Joy, "toggles/applied"), (MarkerArray, "markers")):
            self._publisher(msg_type, name, STATE_QOS)
        # the phase, which canopy carries the jumper (none, main, reserve), the malfunction in force and the
        # landing report (JSON: landing.LandingReport) and the landing pattern's plan (JSON: pattern.PatternPlan):
        # latched, sent on change
        for name in (*LATCHED_WORDS, "landing", "pattern"):
            self._publisher(String, name, LATCHED_QOS)
        self.pub_jump_actions = self._publisher(String, "jump_actions", STATE_QOS)
        self.pub_bookmarks = self._publisher(String, "bookmarks", LATCHED_QOS)  # the run's, core/bookmarks.py
        # the dead-man's releases (core/commands.py), recorded and published as jump actions are
        self.pub_toggles_released = self._publisher(String, "toggles/released", STATE_QOS)
        self.dead_man = DeadMan()
        self.pub_status = self._publisher(String, "sim_status", STATUS_QOS)  # JSON: Session.link_status
        self._next_status_s = 0.0  # when the tick next publishes sim_status [monotonic s]
        simulator = self.session.simulator
        canopies = {"main": (scenario.canopy, canopy_offset_flu(simulator.mass_props))}
        if scenario.reserve_canopy is not None:
            canopies["reserve"] = (scenario.reserve_canopy, canopy_offset_flu(simulator.reserve.mass_props))
        self.scene = SceneMarkers(canopies)
        if p["publish_clock"]:
            self._publisher(Clock, "/clock", STATE_QOS)
        self.pub_diagnostics = self._publisher(DiagnosticArray, "/diagnostics", STATE_QOS)
        self._publisher(TFMessage, "/tf", TF_QOS)
        self.frame_outputs = FrameOutputs(self.scene, p["publish_clock"],
                                          target_in_map(scenario.target, self.session.origin_enu_m))
        self._log_input = CauseLog(self.log.warning)  # refused input: one line a second per cause
        self.sub_toggles = self.create_subscription(Joy, "toggles", self._on_toggles_received, COMMAND_QOS)
        self.live_view = self._open_live_view()
        self._serve(Trigger, RESET, self._on_reset)
        self._serve(SetBool, "pause", self._on_pause)
        self.simulation_control = SimulationControl(self, self, self._serve)
        self._serve(Trigger, "bookmark", self._on_bookmark)
        for action in JUMP_ACTIONS:
            self._serve(Trigger, action,
                        lambda _request, response, action=action: self._on_jump_action(action, response))
        self.tick_timer = self.create_timer(self._tick_period_s(), self._on_tick)
        self.create_timer(DIAGNOSTICS_PERIOD_S, self._publish_diagnostics)
        self.add_on_set_parameters_callback(self._check_parameters)
        self.add_post_set_parameters_callback(self._apply_parameters)

        if p["record"]:
            self.recordings.recover_unfinished()  # in the background, retention after it
        frame = self.session.start(self.branch.first_stamp_ns if self.branch else None)
        if p["record"]:
            self._start_recording(frame)
        self._output(frame)
        self.log.info(
            f"parafoil_sim {__version__}: {scenario.path} ({scenario.canopy.name}, "
            f"{scenario.payload_mass_kg:g} kg, {scenario.altitude_m:g} m), step {scenario.dt_s} s, "
            f"rate {p['rate_hz']:g} Hz, real-time factor {p['real_time_factor']:g}")

    # -- set-up ---------------------------------------------------------------------------------
    def _recorded_run_parameters(self):
        """A branch's run parameters as its recording started (core/session.RUN_PARAMETERS); {} without one."""
        recorded = self.branch.parameters if self.branch else {}
        return {name: recorded[name] for name in RUN_PARAMETERS if name in recorded}

    def _take_recorded_run_parameters(self):
        """A branch re-flies its recorded run, so the run's parameters are the recording's, whatever -p said:
        set before the change callbacks exist, so nothing is recorded as a change."""
        differing = {name: value for name, value in self._recorded_run_parameters().items()
                     if self.params[name] != value}
        if differing:
            self.set_parameters([RosParameter(name, value=value) for name, value in differing.items()])
            self.params.update(differing)
            self.log.warning("branch: the recorded run's " + ", ".join(f"{k} = {v}" for k, v in differing.items())
                             + " (a branch re-flies the recorded run)")

    def _declare_parameters(self, parameters, defaults=None):
        """These parameters with their descriptors (defaults overriding theirs); a bad -p value
        becomes a StartupError naming it."""
        values = {}
        for parameter in parameters:
            default = (defaults or {}).get(parameter.name, parameter.default)
            try:
                self.declare_parameter(parameter.name, default, parameter.descriptor())
            except ParameterException as error:
                raise StartupError(f"parameter {parameter.name}: {error}") from None
            values[parameter.name] = parameter_value(self.get_parameter(parameter.name).value)
        return values

    def _publisher(self, msg_type, name, qos):
        publisher = self.create_publisher(msg_type, name, qos)
        self._offered[publisher] = (publisher.topic_name, offered(qos))  # resolved name, looked up once
        self._publisher_by_name[name] = publisher
        return publisher

    def _serve(self, srv_type, name, callback, calls_per_s=COMMAND_CALLS_PER_S):
        """A service answering every call, a flood's above calls_per_s refused at once (call_limits.py)."""
        return serve_limited(self, srv_type, name, callback, calls_per_s, self._log_input)

    def _open_live_view(self):
        """The Foxglove server offering every published topic, or None (port 0, or it cannot open:
        the simulation runs without it and says why)."""
        p = self.params
        if p["foxglove_port"] == 0:
            return None
        try:
            from .live_view import LiveView, LiveViewError
        except ImportError as error:  # websockets: rosdep key python3-websockets, or pip install websockets
            self.log.warning(f"Foxglove live view unavailable ({error}); install python3-websockets")
            return None
        try:
            view = LiveView(p["foxglove_address"], p["foxglove_port"], self.sub_toggles.topic_name,
                            p["foxglove_client_publish"], name=self.get_fully_qualified_name(),
                            max_rate_hz=p["foxglove_max_rate_hz"], allowed_origins=p["foxglove_allowed_origins"],
                            services={self.resolve_service_name(action): action for action in (*JUMP_ACTIONS, RESET)},
                            log=self.log.warning)
        except LiveViewError as error:
            self.log.warning(f"{error}; running without the live view")
            return None
        for publisher, (topic, _) in self._offered.items():
            view.offer(topic, publisher.msg_type,
                       latched=publisher.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL)
        self.log.info(f"Foxglove live view: ws://{p['foxglove_address']}:{view.port}"
                      + (" (viewers may steer: toggles, jump actions, reset)" if p["foxglove_client_publish"] else ""))
        return view

    def _tick_period_s(self):
        return 1.0 / self.params["rate_hz"] if self.params["real_time_factor"] > 0 else 0.0

    def _use_realtime_priority(self, priority):
        """Like `chrt -f`: the timer's wake-ups stop queueing behind other work (docs/ros.md)."""
        try:
            os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(priority))
            self.log.info(f"running SCHED_FIFO at priority {priority}")
        except (PermissionError, OSError) as error:
            self.log.warning(f"realtime_priority {priority} not granted ({error}); running normally")

    # -- the loop -------------------------------------------------------------------------------
    def _on_tick(self):
        if self.branch is not None:
            self._fly_branch()
            return
        while self.live_view is not None and self.live_view.received_toggles:
            self._on_toggles(self.live_view.received_toggles.popleft())  # as if over DDS: checked, recorded
        while self.live_view is not None and self.live_view.received_calls:
            self._on_viewer_call(self.live_view.received_calls.popleft())
        now_s = time.monotonic()
        self._publish_status_if_due(now_s)
        self._release_if_silent(now_s)
        if self.session.paused:
            if self.live_view is not None:
                self.live_view.send_held()  # the view shows where the run stands
            start = time.monotonic()
            if self.simulation_control.stepping:  # a simulate_steps goal, at the node's pace
                due = self.pacer.steps_due(start)
                self.pacer.done(self.simulation_control.run_action_steps(
                    due if due is not None else UNPACED_ACTION_STEPS), start, time.monotonic())
            else:  # step_simulation calls, as fast as a tick's budget allows
                self.simulation_control.run_called_steps(lambda: self.pacer.budget_left(start, time.monotonic()))
            return
        start = time.monotonic()
        due = self.pacer.steps_due(start)
        steps = 0
        while ((steps < due and self.pacer.budget_left(start, time.monotonic())) if due is not None
               else self._unpaced_may_step(start)):
            self._output(self.session.step())
            steps += 1
        self.pacer.done(steps, start, time.monotonic(), owed=due)

    def _fly_branch(self):
        """Re-fly the recorded run towards the branch point (bags/branch.py), as fast as the recorder
        writes, with every recorded input at its recorded sim time; then hand the run over live."""
        if self.live_view is not None:
            self.live_view.received_toggles.clear()  # a viewer's toggles wait for the live run
            while self.live_view.received_calls:
                self._on_viewer_call(self.live_view.received_calls.popleft())
        self._publish_status_if_due(time.monotonic())
        branch, detail = self.branch, None
        for _ in range(UNPACED_ACTION_STEPS):
            if branch.reached(self.session.clock_ns) or self.recordings.backlog() >= UNPACED_MAX_BACKLOG:
                break
            for record in branch.due(self.session.clock_ns):
                self._take_recorded(record)
            frame = self.session.step()
            self._output(frame)
            if (detail := branch.differs(frame, self.session.origin_enu_m)) is not None:
                break
        if detail is not None:
            self.log.error(f"branch: the run re-flown from {branch.bag} differs from its recording ({detail}); "
                           "live from here")
        elif not branch.reached(self.session.clock_ns):
            return
        else:
            self.log.info(f"branch: {branch.bag} re-flown exactly to {branch.run_time_s:.2f} s of run time; "
                          "the run is live")
        self.branch = None
        self.dead_man.forget()  # the wall-time silence of the re-flight is nobody's
        self.pacer.restart(time.monotonic())

    def _take_recorded(self, record):
        """A recorded input, taken and recorded again as the live node took it (core/inputs.py)."""
        if isinstance(record, Toggles):
            self._on_toggles(record.message)
        elif isinstance(record, ParameterChange):
            run_values = {name: value for name, value in record.values.items() if name in RUN_PARAMETERS}
            if run_values:  # the node's own (its pacing, its recording) stay this node's
                self.set_parameters([RosParameter(name, value=value) for name, value in run_values.items()])
        else:  # a jump action, the dead-man's release
            self._record(self.session.take(record).to_record)

    def _unpaced_may_step(self, tick_start_s):
        """As fast as possible, but never faster than the recorder writes: everything is recorded."""
        return (self.pacer.budget_left(tick_start_s, time.monotonic())
                and self.recordings.backlog() < UNPACED_MAX_BACKLOG)

    def _output(self, frame):
        """Publish and record one frame's messages (frame_outputs.py), then act on its events."""
        self._record(self.session.records_due())  # the last step's last valid toggles, if held back
        outputs = self.frame_outputs.messages(frame, self.session.origin_enu_m, self.session.landing,
                                              self.session.pattern_judge.plan)
        if self.live_view is not None:
            self.live_view.begin_frame(frame.clock_ns)
        for topic, msg in outputs:
            self._emit(self._publisher_by_name[topic], msg)
        if self.live_view is not None:
            self.live_view.flush()
        for event in frame.events:
            if event.kind in ("touchdown", "jump_action", "aad_fired", "malfunction", "brake_released"):
                self.log.info(event.detail)
            elif event.kind == "jump_action_refused":
                self._log_input("jump_action_refused", event.detail)
            elif event.kind in ("diverged", "lines_slack"):
                self.log.error(f"{event.detail}; holding the last state until reset")
            elif event.kind == "run_complete":
                self.recordings.finish()  # the run, start to touchdown and one second after, is on record

    # -- recording ------------------------------------------------------------------------------
    def _emit(self, publisher, msg, of_step=True):
        """Publish one message, record it, and queue it for the live view: one CDR encoding for all
        three (of_step False for a wall-time timer's, live_view.LiveView.publish)."""
        cdr = to_cdr(msg)
        publisher.publish(cdr)
        topic, qos = self._offered[publisher]
        self.recordings.record(topic, type(msg), cdr, self.session.clock_ns, qos)
        if self.live_view is not None:
            self.live_view.publish(topic, cdr, self.session.clock_ns, of_step)

    def _start_recording(self, frame):
        """A bag for the frame's run from this frame on (mid-run if record was just switched on)."""
        self.recordings.start(frame.run_index, self.session.scenario, self.params, frame.clock_ns,
                              self.session.run_start_ns, self.get_fully_qualified_name())

    def close(self):
        """Finish recording (Ctrl-C, SIGTERM): nothing queued is lost and the file is indexed; close
        the live view."""
        self.recordings.close()
        if self.live_view is not None:
            self.live_view.close()

    # -- inputs ---------------------------------------------------------------------------------
    def _on_toggles_received(self, msg):
        """A console's message: taken once the run is live (a branch re-flies its recorded ones first)."""
        if self.branch is None:
            self._on_toggles(msg)

    def _on_toggles(self, msg):
        """Taken by the run core, then recorded as received with the sim time of receipt, as far as
        it says (core/inputs.py); a refused or clamped message costs microseconds, its log line at
        most one a second."""
        taken = self.session.take(Toggles.of_message(msg))
        if not taken.taken:
            self._log_input("rejected", lambda detail=taken.detail: f"rejected toggle message: {detail} "
                                        f"({self.session.commands.counters.rejected} rejected so far)")
        else:
            self.dead_man.heard(time.monotonic())
            if taken.detail:
                self._log_input("clamped", taken.detail)
        self._record(taken.to_record)

    def _release_if_silent(self, now_s):
        """The dead-man (core/commands.py): no valid toggle message for command_timeout_s of wall
        time, so the run takes a CommandLost, recorded and published like any input."""
        timeout_s = self.session.commands.settings.command_timeout_s
        if not self.dead_man.expired(now_s, timeout_s):
            return
        lost = CommandLost(String(data=f"no valid toggle message for {timeout_s:g} s of wall time: hands up"))
        taken = self.session.take(lost)
        if taken.taken:
            self._log_input("released", lost.message.data)
        self._record(taken.to_record)

    def _record(self, records):
        """Input records (core/inputs.py) into the run's bag, each as the message it came in."""
        for clock_ns, record in records:
            if isinstance(record, Toggles):
                self.recordings.record(self.sub_toggles.topic_name, Joy, to_cdr(record.message), clock_ns,
                                       offered(COMMAND_QOS))
            elif isinstance(record, JumpAction):
                self._emit(self.pub_jump_actions, record.message)  # also published: what a debrief sees
            elif isinstance(record, CommandLost):
                self._emit(self.pub_toggles_released, record.message)
            else:
                self.recordings.record(PARAMETER_EVENTS_TOPIC, ParameterEvent, to_cdr(record.message), clock_ns,
                                       offered(PARAMETER_EVENTS_QOS))

    def _on_reset(self, _request, response):
        if (reason := self.new_run_refusal()) is not None:
            response.success, response.message = False, reason
            return response
        frame = self.start_new_run()
        response.success = True
        response.message = f"run {frame.run_index} started from the scenario's initial state"
        return response

    # -- the run as simulation_interfaces drive it (sim_control.ControlledRun), and reset ----------
    def new_run_refusal(self):
        """Why start_new_run would be refused now (runs.RunRecordings.new_run_refusal), or None."""
        if self.branch is not None:
            return BRANCHING
        return self.recordings.new_run_refusal()

    def start_new_run(self):
        """A new run from the scenario's initial state, in a new bag (reset, reset_simulation); a running
        simulate_steps goal ends with it."""
        self.simulation_control.abort_stepping("reset")
        self._record(self.session.records_due())  # the old run's last toggles, in its own bag
        self.recordings.finish()
        frame = self.session.reset()
        self.dead_man.forget()
        self.pacer.restart(time.monotonic())
        if self.params["record"]:
            self._start_recording(frame)
        self._output(frame)
        self.log.info(f"run {frame.run_index} started from the scenario's initial state")
        return frame

    @property
    def paused(self):
        return self.session.paused

    def step_once(self):
        """One model step, published and recorded (simulation_interfaces' stepping while paused)."""
        self._output(self.session.step())

    def restart_pacing(self):
        self.pacer.restart(time.monotonic())

    def set_paused(self, paused):
        self.session.set_paused(paused)
        if not self.session.paused:
            self.simulation_control.abort_stepping("play resumed")
            self.pacer.restart(time.monotonic())

    def entity_parts(self):
        """{entity name: (EnuState of the jumper, the entity's offset from the jumper in FLU [m], sim
        time [ns])} for simulation_interfaces: the jumper, and the canopy overhead at the markers' offset."""
        frame = self.session.frame
        enu = enu_state(frame.observation, self.session.origin_enu_m)
        parts = {JUMPER: (enu, np.zeros(3), frame.clock_ns)}
        shape = self.scene.shapes.get(frame.observation.canopy)
        if shape is not None:
            parts[frame.observation.canopy] = (enu, shape.r_canopy_flu, frame.clock_ns)
        return parts

    def _on_viewer_call(self, call):
        """A viewer's deploy, cutaway, deploy_reserve or reset, taken as the DDS service takes it."""
        response = Trigger.Response()
        if call.name == RESET:
            self._on_reset(None, response)
        else:
            self._on_jump_action(call.name, response)
        call.reply(response.success, response.message)

    def _on_jump_action(self, action, response):
        """deploy, cutaway, deploy_reserve: taken between steps, recorded as received (jump_actions)."""
        if self.branch is not None:
            response.success, response.message = False, BRANCHING
            return response
        taken = self.session.take(JumpAction(action, String(data=action)))
        self._record(taken.to_record)
        response.success, response.message = taken.taken, taken.detail
        return response

    def _on_bookmark(self, _request, response):
        """Mark the current frame, answered at once; the run's bookmarks so far go out latched and on record."""
        try:
            marks = self.session.bookmark()
        except ValueError as error:
            response.success, response.message = False, str(error)
            return response
        self._emit(self.pub_bookmarks, String(data=marks.to_json()), of_step=False)
        mark = marks.bookmarks[-1]
        response.success = True
        response.message = (f"bookmark {mark.index} at {mark.run_time_s:.2f} s, {mark.height_m:.0f} m"
                            f" ({mark.phase})")
        return response

    def _on_pause(self, request, response):
        self.set_paused(request.data)
        response.success = True
        response.message = "paused" if self.session.paused else "running"
        return response

    # -- live parameters ------------------------------------------------------------------------
    def _check_parameters(self, parameters):
        current = dict(self.params)
        for parameter in parameters:
            reason = refusal(parameter.name, parameter.value, current)
            if reason is None and parameter.name == "record" and parameter.value and not current["record"]:
                reason = self.recordings.cannot_record()
            if reason is None and parameter.name in CONDITION_PARAMETERS:
                reason = self.session.conditions_refusal(Conditions.from_parameters({**current, parameter.name:
                                                                                     parameter.value}))
            if reason is not None:
                return SetParametersResult(successful=False, reason=reason)
            current[parameter.name] = parameter.value
        return SetParametersResult(successful=True)

    def _retime(self):
        self.pacer.real_time_factor = self.params["real_time_factor"]
        self.pacer.restart(time.monotonic())
        self.tick_timer.timer_period_ns = int(self._tick_period_s() * 1e9)
        self.pacer.tick_period_s = 1.0 / self.params["rate_hz"]
        self.pacer.stats.clear_periods()  # period percentiles describe the new timer only

    def _set_catch_up(self):
        self.pacer.max_catch_up_steps = self.params["max_catch_up_steps"]

    def _set_client_publish(self):
        if self.live_view is not None:
            self.live_view.client_publish = self.params["foxglove_client_publish"]

    def _set_bag_dir_max_mb(self):
        self.recordings.set_max_mb(self.params["bag_dir_max_mb"])

    def _set_record(self):
        if not self.params["record"]:
            self.recordings.finish()
        elif not self.recordings.active and not self.session.run_complete:
            self._start_recording(self.session.frame)

    def _apply_parameters(self, parameters):
        """Each accepted change takes effect now; it is recorded, so re-simulation honours it."""
        changed = {p.name: parameter_value(p.value) for p in parameters if p.name in self.params}
        self.params.update(changed)
        event = ParameterEvent(node=self.get_fully_qualified_name(), stamp=stamp(self.session.clock_ns),
                               changed_parameters=[p.to_parameter_msg() for p in parameters if p.name in changed])
        self._record(self.session.take(ParameterChange(changed, event)).to_record)
        for effect in dict.fromkeys(NODE_PARAMETER_EFFECTS[name] for name in changed if name in NODE_PARAMETER_EFFECTS):
            getattr(self, effect)()  # each once, however many of its parameters changed
        self.log.info("parameters changed: " + ", ".join(f"{k} = {v}" for k, v in changed.items()))

    # -- diagnostics ----------------------------------------------------------------------------
    def _publish_status_if_due(self, now_s):
        if now_s < self._next_status_s:
            return
        self._next_status_s = now_s + STATUS_PERIOD_S
        self._emit(self.pub_status, String(data=json.dumps(self.session.link_status())), of_step=False)
        if self.live_view is not None:
            self.live_view.flush()

    def _publish_diagnostics(self):
        pacing = {k: f"{v:.3f}" for k, v in self.pacer.stats.summary().items()}
        pacing.update(steps=self.pacer.stats.steps, overruns=self.pacer.stats.overruns, **self._rate_figures(),
                      real_time_factor_asked=self.pacer.real_time_factor)
        level, message, values = simulator_status(self.session.status(), self.recordings.status(), pacing,
                                                  self.live_view.status() if self.live_view is not None else None)
        status = DiagnosticStatus(level=LEVELS[level], name=f"{self.get_fully_qualified_name()}: simulator",
                                  hardware_id=self.session.scenario.canopy.name, message=message,
                                  values=[KeyValue(key=k, value=str(v)) for k, v in values.items()])
        array = DiagnosticArray(status=[status])
        array.header.stamp = stamp(self.session.clock_ns)
        self._emit(self.pub_diagnostics, array, of_step=False)
        if self.live_view is not None:
            self.live_view.flush()

    def _rate_figures(self):
        now = time.monotonic()
        steps, previous = self.pacer.stats.steps, self._rate_sample
        self._rate_sample = (now, steps)
        if previous is None or now <= previous[0]:
            return {}
        step_rate = (steps - previous[1]) / (now - previous[0])
        return {"achieved_rate_hz": f"{step_rate:.2f}",
                "real_time_factor": f"{step_rate * self.session.scenario.dt_s:.3f}"}


def make_executor():
    """rclpy's EventsExecutor where it works (a third less CPU, docs/ros.md), else single-threaded."""
    try:
        from rclpy.experimental import EventsExecutor
        return EventsExecutor()
    except Exception:  # noqa: BLE001 - any failure to build it leaves the portable executor
        return SingleThreadedExecutor()


def main(argv=None):
    own, ros_args = split_ros_args(sys.argv[1:] if argv is None else argv)
    if own:
        print(f"parafoil-sim: cannot start: unexpected arguments {own}; the node takes only "
              "--ros-args (e.g. --ros-args -p real_time_factor:=2.0 -r __ns:=/jumper1)", file=sys.stderr)
        return 2
    with StopRequest() as stop:
        if not start_rclpy("parafoil-sim", ros_args):
            return 2
        try:
            node = ParafoilSimNode()
        except StartupError as error:
            print(f"parafoil-sim: cannot start: {error}", file=sys.stderr)
            rclpy.try_shutdown()
            return 2
        executor = make_executor()
        executor.add_node(node)
        try:
            # spin_once in a loop, not spin(): the loop ends when a signal asks it to, between
            # callbacks, so no tick is ever cut off half-way through publishing.
            while not stop.requested and rclpy.ok():
                executor.spin_once(timeout_sec=0.1)
        finally:
            node.close()
            executor.shutdown()
            node.destroy_node()
            rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
