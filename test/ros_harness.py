"""Real-DDS test harness: the node and consoles run as their own processes; this (pytest)
process is the visualiser. Everything stays on loopback in a domain of its own."""
import contextlib
import os
import re
import signal
import subprocess
import sys
import threading
import time
from collections import defaultdict
from pathlib import Path

import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.experimental import EventsExecutor
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from conftest import REPO, require_tier, ros_domain_id

DOMAIN_ID = str(ros_domain_id())
ROS_ENV = {"ROS_DOMAIN_ID": DOMAIN_ID, "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST",
           "RMW_IMPLEMENTATION": "rmw_fastrtps_cpp", "PYTHONUNBUFFERED": "1"}
os.environ.update(ROS_ENV)

RELIABLE = QoSProfile(depth=200, reliability=ReliabilityPolicy.RELIABLE)
BEST_EFFORT = QoSProfile(depth=200, reliability=ReliabilityPolicy.BEST_EFFORT)
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)


ROS_COMMANDS = {"parafoil-sim", "parafoil-console", "parafoil-instructor", "parafoil-replay"}


def command(name):
    """An installed console script of this package (what a user runs), e.g. command("parafoil-sim")."""
    if name in ROS_COMMANDS:
        require_tier("ros")
    return str(Path(sys.executable).parent / name)


def release_command(name, checkout):
    """A console script as an earlier release's checkout defines it (its setup.py's entry point, its
    modules found through PYTHONPATH): the installed script imports this release's module layout."""
    target = re.search(rf'"{re.escape(name)} = ([\w.]+):(\w+)"', (Path(checkout) / "setup.py").read_text())
    module, function = target[1], target[2]
    return [sys.executable, "-c", f"import sys; from {module} import {function}; sys.exit({function}())"]


def start_node(*ros_args, namespace=None, params=None, log=None, preexec_fn=None, env=None, checkout=None):
    """The simulator node as a separate process (recording and the Foxglove live view off unless
    params say otherwise: tests run nodes side by side, and a port is one machine's); env adds to
    its environment; checkout runs an earlier release's node instead (a benchmark's, whose
    PYTHONPATH env puts that checkout first).

    Its output goes to a pipe that stop() reads, so keep runs short or pass a log file.
    """
    require_tier("ros")
    node = release_command("parafoil-sim", checkout) if checkout else [command("parafoil-sim")]
    args = [*node, "--ros-args", "-p", "record:=false", "-p", "foxglove_port:=0"]
    for name, value in (params or {}).items():
        args += ["-p", f"{name}:={value}"]
    if namespace:
        args += ["-r", f"__ns:={namespace}"]
    args += list(ros_args)
    # an earlier release runs in its checkout: `python -c` puts the working directory first on the path
    return subprocess.Popen(args, cwd=checkout or REPO, env={**os.environ, **ROS_ENV, **(env or {})},
                            stdout=log or subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True, preexec_fn=preexec_fn)


def resident_kb(pid):
    """A process's resident memory (VmRSS) in kB."""
    status = (Path("/proc") / str(pid) / "status").read_text()
    return int(next(line for line in status.splitlines() if line.startswith("VmRSS:")).split()[1])


def stop(process, timeout_s=15.0):
    """SIGINT, as Ctrl-C would; the exit code and output."""
    if process.poll() is None:
        process.send_signal(signal.SIGINT)
        try:
            process.wait(timeout_s)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()
    if not hasattr(process, "captured_output"):  # stop() may be called again after the context ends
        process.captured_output = process.stdout.read() if process.stdout else ""
    return process.returncode, process.captured_output


@contextlib.contextmanager
def running_node(*ros_args, **kwargs):
    process = start_node(*ros_args, **kwargs)
    try:
        yield process
    finally:
        stop(process)


def wait_until(condition, timeout_s=10.0, poll_s=0.1):
    """Whether condition() came true within timeout_s, asked every poll_s and never again once true
    (a condition may act: a service call)."""
    deadline = time.monotonic() + timeout_s
    while not condition():
        if time.monotonic() >= deadline:
            return False
        time.sleep(poll_s)
    return True


def console(*args):
    """A scripted trainee console process (test/helpers/console_script.py)."""
    require_tier("ros")
    return subprocess.Popen([sys.executable, str(REPO / "test" / "helpers" / "console_script.py"), *map(str, args)],
                            cwd=REPO, env={**os.environ, **ROS_ENV}, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)


class Visualiser:
    """Subscribes like a front-end and keeps (time, message) per topic.

    The time is this process's monotonic receive time, or with source_times the publisher's own DDS
    write time in seconds: that one times the sender alone, free of this process's scheduling (a
    test of a sender's pacing must not fail because pytest's thread was late to a callback)."""

    def __init__(self, name="test_visualiser", source_times=False):
        require_tier("ros")
        self.node = rclpy.create_node(name)
        self.messages = defaultdict(list)
        self._clients = {}
        self.lock = threading.Lock()
        self.source_times = source_times
        # The events executor has lower per-message overhead but hands no message info to callbacks.
        self.executor = SingleThreadedExecutor() if source_times else EventsExecutor()
        self.executor.add_node(self.node)
        self._spinning = threading.Lock()  # held by each spin and while an entity is made (action_client)
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._running = True
        self._thread.start()

    def _spin(self):
        while self._running:
            with self._spinning:
                self.executor.spin_once(timeout_sec=0.05)

    def action_client(self, action_type, name):
        """An rclpy ActionClient on this node, made between two spins: rclpy's ActionClient joins the
        node's waitables before its own lock exists, and a spin in between kills the spin thread."""
        from rclpy.action import ActionClient
        with self._spinning:
            return ActionClient(self.node, action_type, name)

    def subscribe(self, msg_type, topic, qos=RELIABLE):
        def store(msg):
            with self.lock:
                self.messages[topic].append((time.monotonic(), msg))

        def store_with_source_time(msg, info):
            with self.lock:
                self.messages[topic].append((info["source_timestamp"] * 1e-9, msg))
        self.node.create_subscription(
            msg_type, topic, store_with_source_time if self.source_times else store, qos)

    def get(self, topic):
        with self.lock:
            return list(self.messages[topic])

    def clear(self):
        with self.lock:
            self.messages.clear()

    def wait_for(self, topic, count=1, timeout_s=20.0, predicate=None):
        """Messages on topic once count of them satisfy predicate; AssertionError on timeout."""
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            found = [m for _, m in self.get(topic) if predicate is None or predicate(m)]
            if len(found) >= count:
                return found
            time.sleep(0.02)
        raise AssertionError(f"timed out waiting for {count} message(s) on {topic}")

    def call(self, srv_type, name, request, timeout_s=10.0):
        """One service call. Clients are kept: a fresh client's reply reader may not yet be matched
        by the server when wait_for_service returns (the reply is then lost), so each new client
        waits for the match to settle once."""
        client = self._clients.get((srv_type, name))
        if client is None:
            client = self._clients[(srv_type, name)] = self.node.create_client(srv_type, name)
            assert client.wait_for_service(timeout_sec=timeout_s), f"service {name} not available"
            time.sleep(0.3)
        future = client.call_async(request)
        deadline = time.monotonic() + timeout_s
        while not future.done() and time.monotonic() < deadline:
            time.sleep(0.01)
        assert future.done(), f"service {name} did not answer"
        return future.result()

    def close(self):
        self._running = False
        self._thread.join()
        self.executor.shutdown()
        self.node.destroy_node()
