"""The node under abuse, this code beside an earlier release run the same way in turn:
a flood of toggles over DDS (three refused or clamped for each valid one, test/helpers/flood_toggles.py)
at 0, 2,000 and 10,000 messages a second, the same through the live view (a viewer allowed to publish,
test/helpers/flood_view.py), and a storm of resets (5 a second) with recording on.
For each: the achieved step rate (sim time over wall time, from /clock), the tick period p99 and the
tick's own cost p99 (the node's diagnostics), the node's CPU, the bag's growth.

Run: ./dev bench abuse [--duration 10] [--against CHECKOUT [--against-deps DIR]]
(CHECKOUT: git worktree add /tmp/wt_old COMMIT; DIR: what that release needs and this set-up no longer
installs, `pip install --target DIR --no-deps scipy==1.17.1` for 0.12.0)
Figures to test/benchmarks/results/abuse.json. Goals: 100 Hz held through floods of 2,000 and
10,000 a second; a reset or record change delays a tick by at most 1 ms at p99.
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
import psutil  # noqa: E402
import rclpy  # noqa: E402
from diagnostic_msgs.msg import DiagnosticArray  # noqa: E402
from rosgraph_msgs.msg import Clock  # noqa: E402
from std_srvs.srv import Trigger  # noqa: E402

from bench_node import cpu_seconds, free_port  # noqa: E402

FLOOD = HERE.parent / "helpers" / "flood_toggles.py"
FLOOD_VIEW = HERE.parent / "helpers" / "flood_view.py"


def bag_bytes(bag_dir):
    return sum(f.stat().st_size for f in Path(bag_dir).rglob("*") if f.is_file())


def one_run(duration_s, checkout, flood_rate=0, resets_per_s=0.0, through_view=False, padding=(), deps=None):
    """One node (this code, or the checkout's) for duration_s under the given abuse (through_view:
    the flood comes from a live-view client allowed to publish, test/helpers/flood_view.py; padding:
    the flood's extra axes, buttons and frame id characters, flood_toggles.py)."""
    visualiser = rh.Visualiser("bench_abuse")
    visualiser.subscribe(Clock, "/clock", rh.BEST_EFFORT)
    visualiser.subscribe(DiagnosticArray, "/diagnostics")
    with tempfile.TemporaryDirectory() as bag_dir:
        env = {"PYTHONPATH": os.pathsep.join(str(p) for p in (checkout, deps) if p)} if checkout else None
        port = free_port()
        view = {"foxglove_port": port, "foxglove_client_publish": "true"} if through_view else {}
        with rh.running_node(params={"record": "true", "bag_dir": bag_dir, **view}, env=env, checkout=checkout) as node:
            visualiser.wait_for("/clock", 10, timeout_s=120)
            time.sleep(2.0)
            flooder = [str(FLOOD_VIEW), str(port)] if through_view else [str(FLOOD), "/toggles"]
            flood = (subprocess.Popen([sys.executable, *flooder, str(flood_rate), str(duration_s), "0.5",
                                       *map(str, padding)],
                                      env={**os.environ, **rh.ROS_ENV}, stdout=subprocess.PIPE, text=True)
                     if flood_rate else None)
            time.sleep(0.5 if flood else 0.0)  # the flood's discovery
            visualiser.clear()
            bytes0, cpu0, wall0 = bag_bytes(bag_dir), cpu_seconds(node.pid), time.monotonic()
            rss0 = psutil.Process(node.pid).memory_info().rss
            answers_ms = []  # how long each reset takes to answer: what it holds the node's thread for
            while time.monotonic() - wall0 < duration_s:
                if resets_per_s:
                    asked = time.monotonic()
                    visualiser.call(Trigger, "/reset", Trigger.Request())
                    answers_ms.append(1e3 * (time.monotonic() - asked))
                    time.sleep(1.0 / resets_per_s)
                else:
                    time.sleep(0.1)
            cpu1, wall1 = cpu_seconds(node.pid), time.monotonic()
            rss_growth_mb = (psutil.Process(node.pid).memory_info().rss - rss0) / 1e6
            sent = int(flood.communicate(timeout=60)[0].split()[-1]) if flood else 0
            time.sleep(1.2)
            diagnostics = visualiser.get("/diagnostics")
            grown = bag_bytes(bag_dir) - bytes0
    clock = visualiser.get("/clock")
    visualiser.close()
    window = [(t, m.clock.sec + m.clock.nanosec * 1e-9) for t, m in clock if wall0 <= t <= wall1]
    # a reset starts the clock again: add up the sim time of each stretch between resets
    sim_s = sum(max(0.0, b[1] - a[1]) for a, b in zip(window, window[1:]))
    values = {kv.key: kv.value for kv in diagnostics[-1][1].status[0].values} if diagnostics else {}
    return {"step_rate_hz": sim_s / (wall1 - wall0) / 0.01, "cpu_core": (cpu1 - cpu0) / (wall1 - wall0),
            "period_p99_ms": float(values.get("period_p99_ms", "nan")),
            "tick_cost_p99_ms": float(values.get("tick_cost_p99_ms", "nan")),
            "flood_sent_per_s": sent / duration_s, "bag_growth_mb_per_s": grown / 1e6 / duration_s,
            "node_rss_growth_mb": rss_growth_mb,
            **({"resets": len(answers_ms), "reset_answer_ms_p50": float(np.percentile(answers_ms, 50)),
                "reset_answer_ms_p99": float(np.percentile(answers_ms, 99))} if answers_ms else {})}


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--duration", type=float, default=10.0)
    parser.add_argument("--against", metavar="CHECKOUT", help="an earlier release's checkout, run the same way in turn")
    parser.add_argument("--against-deps", metavar="DIR", help="packages the earlier release needs beyond this set-up")
    parser.add_argument("--cases", nargs="*", help="only these cases (by name)")
    args = parser.parse_args()
    rclpy.init()
    releases = {"this": None, **({"earlier": Path(args.against).resolve()} if args.against else {})}
    cases = {"no flood": {}, "flood 2000/s": {"flood_rate": 2000}, "flood 10000/s": {"flood_rate": 10000},
             "resets 5/s": {"resets_per_s": 5.0},
             "view flood 2000/s": {"flood_rate": 2000, "through_view": True},
             "view flood 10000/s": {"flood_rate": 10000, "through_view": True},
             # 100,000 axes a message (400 kB), and a device's largest message (commands.MAX_TOGGLE_*)
             "padded flood 100/s": {"flood_rate": 100, "padding": (100_000, 0, 0)},
             "largest valid 2000/s": {"flood_rate": 2000, "padding": (62, 128, 64)},
             "view padded flood 100/s": {"flood_rate": 100, "through_view": True, "padding": (100_000, 0, 0)}}
    figures = {}
    cases = {case: abuse for case, abuse in cases.items() if not args.cases or case in args.cases}
    for case, abuse in cases.items():  # the releases in turn within each case: drifting load falls on both
        figures[case] = {which: one_run(args.duration, checkout, **abuse, deps=args.against_deps)
                         for which, checkout in releases.items()}
    if args.against:
        figures["against"] = subprocess.run(["git", "-C", args.against, "describe", "--always", "--tags"],
                                            capture_output=True, text=True).stdout.strip()
    figures["goals"] = "100 Hz through floods of 2,000 and 10,000 a second; tick cost p99 under 1 ms through resets"
    rclpy.shutdown()
    write_results("abuse" if not args.cases else "abuse_" + "_".join(c.replace(" ", "_").replace("/", "")
                                                                     for c in args.cases), figures)


if __name__ == "__main__":
    main()
