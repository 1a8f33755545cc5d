"""A jump from the aircraft door (model/jump.py): exit, freefall, deployment and opening, against the
closed-form terminal speed, momentum at the hand-over and published opening figures."""
import math

import numpy as np
import pytest
from std_msgs.msg import String

import ros_harness as rh
from conftest import CONFIG, REPO
from parafoil_sim_ros.flight_log import read_csv
from parafoil_sim_ros.model.atmosphere import UNIFORM_SEA_LEVEL, AirState, air_values, isa_1976
from parafoil_sim_ros.model.rotation import dcm_body_to_ned
from parafoil_sim_ros.model.scenario import ScenarioFileError, load_scenario, parse_scenario
from parafoil_sim_ros.session import run_scenario
from test_scenario_runner import run

G = 9.80665
SEA_LEVEL = AirState(*air_values(UNIFORM_SEA_LEVEL, 0.0))
JUMP = CONFIG / "scenarios" / "jump.yaml"


def jump_text(**changes):
    text = JUMP.read_text()
    for old, new in changes.items():
        assert old in text
        text = text.replace(old, new)
    return text


def scenario(text):
    return parse_scenario(text, "jump.yaml", CONFIG / "scenarios")


def speeds(observation):
    v = observation.velocity_ned_mps
    return math.hypot(v[0], v[1]), v[2]


def test_exit_leaves_with_the_aircrafts_airspeed_along_the_heading():
    sim = scenario(jump_text(**{"heading_deg: 0": "heading_deg: 90"})).build_simulator()
    np.testing.assert_allclose(sim.observation.velocity_ned_mps, [0.0, 40.0, 0.0], atol=1e-12)
    assert sim.observation.phase == "freefall" and sim.observation.canopy == "none"


def test_freefall_reaches_the_closed_form_terminal_speed_in_air_of_one_density():
    # W = 1/2 rho V^2 CdA: in air of one density the fall approaches V_t = sqrt(2 m g / (rho CdA)).
    # (100 s from 9000 m: the exit's horizontal speed decays about as exp(-g t / V_t), to 1e-6 m/s)
    sim = scenario(jump_text(**{"deploy_altitude_m: 1000": "deploy_altitude_m: 10",
                                "altitude_m: 4000": "altitude_m: 9000"})).build_simulator()
    sim.main.atmosphere_law = UNIFORM_SEA_LEVEL
    sim.reset()
    for _ in range(10000):
        observation = sim.step(0.0, 0.0)
    horizontal, vertical = speeds(observation)
    terminal = math.sqrt(2 * sim.mass_props.mass_kg * G / (SEA_LEVEL.rho_kgpm3 * sim.settings.freefall_drag_area_m2))
    assert vertical == pytest.approx(terminal, rel=1e-9) and horizontal < 1e-5
    assert observation.load_factor == pytest.approx(1.0, abs=1e-6)  # drag carries the weight: 1 g


def test_calibration_belly_to_earth_terminal_speed_is_about_120_mph_and_faster_aloft():
    # USPA Skydiver's Information Manual: belly to earth about 120 mph (54 m/s); the drag area is chosen so.
    sim = scenario(JUMP.read_text()).build_simulator()
    mass, area = sim.mass_props.mass_kg, sim.settings.freefall_drag_area_m2
    sea_level, aloft = (math.sqrt(2 * mass * G / (isa_1976(h).rho_kgpm3 * area)) for h in (0.0, 4000.0))
    assert sea_level == pytest.approx(54.0, rel=0.05) and 45.0 < sea_level < aloft < 70.0


@pytest.fixture(scope="module")
def jump():
    observations = run_scenario(load_scenario(JUMP))
    t = np.array([o.t_s for o in observations])
    phases = [("landed" if o.landed else o.phase) for o in observations]
    return observations, t, phases


def test_the_jump_goes_through_its_phases_in_order_and_lands(jump):
    observations, t, phases = jump
    order = [p for i, p in enumerate(phases) if i == 0 or p != phases[i - 1]]
    assert order == ["freefall", "deploying", "flying", "landed"]
    assert observations[phases.index("deploying")].height_m == pytest.approx(1000.0, abs=1.0)
    assert observations[-1].touchdown.vertical_speed_mps < 3.0


def test_the_opening_shock_and_the_descent_after_it_are_within_published_ranges(jump):
    # Ram-air openings (slider reefed): a peak of a few g and under 10 m/s descent a few seconds
    # after the pull (the 2-10 g and 2-8 s). The shock is computed by the dynamics.
    observations, t, phases = jump
    pull = t[phases.index("deploying")]
    opening = (t >= pull) & (t <= pull + 10.0)
    peak = max(o.load_factor for o, keep in zip(observations, opening) if keep)
    assert 2.0 < peak < 10.0
    slow = next(ti for ti, o in zip(t, observations) if ti > pull and speeds(o)[1] < 10.0)
    assert 2.0 < slow - pull < 8.0


def test_momentum_and_the_payloads_place_carry_over_at_line_stretch():
    # The canopy model starts where the freefall step that stretched the lines ended: its payload at
    # the jumper, every point with the jumper's velocity (no rotation), so momentum carries over.
    sim = scenario(JUMP.read_text()).build_simulator()
    while sim.observation.canopy == "none":
        after = sim.step(0.0, 0.0)
    payload = after.x[0:3] + dcm_body_to_ned(after.x[3:7]) @ sim.mass_props.r_payload_from_cg_m
    assert after.phase == "deploying" and after.stall_fraction == 1.0
    np.testing.assert_allclose(payload, sim.position_ned_m, atol=1e-9)
    np.testing.assert_allclose(after.velocity_ned_mps, sim.velocity_ned_mps, atol=1e-12)
    np.testing.assert_allclose(after.x[10:13], 0.0)


def test_a_deploy_event_pulls_at_its_time():
    text = jump_text(**{"jump: {exit_airspeed_mps: 40, deploy_altitude_m: 1000}": "jump: {exit_airspeed_mps: 40}",
                        "toggles: [[0, 0, 0]]": "toggles: [[0, 0, 0]]\nevents: [[20, deploy]]"})
    observations = run_scenario(scenario(text))
    first = next(o for o in observations if o.phase == "deploying")
    assert first.t_s == pytest.approx(20.0, abs=0.011)


def test_runner_csv_has_the_phase_canopy_and_load_factor(tmp_path):
    out = tmp_path / "jump.csv"
    result = run(JUMP, "--out", out)
    assert result.returncode == 0, result.stderr
    cols = read_csv(out)
    assert cols["phase"][0] == "freefall" and cols["phase"][-1] == "landed"
    assert set(cols["canopy"]) == {"none", "main"} and cols["load_factor"].max() > 2.0


@pytest.mark.parametrize("text, key", [
    (lambda: jump_text(**{"jump: {exit_airspeed_mps: 40, deploy_altitude_m: 1000}": ""}) + "events: [[3, deploy]]\n",
     "events need a jump"),
    (lambda: jump_text(**{"exit_airspeed_mps: 40": "exit_airspeed_mps: -4"}), "jump.exit_airspeed_mps"),
    (lambda: jump_text(**{"toggles: [[0, 0, 0]]": "toggles: [[0, 0, 0]]\nevents: [[3, land]]"}), "events"),
])
def test_bad_jump_keys_are_refused_naming_the_key(text, key):
    with pytest.raises(ScenarioFileError, match=key):
        scenario(text())


@pytest.mark.usefixtures("ros")
def test_over_dds_the_nodes_phase_goes_from_freefall_through_deploying_to_flying(visualiser):
    visualiser.subscribe(String, "/phase", rh.LATCHED)
    with rh.running_node(params={"scenario": REPO / "test" / "data" / "short_jump.yaml", "real_time_factor": 2.0}):
        visualiser.wait_for("/phase", predicate=lambda m: m.data == "flying", timeout_s=60)
    assert [m.data for _, m in visualiser.get("/phase")][:3] == ["freefall", "deploying", "flying"]
