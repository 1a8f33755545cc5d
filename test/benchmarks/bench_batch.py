"""Throughput of the headless tools, whole commands as a user runs them (start-up and output included).

    ./dev bench batch [--runs 100] [--repeats 3] [--full]   -> results/batch.json

- parafoil-sim-batch: the shipped default-jump sweep (config/sweeps/default_jump.yaml: RA-1, 80 kg,
  1000 m, light turbulence, shear, target; wind and exit point varied) cut to --runs runs, on both
  cores: model steps per second of the whole command; with --full, the whole 1,000-run sweep once.
- parafoil-sim-run: a 300 s RA-1 flight with its CSV written, x real time with and without the
  command's start-up (timed on a 1 s flight of the same scenario), and its model steps per second
  beside the batch's.
Goals: the batch at 1e5 model steps/s or more; the single runner at 200x or more.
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


def sweep_rate(tmp, name, runs):
    """(wall s, model steps, steps/s) of parafoil-sim-batch over the shipped default-jump sweep cut to runs."""
    keys = yaml.safe_load((REPO / "config" / "sweeps" / "default_jump.yaml").read_text())
    keys.update(scenario=str(REPO / "config" / "scenarios" / "default.yaml"), runs=runs)
    sweep = Path(tmp) / f"{name}.yaml"
    sweep.write_text(yaml.safe_dump(keys))
    out = Path(tmp) / name
    wall_s = timed(BIN / "parafoil-sim-batch", sweep, "--out", out)
    summary = json.loads((out / "summary.json").read_text())
    return wall_s, summary["steps"], summary["steps"] / wall_s, summary


def batch_figures(tmp, runs, repeats, full):
    measured = [sweep_rate(tmp, f"sweep{i}", runs) for i in range(repeats)]
    rates = [rate for _, _, rate, _ in measured]
    best = max(rates)
    figures = {"runs": runs, "steps_per_run_mean": measured[0][1] / runs,
               "whole_command_wall_s": [wall for wall, _, _, _ in measured],
               "steps_per_s (whole command)": {"best": best, "median": statistics.median(rates)},
               "goal_steps_per_s": 1e5, "ratio_to_goal (best)": best / 1e5,
               "estimated_minutes_for_1000_runs": 1000 * measured[0][1] / runs / best / 60}
    if full:
        wall_s, steps, rate, summary = sweep_rate(tmp, "full", 1000)
        figures["full 1000-run sweep"] = {"wall_min": wall_s / 60, "steps": steps, "steps_per_s": rate,
                                          "landed": summary["landed"], "cep50_m": summary["cep50_m"],
                                          "cep90_m": summary["cep90_m"]}
    return figures


def single_figures(tmp, repeats):
    flight = scenario(tmp, "ra1_300s", turbulence=None, initial={"altitude_m": 3000, "east_m": 0, "north_m": 0,
                                                                 "heading_deg": 0}, duration_s=300)
    start_up = scenario(tmp, "ra1_1s", turbulence=None, duration_s=1)
    whole, startup = [], []
    for _ in range(repeats):
        whole.append(timed(BIN / "parafoil-sim-run", flight, "--out", Path(tmp) / "run.csv"))
        startup.append(timed(BIN / "parafoil-sim-run", start_up, "--out", Path(tmp) / "short.csv"))
    net = [w - s for w, s in zip(whole, startup)]
    return {"flight_s": 300, "steps_per_s (start-up excluded, best)": 30_000 / min(net), "whole_command_wall_s": whole,
            "start_up_wall_s (1 s flight)": startup,
            "x_real_time (whole command)": {"best": 300 / min(whole), "median": 300 / statistics.median(whole)},
            "x_real_time (start-up excluded)": {"best": 300 / min(net), "median": 300 / statistics.median(net)},
            "goal_x_real_time": 200}


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--runs", type=int, default=100)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--full", action="store_true", help="also the whole 1,000-run sweep, once")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        figures = {"parafoil-sim-batch": batch_figures(tmp, args.runs, args.repeats, args.full),
                   "parafoil-sim-run": single_figures(tmp, args.repeats)}
    write_results("batch", figures)


if __name__ == "__main__":
    main()
