"""A training day on one machine, over real DDS with recording on.

    ./dev bench training_day [--trainees 8] [--duration 60]   -> results/training_day.json
    ./dev bench training_day --soak-minutes 60                -> results/soak.json

Eight trainees: that many namespaced nodes (/trainee1 ...) flying the default jump at once, each
with a console publishing toggles at 20 Hz (joy_node's rate); per trainee the node timer's period
percentiles and overruns (its diagnostics), its CPU share, and toggle-to-state latency measured one
trainee at a time while the others fly on.

The soak: one trainee jumping again and again for an hour (reset a few seconds after each landing),
sampled every minute: the node's resident memory, its CPU share, its timer period p99 over the last
minute, and the bytes its bags hold.
"""
import argparse
import math
import shutil
import statistics
import sys
import tempfile
import threading
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent))
from bench_node import cpu_seconds  # noqa: E402
from common import write_results  # noqa: E402
import ros_harness as rh  # noqa: E402  (sets the loopback-only domain before rclpy starts)

import numpy as np  # noqa: E402
import psutil  # noqa: E402
import rclpy  # noqa: E402
from diagnostic_msgs.msg import DiagnosticArray  # noqa: E402
from rclpy.qos import QoSProfile, ReliabilityPolicy  # noqa: E402
from sensor_msgs.msg import Joy  # noqa: E402
from std_msgs.msg import String  # noqa: E402
from std_srvs.srv import Trigger  # noqa: E402

CONSOLE_PERIOD_S = 0.05
RESET_AFTER_LANDING_S = 3.0
COMMANDS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)


class Consoles:
    """Every trainee's console in this process: toggles at 20 Hz, a slow turn-and-flare pattern
    (phase-shifted per trainee); latency_level, when set, is sent instead to that one trainee."""

    def __init__(self, visualiser, namespaces):
        self.publishers = {ns: visualiser.node.create_publisher(Joy, f"{ns}/toggles", COMMANDS) for ns in namespaces}
        self.override = {}
        self._running = True
        self._thread = threading.Thread(target=self._publish, daemon=True)
        self._thread.start()

    def _publish(self):
        start = time.monotonic()
        while self._running:
            t = time.monotonic() - start
            for i, (ns, publisher) in enumerate(self.publishers.items()):
                level = self.override.get(ns)
                if level is None:
                    phase = t / 20.0 + i / len(self.publishers)
                    left = 0.3 + 0.3 * math.sin(2 * math.pi * phase)
                    level = (left, 0.6 - left)
                publisher.publish(Joy(axes=list(level)))
            time.sleep(CONSOLE_PERIOD_S)

    def close(self):
        self._running = False
        self._thread.join()


def diagnostics_of(visualiser, namespace):
    """The latest diagnostics key-values of the node in namespace."""
    name = f"{namespace}/parafoil_sim: simulator"
    for _, msg in reversed(visualiser.get("/diagnostics")):
        if msg.status and msg.status[0].name == name:
            return {kv.key: kv.value for kv in msg.status[0].values}
    return None


def toggle_latency(visualiser, consoles, namespace, samples):
    """As bench_node.latency, for one trainee while the others fly: a new level sent on its
    console's publisher, the time until its toggles/applied first shows it."""
    topic = f"{namespace}/toggles/applied"
    arrivals = []
    subscription = visualiser.node.create_subscription(Joy, topic, lambda m: arrivals.append((time.monotonic(), m)), 50)
    consoles.override[namespace] = (0.1, 0.1)
    time.sleep(1.5)  # settled at the first level, and the subscription matched
    delays_ms = []
    for i in range(samples):
        level = 0.1 + 0.02 * ((i + 1) % 2)  # within one step of the rate limit: it shows at once
        arrivals.clear()
        consoles.override[namespace] = (level, level)  # its console goes on sending the new level
        sent = time.monotonic()
        consoles.publishers[namespace].publish(Joy(axes=[level, level]))  # sent now, not at the console's next tick
        deadline = sent + 2.0
        while time.monotonic() < deadline and not any(abs(m.axes[0] - level) < 1e-6 for _, m in list(arrivals)):
            time.sleep(0.001)
        shown = [t for t, m in list(arrivals) if abs(m.axes[0] - level) < 1e-6]
        if shown:
            delays_ms.append((shown[0] - sent) * 1e3)
        time.sleep(0.15 + 0.007 * (i % 3))
    consoles.override.pop(namespace)
    visualiser.node.destroy_subscription(subscription)
    return {"samples": len(delays_ms), "p50_ms": float(np.percentile(delays_ms, 50)),
            "p99_ms": float(np.percentile(delays_ms, 99)), "max_ms": float(np.max(delays_ms))}


def eight_trainees(count, duration_s, bag_root):
    namespaces = [f"/trainee{i + 1}" for i in range(count)]
    visualiser = rh.Visualiser("bench_instructor")
    visualiser.subscribe(DiagnosticArray, "/diagnostics")
    nodes = {ns: rh.start_node(namespace=ns, log=open(Path(bag_root) / f"{ns[1:]}.log", "w"),
                               params={"record": "true", "bag_dir": Path(bag_root) / ns[1:],
                                       "publish_clock": "true" if ns == namespaces[0] else "false"})
             for ns in namespaces}
    try:
        deadline = time.monotonic() + 120
        while any(diagnostics_of(visualiser, ns) is None for ns in namespaces) and time.monotonic() < deadline:
            time.sleep(0.2)
        consoles = Consoles(visualiser, namespaces)
        time.sleep(3.0)
        cpu0 = {ns: cpu_seconds(p.pid) for ns, p in nodes.items()}
        wall0 = time.monotonic()
        time.sleep(duration_s)
        wall = time.monotonic() - wall0
        cpu = {ns: (cpu_seconds(p.pid) - cpu0[ns]) / wall for ns, p in nodes.items()}
        time.sleep(1.2)
        timers = {ns: diagnostics_of(visualiser, ns) for ns in namespaces}
        latencies = {ns: toggle_latency(visualiser, consoles, ns, 40) for ns in namespaces}
        consoles.close()
    finally:
        for process in nodes.values():
            rh.stop(process)
        visualiser.close()
    per_trainee = {ns: {"tick_period_p50_ms": float(timers[ns]["period_p50_ms"]),
                        "tick_period_p99_ms": float(timers[ns]["period_p99_ms"]),
                        "tick_period_max_ms": float(timers[ns]["period_max_ms"]),
                        "overruns": int(timers[ns]["overruns"]), "recorder": timers[ns]["recorder"],
                        "cpu_share_of_one_core": cpu[ns], "toggle_to_state_latency": latencies[ns]}
                   for ns in namespaces}
    return {"trainees": count, "duration_s": duration_s, "per_trainee": per_trainee,
            "worst_tick_period_p99_ms": max(t["tick_period_p99_ms"] for t in per_trainee.values()),
            "total_cpu_cores": sum(cpu.values()),
            "worst_latency_p99_ms": max(t["toggle_to_state_latency"]["p99_ms"] for t in per_trainee.values())}


def resident_mb(pid):
    return psutil.Process(pid).memory_info().rss / 2 ** 20


def directory_bytes(path):
    return sum(f.stat().st_size for f in Path(path).rglob("*") if f.is_file())


def soak(minutes, bag_dir):
    visualiser = rh.Visualiser("bench_soak")
    visualiser.subscribe(DiagnosticArray, "/diagnostics")
    visualiser.subscribe(String, "/trainee1/phase", rh.LATCHED)
    samples = []
    with rh.running_node(namespace="/trainee1", log=open(Path(bag_dir).parent / "soak_node.log", "w"),
                         params={"record": "true", "bag_dir": bag_dir}) as node:
        while diagnostics_of(visualiser, "/trainee1") is None:
            time.sleep(0.2)
        consoles = Consoles(visualiser, ["/trainee1"])
        jumps, landed_at = 1, None
        start = next_sample = time.monotonic()
        cpu_before = cpu_seconds(node.pid)
        while time.monotonic() - start < minutes * 60:
            phase = visualiser.get("/trainee1/phase")[-1][1].data if visualiser.get("/trainee1/phase") else ""
            if phase == "landed":
                landed_at = landed_at or time.monotonic()
                if time.monotonic() - landed_at > RESET_AFTER_LANDING_S:
                    visualiser.call(Trigger, "/trainee1/reset", Trigger.Request())
                    jumps, landed_at = jumps + 1, None
                    time.sleep(0.5)
            if time.monotonic() >= next_sample:
                values = diagnostics_of(visualiser, "/trainee1")
                cpu_now = cpu_seconds(node.pid)
                samples.append({"minute": round((time.monotonic() - start) / 60, 2), "rss_mb": resident_mb(node.pid),
                                "cpu_share": (cpu_now - cpu_before) / 60.0 if samples else None,
                                "tick_period_p99_ms": float(values["period_p99_ms"]),
                                "overruns": int(values["overruns"]), "bag_bytes": directory_bytes(bag_dir),
                                "jumps": jumps})
                cpu_before = cpu_now
                next_sample += 60.0
            time.sleep(0.2)
        consoles.close()
    visualiser.close()
    warm = [s for s in samples if s["minute"] >= 5] or samples  # a short trial run: all of it
    first, last = warm[: len(warm) // 4 or 1], warm[-(len(warm) // 4 or 1):]
    minutes_run = samples[-1]["minute"] - samples[0]["minute"]
    return {"minutes": minutes, "jumps": samples[-1]["jumps"], "samples": samples,
            "rss_growth_mb (minute 5 to the end)": warm[-1]["rss_mb"] - warm[0]["rss_mb"],
            "rss_mb (start, end)": [samples[0]["rss_mb"], samples[-1]["rss_mb"]],
            "tick_period_p99_ms (median of the first and of the last quarter)": [
                statistics.median(s["tick_period_p99_ms"] for s in first),
                statistics.median(s["tick_period_p99_ms"] for s in last)],
            "bag_mb_per_minute": (samples[-1]["bag_bytes"] - samples[0]["bag_bytes"]) / 1e6 / max(minutes_run, 1e-9),
            "overruns": samples[-1]["overruns"]}


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--trainees", type=int, default=8)
    parser.add_argument("--duration", type=float, default=60.0)
    parser.add_argument("--soak-minutes", type=float, help="run the one-trainee soak instead, this many minutes")
    args = parser.parse_args()
    rclpy.init()
    bag_root = tempfile.mkdtemp(prefix="training_day_")
    try:
        if args.soak_minutes:
            write_results("soak", soak(args.soak_minutes, Path(bag_root) / "bags"))
        else:
            write_results("training_day", eight_trainees(args.trainees, args.duration, bag_root))
    finally:
        rclpy.shutdown()
        shutil.rmtree(bag_root, ignore_errors=True)


if __name__ == "__main__":
    main()
