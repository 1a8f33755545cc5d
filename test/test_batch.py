"""parafoil-sim-batch: Monte-Carlo landing dispersion on local processes and on a Dask cluster."""
import csv
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from conftest import CONFIG, REPO, free_port

BIN = Path(sys.executable).parent


def scenario(tmp_path, turbulence=True):
    """The default jump's RA-1 and air from 60 m: a landing in about 30 s."""
    keys = {"canopy": str(CONFIG / "canopies" / "ra1.yaml"), "payload_mass_kg": 80,
            "initial": {"altitude_m": 60, "east_m": 0, "north_m": 0, "heading_deg": 0}, "wind_enu_mps": [3, 0, 0],
            "wind_shear": {"roughness_length_m": 0.03, "reference_height_m": 100},
            "target": {"east_m": 60, "north_m": 200, "radius_m": 5}, "duration_s": 300, "toggles": [[0, 0, 0]]}
    if turbulence:
        keys["turbulence"] = {"intensity": "light", "seed": 1}
    path = tmp_path / ("low.yaml" if turbulence else "low_calm.yaml")
    path.write_text(yaml.safe_dump(keys))
    return path


def sweep(tmp_path, base, runs=6, vary=None, **keys):
    path = tmp_path / f"sweep_{len(list(tmp_path.glob('sweep_*')))}.yaml"
    path.write_text(yaml.safe_dump({"scenario": base.name, "runs": runs, "seed": 11, **keys, "vary": vary or {
        "wind_enu_mps": {"normal": {"mean": [3, 0, 0], "std": [1.5, 1.5, 0]}},
        "initial.east_m": {"uniform": [-50, 50]}}}))
    return path


def batch(*args):
    result = subprocess.run([str(BIN / "parafoil-sim-batch"), *map(str, args)], cwd=REPO, capture_output=True,
                            text=True, timeout=600)
    return result


def rows(out):
    with open(Path(out) / "runs.csv") as stream:
        return list(csv.DictReader(stream))


def test_a_run_of_the_batch_reflown_by_the_single_runner_lands_exactly_where_the_batch_says(tmp_path):
    result = batch(sweep(tmp_path, scenario(tmp_path)), "--out", tmp_path / "out", "--workers", "2")
    assert result.returncode == 0, result.stderr
    table = rows(tmp_path / "out")
    assert [int(r["run"]) for r in table] == list(range(6)) and all(r["landed"] == "True" for r in table)
    run = table[3]
    report = tmp_path / "run3.json"
    single = subprocess.run([str(BIN / "parafoil-sim-run"), str(tmp_path / "out" / "scenarios" / "run_00003.yaml"),
                             "--out", str(tmp_path / "run3.csv"), "--report", str(report)], capture_output=True,
                            text=True, timeout=300)
    assert single.returncode == 0, single.stderr
    landing = json.loads(report.read_text())
    for key in ("touchdown_east_m", "touchdown_north_m", "vertical_speed_mps", "horizontal_speed_mps",
                "distance_to_target_m"):
        assert float(run[key]) == landing[key]  # the same floats: the same code and inputs
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    distances = sorted(float(r["distance_to_target_m"]) for r in table)
    assert summary["cep_about"] == "target"
    assert distances[0] <= summary["cep50_m"] <= summary["cep90_m"] <= distances[-1]
    assert summary["steps"] == sum(int(r["steps"]) for r in table)
    assert (tmp_path / "out" / "dispersion.png").stat().st_size > 10_000
    # turbulence seeds differ per run unless fixed
    seeds = {yaml.safe_load(p.read_text())["turbulence"]["seed"] for p in (tmp_path / "out" / "scenarios").iterdir()}
    assert len(seeds) == 6


def test_in_calm_air_an_offset_exit_lands_offset_by_the_same_amount_on_any_number_of_workers(tmp_path):
    """Translation invariance over flat ground: only the exit point varies, so each landing is the
    base landing moved by the exit's offset; and rows do not depend on how many workers fly them."""
    base = scenario(tmp_path, turbulence=False)
    plan = sweep(tmp_path, base, runs=5, set={"initial.altitude_m": 40.0},
                 vary={"initial.east_m": {"uniform": [-100, 100]}, "initial.north_m": {"uniform": [-100, 100]}})
    for workers in ("1", "2"):
        result = batch(plan, "--out", tmp_path / f"out{workers}", "--workers", workers)
        assert result.returncode == 0, result.stderr
    one, two = rows(tmp_path / "out1"), rows(tmp_path / "out2")
    assert one == two
    assert all(yaml.safe_load(p.read_text())["initial"]["altitude_m"] == 40.0
               for p in (tmp_path / "out1" / "scenarios").iterdir())  # the sweep's set
    offsets = [(float(r["touchdown_east_m"]) - float(r["initial.east_m"]),
                float(r["touchdown_north_m"]) - float(r["initial.north_m"])) for r in one]
    for east, north in offsets[1:]:
        assert east == pytest.approx(offsets[0][0], abs=1e-6) and north == pytest.approx(offsets[0][1], abs=1e-6)
    summary = json.loads((tmp_path / "out1" / "summary.json").read_text())
    assert summary["touchdown_speed_percentiles"]["vertical_speed_mps"]["p50"] == pytest.approx(
        float(one[0]["vertical_speed_mps"]), abs=1e-9)  # the same touchdown everywhere


@pytest.mark.slow
def test_the_same_sweep_on_a_dask_scheduler_with_two_workers_gives_identical_rows(tmp_path):
    plan = sweep(tmp_path, scenario(tmp_path), runs=6)
    local = batch(plan, "--out", tmp_path / "local", "--workers", "2")
    assert local.returncode == 0, local.stderr
    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    env = {**os.environ, "DASK_DISTRIBUTED__WORKER__DAEMON": "False"}
    logs = open(tmp_path / "dask.log", "w")
    cluster = [subprocess.Popen([str(BIN / "dask"), "scheduler", "--host", "127.0.0.1", "--port", str(port),
                                 "--no-dashboard"], stdout=logs, stderr=subprocess.STDOUT, env=env, cwd=tmp_path)]
    try:
        time.sleep(2.0)
        cluster += [subprocess.Popen([str(BIN / "dask"), "worker", address, "--nthreads", "1", "--nworkers", "1",
                                      "--no-dashboard", "--host", "127.0.0.1", "--name", f"w{i}"],
                                     stdout=logs, stderr=subprocess.STDOUT, env=env, cwd=tmp_path) for i in range(2)]
        remote = batch(plan, "--out", tmp_path / "dask", "--scheduler", address)
        assert remote.returncode == 0, remote.stderr + (tmp_path / "dask.log").read_text()[-3000:]
    finally:
        for process in reversed(cluster):
            process.terminate()
        for process in cluster:
            try:
                process.wait(20)
            except subprocess.TimeoutExpired:
                process.kill()
        logs.close()
    assert rows(tmp_path / "dask") == rows(tmp_path / "local")
    assert json.loads((tmp_path / "dask" / "summary.json").read_text())["workers"] == f"dask {address}"


@pytest.mark.parametrize("text, named", [("runs: [", "not valid YAML"), ("scenario: low.yaml\nruns: 0\n", "runs"),
                                         ("scenario: low.yaml\nruns: 2\nvary: {initial.east_m: {gauss: 1}}\n",
                                          "vary.initial.east_m"),
                                         ("scenario: low.yaml\nruns: 2\nvary: {wind_enu_mps: {uniform: [0, 1]}}\n",
                                          "another size"),
                                         ("scenario: missing.yaml\nruns: 2\n", "missing.yaml")])
def test_a_bad_sweep_file_is_named_without_a_traceback(tmp_path, text, named):
    scenario(tmp_path)
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    result = batch(path, "--out", tmp_path / "out")
    assert result.returncode == 2 and named in result.stderr and "Traceback" not in result.stderr


@pytest.mark.parametrize("name", sorted(p.name for p in (CONFIG / "sweeps").glob("*.yaml")))
def test_a_shipped_sweep_resolves_to_a_valid_scenario_for_its_runs(name):
    from parafoil_sim_ros.model.files.scenario import parse_scenario
    from parafoil_sim_ros.tools.batch import Sweep
    plan = Sweep(CONFIG / "sweeps" / name)
    for run in (0, plan.runs - 1):
        assert parse_scenario(plan.scenario_text(run)[0]).canopy is not None


def test_a_draw_that_makes_one_run_invalid_is_named_before_anything_is_written(tmp_path):
    plan = sweep(tmp_path, scenario(tmp_path), runs=40,
                 vary={"initial.altitude_m": {"normal": {"mean": 60, "std": 40}}})
    result = batch(plan, "--out", tmp_path / "out")
    assert result.returncode == 2 and "initial.altitude_m" in result.stderr and "run " in result.stderr
    assert result.stderr.count("\n") <= 2 and "Traceback" not in result.stderr
    assert not (tmp_path / "out").exists()


def test_workers_beyond_the_machine_are_refused(tmp_path):
    plan = sweep(tmp_path, scenario(tmp_path), runs=2)
    result = batch(plan, "--out", tmp_path / "out", "--workers", "256")
    assert result.returncode == 2 and "--workers must be from 1 to" in result.stderr
    assert not (tmp_path / "out").exists()


def test_a_scheduler_with_no_workers_is_reported_within_the_wait(tmp_path):
    plan = sweep(tmp_path, scenario(tmp_path), runs=2)
    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    log = open(tmp_path / "dask.log", "w")
    scheduler = subprocess.Popen([str(BIN / "dask"), "scheduler", "--host", "127.0.0.1", "--port", str(port),
                                  "--no-dashboard"], stdout=log, stderr=subprocess.STDOUT, cwd=tmp_path)
    try:
        time.sleep(2.0)
        start = time.monotonic()
        result = batch(plan, "--out", tmp_path / "out", "--scheduler", address, "--scheduler-wait", "3")
        waited_s = time.monotonic() - start
    finally:
        scheduler.terminate()
        scheduler.wait(20)
        log.close()
    assert result.returncode == 2 and "has no workers" in result.stderr, result.stderr
    assert "Traceback" not in result.stderr and waited_s < 60
