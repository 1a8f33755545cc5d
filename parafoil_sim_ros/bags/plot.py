"""``parafoil-plot BAG -o DEBRIEF.png``: the debrief picture of a recorded jump."""
import argparse
import math
import sys

import numpy as np

from ..common.cli import parse_own_args
from .figure import plot_flight
from ..model import atmosphere_by_name
from .bag_reading import messages_of, setup_of
from .recorded_setup import recorded_scenario


def bag_columns(bag, recorded=None):
    """flight_log columns of a recorded run (REP-103 frames, as published); the density is the
    scenario's atmosphere at each height (the bag keeps the scenario), as the model had it.
    recorded: the bag's messages_of, if already read."""
    from geometry_msgs.msg import Vector3Stamped
    from nav_msgs.msg import Odometry
    from sensor_msgs.msg import Joy
    from std_msgs.msg import String

    from msg_adapters.state import ground_velocity_enu, stamp_ns

    from ..core.frames import euler_from_quaternion

    recorded = messages_of(bag) if recorded is None else recorded

    def on(name, msg_class):
        """(log_time, message) of the topic NAME under whatever namespace the node ran in."""
        return [(m.log_time_ns, m.decode(msg_class)) for m in recorded if m.topic.endswith("/" + name)]
    odoms = [odom for _, odom in on("odom", Odometry)]
    if not odoms:
        raise ValueError(f"{bag}: no odom messages")
    stamps = np.array([stamp_ns(m.header.stamp) for m in odoms])
    air = {t: m.vector for t, m in on("air_data/velocity", Vector3Stamped)}
    applied = {t: m.axes for t, m in on("toggles/applied", Joy) if len(m.axes) == 2}
    words = {name: [(t, m.data) for t, m in on(name, String)]
             for name in ("phase", "canopy", "malfunction")}  # latched, published on changes
    landed_ns = min([t for t, phase in words["phase"] if phase == "landed"], default=None)
    cols = {"t_s": (stamps - stamps[0]) / 1e9}
    cols["east_m"], cols["north_m"], cols["up_m"] = np.array(
        [[m.pose.pose.position.x, m.pose.pose.position.y, m.pose.pose.position.z] for m in odoms]).T
    euler = np.array([euler_from_quaternion((q.w, q.x, q.y, q.z)) for q in (m.pose.pose.orientation for m in odoms)])
    cols["roll_rad"], cols["pitch_rad"], cols["yaw_rad"] = euler.T
    velocities = np.array([ground_velocity_enu(m) for m in odoms]).T
    cols["vel_east_mps"], cols["vel_north_mps"], cols["vel_up_mps"] = velocities
    cols["p_radps"], cols["q_radps"], cols["r_radps"] = np.array(
        [[m.twist.twist.angular.x, m.twist.twist.angular.y, m.twist.twist.angular.z] for m in odoms]).T
    wind = {t: m.vector for t, m in on("air_data/wind", Vector3Stamped)}
    cols["wind_east_mps"], cols["wind_north_mps"], cols["wind_up_mps"] = np.array(
        [[v.x, v.y, v.z] if (v := wind.get(t)) else [math.nan] * 3 for t in stamps]).T
    setup = setup_of(bag)
    scenario = recorded_scenario(setup)
    atmosphere = atmosphere_by_name(scenario.atmosphere)
    cols["rho_kgpm3"] = np.array([atmosphere(h + scenario.ground_elevation_m).rho_kgpm3 for h in cols["up_m"]])
    cols["airspeed_mps"] = np.array([math.sqrt(v.x ** 2 + v.y ** 2 + v.z ** 2) if (v := air.get(t)) else math.nan
                                     for t in stamps])
    cols["toggle_left"] = np.array([applied[t][0] if t in applied else math.nan for t in stamps])
    cols["toggle_right"] = np.array([applied[t][1] if t in applied else math.nan for t in stamps])
    cols["landed"] = (stamps >= landed_ns).astype(float) if landed_ns is not None else np.zeros(len(stamps))
    # the word in force at each state: the last one published at or before it (a bag without
    # canopy or malfunction topics is a ride under the main without malfunctions)
    for name, default in (("phase", "flying"), ("canopy", "main"), ("malfunction", "none")):
        changes = np.array([t for t, _ in words[name]], dtype=np.int64)
        names = [word for _, word in words[name]] or [default]
        cols[name] = np.array([names[max(int(np.searchsorted(changes, t, side="right")) - 1, 0)] for t in stamps])
    return cols


def main(argv=None):
    parser = argparse.ArgumentParser(prog="parafoil-plot", description=__doc__)
    parser.add_argument("bag", help="bag directory or .mcap file")
    parser.add_argument("-o", "--output", required=True, help="PNG file to write")
    args = parse_own_args(parser, argv)
    try:
        cols = bag_columns(args.bag)
        setup = setup_of(args.bag)
    except (OSError, ValueError) as error:
        print(f"parafoil-plot: {error}", file=sys.stderr)
        return 2
    plot_flight(cols, args.output, f"debrief: {setup.get('scenario_path', args.bag)} ({setup.get('node', '')})")
    print(f"wrote {args.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
