"""Shared fixtures: repository paths, the shipped canopies, a free local port; the suite's tiers and
its two phases (parallel workers, then the timed tests alone)."""
import hashlib
import os
import random
import socket
from pathlib import Path

import pytest

from parafoil_sim_ros.model.files.canopy import CanopyFileError, load_canopy, parse_canopy

REPO = Path(__file__).resolve().parents[1]
CONFIG = REPO / "config"


_running = {}  # the test being set up, run or torn down, for require_tier

# ./dev test runs the suite in two phases (README, its second command): every test but the timed ones on parallel
# workers, then the timed ones in one process, so that no rate or deadline is measured while other
# workers load the two cores. Unset, pytest runs whatever it is asked.
PHASE = os.environ.get("PARAFOIL_TEST_PHASE", "")
if PHASE not in ("", "parallel", "timed"):
    raise pytest.UsageError(f"PARAFOIL_TEST_PHASE={PHASE!r}: expected parallel or timed")


def worker_slot():
    """(index, count) of this pytest-xdist worker, (0, 1) without workers."""
    worker = os.environ.get("PYTEST_XDIST_WORKER", "gw0")
    return int(worker.removeprefix("gw")), int(os.environ.get("PYTEST_XDIST_WORKER_COUNT", "1"))


def ros_domain_id():
    """A DDS domain of this worker's own. A run's workers take consecutive domains, and runs (two suites
    at once, or a suite beside a benchmark) are spread by their run id or, without workers, by pid.
    Fast DDS's ports for domain d start at 7400 + 250 d, so d stays at 232 or below."""
    index, count = worker_slot()
    run = os.environ.get("PYTEST_XDIST_TESTRUNUID") or str(os.getpid())
    runs = 200 // count
    return 1 + count * (int(hashlib.sha1(run.encode()).hexdigest(), 16) % runs) + index


@pytest.hookimpl(tryfirst=True)
def pytest_runtest_setup(item):
    _running["item"] = item


def pytest_runtest_logfinish():
    _running.pop("item", None)


# The files that take a worker over a minute, longest first (measured on two cores, three workers:
# 170 s for test_setup's fresh clone down to 63 s): started first, each runs beside the rest of the
# suite rather than after it.
LONGEST_FILES = ("test_setup.py", "test_trainer_page.py", "test_identify.py", "test_damaged_inputs.py",
                 "test_ros_conventions.py", "test_node.py")


def pytest_collection_modifyitems(config, items):
    """A test that uses the ros fixture (directly, or through visualiser or publisher_timed) is a ros test.
    LONGEST_FILES go first, then the other files holding slow tests, each file's tests in their own
    order, so that the workers (which take a file each, in this order) start the longest ones early and
    finish together; a phase keeps only its tests."""
    for item in items:
        if "ros" in getattr(item, "fixturenames", ()):
            item.add_marker(pytest.mark.ros)
    slow_files = {item.path for item in items if item.get_closest_marker("slow")}
    items.sort(key=lambda item: (LONGEST_FILES.index(item.path.name) if item.path.name in LONGEST_FILES
                                 else len(LONGEST_FILES) + (item.path not in slow_files)))
    if PHASE:
        phase_of = {True: [], False: []}  # timed or not
        for item in items:
            phase_of[item.get_closest_marker("timed") is not None].append(item)
        config.hook.pytest_deselected(items=phase_of[PHASE != "timed"])
        items[:] = phase_of[PHASE == "timed"]


def require_tier(marker):
    """Fail the running test unless it carries marker (pytest.ini): what starts ROS processes or a browser
    calls this, so a tier chosen with -m holds every test that needs them and no other."""
    item = _running.get("item")
    if item is not None and item.get_closest_marker(marker) is None:
        pytest.fail(f"{item.nodeid} needs what its tier provides but is not marked @pytest.mark.{marker}",
                    pytrace=False)


def free_port():
    """A TCP port on 127.0.0.1 that nothing listens on now, for a server a test starts: drawn below the
    kernel's ephemeral range, so that between this check and the server's bind no outgoing connection
    (a browser's, a Dask client's) is given it, as one asking the kernel for any port (bind to 0)
    could be. Each worker draws from its own share of that range."""
    ephemeral_low = int(Path("/proc/sys/net/ipv4/ip_local_port_range").read_text().split()[0])
    lowest = max(1024, ephemeral_low - 12000)
    index, count = worker_slot()
    share = (ephemeral_low - lowest) // count
    draw = random.Random()
    for _ in range(1000):
        port = draw.randrange(lowest + index * share, lowest + (index + 1) * share)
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
