"""``parafoil-sim-run SCENARIO.yaml --out RUN.csv [--plot RUN.png] [--report REPORT.json]``: fly a
scenario headless; the report is the landing's (landing.py), as the node publishes on ``landing``."""
import argparse
import sys
import time

from ..common.cli import parse_own_args
from ..common.plain_data import json_text
from ..bags.figure import plot_flight
from ..core.flight_log import columns, write_csv
from ..core.session import landing_summary, run_scenario
from ..model import CanopyFileError, ScenarioFileError, SimulationStopped, load_scenario


def summary(scenario, flight, wall_s):
    last, landing = flight[-1], flight.landing
    sim_s = last.t_s
    lines = [f"scenario {scenario.path}: {len(flight) - 1} steps, {sim_s:.2f} s simulated "
             f"in {wall_s:.2f} s wall ({sim_s / max(wall_s, 1e-9):.0f}x real time)"]
    if landing is not None:
        lines.append(landing_summary(landing))
    else:
        lines.append(f"still flying at {last.height_m:.1f} m after duration_s")
    return "\n".join(lines)


def written(path, flight):
    """Whether flight's CSV could be written to path (saying why not on stderr)."""
    try:
        write_csv(path, flight)
    except OSError as error:
        print(f"parafoil-sim-run: cannot write {error.filename}: {error.strerror}", file=sys.stderr)
        return False
    return True


def main(argv=None):
    parser = argparse.ArgumentParser(prog="parafoil-sim-run", description=__doc__)
    parser.add_argument("scenario", help="scenario YAML file")
    parser.add_argument("--out", required=True, help="CSV file to write (REP-103 frames)")
    parser.add_argument("--plot", help="PNG file for the trajectory plot")
    parser.add_argument("--report", help="JSON file for the landing report (the node's landing topic)")
    args = parse_own_args(parser, argv)
    try:
        scenario = load_scenario(args.scenario)
        start = time.perf_counter()
        flight = run_scenario(scenario)
        wall_s = time.perf_counter() - start
    except SimulationStopped as error:
        # The model stopped (diverged, or its lines slack): the flight up to then is kept.
        kept = written(args.out, error.flight)
        print(f"parafoil-sim-run: {error}" + (f"; the flight up to then is in {args.out}" if kept else ""),
              file=sys.stderr)
        return 2
    except (ScenarioFileError, CanopyFileError, ValueError) as error:
        print(f"parafoil-sim-run: {error}", file=sys.stderr)
        return 2
    landing = flight.landing
    try:
        write_csv(args.out, flight)
        if args.plot:
            plot_flight(columns(flight), args.plot, f"{scenario.path} ({scenario.canopy.name}, "
                        f"{scenario.payload_mass_kg:g} kg)")
        if args.report:
            with open(args.report, "w") as report:
                report.write((landing.to_json() if landing is not None else json_text(
                    {"landed": False, "height_m": flight[-1].height_m})) + "\n")
    except OSError as error:
        print(f"parafoil-sim-run: cannot write {error.filename}: {error.strerror}", file=sys.stderr)
        return 2
    print(summary(scenario, flight, wall_s))
    return 0


if __name__ == "__main__":
    sys.exit(main())
