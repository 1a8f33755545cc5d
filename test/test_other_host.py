"""A front-end on another host, over real DDS: the node in one network namespace, a visualiser and
console in another, joined by a veth pair with TEST-NET addresses (192.0.2.0/24); nothing leaves
the two namespaces, which are removed afterwards. Fast DDS is held to UDP (no shared memory
between the "hosts"), so every message crosses the veth. Needs root (CI runs as root).
"""
import json
import os
import shutil
import subprocess
import sys

import pytest

import ros_harness as rh
from conftest import REPO

pytestmark = pytest.mark.skipif(os.geteuid() != 0 or shutil.which("ip") is None,
                                reason="network namespaces need root and iproute2")

SIM_ADDRESS, VIEW_ADDRESS = "192.0.2.10", "192.0.2.20"
TAG = f"pst{os.getpid() % 100000}"
NAMESPACES = {"sim": (f"{TAG}s", f"{TAG}s0", SIM_ADDRESS), "view": (f"{TAG}v", f"{TAG}v0", VIEW_ADDRESS)}
HANDS_UP_S, TURN_S = 3.0, 6.0


def sh(*args):
    subprocess.run(args, check=True, capture_output=True, text=True)


@pytest.fixture(scope="module")
def hosts():
    """Two namespaces on one veth pair, each with a multicast route (Fast DDS discovers by multicast)."""
    (sim_ns, sim_if, _), (view_ns, view_if, _) = NAMESPACES["sim"], NAMESPACES["view"]
    try:
        sh("ip", "netns", "add", sim_ns)
        sh("ip", "netns", "add", view_ns)
        sh("ip", "link", "add", sim_if, "netns", sim_ns, "type", "veth", "peer", "name", view_if, "netns", view_ns)
        for ns, interface, address in NAMESPACES.values():
            sh("ip", "-n", ns, "link", "set", "lo", "up")
            sh("ip", "-n", ns, "addr", "add", f"{address}/24", "dev", interface)
            sh("ip", "-n", ns, "link", "set", interface, "up")
            sh("ip", "-n", ns, "route", "add", "224.0.0.0/4", "dev", interface)
        yield NAMESPACES
    finally:
        for ns, _, _ in NAMESPACES.values():
            subprocess.run(["ip", "netns", "del", ns], capture_output=True)


def block_multicast(ns):
    """nftables in the namespace: drop every multicast datagram in and out."""
    rules = ("table inet pst_no_multicast {\n"
             " chain out { type filter hook output priority 0; policy accept; ip daddr 224.0.0.0/4 drop; }\n"
             " chain in { type filter hook input priority 0; policy accept; ip daddr 224.0.0.0/4 drop; }\n}\n")
    subprocess.run(["ip", "netns", "exec", ns, "nft", "-f", "-"], input=rules, check=True, capture_output=True,
                   text=True)


def unblock_multicast(ns):
    subprocess.run(["ip", "netns", "exec", ns, "nft", "delete", "table", "inet", "pst_no_multicast"],
                   capture_output=True)


def dds_env(static_peers=None):
    """A participant's environment on a real network: the test's domain, discovery on the subnet."""
    env = {**os.environ, **rh.ROS_ENV, "ROS_AUTOMATIC_DISCOVERY_RANGE": "SUBNET",
           "FASTDDS_BUILTIN_TRANSPORTS": "UDPv4"}
    env.pop("ROS_STATIC_PEERS", None)
    if static_peers:
        env["ROS_STATIC_PEERS"] = static_peers
    return env


def rx_bytes(ns, interface):
    out = subprocess.run(["ip", "netns", "exec", ns, "cat", f"/sys/class/net/{interface}/statistics/rx_bytes"],
                         check=True, capture_output=True, text=True).stdout
    return int(out)


def fly_from_the_far_side(hosts, wait_s, static_peers=None):
    """Start the node in the sim namespace and the far side in the view namespace; its summary."""
    sim_ns, view_ns = hosts["sim"][0], hosts["view"][0]
    node = subprocess.Popen(["ip", "netns", "exec", sim_ns, rh.command("parafoil-sim"), "--ros-args",
                             "-p", "record:=false", "-p", "command_timeout_s:=1.0"],
                            cwd=REPO, env=dds_env(static_peers), stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True)
    try:
        before = rx_bytes(view_ns, hosts["view"][1])
        far = subprocess.run(["ip", "netns", "exec", view_ns, sys.executable,
                              str(REPO / "test" / "helpers" / "far_side.py"), str(wait_s), str(HANDS_UP_S),
                              str(TURN_S)],
                             cwd=REPO, env=dds_env(static_peers), capture_output=True, text=True,
                             timeout=wait_s + HANDS_UP_S + TURN_S + 30)
        crossed = rx_bytes(view_ns, hosts["view"][1]) - before
    finally:
        code, output = rh.stop(node)
    assert code == 0, output
    assert far.returncode == 0, far.stdout + far.stderr
    return json.loads(far.stdout.strip().splitlines()[-1]), crossed


def assert_full_rate_and_steering(summary, crossed_bytes):
    assert summary["received"] >= 0.9 * 100 * (HANDS_UP_S + TURN_S)
    assert summary["stamp_steps_ns"] == [10_000_000]  # every step arrived, in order, none twice
    assert summary["wall_rate_hz"] == pytest.approx(100.0, rel=0.1)
    assert summary["yaw_change_rad"] < -0.5  # right toggle: clockwise seen from above, ENU yaw falls
    assert crossed_bytes > summary["received"] * 100  # the odometry really crossed the veth


@pytest.mark.timed
@pytest.mark.ros
@pytest.mark.slow
def test_a_front_end_on_another_host_receives_odom_at_full_rate_and_steers_by_multicast_discovery(hosts):
    summary, crossed = fly_from_the_far_side(hosts, wait_s=20.0)
    assert summary["first_odom_s"] is not None, "no odom across the veth"
    assert_full_rate_and_steering(summary, crossed)


@pytest.mark.timed
@pytest.mark.ros
@pytest.mark.slow
def test_where_multicast_is_blocked_ros_static_peers_makes_discovery_work(hosts):
    for ns, _, _ in hosts.values():
        block_multicast(ns)
    try:
        # the control: with multicast dropped and no peers listed, the two sides never meet
        summary, _ = fly_from_the_far_side(hosts, wait_s=8.0)
        assert summary["first_odom_s"] is None
        summary, crossed = fly_from_the_far_side(hosts, wait_s=20.0, static_peers=f"{SIM_ADDRESS};{VIEW_ADDRESS}")
        assert summary["first_odom_s"] is not None, "no odom with ROS_STATIC_PEERS"
        assert_full_rate_and_steering(summary, crossed)
    finally:
        for ns, _, _ in hosts.values():
            unblock_multicast(ns)
