"""parafoil-identify: least-squares estimates of a canopy file's own coefficients (seed 001, section 2),
from the paper's forced oscillations and from recorded flights (a runner CSV, a bag of the live node)."""
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

import ros_harness as rh
from conftest import CONFIG, REPO
from test_scenario_runner import run as run_scenario

# Table 1's sums, with the weight of q in them that the paper's motions give (alpha_dot and q agree to 6e-6)
TABLE_1_SUMS = {("CL_alpha_dot", "CL_q"): 2.113513, ("Cm_alpha_dot", "Cm_q"): -1.521249}


def identify(*args):
    return subprocess.run([str(Path(sys.executable).parent / "parafoil-identify"), *map(str, args)],
                          capture_output=True, text=True, cwd=REPO, timeout=600)


def estimates(path):
    return yaml.safe_load(Path(path).read_text())


def assert_recovered(found):
    """Each estimate within three standard errors of the file's value, or 5 % of it (the float round-off
    of an exact fit, 1e-9, for a value of zero), and every one within its error bound."""
    for name, entry in [*found["derivatives"].items(), *found.get("combinations", {}).items()]:
        error = abs(entry["value"] - entry["canopy_file_value"])
        assert error <= max(3 * entry["standard_error"], 0.05 * abs(entry["canopy_file_value"]), 1e-9), (name, entry)
    assert_bounds_hold(found)


def assert_bounds_hold(found):
    """The canopy's own value lies within every reported value's and combination's error bound (data
    flown by this model, so the file's values are the truth; the round-off of an exact fit, 1e-9, is
    allowed)."""
    for name, entry in [*found["derivatives"].items(), *found.get("combinations", {}).items()]:
        error = abs(entry["value"] - entry["canopy_file_value"])
        assert error <= entry["error_bound"] + 1e-9, (name, entry)


@pytest.mark.parametrize("name", ["ghoreyshi_closed_inlet", "ghoreyshi_open_inlet"])
def test_forced_oscillations_recover_a_derivative_canopys_table(tmp_path, name):
    out = tmp_path / "id.yaml"
    result = identify(CONFIG / "canopies" / f"{name}.yaml", "--payload-mass-kg", 80, "--out", out)
    assert result.returncode == 0, result.stderr
    found = estimates(out)
    assert found["not_identifiable"] == {} and len(found["derivatives"]) == 29
    assert_recovered(found)


def test_the_papers_three_oscillations_identify_alpha_dot_with_q_only_as_table_1s_sums(tmp_path):
    # Seed 001: "during a forced-oscillation pitch, the lift and pitching moment can be written as
    # C_L0 + C_L_alpha alpha + (C_L_alpha_dot + C_Lq) qc/2V": Table 1 lists only the sums, and so must
    # the regression on those motions alone.
    out = tmp_path / "paper.yaml"
    result = identify(CONFIG / "canopies" / "ghoreyshi_closed_inlet.yaml", "--payload-mass-kg", 80, "--out", out,
                      "--motions", "paper")
    assert result.returncode == 0, result.stderr
    found = estimates(out)
    for (first, second), table_value in TABLE_1_SUMS.items():
        # the expression's weight is printed to 6 digits, which round-off can move in the last one
        (expression, combination), = [(e, c) for e, c in found["combinations"].items()
                                      if e.startswith(f"{first} + ") and e.endswith(f" {second}")]
        assert float(expression.split()[2]) == pytest.approx(0.999994, abs=3e-6)
        assert combination["value"] == pytest.approx(table_value, rel=1e-5)
    for name in ("CL_q", "CL_alpha_dot", "Cm_q", "Cm_alpha_dot", "Cn_r", "Cn_beta_dot"):
        assert name in found["not_identifiable"] and name not in found["derivatives"]
    assert_recovered(found)


def test_a_runner_flight_with_varied_toggles_recovers_ra1(tmp_path):
    flight, out = tmp_path / "flight.csv", tmp_path / "ra1.yaml"
    assert run_scenario(REPO / "test" / "data" / "ra1_varied_toggles.yaml", "--out", flight).returncode == 0
    result = identify(CONFIG / "canopies" / "ra1.yaml", "--payload-mass-kg", 80, "--out", out, "--from", flight)
    assert result.returncode == 0, result.stderr
    found = estimates(out)
    assert len(found["derivatives"]) >= 15
    assert_recovered(found)
    # a glide at a few degrees of alpha cannot split the drag polar: it says so, and gives the sum
    assert {"CD0", "CD_alpha", "CD_alpha2"} <= set(found["not_identifiable"])
    assert any(key.startswith("CD0 +") for key in found["combinations"])


@pytest.mark.slow
def test_a_flight_with_toggles_changed_every_10_to_40_s_recovers_ra1_checked_by_its_halves(tmp_path):
    """A trainee's flight: a setting held 10-40 s, then a 1 s stroke to the next: most of
    its rows are held settings, whose combinations a fit can report many times off with tiny standard errors.
    Every reported value within 5 % of the file's, and the halves' check leaves the well-excited ones."""
    flight, out = tmp_path / "flight.csv", tmp_path / "ra1.yaml"
    assert run_scenario(REPO / "test" / "data" / "ra1_held_toggles.yaml", "--out", flight).returncode == 0
    result = identify(CONFIG / "canopies" / "ra1.yaml", "--payload-mass-kg", 80, "--out", out, "--from", flight)
    assert result.returncode == 0, result.stderr
    found = estimates(out)
    assert found["rows"] >= 6 * 25_000  # most of the 30,000 states: held toggles are the flight
    assert len(found["derivatives"]) >= 15
    for name, entry in [*found["derivatives"].items(), *found["combinations"].items()]:
        assert abs(entry["value"] - entry["canopy_file_value"]) <= 0.05 * abs(entry["canopy_file_value"]), name
    assert_bounds_hold(found)
    assert "checked against the two halves" in found["data"]


@pytest.mark.slow
def test_a_flight_with_3_s_strokes_reports_only_values_within_5_percent_of_the_file(tmp_path):
    """The same settings reached by 3 s strokes: a quasi-steady flight, whose pitch-rate column is weak.
    With the strokes' samples used as data, the strokes excite the pitching moment and the flight
    fixes 16 values, each within 1 % of the file's (0.7 % at most, Cm0) and within its error bound;
    the drag polar stays a combination (the flight is this model's own: code against itself)."""
    flight, out = tmp_path / "flight.csv", tmp_path / "ra1.yaml"
    assert run_scenario(REPO / "test" / "data" / "ra1_slow_strokes.yaml", "--out", flight).returncode == 0
    result = identify(CONFIG / "canopies" / "ra1.yaml", "--payload-mass-kg", 80, "--out", out, "--from", flight)
    assert result.returncode == 0, result.stderr
    found = estimates(out)
    assert {"CL0", "CL_delta_s", "Cm_q", "Cm_delta_s", "Cn_r", "Cn_delta_a"} <= set(found["derivatives"])
    for name, entry in [*found["derivatives"].items(), *found["combinations"].items()]:
        assert abs(entry["value"] - entry["canopy_file_value"]) <= 0.01 * abs(entry["canopy_file_value"]), name
    assert_bounds_hold(found)
    assert "CD0" in found["not_identifiable"]


@pytest.mark.slow
def test_a_flight_whose_toggles_only_ramp_reports_what_it_fixes_within_error_bounds_holding_the_files(tmp_path):
    """Piecewise-linear toggles never held: every sample is data. A slow ramp hardly moves the rates, so
    the flight fixes the lift, the brakes' lift and drag, the side force and a drag combination (their
    standard errors alone would put the file's values up to 150 of them away: the residuals of a
    quasi-steady glide are not independent), and says the rest are not determined; every value it
    reports holds the file's within its error bound."""
    flight, out = tmp_path / "flight.csv", tmp_path / "ra1.yaml"
    assert run_scenario(REPO / "test" / "data" / "ra1_ramped_toggles.yaml", "--out", flight).returncode == 0
    result = identify(CONFIG / "canopies" / "ra1.yaml", "--payload-mass-kg", 80, "--out", out, "--from", flight)
    assert result.returncode == 0, result.stderr
    found = estimates(out)
    assert found["rows"] >= 6 * 29_900
    assert {"CL0", "CL_delta_s", "CD_delta_s", "CY_beta"} <= set(found["derivatives"])
    assert_bounds_hold(found)
    assert any(reason.startswith("not determined") for reason in found["not_identifiable"].values())


@pytest.mark.slow
def test_the_files_own_coefficients_explain_a_ramping_flight_to_its_differencing_error(tmp_path):
    """A flight flown by this model is its canopy file's loads exactly; what the regression's data
    leave over with the file's values is the flight's own differencing error. With the toggles
    moving, that holds only if each sample's deflection is the one acting at
    its instant: a row's toggles are the step's into it, so the centred derivative sees the mean of
    that row's and the next (without it the normal-force rows are left 5e-5 in CL, linear in the
    toggle rate)."""
    from parafoil_sim_ros.model.files.canopy import load_canopy
    from parafoil_sim_ros.tools import identify as tool
    flight = tmp_path / "flight.csv"
    assert run_scenario(REPO / "test" / "data" / "ra1_ramped_toggles.yaml", "--out", flight).returncode == 0
    canopy = load_canopy(CONFIG / "canopies" / "ra1.yaml")
    samples, loads, _ = tool.flight_samples(canopy, 80.0, tool.read_flight(flight))
    aero, names = tool.aero_parameters(canopy), tool.coefficient_names(canopy)
    x, scales = tool.design_matrix(aero, names, samples)
    y = np.concatenate([load * w for load, w in zip(loads, scales)])
    left_over = (y - x @ np.array([getattr(aero, name) for name in names])).reshape(-1, 6)
    assert len(samples) > 29_000
    assert np.sqrt((left_over ** 2).mean(axis=0)).max() < 3e-6


def test_the_halves_check_moves_a_value_the_halves_disagree_on_to_not_determined():
    from parafoil_sim_ros.tools.identify import checked_by_halves, least_squares
    rng = np.random.default_rng(3)
    a, b = rng.normal(size=(2, 600))
    x = np.column_stack([a, b])
    # y fixes the first coefficient (2) throughout; the second's effect changes sign half way, as a
    # load the model lacks would make it: one fit of the whole is confident, the halves disagree
    y = 2.0 * a + np.concatenate([0.5 * b[:300], -0.5 * b[300:]])
    estimate = checked_by_halves(x, y, ["first", "second"], least_squares(x, y, ["first", "second"]))
    assert estimate.values["first"] == pytest.approx(2.0, rel=1e-2)
    assert "second" not in estimate.values and estimate.not_identifiable["second"].startswith("not determined")


@pytest.mark.usefixtures("ros")
@pytest.mark.slow
def test_a_recorded_bag_of_the_live_node_recovers_ra1(tmp_path):
    params = {"scenario": CONFIG / "scenarios" / "no_brakes.yaml", "record": "true", "bag_dir": tmp_path,
              "real_time_factor": 4.0}
    with rh.running_node(params=params):
        trainee = rh.console("/toggles", "reliable", "2:0,0", "2.5:0.3,0.3", "3:0,0.5", "3:0.6,0", "2.5:0.5,0.5",
                             "3:0.2,0.7", "2:0,0")
        assert trainee.wait(120) == 0
    (bag,) = [p.parent for p in tmp_path.rglob("metadata.yaml")]
    out = tmp_path / "ra1.yaml"
    result = identify(CONFIG / "canopies" / "ra1.yaml", "--payload-mass-kg", 80, "--out", out, "--from", bag)
    assert result.returncode == 0, result.stderr
    found = estimates(out)
    assert len(found["derivatives"]) >= 12
    assert_recovered(found)


@pytest.mark.parametrize("args, message", [
    (["--payload-mass-kg", "nan"], "payload-mass-kg"),
    (["--payload-mass-kg", "80", "--from", "missing.csv"], "cannot read the flight"),
    (["--payload-mass-kg", "80", "--from", "config/parafoil_sim.yaml"], "cannot read the flight"),
    (["--payload-mass-kg", "80", "--from", "bags/sample_toggles"], "turbulence"),
])
def test_bad_input_is_refused_naming_what_is_wrong(tmp_path, args, message):
    result = identify(CONFIG / "canopies" / "ra1.yaml", "--out", tmp_path / "x.yaml", *args)
    assert result.returncode == 2 and message in result.stderr and "Traceback" not in result.stderr
    assert not (tmp_path / "x.yaml").exists()
