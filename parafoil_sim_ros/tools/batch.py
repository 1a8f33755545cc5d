"""``parafoil-sim-batch SWEEP.yaml --out DIR [--workers N] [--scheduler tcp://HOST:PORT]``:
Monte-Carlo landing dispersion, many headless runs of one scenario with varied conditions.

A sweep file names a base scenario (relative to the sweep file), how many runs, a seed, and the
scenario keys to vary, by dotted name, each with a distribution:

    scenario: ../config/scenarios/default.yaml
    runs: 1000
    seed: 7
    set: {initial.altitude_m: 300}  # optional: keys every run changes alike
    vary:
      wind_enu_mps: {normal: {mean: [3, 0, 0], std: [1.5, 1.5, 0]}}
      initial.east_m: {uniform: [-50, 50]}
    turbulence_seed: per_run        # or fixed: every run flies the base scenario's gusts

Run i draws its values from its own generator, numpy's default_rng([seed, i]), in the keys' sorted
order, so a run's conditions do not depend on how many workers there are or in which order they
finish: the same sweep gives the same rows on one machine or a Dask cluster. Each run's resolved
scenario is written to DIR/scenarios/run_NNNNN.yaml (canopy paths made absolute), and
``parafoil-sim-run`` flies it to the same landing. Every run is flown by the headless runner's own
code (session.run_scenario and its landing report): the same physics, step and results.

Writes DIR/runs.csv (one row per run), DIR/summary.json (CEP about the target, or about the mean
landing point without one; touchdown-speed percentiles; runs, steps, wall time) and
DIR/dispersion.png. Workers are plain processes on this machine (--workers, default the CPU
count), or a dask.distributed cluster's (--scheduler), which must run this same package.
"""
import argparse
import copy
import csv
import math
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path
from typing import Annotated, Literal, Union

import numpy as np
import yaml
from pydantic import Field

from ..common.cli import parse_own_args
from ..common.plain_data import csv_cell, json_text
from ..model import FileSection, Integer, Number, read_text, validate, yaml_mapping

RUN_COLUMNS = ["run", "landed", "touchdown_east_m", "touchdown_north_m", "vertical_speed_mps",
               "horizontal_speed_mps", "flight_time_s", "steps"]
TARGET_COLUMN = "distance_to_target_m"
SPEED_PERCENTILES = (50, 90, 99)
SCHEDULER_WAIT_S = 30.0  # default wait for the scheduler to answer, and then for its first worker


class SweepFileError(ValueError):
    """A sweep file that cannot be used; the message names the file and the key."""


class SchedulerError(RuntimeError):
    """A Dask scheduler that cannot run the sweep (none answers, or it has no workers)."""


class Normal(FileSection):
    mean: Union[Number, list[Number]]
    std: Union[Annotated[float, Field(ge=0.0)], list[Annotated[float, Field(ge=0.0)]]]


class NormalDistribution(FileSection):
    normal: Normal


class UniformDistribution(FileSection):
    uniform: Annotated[list[Union[Number, list[Number]]], Field(min_length=2, max_length=2)]


class SweepFile(FileSection):
    scenario: str
    runs: Annotated[Integer, Field(ge=1, le=1_000_000)]
    seed: Annotated[Integer, Field(ge=0)] = 0
    set: dict[str, object] = {}
    vary: dict[str, Union[NormalDistribution, UniformDistribution]] = {}
    turbulence_seed: Literal["per_run", "fixed"] = "per_run"


class Sweep:
    """A parsed sweep: the base scenario's keys and how run i varies them."""

    def __init__(self, path):
        path = Path(path)
        keys = validate(SweepFile, yaml_mapping(read_text(path, "sweep file", SweepFileError), path, SweepFileError),
                        path, SweepFileError)
        self.path = path
        self.runs, self.seed, self.turbulence_seed = keys.runs, keys.seed, keys.turbulence_seed
        self.scenario_path = (path.parent / keys.scenario).resolve()
        from ..model import ScenarioFileError
        try:
            self.base = yaml_mapping(read_text(self.scenario_path, "scenario file", ScenarioFileError),
                                     self.scenario_path, ScenarioFileError)
        except ScenarioFileError as error:
            raise SweepFileError(f"{path}: scenario: {error}") from None
        self.base["canopy"] = str((self.scenario_path.parent / self.base["canopy"]).resolve())
        if isinstance(self.base.get("jump"), dict) and "reserve_canopy" in self.base["jump"]:
            self.base["jump"]["reserve_canopy"] = str((self.scenario_path.parent
                                                       / self.base["jump"]["reserve_canopy"]).resolve())
        for key, value in keys.set.items():
            assign(self.base, key, value)
        self.vary = {}
        for key in sorted(keys.vary):
            distribution = keys.vary[key]
            if isinstance(distribution, NormalDistribution):
                normal = distribution.normal
                spec = ("normal", np.asarray(normal.mean, float), np.asarray(normal.std, float))
            else:
                spec = ("uniform", *(np.asarray(bound, float) for bound in distribution.uniform))
            if spec[1].shape != spec[2].shape:
                raise SweepFileError(f"{path}: vary.{key}: the two parameters must have the same size")
            current = lookup(self.base, key)
            if current is not None and np.shape(current) != spec[1].shape:
                raise SweepFileError(f"{path}: vary.{key}: the scenario's value {current!r} has another size")
            self.vary[key] = spec
        self.target = self.base.get("target")

    def varied(self, run):
        """(the varied values of run `run`, its generator after drawing them)."""
        rng = np.random.default_rng([self.seed, run])
        values = {}
        for key, (kind, first, second) in self.vary.items():
            value = rng.normal(first, second) if kind == "normal" else rng.uniform(first, second)
            values[key] = np.asarray(value).tolist()
        return values, rng

    def scenario_text(self, run):
        """(the resolved scenario YAML of run `run`, its varied values)."""
        keys = copy.deepcopy(self.base)
        values, rng = self.varied(run)
        for key, value in values.items():
            assign(keys, key, value)
        if self.turbulence_seed == "per_run" and isinstance(keys.get("turbulence"), dict):
            keys["turbulence"]["seed"] = int(rng.integers(0, 2**31 - 1))
        header = f"# run {run} of sweep {self.path} (seed {self.seed}): {json_text(values)}\n"
        return header + yaml.safe_dump(keys, sort_keys=False), values


def lookup(keys, dotted_key):
    node = keys
    for part in dotted_key.split("."):
        if not isinstance(node, dict) or part not in node:
            return None
        node = node[part]
    return node


def assign(keys, dotted_key, value):
    parts = dotted_key.split(".")
    node = keys
    for part in parts[:-1]:
        node = node.setdefault(part, {})
    node[parts[-1]] = value


def fly_run(run, text, canopies):
    """One run of the sweep (in a worker): its CSV row, by the headless runner's own code, with the
    canopies the sweep read once (drawn_scenarios): each run's file would parse them again, a sixth of
    a run's time."""
    from ..core.session import run_scenario
    from ..model import SimulationStopped, parse_scenario

    scenario = parse_scenario(text, f"run {run}", **canopies)
    try:
        flight = run_scenario(scenario)
    except SimulationStopped as error:
        return {"run": run, "landed": False, "error": str(error)}
    landing = flight.landing
    row = {"run": run, "landed": landing is not None, "steps": len(flight) - 1, "flight_time_s": float(flight.t_s[-1])}
    if landing is not None:
        row.update(touchdown_east_m=landing.touchdown_east_m, touchdown_north_m=landing.touchdown_north_m,
                   vertical_speed_mps=landing.vertical_speed_mps, horizontal_speed_mps=landing.horizontal_speed_mps,
                   flight_time_s=landing.touchdown_t_s)
        if landing.distance_to_target_m is not None:
            row[TARGET_COLUMN] = landing.distance_to_target_m
    return row


def fly_runs(runs_and_texts, canopies):
    """A chunk of runs in one worker call (fewer round trips than one call a run)."""
    return [fly_run(run, text, canopies) for run, text in runs_and_texts]


def chunks(items, size):
    return [items[i:i + size] for i in range(0, len(items), size)]


def execute(jobs, canopies, workers, scheduler, progress, scheduler_wait_s=SCHEDULER_WAIT_S):
    """Rows of every chunk of (run, text), flown with the canopies by local processes or a Dask cluster."""
    work = chunks(jobs, max(1, min(20, len(jobs) // (4 * workers))))  # about four chunks a worker, for balance
    rows = []
    if scheduler:
        from distributed import Client, as_completed as dask_completed
        with Client(scheduler, timeout=f"{scheduler_wait_s}s") as client:
            try:
                client.wait_for_workers(1, timeout=scheduler_wait_s)
            except TimeoutError:
                raise SchedulerError(f"the scheduler {scheduler} has no workers (waited {scheduler_wait_s:g} s): "
                                     f"start some with: dask worker {scheduler}") from None
            futures = client.map(fly_runs, work, canopies=canopies, pure=False)
            for future in dask_completed(futures):
                rows += future.result()
                progress(len(rows))
        return rows
    with ProcessPoolExecutor(max_workers=min(workers, len(work))) as pool:
        for future in as_completed([pool.submit(fly_runs, chunk, canopies) for chunk in work]):
            rows += future.result()
            progress(len(rows))
    return rows


def cep_m(east, north, centre, fraction):
    """The radius about centre holding `fraction` of the landing points (circular error probable)."""
    distances = np.hypot(np.asarray(east) - centre[0], np.asarray(north) - centre[1])
    return float(np.quantile(distances, fraction)) if distances.size else math.nan


def summarize(sweep, rows, wall_s, workers, scheduler):
    landed = [r for r in rows if r.get("landed")]
    east = np.array([r["touchdown_east_m"] for r in landed])
    north = np.array([r["touchdown_north_m"] for r in landed])
    if sweep.target is not None:
        centre, about = (sweep.target["east_m"], sweep.target["north_m"]), "target"
    else:
        centre, about = ((float(east.mean()), float(north.mean())) if landed else (math.nan, math.nan),
                         "mean landing point")
    steps = sum(r.get("steps", 0) for r in rows)
    speeds = {}
    for name in ("vertical_speed_mps", "horizontal_speed_mps"):
        values = np.array([r[name] for r in landed])
        speeds[name] = {f"p{p}": float(np.percentile(values, p)) if landed else math.nan for p in SPEED_PERCENTILES}
    return {"sweep": str(sweep.path), "scenario": str(sweep.scenario_path), "runs": len(rows), "landed": len(landed),
            "stopped": sum(1 for r in rows if "error" in r), "cep_about": about, "cep_centre_east_north_m": centre,
            "cep50_m": cep_m(east, north, centre, 0.5), "cep90_m": cep_m(east, north, centre, 0.9),
            "mean_landing_east_north_m": [float(east.mean()), float(north.mean())] if landed else None,
            "touchdown_speed_percentiles": speeds, "steps": steps, "wall_s": wall_s,
            "steps_per_s": steps / wall_s if wall_s > 0 else math.nan,
            "workers": "dask " + scheduler if scheduler else workers}


def plot_dispersion(sweep, rows, summary, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    landed = [r for r in rows if r.get("landed")]
    figure, axis = plt.subplots(figsize=(7, 7))
    axis.scatter([r["touchdown_east_m"] for r in landed], [r["touchdown_north_m"] for r in landed], s=8, alpha=0.6,
                 label=f"landing points ({len(landed)} of {len(rows)} runs)")
    centre = summary["cep_centre_east_north_m"]
    for name, style in (("cep50_m", "-"), ("cep90_m", "--")):
        radius = summary[name]
        if math.isfinite(radius):
            axis.add_patch(plt.Circle(centre, radius, fill=False, ls=style, color="black",
                                      label=f"CEP{name[3:5]} {radius:.0f} m about the {summary['cep_about']}"))
    if sweep.target is not None:
        axis.plot(centre[0], centre[1], "+", color="darkorange", ms=16, mew=2, label="target")
    axis.set_aspect("equal", adjustable="datalim")
    axis.set_xlabel("east [m] (world ENU)")
    axis.set_ylabel("north [m]")
    axis.set_title(f"landing dispersion: {sweep.path.name}, {summary['runs']} runs")
    axis.grid(alpha=0.3)
    axis.legend(fontsize=8, loc="best")
    figure.tight_layout()
    figure.savefig(path, dpi=90)
    plt.close(figure)


def write_rows(sweep, rows, varied, path):
    """runs.csv: each row with its run's varied values (varied[run], JSON for vectors)."""
    columns = RUN_COLUMNS + ([TARGET_COLUMN] if sweep.target is not None else []) + list(sweep.vary) + ["error"]
    with open(path, "w", newline="") as stream:
        writer = csv.DictWriter(stream, columns, restval="", extrasaction="ignore")
        writer.writeheader()
        for row in sorted(rows, key=lambda r: r["run"]):
            values = {key: json_text(value) for key, value in varied[row["run"]].items()}
            writer.writerow({**{k: csv_cell(v) for k, v in row.items()}, **values})


def progress_bar(total, stream=sys.stderr):
    """A callback drawing 'runs done' on a terminal (nothing when stderr is not one)."""
    start = time.monotonic()
    if not stream.isatty():
        return lambda done: None

    def draw(done):
        width = 30
        filled = int(width * done / total)
        rate = done / max(time.monotonic() - start, 1e-9)
        stream.write(f"\r[{'#' * filled}{'.' * (width - filled)}] {done}/{total} runs, {rate:.1f} runs/s")
        if done == total:
            stream.write("\n")
        stream.flush()
    return draw


def drawn_scenarios(sweep):
    """[(run, resolved scenario text)], [varied values] of every run, each validated as the runner
    will read it, and the canopies, read once (parse_scenario's canopy and reserve_canopy: every run
    names the same files, since `set` is the same for all and `vary` draws numbers): a draw that makes
    any run invalid is named before anything is written or flown."""
    from ..model import ScenarioFileError, parse_scenario
    jobs, varied = [], []
    canopies = {}
    for run in range(sweep.runs):
        text, values = sweep.scenario_text(run)
        try:
            scenario = parse_scenario(text, f"run {run}", **canopies)
        except ScenarioFileError as error:
            raise SweepFileError(f"{sweep.path}: run {run} (values {json_text(values)}): {error}") from None
        canopies = {"canopy": scenario.canopy, "reserve_canopy": scenario.reserve_canopy}
        jobs.append((run, text))
        varied.append(values)
    return jobs, varied, canopies


def machine_workers():
    """The CPUs this process may run on (its affinity, as a container or taskset allows)."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1


def run_sweep(sweep_path, out_dir, workers=None, scheduler=None, progress=True, scheduler_wait_s=SCHEDULER_WAIT_S):
    sweep = Sweep(sweep_path)
    jobs, varied, canopies = drawn_scenarios(sweep)
    out = Path(out_dir)
    (out / "scenarios").mkdir(parents=True, exist_ok=True)
    for run, text in jobs:
        (out / "scenarios" / f"run_{run:05d}.yaml").write_text(text)
    workers = workers or machine_workers()
    start = time.perf_counter()
    rows = execute(jobs, canopies, workers, scheduler, progress_bar(sweep.runs) if progress else (lambda done: None),
                   scheduler_wait_s)
    wall_s = time.perf_counter() - start
    summary = summarize(sweep, rows, wall_s, workers, scheduler)
    write_rows(sweep, rows, varied, out / "runs.csv")
    (out / "summary.json").write_text(json_text(summary, indent=2) + "\n")
    plot_dispersion(sweep, rows, summary, out / "dispersion.png")
    return summary


def main(argv=None):
    parser = argparse.ArgumentParser(prog="parafoil-sim-batch", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("sweep", help="sweep YAML file")
    parser.add_argument("--out", required=True, help="directory for runs.csv, summary.json, dispersion.png, scenarios/")
    parser.add_argument("--workers", type=int, help="worker processes on this machine (default: the CPU count)")
    parser.add_argument("--scheduler", help="a dask.distributed scheduler, tcp://HOST:PORT, instead of local processes")
    parser.add_argument("--scheduler-wait", type=float, default=SCHEDULER_WAIT_S, metavar="S",
                        help=f"seconds to wait for the scheduler and its first worker ({SCHEDULER_WAIT_S:g})")
    args = parse_own_args(parser, argv)
    if args.workers is not None and not 1 <= args.workers <= machine_workers():
        print(f"parafoil-sim-batch: --workers must be from 1 to {machine_workers()} (the CPUs this machine gives "
              f"it; more processes only share them), got {args.workers}", file=sys.stderr)
        return 2
    if not (math.isfinite(args.scheduler_wait) and args.scheduler_wait > 0):
        print(f"parafoil-sim-batch: --scheduler-wait must be a finite number of seconds > 0, got {args.scheduler_wait}",
              file=sys.stderr)
        return 2
    from ..model import CanopyFileError, ScenarioFileError
    try:
        summary = run_sweep(args.sweep, args.out, args.workers, args.scheduler, scheduler_wait_s=args.scheduler_wait)
    except (SweepFileError, ScenarioFileError, CanopyFileError, SchedulerError) as error:
        print(f"parafoil-sim-batch: {error}", file=sys.stderr)
        return 2
    except OSError as error:
        print(f"parafoil-sim-batch: {error}", file=sys.stderr)
        return 2
    print(f"{summary['runs']} runs ({summary['landed']} landed), {summary['steps']} steps in {summary['wall_s']:.1f} s "
          f"({summary['steps_per_s']:.0f} steps/s); CEP50 {summary['cep50_m']:.1f} m, CEP90 {summary['cep90_m']:.1f} m "
          f"about the {summary['cep_about']}; wrote {args.out}/runs.csv, summary.json, dispersion.png")
    return 0


if __name__ == "__main__":
    sys.exit(main())
