"""Command-line tools for recorded runs.

    parafoil-bag-recover BAG           rewrite a truncated bag into a valid, indexed one
    parafoil-replay BAG [--rate R] [--loop] [--start-offset S] [--topics T ...]
                                       republish over DDS with the recorded timing, types and QoS
    parafoil-resim BAG                 re-fly the run from its stored set-up and recorded toggles
    parafoil-plot BAG -o DEBRIEF.png   debrief picture of the jump
"""
import argparse
import json
import math
import sys
import time

import numpy as np

from ..flight_log import plot_flight
from ..model.canopy import parse_canopy
from ..model.scenario import parse_scenario
from .bag_files import messages_of, recover, setup_of

SPIN_WAIT_S = 0.002  # the last moments before a message are busy-waited for sub-millisecond timing


def _parser(prog, description):
    parser = argparse.ArgumentParser(prog=prog, description=description)
    parser.add_argument("bag", help="bag directory or .mcap file")
    return parser


def recover_main(argv=None):
    args = _parser("parafoil-bag-recover", "Rewrite a truncated bag into a valid, indexed one.").parse_args(argv)
    try:
        kept, complete = recover(args.bag)
    except (OSError, ValueError) as error:
        print(f"parafoil-bag-recover: {error}", file=sys.stderr)
        return 2
    print(f"{args.bag}: {kept} messages kept" + ("" if complete else "; the file was truncated, the rest was lost"))
    return 0


# -- replay ---------------------------------------------------------------------------------
def _qos(offered_yaml):
    import yaml
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    profile = (yaml.safe_load(offered_yaml) or [{}])[0] if offered_yaml else {}
    return QoSProfile(
        depth=int(profile.get("depth", 10)),
        reliability=ReliabilityPolicy.BEST_EFFORT if profile.get("reliability") == "best_effort"
        else ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if profile.get("durability") == "transient_local"
        else DurabilityPolicy.VOLATILE)


def _wait_for_subscribers(node, publishers, wait_s, required_topics=(), settle_s=0.3):
    """Wait (at most wait_s) until some subscriber is known, every subscriber the graph knows of is
    matched to our publisher, each required topic has one, and that has held for settle_s: a
    visualiser that is already running then receives the first message of every topic."""
    deadline = time.monotonic() + wait_s
    ready_since = None
    while time.monotonic() < deadline:
        known = {topic: node.count_subscribers(topic) for topic in publishers}
        ready = (sum(known.values()) > 0
                 and all(publishers[t].get_subscription_count() >= n for t, n in known.items())
                 and all(publishers[t].get_subscription_count() > 0 for t in required_topics if t in publishers))
        if not ready:
            ready_since = None
        elif ready_since is None:
            ready_since = time.monotonic()
        elif time.monotonic() - ready_since >= settle_s:
            return
        time.sleep(0.02)


def replay_main(argv=None):
    parser = _parser("parafoil-replay", "Republish a recorded run over DDS, publishing /clock as it goes.")
    parser.add_argument("--rate", type=float, default=1.0, help="playback speed (1 = as recorded)")
    parser.add_argument("--loop", action="store_true", help="start again at the end")
    parser.add_argument("--start-offset", type=float, default=0.0, help="skip this many seconds")
    parser.add_argument("--topics", nargs="+", help="only these topics")
    parser.add_argument("--wait", type=float, default=2.0,
                        help="seconds to wait for subscribers before starting (default 2)")
    parser.add_argument("--wait-for", nargs="+", default=[], metavar="TOPIC",
                        help="within --wait, wait until each of these topics has a matched subscriber")
    args = parser.parse_args(argv)
    if not (args.rate > 0 and math.isfinite(args.rate)):
        parser.error("--rate must be > 0")
    messages = messages_of(args.bag, set(args.topics) if args.topics else None)
    if not messages:
        print(f"parafoil-replay: {args.bag}: no messages to replay", file=sys.stderr)
        return 2

    import rclpy
    from rclpy.executors import ExternalShutdownException
    from rosgraph_msgs.msg import Clock

    from msg_adapters.ros_messages import stamp
    from .schema import message_class

    rclpy.init()
    node = rclpy.create_node("parafoil_replay")
    publishers = {}
    for topic, type_name, *_, offered in messages:
        if topic not in publishers:
            publishers[topic] = node.create_publisher(message_class(type_name), topic, _qos(offered))
    clock = None if "/clock" in publishers else node.create_publisher(Clock, "/clock", 10)
    first_ns = messages[0][2] + int(args.start_offset * 1e9)
    _wait_for_subscribers(node, publishers, args.wait, args.wait_for)
    try:
        while rclpy.ok():
            start = time.monotonic()
            for topic, _, log_time, _, data, _ in messages:
                if log_time < first_ns:
                    continue
                due = start + (log_time - first_ns) / 1e9 / args.rate
                while (left := due - time.monotonic()) > 0:
                    time.sleep(max(left - SPIN_WAIT_S, 0.0) if left > SPIN_WAIT_S else 0.0)
                if not rclpy.ok():  # Ctrl-C: rclpy's signal handler has shut the context down
                    break
                publishers[topic].publish(data)  # the recorded CDR bytes, unchanged
                if clock is not None:
                    clock.publish(Clock(clock=stamp(log_time)))
            if not args.loop or not rclpy.ok():
                time.sleep(0.5 if rclpy.ok() else 0.0)  # reliable publishers deliver their last messages
                break
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


# -- re-simulation --------------------------------------------------------------------------
def resimulate(bag):
    """Re-fly a recorded run. Returns (steps compared, first diverging step or None, detail)."""
    from rclpy.serialization import deserialize_message
    from geometry_msgs.msg import PoseStamped, TwistStamped
    from sensor_msgs.msg import Joy

    from msg_adapters.ros_messages import BadToggleMessage, StateMessages, stamp_ns
    from ..commands import ToggleCommands

    setup = setup_of(bag)
    canopy = parse_canopy(setup["canopy_yaml"], "bag:canopy.yaml")
    scenario = parse_scenario(setup["scenario_yaml"], setup["scenario_path"], canopy=canopy)
    params = json.loads(setup["parameters_json"])
    simulator = scenario.build_simulator()
    commands = ToggleCommands(params["toggle_axes"], params["toggle_input_range"], params["command_timeout_s"])
    origin = (scenario.east_m, scenario.north_m, 0.0)
    dt_ns = int(round(scenario.dt_s * 1e9))

    recorded = messages_of(bag)
    toggles = [(t, deserialize_message(d, Joy)) for topic, _, t, _, d, _ in recorded if topic.endswith("/toggles")]
    poses = [deserialize_message(d, PoseStamped) for topic, _, _, _, d, _ in recorded if topic.endswith("/pose")]
    twists = {stamp_ns(m.header.stamp): m for m in (deserialize_message(d, TwistStamped)
                                                   for topic, _, _, _, d, _ in recorded if topic.endswith("/twist"))}
    if not poses:
        raise ValueError(f"{bag}: no pose messages")
    clock = stamp_ns(poses[0].header.stamp)
    observation = simulator.observation
    next_toggle = 0
    for step, pose in enumerate(poses):
        target = stamp_ns(pose.header.stamp)
        while clock < target:  # the node applies toggles received up to the state before the step
            while next_toggle < len(toggles) and toggles[next_toggle][0] <= clock:
                try:
                    commands.accept(toggles[next_toggle][1], toggles[next_toggle][0])
                except BadToggleMessage:
                    pass
                next_toggle += 1
            left, right, _ = commands.command(clock)
            observation = simulator.step(left, right)
            clock += dt_ns
        expected = StateMessages(observation, clock, origin)
        if (expected.pose.pose != pose.pose or target in twists and expected.twist.twist != twists[target].twist):
            return step, step, (f"step {step} (t = {(target - stamp_ns(poses[0].header.stamp)) / 1e9:.2f} s): "
                                f"recorded {pose.pose.position}, re-simulated {expected.pose.pose.position}")
    return len(poses), None, "identical"


def resim_main(argv=None):
    args = _parser("parafoil-resim", "Re-fly a recorded run and compare it with the recording.").parse_args(argv)
    try:
        steps, diverged_at, detail = resimulate(args.bag)
    except (OSError, ValueError, KeyError) as error:
        print(f"parafoil-resim: {error}", file=sys.stderr)
        return 2
    if diverged_at is None:
        print(f"{args.bag}: {steps} states re-simulated, identical to the recording (difference 0)")
        return 0
    print(f"{args.bag}: re-simulation diverges first at {detail}")
    return 1


# -- debrief plot ---------------------------------------------------------------------------
def bag_columns(bag):
    """flight_log columns of a recorded run (REP-103 frames, as published)."""
    from rclpy.serialization import deserialize_message
    from geometry_msgs.msg import Vector3Stamped
    from nav_msgs.msg import Odometry
    from sensor_msgs.msg import Joy
    from std_msgs.msg import String

    from msg_adapters.frames import euler_from_quaternion
    from msg_adapters.ros_messages import ground_velocity_enu, stamp_ns

    recorded = messages_of(bag)

    def on(name):
        """(log_time, data) of the topic NAME under whatever namespace the node ran in."""
        return [(t, d) for topic, _, t, _, d, _ in recorded if topic.endswith("/" + name)]
    odoms = [deserialize_message(d, Odometry) for _, d in on("odom")]
    if not odoms:
        raise ValueError(f"{bag}: no odom messages")
    stamps = np.array([stamp_ns(m.header.stamp) for m in odoms])
    air = {t: deserialize_message(d, Vector3Stamped).vector for t, d in on("air_data/velocity")}
    applied = {t: deserialize_message(d, Joy).axes for t, d in on("toggles/applied")}
    landed_ns = min([t for t, d in on("phase") if deserialize_message(d, String).data == "landed"], default=None)
    cols = {"t_s": (stamps - stamps[0]) / 1e9}
    cols["east_m"], cols["north_m"], cols["up_m"] = np.array(
        [[m.pose.pose.position.x, m.pose.pose.position.y, m.pose.pose.position.z] for m in odoms]).T
    euler = np.array([euler_from_quaternion((q.w, q.x, q.y, q.z)) for q in (m.pose.pose.orientation for m in odoms)])
    cols["roll_rad"], cols["pitch_rad"], cols["yaw_rad"] = euler.T
    cols["vel_east_mps"], cols["vel_north_mps"], cols["vel_up_mps"] = np.array([ground_velocity_enu(m) for m in odoms]).T
    cols["airspeed_mps"] = np.array([math.sqrt(v.x ** 2 + v.y ** 2 + v.z ** 2) if (v := air.get(t)) else math.nan
                                     for t in stamps])
    cols["toggle_left"] = np.array([applied[t][0] if t in applied else math.nan for t in stamps])
    cols["toggle_right"] = np.array([applied[t][1] if t in applied else math.nan for t in stamps])
    cols["landed"] = (stamps >= landed_ns).astype(float) if landed_ns is not None else np.zeros(len(stamps))
    return cols


def plot_main(argv=None):
    parser = _parser("parafoil-plot", "Debrief picture of a recorded jump.")
    parser.add_argument("-o", "--output", required=True, help="PNG file to write")
    args = parser.parse_args(argv)
    try:
        cols = bag_columns(args.bag)
        setup = setup_of(args.bag)
    except (OSError, ValueError) as error:
        print(f"parafoil-plot: {error}", file=sys.stderr)
        return 2
    plot_flight(cols, args.output, f"debrief: {setup.get('scenario_path', args.bag)} ({setup.get('node', '')})")
    print(f"wrote {args.output}")
    return 0
