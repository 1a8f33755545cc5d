"""Issue 26's figures, this checkout against an earlier release's, measured in alternation on one
machine (its load drifts by minutes; each pair shares it):

- the model step in blocks of 4096 (the runner's and the batch's way) and one a call (the node's),
  no turbulence (asymmetric.yaml) and with turbulence and shear (default.yaml);
- parafoil-sim-run, whole command with its CSV: a 300 s RA-1 canopy flight and jump.yaml (4000 m
  exit, freefall, opening, canopy ride); the same two runs in-process, start-up and output left out
  (the goal's comparison of a jump with a canopy flight: a whole command is start-up-bound);
- parafoil-sim-run's start-up: the whole command on a 0.01 s flight;
- parafoil-sim-batch, whole command, on the shipped default-jump sweep cut to --runs runs
  (--full: the whole 1,000-run sweep, once each).

Run: git worktree add /tmp/wt_old COMMIT; ./dev bench speed --against /tmp/wt_old [--repeats 3]
[--runs 100] [--full] [--earlier-site DIR]   (figures to test/benchmarks/results/speed.json). Each
checkout's commands run by its own entry points with its modules first on PYTHONPATH
(ros_harness.release_command), each once untimed first so that both find their compiled cache, on
scenarios of its own config/ (a release reads the canopy files of its own schema).
--earlier-site adds a directory of packages the earlier release needs and this one no longer
installs (0.12 imported scipy: pip install --target DIR --no-deps scipy==1.17.1), for its runs only.
"""
import argparse
import csv
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import yaml

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent))
from common import write_results  # noqa: E402
from ros_harness import release_command  # noqa: E402

REPO = HERE.parents[1]

# Run in each checkout's interpreter: the step's cost, in blocks and one a call, best block of five.
STEP_SCRIPT = r"""
import json, sys, time
import numpy as np
try:
    from parafoil_sim_ros.model import build_simulator, load_scenario
except ImportError:  # a release before the model's rooms (0.12 and older)
    from parafoil_sim_ros.model.scenario import load_scenario
    build_simulator = lambda scenario: scenario.build_simulator()
out = {}
for name in sys.argv[1:]:
    scenario = load_scenario(name)
    blocks = []
    for _ in range(5):
        simulator = build_simulator(scenario)
        simulator.step(0.0, 0.0)
        start = time.perf_counter()
        taken = len(simulator.advance(np.zeros((4096, 2))))
        blocks.append((time.perf_counter() - start) / taken * 1e6)
    simulator = build_simulator(scenario)
    simulator.step(0.0, 0.0)
    calls = []
    for block in range(5):
        samples = []
        for k in range(1000):
            start = time.perf_counter_ns()
            simulator.step(0.1, 0.0)
            samples.append(time.perf_counter_ns() - start)
        calls.append(float(np.percentile(samples, 50)) / 1e3)
    out[name] = {"block_us": min(blocks), "one_a_call_p50_us": min(calls)}
print(json.dumps(out))
"""

# Run in each checkout's interpreter: a whole run in-process as the runner takes it (blocks of 4096),
# start-up and output left out, best of three: the simulated seconds per wall second.
RUN_SCRIPT = r"""
import json, sys, time
try:
    from parafoil_sim_ros.model import load_scenario
except ImportError:  # a release before the model's rooms (0.12 and older)
    from parafoil_sim_ros.model.scenario import load_scenario
try:
    from parafoil_sim_ros.core.session import run_scenario
except ImportError:  # before the tree's rooms (0.12)
    from parafoil_sim_ros.session import run_scenario
out = {}
for name in sys.argv[1:]:
    scenario = load_scenario(name)
    rates = []
    for _ in range(3):
        start = time.perf_counter()
        flight = run_scenario(scenario)
        rates.append(len(flight) * scenario.dt_s / (time.perf_counter() - start))
    out[name] = max(rates)
print(json.dumps(out))
"""


EXTRA_PATH = {}  # checkout -> a directory of its own packages (--earlier-site)


def run(checkout, command, **kwargs):
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(checkout), *EXTRA_PATH.get(checkout, [])])}
    result = subprocess.run(command, capture_output=True, text=True, cwd=checkout, env=env, **kwargs)
    if result.returncode != 0:
        raise RuntimeError(f"{command}: {result.stderr[-2000:]}")
    return result


def timed(checkout, name, *args):
    start = time.perf_counter()
    run(checkout, [*release_command(name, checkout), *map(str, args)])
    return time.perf_counter() - start


def scenario_file(tmp, checkout, name, base, **changes):
    """A shipped scenario of checkout's, changed, whose canopy files are that checkout's own (a
    release reads the canopy files of its own schema)."""
    scenarios = checkout / "config" / "scenarios"
    keys = yaml.safe_load((scenarios / base).read_text())
    keys.update(changes)
    for section in (keys, keys.get("jump") or {}):  # the files it names, found from the temporary copy
        for key in ("canopy", "reserve_canopy"):
            if key in section:
                section[key] = str((scenarios / section[key]).resolve())
    path = Path(tmp) / f"{name}.yaml"
    path.write_text(yaml.safe_dump(keys))
    return path


def sweep_file(tmp, checkout, runs):
    keys = yaml.safe_load((checkout / "config" / "sweeps" / "default_jump.yaml").read_text())
    keys.update(scenario=str(checkout / "config" / "scenarios" / "default.yaml"), runs=runs)
    path = Path(tmp) / f"sweep_{runs}.yaml"
    path.write_text(yaml.safe_dump(keys))
    return path


def files_of(tmp, checkout, runs):
    """The scenario and sweep files measure flies, in checkout's own config."""
    return {"asymmetric": scenario_file(tmp, checkout, "asymmetric", "asymmetric.yaml"),
            "default": scenario_file(tmp, checkout, "default", "default.yaml"),
            "start_up": scenario_file(tmp, checkout, "start_up", "asymmetric.yaml", duration_s=0.01),
            "canopy_300s": scenario_file(tmp, checkout, "canopy_300s", "asymmetric.yaml", toggles=[[0, 0, 0]],
                                         initial={"altitude_m": 3000, "east_m": 0, "north_m": 0,
                                                  "heading_deg": 0}, duration_s=300),
            "jump": scenario_file(tmp, checkout, "jump", "jump.yaml"),
            "sweep": sweep_file(tmp, checkout, runs), "sweep_full": sweep_file(tmp, checkout, 1000)}


def measure(checkout, files, tmp, full):
    """One pass of every figure for one checkout."""
    steps = json.loads(run(checkout, [sys.executable, "-c", STEP_SCRIPT, str(files["asymmetric"]),
                                      str(files["default"])]).stdout)
    figures = {"step_in_blocks_us (no turbulence)": steps[str(files["asymmetric"])]["block_us"],
               "step_in_blocks_us (turbulence, shear)": steps[str(files["default"])]["block_us"],
               "step_one_a_call_p50_us (no turbulence)": steps[str(files["asymmetric"])]["one_a_call_p50_us"],
               "step_one_a_call_p50_us (turbulence, shear)": steps[str(files["default"])]["one_a_call_p50_us"]}
    in_process = json.loads(run(checkout, [sys.executable, "-c", RUN_SCRIPT, str(files["canopy_300s"]),
                                           str(files["jump"])]).stdout)
    figures["canopy_flight_x_real_time (300 s, in-process)"] = in_process[str(files["canopy_300s"])]
    figures["jump_x_real_time (jump.yaml, in-process)"] = in_process[str(files["jump"])]
    csv_path = Path(tmp) / "run.csv"
    figures["start_up_s (parafoil-sim-run, 0.01 s flight)"] = timed(checkout, "parafoil-sim-run", files["start_up"],
                                                                    "--out", csv_path)
    figures["canopy_flight_x_real_time (300 s, whole command)"] = 300.0 / timed(
        checkout, "parafoil-sim-run", files["canopy_300s"], "--out", csv_path)
    jump_s = timed(checkout, "parafoil-sim-run", files["jump"], "--out", csv_path)
    with open(csv_path, newline="") as stream:
        simulated_s = float(list(csv.DictReader(stream))[-1]["t_s"])
    figures["jump_x_real_time (jump.yaml, whole command)"] = simulated_s / jump_s
    for label, sweep in (("batch", files["sweep"]), *((("batch_full_1000", files["sweep_full"]),) if full else ())):
        out = Path(tmp) / f"out_{label}"
        wall_s = timed(checkout, "parafoil-sim-batch", sweep, "--out", out)
        summary = json.loads((out / "summary.json").read_text())
        figures[f"{label}_wall_s (whole command)"] = wall_s
        figures[f"{label}_model_steps_per_s"] = summary["steps"] / wall_s
        figures[f"{label}_runs"] = summary["runs"]
    return figures


def summarise(passes):
    """{figure: {best, median, all}}: best is the least time (or the highest rate)."""
    out = {}
    for name in passes[0]:
        values = [p[name] for p in passes if p.get(name) is not None]
        if not values:
            continue
        higher_is_better = "x_real_time" in name or "per_s" in name
        out[name] = {"best": max(values) if higher_is_better else min(values), "median": statistics.median(values),
                     "all": values}
    return out


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--against", metavar="CHECKOUT", help="an earlier release's checkout (without: this one alone)")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--runs", type=int, default=100)
    parser.add_argument("--full", action="store_true", help="also the whole 1,000-run sweep, once each")
    parser.add_argument("--earlier-site", metavar="DIR", help="packages only the earlier release needs")
    args = parser.parse_args()
    checkouts = {"this": REPO, **({"earlier": Path(args.against).resolve()} if args.against else {})}
    if args.against and args.earlier_site:
        EXTRA_PATH[checkouts["earlier"]] = [str(Path(args.earlier_site).resolve())]
    with tempfile.TemporaryDirectory() as tmp:
        files = {}
        for name, checkout in checkouts.items():
            (Path(tmp) / name).mkdir()
            files[name] = files_of(Path(tmp) / name, checkout, args.runs)
        for name, checkout in checkouts.items():  # untimed: each finds (or fills) its compiled cache
            timed(checkout, "parafoil-sim-run", files[name]["start_up"], "--out", Path(tmp) / "warm.csv")
            timed(checkout, "parafoil-sim-run", files[name]["jump"], "--out", Path(tmp) / "warm.csv")
        passes = {name: [] for name in checkouts}
        for _ in range(args.repeats):
            for name, checkout in checkouts.items():
                passes[name].append(measure(checkout, files[name], tmp, args.full and not passes[name]))
    figures = {name: summarise(p) for name, p in passes.items()}
    if args.against:
        figures["this_over_earlier (medians)"] = {
            name: this["median"] / figures["earlier"][name]["median"] for name, this in figures["this"].items()
            if name in figures["earlier"] and not name.endswith("_runs")}
        figures["against"] = subprocess.run(["git", "-C", str(checkouts["earlier"]), "describe", "--always", "--tags"],
                                            capture_output=True, text=True).stdout.strip()
    figures["goals"] = {"step in blocks": "<= 3 us", "step one a call": "<= 15 us",
                        "jump": "within 1.5x of a canopy flight's x real time", "1,000-run sweep": "< 60 s",
                        "start-up": "<= 0.5 s"}
    write_results("speed", figures)


if __name__ == "__main__":
    main()
