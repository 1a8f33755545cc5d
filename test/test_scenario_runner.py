"""parafoil-sim-run: the scenario contract other tools depend on."""
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from conftest import CONFIG, REPO
from parafoil_sim_ros.core.flight_log import read_csv
from parafoil_sim_ros.model.files.scenario import ScenarioFileError, load_scenario, parse_scenario

REQUIRED = ["t_s", "east_m", "north_m", "up_m", "roll_rad", "pitch_rad", "yaw_rad", "vel_east_mps",
            "vel_north_mps", "vel_up_mps", "p_radps", "q_radps", "r_radps", "airspeed_mps", "alpha_rad",
            "beta_rad", "rho_kgpm3", "toggle_left", "toggle_right", "landed"]


def run(*args):
    return subprocess.run([str(Path(sys.executable).parent / "parafoil-sim-run"), *map(str, args)],
                          capture_output=True, text=True, cwd=REPO, timeout=300)


def test_runner_writes_the_csv_and_plot_and_stops_at_touchdown(tmp_path):
    out, plot = tmp_path / "flare.csv", tmp_path / "flare.png"
    result = run(CONFIG / "scenarios" / "flare.yaml", "--out", out, "--plot", plot)
    assert result.returncode == 0, result.stderr
    assert "touchdown" in result.stdout
    cols = read_csv(out)
    assert all(name in cols for name in REQUIRED)
    assert cols["landed"][-1] == 1 and cols["landed"][:-1].max() == 0
    np.testing.assert_allclose(np.diff(cols["t_s"]), 0.01, atol=1e-9)
    assert cols["up_m"][0] == pytest.approx(60.0)
    assert cols["yaw_rad"][0] == pytest.approx(math.pi / 2)  # heading north = ENU yaw 90 deg
    assert cols["north_m"][-1] > 100.0  # glided north into a 3 m/s headwind
    assert cols["toggle_left"][-1] == 1.0  # it flared
    assert plot.stat().st_size > 20_000


@pytest.mark.parametrize("name, canopy", [("no_brakes", "ra1"), ("half_brakes", "ra1"), ("asymmetric", "ra1"),
                                          ("flare", "ra1"), ("default", "ra1"), ("heavy_cargo", "heavy_1555kg")])
def test_shipped_scenarios_load(name, canopy):
    scenario = load_scenario(CONFIG / "scenarios" / f"{name}.yaml")
    assert scenario.canopy.name == canopy


BASE = ("canopy: ../canopies/ra1.yaml\npayload_mass_kg: 80\ninitial: {altitude_m: 10}\nduration_s: 1\n"
        "toggles: [[0, 0, 0]]\n")


@pytest.mark.parametrize("text, key", [
    ("payload_mass_kg: 80\ninitial: {altitude_m: 10}\nduration_s: 1\ntoggles: [[0, 0, 0]]", "canopy"),
    ("canopy: ../canopies/ra1.yaml\npayload_mass_kg: 300\ninitial: {altitude_m: 10}\nduration_s: 1\n"
     "toggles: [[0, 0, 0]]", "max_suspended_mass_kg"),
    ("canopy: ../canopies/ra1.yaml\npayload_mass_kg: 80\ninitial: {altitude_m: 10}\nduration_s: 1\n"
     "toggles: [[0, 0, 1.5]]", r"toggles\[0\]\[2\]"),
    ("canopy: ../canopies/ra1.yaml\npayload_mass_kg: 80\ninitial: {altitude_m: 10, heading_rad: 1}\n"
     "duration_s: 1\ntoggles: [[0, 0, 0]]", "initial.heading_rad"),
    ("canopy: ../canopies/ra1.yaml\npayload_mass_kg: 80\ninitial: {altitude_m: 10}\nduration_s: 1\n"
     "wind_enu_mps: [.nan, 0, 0]\ntoggles: [[0, 0, 0]]", r"wind_enu_mps\[0\]"),
    ("canopy: ../canopies/missing.yaml\npayload_mass_kg: 80\ninitial: {altitude_m: 10}\nduration_s: 1\n"
     "toggles: [[0, 0, 0]]", "cannot read"),
    (BASE + "turbulence: {intensity: strong}\n", "turbulence.intensity"),
    (BASE + "turbulence: {intensity: light, seed: abc}\n", "turbulence.seed"),
    (BASE + "turbulence: {intensity: light, seed: 1.7}\n", "turbulence.seed"),  # not silently 1
    (BASE + "turbulence: {intensity: light, seed: -2}\n", "turbulence.seed"),
    (BASE + "wind_shear: {roughness_length_m: 0.03}\n", "wind_shear.reference_height_m"),
    (BASE + "dt_s: true\n", "dt_s"),
    (BASE + "atmosphere: venus\n", "atmosphere"),
    (BASE + "payload_inertia_kgm2: [[1, 0, 0], [0, 1, 0]]\n", "payload_inertia_kgm2"),
    (BASE + "payload_inertia_kgm2: [[1, 0, 0], [0, -1, 0], [0, 0, 1]]\n", "payload_inertia_kgm2"),
    (BASE.replace("duration_s: 1", "duration_s: .inf"), "duration_s"),
])
def test_invalid_scenarios_are_rejected_naming_the_file_and_key(text, key):
    with pytest.raises(ScenarioFileError, match=f"bad.yaml: .*{key}"):
        parse_scenario(text, "bad.yaml", CONFIG / "scenarios")


def test_runner_reports_a_bad_scenario_and_exits_nonzero(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("canopy: [")
    result = run(bad, "--out", tmp_path / "x.csv")
    assert result.returncode == 2
    assert "not valid YAML" in result.stderr
