"""The pictures (docs/flight_model.md) of the source papers' other parachutes (docs/images/):
g12_riser_glide.png, cargo_drogue_froude.png, derivative_canopies.png and identify_ra1.png.

usage: ./dev run python test/helpers/render_other_parachutes.py
"""
import math
import subprocess
import sys
import tempfile
from pathlib import Path

import matplotlib
import yaml

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from parafoil_sim_ros.bags.figure import plot_flight  # noqa: E402
from parafoil_sim_ros.core.flight_log import columns, read_csv  # noqa: E402
from parafoil_sim_ros.core.session import run_scenario  # noqa: E402
from parafoil_sim_ros.model.files.canopy import load_canopy  # noqa: E402
from parafoil_sim_ros.model.executive.observation import Flight  # noqa: E402
from parafoil_sim_ros.model.files.scenario import load_scenario  # noqa: E402
from parafoil_sim_ros.model.executive.simulator import ParafoilSimulator  # noqa: E402

REPO = Path(__file__).resolve().parents[2]
CONFIG, IMAGES = REPO / "config", REPO / "docs" / "images"


def g12():
    scenario = load_scenario(CONFIG / "scenarios" / "g12_riser_glide.yaml")
    plot_flight(columns(run_scenario(scenario)), IMAGES / "g12_riser_glide.png",
                "G-12 (998 kg): vertical descent, right riser pair retracted from 10 s to 40 s")


def cargo():
    figure, (track, speed) = plt.subplots(1, 2, figsize=(12, 4.5))
    ratio = 16.0
    for name, scale, style in (("dlr_cargo_drogue", ratio, "-"), ("dlr_cargo_drogue_full_scale", 1.0, "--")):
        cols = columns(run_scenario(load_scenario(CONFIG / "scenarios" / f"{name}.yaml")))
        time_scale = math.sqrt(scale)
        label = "wind-tunnel model x Froude scaling" if scale > 1 else "full scale (length ratio 16)"
        track.plot(cols["north_m"] * scale, (cols["up_m"] - cols["up_m"][0]) * scale, style, lw=2, label=label)
        speed.plot(cols["t_s"] * time_scale, -cols["vel_up_mps"] * time_scale, style, lw=2, label=f"sink, {label}")
        speed.plot(cols["t_s"] * time_scale, cols["vel_north_mps"] * time_scale, style, lw=1,
                   label=f"forward, {label}")
    track.set_xlabel("north [m, full scale]")
    track.set_ylabel("height fallen [m, full scale]")
    track.set_title("released level at 67 m/s (16.75 m/s in the tunnel)")
    track.set_aspect("equal", adjustable="datalim")
    track.legend()
    speed.set_xlabel("t [s, full scale]")
    speed.set_ylabel("speed [m/s, full scale]")
    speed.set_title("v_full(sqrt(M) t) = sqrt(M) v_model(t)")
    speed.legend(fontsize=8)
    figure.suptitle("DLR cargo body under its rigid drogue (seed 003) and its Froude-scaled counterpart")
    figure.tight_layout()
    figure.savefig(IMAGES / "cargo_drogue_froude.png", dpi=90)


def derivative_canopies():
    figure, (track, sink) = plt.subplots(1, 2, figsize=(12, 4.5))
    for name, colour in (("ghoreyshi_closed_inlet", "tab:blue"), ("ghoreyshi_open_inlet", "tab:orange"),
                         ("ra1", "tab:gray")):
        sim = ParafoilSimulator(load_canopy(CONFIG / "canopies" / f"{name}.yaml"), 80.0, altitude_m=1500.0)
        observations = [sim.step(0.0, 0.0 if k < 1000 else 0.05) for k in range(6000)]
        cols = columns(Flight.of(observations, sim.dt_s))
        track.plot(cols["east_m"], cols["north_m"], color=colour, label=name)
        sink.plot(cols["t_s"], -cols["vel_up_mps"], color=colour, label=name)
    track.set_xlabel("east [m]")
    track.set_ylabel("north [m]")
    track.set_title("80 kg, hands up, then 5 % right toggle from 10 s")
    track.set_aspect("equal", adjustable="datalim")
    track.legend()
    sink.set_xlabel("t [s]")
    sink.set_ylabel("sink rate [m/s]")
    sink.set_title("the closed inlet diverges into a spin; the open inlet turns")
    figure.suptitle("Ghoreyshi et al.'s CFD derivatives (seed 001, Table 1) scaled to 24.5 m^2")
    figure.tight_layout()
    figure.savefig(IMAGES / "derivative_canopies.png", dpi=90)


def identify_ra1():
    with tempfile.TemporaryDirectory() as tmp:
        flight, out = Path(tmp) / "flight.csv", Path(tmp) / "ra1.yaml"
        bin_dir = Path(sys.executable).parent
        subprocess.run([bin_dir / "parafoil-sim-run", REPO / "test" / "data" / "ra1_varied_toggles.yaml", "--out",
                        flight], check=True, capture_output=True)
        subprocess.run([bin_dir / "parafoil-identify", CONFIG / "canopies" / "ra1.yaml", "--payload-mass-kg", "80",
                        "--out", out, "--from", flight], check=True, capture_output=True)
        found = yaml.safe_load(out.read_text())
        cols = read_csv(flight)
    entries = {**found["derivatives"], **{k.split(" ")[0] + " + ...": v for k, v in found["combinations"].items()}}
    names = list(entries)
    errors = [100.0 * (e["value"] - e["canopy_file_value"]) / abs(e["canopy_file_value"]) for e in entries.values()]
    figure, (flight_axis, bars) = plt.subplots(1, 2, figsize=(13, 4.5), gridspec_kw={"width_ratios": [1, 2]})
    flight_axis.plot(cols["t_s"], cols["toggle_left"], label="left")
    flight_axis.plot(cols["t_s"], cols["toggle_right"], label="right")
    flight_axis.set_xlabel("t [s]")
    flight_axis.set_title("the flight's toggles (test/data/ra1_varied_toggles.yaml)")
    flight_axis.legend()
    bars.bar(range(len(names)), errors, color=["tab:blue" if "+" not in n else "tab:orange" for n in names])
    bars.axhline(5.0, color="k", lw=0.5, ls=":")
    bars.axhline(-5.0, color="k", lw=0.5, ls=":")
    bars.set_xticks(range(len(names)), names, rotation=60, ha="right", fontsize=8)
    bars.set_ylabel("estimate - file value [% of it]")
    bars.set_title("parafoil-identify ra1.yaml --from the flight (orange: the drag polar's identified sum)")
    figure.tight_layout()
    figure.savefig(IMAGES / "identify_ra1.png", dpi=90)


if __name__ == "__main__":
    g12()
    cargo()
    derivative_canopies()
    identify_ra1()
