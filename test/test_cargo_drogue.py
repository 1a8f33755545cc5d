"""DLR's airdrop body under its rigid drogue (seed 003) and its Froude-scaled full-scale counterpart:
the scaling law (v_O(sqrt(M) t) = sqrt(M) v_M(t)), a release from a given velocity, and the
drogue's terminal descent against the closed-form balance of drag and weight."""
import math

import numpy as np
import pytest

from conftest import CONFIG
from parafoil_sim_ros.model import build_simulator
from parafoil_sim_ros.core.flight_log import read_csv
from parafoil_sim_ros.model.physics.atmosphere import UNIFORM_SEA_LEVEL, AirState, air_values
from parafoil_sim_ros.model.files.canopy import CanopyFileError, load_canopy, parse_canopy
from parafoil_sim_ros.model.physics.rotation import dcm_body_to_ned
from parafoil_sim_ros.model.files.scenario import ScenarioFileError, load_scenario, parse_scenario
from test_scenario_runner import run

RATIO = 16.0
SEA_LEVEL = AirState(*air_values(UNIFORM_SEA_LEVEL, 0.0))


@pytest.fixture(scope="module")
def pair():
    return (load_scenario(CONFIG / "scenarios" / "dlr_cargo_drogue.yaml"),
            load_scenario(CONFIG / "scenarios" / "dlr_cargo_drogue_full_scale.yaml"))


def test_dlr_model_is_the_seeds_wind_tunnel_body(pair):
    model, _ = pair
    sim = build_simulator(model)
    assert sim.mass_props.mass_kg == pytest.approx(0.369)  # 335 g cuboid + 22 g canopy + 12 g rods
    assert model.canopy.geometry.projected_diameter_m == 0.130


def test_froude_scaled_file_scales_each_value_by_the_power_of_length_its_unit_has(pair):
    model, full = pair[0].canopy, pair[1].canopy
    assert full.geometry.projected_diameter_m == pytest.approx(RATIO * model.geometry.projected_diameter_m)
    assert full.payload.drag_area_m2 == pytest.approx(RATIO ** 2 * model.payload.drag_area_m2)
    assert full.mass.enclosed_air_volume_m3 == pytest.approx(RATIO ** 3 * model.mass.enclosed_air_volume_m3)
    assert full.mass.canopy_mass_kg == pytest.approx(RATIO ** 3 * model.mass.canopy_mass_kg)
    np.testing.assert_allclose(full.mass.canopy_inertia_kgm2, RATIO ** 5 * np.array(model.mass.canopy_inertia_kgm2))
    assert full.controls.toggle_rate_limit_per_s == pytest.approx(model.controls.toggle_rate_limit_per_s / 4.0)
    assert full.aerodynamics == model.aerodynamics  # coefficients are dimensionless
    assert full.name == "dlr_cargo_drogue_full_scale"
    # the bag keeps the expanded file: it parses on its own, without the model next to it
    assert parse_canopy(full.source_text, "bag:canopy.yaml") == full


def test_froude_scaled_pair_fly_as_the_scaling_law_says(pair):
    # Seed 003, eqs. 1-3: the full-scale body at time sqrt(M) t moves sqrt(M) times as fast, M times
    # as far, with the same attitude, as the model at t. Checked in air of one density (the law
    # holds in the same air; the scenarios' ISA differs by 3 % between 20 m and 320 m) and with the
    # model stepping at dt / sqrt(M), so that the two runs step at corresponding instants.
    sims = [build_simulator(scenario) for scenario in pair]
    for sim in sims:
        sim.environment.atmosphere_law = UNIFORM_SEA_LEVEL
        sim.reset()
    model, full = sims
    assert model.dt_s * math.sqrt(RATIO) == pytest.approx(full.dt_s)
    start_model, start_full = model.x.copy(), full.x.copy()
    for _ in range(300):  # 3 s full scale, 0.75 s in the model, through the drogue's swing
        model.step(0.0, 0.0)
        full.step(0.0, 0.0)
    np.testing.assert_allclose(full.x[0:3] - start_full[0:3], RATIO * (model.x[0:3] - start_model[0:3]),
                               rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(full.x[3:7], model.x[3:7], atol=1e-9)
    np.testing.assert_allclose(full.x[7:10], math.sqrt(RATIO) * model.x[7:10], rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(full.x[10:13], model.x[10:13] / math.sqrt(RATIO), rtol=1e-9, atol=1e-9)
    assert np.max(np.abs(model.observation.euler_ned_rad[1])) > 0.3  # the drogue swung the body round


def test_a_release_starts_level_at_its_heading_with_the_given_velocity(pair):
    model, _ = pair
    sim = build_simulator(model)
    np.testing.assert_allclose(sim.observation.velocity_ned_mps, [16.75, 0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(sim.observation.euler_ned_rad, [0.0, 0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(sim.x[10:13], 0.0)


def test_the_drogue_trails_the_cargo_and_it_falls_at_the_closed_form_terminal_speed(pair):
    # Held long enough, the drogue's axis lines up with the flight path behind the cargo and the
    # body falls at the speed where drag balances weight: W = 1/2 rho V^2 (CT0 S0 + CD S_payload).
    model, _ = pair
    sim = build_simulator(model)
    sim.environment.atmosphere_law = UNIFORM_SEA_LEVEL
    sim.initial = (400.0,) + sim.initial[1:]
    sim.reset()
    for _ in range(8000):  # 20 s
        observation = sim.step(0.0, 0.0)
    aero, props = sim.aero, sim.mass_props
    drag_area = aero.CT0 * aero.area_m2 + aero.payload_drag_coefficient * aero.payload_drag_area_m2
    terminal = math.sqrt(props.mass_kg * 9.80665 / (0.5 * SEA_LEVEL.rho_kgpm3 * drag_area))
    velocity = observation.velocity_ned_mps
    np.testing.assert_allclose(velocity, [0.0, 0.0, terminal], atol=1e-3 * terminal)
    axis_ned = dcm_body_to_ned(observation.x[3:7]) @ np.array([0.0, 0.0, 1.0])  # cargo -> ahead, drogue behind
    assert axis_ned @ velocity / terminal == pytest.approx(1.0, abs=1e-5)


def test_runner_flies_both_scales_and_their_times_scale_by_sqrt_m(tmp_path):
    landed = []
    for name in ("dlr_cargo_drogue", "dlr_cargo_drogue_full_scale"):
        out = tmp_path / f"{name}.csv"
        result = run(CONFIG / "scenarios" / f"{name}.yaml", "--out", out)
        assert result.returncode == 0, result.stderr
        cols = read_csv(out)
        assert cols["landed"][-1] == 1
        landed.append(cols["t_s"][-1])
    assert landed[1] / landed[0] == pytest.approx(math.sqrt(RATIO), rel=0.02)  # ISA differs a little


@pytest.mark.parametrize("froude, message", [
    ("{model: dlr_cargo_drogue.yaml}", "froude: must be"),
    ("{model: dlr_cargo_drogue.yaml, length_ratio: -2}", "froude.length_ratio"),
    ("{model: dlr_cargo_drogue.yaml, length_ratio: .nan}", "froude.length_ratio"),
    ("{model: missing.yaml, length_ratio: 2}", "cannot read canopy file"),
    ("{model: dlr_cargo_drogue_full_scale.yaml, length_ratio: 2}", "not another scaled one"),
])
def test_bad_froude_specs_are_refused_naming_what_is_wrong(tmp_path, froude, message):
    path = tmp_path / "scaled.yaml"
    for name in ("dlr_cargo_drogue.yaml", "dlr_cargo_drogue_full_scale.yaml"):
        (tmp_path / name).write_text((CONFIG / "canopies" / name).read_text())
    path.write_text(f"name: scaled\nfroude: {froude}\n")
    with pytest.raises(CanopyFileError, match=message):
        load_canopy(path)


def test_a_scaled_file_with_its_own_sections_is_refused():
    with pytest.raises(CanopyFileError, match="unknown key payload"):
        parse_canopy("name: s\nfroude: {model: m.yaml, length_ratio: 2}\npayload: {}\n", "s.yaml", CONFIG)


@pytest.mark.parametrize("velocity", ["[0, .nan, 0]", "[0, 1]", "[0, 400, 0]"])
def test_a_bad_release_velocity_is_refused_naming_the_key(velocity):
    text = (CONFIG / "scenarios" / "dlr_cargo_drogue.yaml").read_text().replace("[0, 16.75, 0]", velocity)
    with pytest.raises(ScenarioFileError, match="initial.velocity_enu_mps"):
        parse_scenario(text, "drop.yaml", CONFIG / "scenarios")
