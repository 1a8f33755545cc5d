"""Recording and replay speed: what recording adds to a tick (p99), and how faithfully replay
reproduces the recorded spacing at rate 1.

Run: ./dev bench recording [--duration 30]   (figures to test/benchmarks/results/recording.json)
Goals: recording adds <= 0.2 ms to a tick at p99; replay spacing within 1 ms at p99.
"""
import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent))
from common import write_results  # noqa: E402
import ros_harness as rh  # noqa: E402

import numpy as np  # noqa: E402
import rclpy  # noqa: E402
from diagnostic_msgs.msg import DiagnosticArray  # noqa: E402
from geometry_msgs.msg import PoseStamped  # noqa: E402

from msg_adapters.state import stamp_ns  # noqa: E402

SAMPLE = HERE.parents[1] / "bags" / "sample_toggles"


def tick_costs(record, duration_s, bag_dir):
    visualiser = rh.Visualiser(f"bench_rec_{int(record)}")
    visualiser.subscribe(DiagnosticArray, "/diagnostics")
    visualiser.subscribe(PoseStamped, "/pose")
    with rh.running_node(params={"record": str(record).lower(), "bag_dir": bag_dir}):
        visualiser.wait_for("/pose", 100)
        time.sleep(duration_s)
        values = {kv.key: kv.value for kv in visualiser.wait_for("/diagnostics")[-1].status[0].values}
    visualiser.close()
    return {"tick_cost_p99_ms": float(values["tick_cost_p99_ms"]), "period_p99_ms": float(values["period_p99_ms"]),
            "recorder": values["recorder"], "recorded_messages": int(values["recorded_messages"])}


def replay_spacing():
    visualiser = rh.Visualiser("bench_replay")
    visualiser.subscribe(PoseStamped, "/pose")
    subprocess.run([rh.command("parafoil-replay"), str(SAMPLE), "--wait", "10", "--wait-for", "/pose"], check=True,
                   env={**os.environ, **rh.ROS_ENV})
    received = visualiser.get("/pose")
    visualiser.close()
    arrival = np.diff([t for t, _ in received])
    recorded = np.diff([stamp_ns(m.header.stamp) for _, m in received]) / 1e9
    error_ms = np.abs(arrival - recorded) * 1e3
    return {"messages": len(received), "spacing_error_p50_ms": float(np.percentile(error_ms, 50)),
            "spacing_error_p99_ms": float(np.percentile(error_ms, 99)), "spacing_error_max_ms": float(error_ms.max())}


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--duration", type=float, default=30.0)
    args = parser.parse_args()
    rclpy.init()
    with tempfile.TemporaryDirectory() as bag_dir:
        on = tick_costs(True, args.duration, bag_dir)
        off = tick_costs(False, args.duration, bag_dir)
    figures = {"duration_s": args.duration, "recording_on": on, "recording_off": off,
               "recording_adds_to_tick_p99_ms": on["tick_cost_p99_ms"] - off["tick_cost_p99_ms"],
               "replay_rate_1": replay_spacing(),
               "goals": "recording adds <= 0.2 ms at p99; replay spacing error p99 <= 1 ms"}
    rclpy.shutdown()
    write_results("recording", figures)


if __name__ == "__main__":
    main()
