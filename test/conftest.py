"""Shared fixtures: repository paths, the shipped canopies, a free local port."""
import random
import socket
from pathlib import Path

import pytest

from parafoil_sim_ros.model.canopy import CanopyFileError, load_canopy, parse_canopy

REPO = Path(__file__).resolve().parents[1]
CONFIG = REPO / "config"


def free_port():
    """A TCP port on 127.0.0.1 that nothing listens on now, for a server a test starts: drawn below the
    kernel's ephemeral range, so that between this check and the server's bind no outgoing connection
    (a browser's, a Dask client's) is given it, as one asking the kernel for any port (bind to 0)
    could be."""
    ephemeral_low = int(Path("/proc/sys/net/ipv4/ip_local_port_range").read_text().split()[0])
    draw = random.Random()
    for _ in range(1000):
        port = draw.randrange(max(1024, ephemeral_low - 12000), ephemeral_low)
        with socket.socket() as s:
            try:
                s.bind(("127.0.0.1", port))
            except OSError:
                continue
            return port
    raise RuntimeError(f"no free TCP port below {ephemeral_low} on 127.0.0.1")


def assert_edit_refused_naming_the_key(canopy_file, change, replacement):
    """The shipped canopy file with change replaced is refused, and the message names the key."""
    text = (CONFIG / "canopies" / canopy_file).read_text()
    assert change in text
    with pytest.raises(CanopyFileError) as error:
        parse_canopy(text.replace(change, replacement), canopy_file)
    assert replacement.split(":")[0] in str(error.value)


@pytest.fixture(scope="session")
def ra1():
    return load_canopy(CONFIG / "canopies" / "ra1.yaml")


@pytest.fixture(scope="session")
def research_2kg():
    return load_canopy(CONFIG / "canopies" / "research_2kg.yaml")


@pytest.fixture(scope="session")
def heavy_1555kg():
    return load_canopy(CONFIG / "canopies" / "heavy_1555kg.yaml")


@pytest.fixture(scope="module")
def ros():
    """rclpy for one test module whose tests talk over DDS (ros_harness picks the domain first)."""
    import ros_harness  # noqa: F401 - sets ROS_DOMAIN_ID and the loopback-only discovery range
    import rclpy
    rclpy.init()
    yield
    rclpy.shutdown()


@pytest.fixture
def visualiser(ros):
    """A subscribing front-end in this (pytest) process, separate from the node's process."""
    import ros_harness
    v = ros_harness.Visualiser()
    yield v
    v.close()


@pytest.fixture
def publisher_timed(ros):
    """A subscriber that keeps each message's DDS source timestamp, the publisher's clock, in place of
    its receive time: a rate measured on it is the sender's, not this busy process's lag in taking
    messages in."""
    import ros_harness
    v = ros_harness.Visualiser("publisher_timed", source_times=True)
    yield v
    v.close()
