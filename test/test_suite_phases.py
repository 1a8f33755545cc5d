"""The suite's own machinery (test/conftest.py, ./dev test): its two phases hold every test once, and a
worker's DDS domain and ports are its own."""
import os
import subprocess
import sys

from conftest import LONGEST_FILES, REPO, ros_domain_id


def collected(phase, *args):
    """The test ids pytest collects in a phase ("" for none), as ./dev test would ask."""
    env = {**os.environ, "PARAFOIL_TEST_PHASE": phase}
    result = subprocess.run([sys.executable, "-m", "pytest", "--collect-only", "-q", "-p", "no:cacheprovider", *args],
                            cwd=REPO, env=env, capture_output=True, text=True, timeout=300)
    assert result.returncode in (0, 5), result.stdout[-2000:] + result.stderr[-2000:]
    return [line for line in result.stdout.splitlines() if "::" in line]


# files that hold timed and untimed tests, ROS ones among both (collecting the whole suite three times
# would cost half a minute of a core)
MIXED_FILES = ("test/test_node.py", "test/test_recording.py", "test/test_pacing.py", "test/test_other_host.py")


def test_the_parallel_and_the_timed_phase_together_hold_every_test_once():
    everything, parallel, timed = (collected(phase, *MIXED_FILES) for phase in ("", "parallel", "timed"))
    assert len(everything) > 30 and len(timed) >= 8 and len(parallel) >= 20
    assert sorted(parallel + timed) == sorted(everything) and not set(parallel) & set(timed)
    assert set(timed) == set(collected("", "-m", "timed", *MIXED_FILES))  # the timed phase: what is marked so
    assert not any(test.startswith("test/test_pacing.py") for test in timed)  # fake clocks measure no wall time


def test_an_unknown_phase_is_refused_naming_it():
    env = {**os.environ, "PARAFOIL_TEST_PHASE": "paralel"}
    result = subprocess.run([sys.executable, "-m", "pytest", "--collect-only", "-q", "test/test_lint.py"], cwd=REPO,
                            env=env, capture_output=True, text=True, timeout=120)
    assert result.returncode != 0 and "PARAFOIL_TEST_PHASE='paralel'" in result.stdout + result.stderr
    assert "Traceback" not in result.stdout + result.stderr


def test_workers_of_one_run_take_distinct_domains_within_fast_dds_range(monkeypatch):
    for count in (1, 2, 3, 4, 8):
        domains = set()
        for index in range(count):
            monkeypatch.setenv("PYTEST_XDIST_WORKER", f"gw{index}")
            monkeypatch.setenv("PYTEST_XDIST_WORKER_COUNT", str(count))
            monkeypatch.setenv("PYTEST_XDIST_TESTRUNUID", "a run")
            domains.add(ros_domain_id())
        assert len(domains) == count and 1 <= min(domains) and max(domains) <= 232


def test_the_files_the_workers_start_first_exist():
    assert all((REPO / "test" / name).is_file() for name in LONGEST_FILES)
