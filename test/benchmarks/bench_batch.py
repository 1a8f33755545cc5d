"""Throughput of the headless tools, whole commands as a user runs them (start-up and output included).

    ./dev bench batch [--runs 100] [--repeats 3]        -> results/batch.json

- parafoil-sim-batch: a sweep of the default jump's air (RA-1, 80 kg, light turbulence, shear,
  target) from 150 m, wind and exit point varied, on both cores: model steps per second of the
  whole command, and what a 1,000-run sweep of the full default jump (49,400 steps a run) would take.
- parafoil-sim-run: a 300 s RA-1 flight with its CSV written, x real time with and without the
  command's start-up (timed on a 1 s flight of the same scenario).
Goals (issue 13): the batch at 1e5 model steps/s or more; the single runner at 200x or more.
"""
import argparse
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from common import write_results  # noqa: E402

REPO = HERE.parents[1]
BIN = Path(sys.executable).parent
DEFAULT_JUMP_STEPS = 49_400


def timed(*command):
    start = time.perf_counter()
    result = subprocess.run([str(c) for c in command], capture_output=True, text=True, cwd=REPO)
    wall_s = time.perf_counter() - start
    if result.returncode != 0:
        raise RuntimeError(result.stderr)
    return wall_s


def scenario(tmp, name, **changes):
    keys = yaml.safe_load((REPO / "config" / "scenarios" / "default.yaml").read_text())
    keys["canopy"] = str(REPO / "config" / "canopies" / "ra1.yaml")
    keys.update(changes)
    path = Path(tmp) / f"{name}.yaml"
    path.write_text(yaml.safe_dump(keys))
    return path


def batch_figures(tmp, runs, repeats):
    base = scenario(tmp, "low_default", initial={"altitude_m": 150, "east_m": 0, "north_m": 0, "heading_deg": 0})
    sweep = Path(tmp) / "sweep.yaml"
    sweep.write_text(yaml.safe_dump({"scenario": base.name, "runs": runs, "seed": 1, "vary": {
        "wind_enu_mps": {"normal": {"mean": [3, 0, 0], "std": [1.5, 1.5, 0]}}, "initial.east_m": {"uniform": [-50, 50]}}}))
    rates, walls = [], []
    for i in range(repeats):
        out = Path(tmp) / f"out{i}"
        wall_s = timed(BIN / "parafoil-sim-batch", sweep, "--out", out)
        steps = json.loads((out / "summary.json").read_text())["steps"]
        rates.append(steps / wall_s)
        walls.append(wall_s)
    best = max(rates)
    return {"runs": runs, "steps_per_run_mean": steps / runs, "whole_command_wall_s": walls,
            "steps_per_s (whole command)": {"best": best, "median": statistics.median(rates)},
            "goal_steps_per_s": 1e5, "ratio_to_goal (best)": best / 1e5,
            "estimated_minutes_for_1000_runs_of_the_default_jump": 1000 * DEFAULT_JUMP_STEPS / best / 60}


def single_figures(tmp, repeats):
    flight = scenario(tmp, "ra1_300s", turbulence=None, initial={"altitude_m": 3000, "east_m": 0, "north_m": 0,
                                                                 "heading_deg": 0}, duration_s=300)
    start_up = scenario(tmp, "ra1_1s", turbulence=None, duration_s=1)
    whole, startup = [], []
    for _ in range(repeats):
        whole.append(timed(BIN / "parafoil-sim-run", flight, "--out", Path(tmp) / "run.csv"))
        startup.append(timed(BIN / "parafoil-sim-run", start_up, "--out", Path(tmp) / "short.csv"))
    net = [w - s for w, s in zip(whole, startup)]
    return {"flight_s": 300, "whole_command_wall_s": whole, "start_up_wall_s (1 s flight)": startup,
            "x_real_time (whole command)": {"best": 300 / min(whole), "median": 300 / statistics.median(whole)},
            "x_real_time (start-up excluded)": {"best": 300 / min(net), "median": 300 / statistics.median(net)},
            "goal_x_real_time": 200}


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--runs", type=int, default=100)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        figures = {"parafoil-sim-batch": batch_figures(tmp, args.runs, args.repeats),
                   "parafoil-sim-run": single_figures(tmp, args.repeats)}
    write_results("batch", figures)


if __name__ == "__main__":
    main()
