"""Canopies flown on Ghoreyshi et al.'s stability derivatives (seed 001, eq. 1 and Table 1):
config/canopies/ghoreyshi_{closed,open}_inlet.yaml, against closed forms of their own coefficients."""
import csv
import math

import numpy as np
import pytest

from conftest import CONFIG, REPO, assert_edit_refused_naming_the_key
from parafoil_sim_ros.core.flight_log import read_csv
from parafoil_sim_ros.model.files.canopy import aero_parameters, load_canopy, mass_parameters
from parafoil_sim_ros.model.physics.equations_of_motion import state_derivative, step_inputs
from parafoil_sim_ros.model.physics.mass_properties import system_mass_properties
from parafoil_sim_ros.model.physics.rotation import dcm_rows
from parafoil_sim_ros.model.executive.simulator import LinesSlack, ParafoilSimulator, canopy_elevation_rad, trim_glide
from parafoil_sim_ros.model.physics.state import make_state
from test_scenario_runner import run

RHO, G, MASS_KG = 1.225, 9.80665, 80.0
TRIM_ALPHA_DEG = {"ghoreyshi_closed_inlet": 8.0, "ghoreyshi_open_inlet": 6.0}


def canopy(name):
    return load_canopy(CONFIG / "canopies" / f"{name}.yaml")


def trimmed(c):
    aero, props = aero_parameters(c), system_mass_properties(mass_parameters(c), MASS_KG)
    v_air, pitch = trim_glide(aero, props, RHO)
    return aero, props, v_air, pitch


@pytest.mark.parametrize("name", sorted(TRIM_ALPHA_DEG))
def test_derivative_canopy_glides_at_the_closed_form_balance_of_its_eq1_coefficients(name):
    # In a steady glide the rates and angle rates vanish, so eq. (1) leaves CL and CD at the trim
    # alpha; lift, drag and the payload's drag balance the weight: cot(gamma) = CL / (CD + CD_p S_p / S)
    # and W = 1/2 rho V^2 S sqrt(CL^2 + CD_total^2).
    c = canopy(name)
    aero, props, v_air, pitch = trimmed(c)
    alpha = math.atan2(v_air[2], v_air[0]) + aero.rigging_angle_rad
    cl = aero.CL0 + aero.CL_alpha * alpha
    cd = (aero.CD0 + aero.CD_alpha * alpha + aero.CD_alpha2 * alpha ** 2
          + aero.payload_drag_coefficient * aero.payload_drag_area_m2 / aero.area_m2)
    gamma = math.atan2(v_air[2], v_air[0]) - pitch
    assert 1.0 / math.tan(gamma) == pytest.approx(cl / cd, rel=1e-6)
    airspeed = math.sqrt(props.mass_kg * G / (0.5 * RHO * aero.area_m2 * math.hypot(cl, cd)))
    assert np.linalg.norm(v_air) == pytest.approx(airspeed, rel=1e-6)


@pytest.mark.parametrize("name", sorted(TRIM_ALPHA_DEG))
def test_calibration_derivative_canopy_rigging_trims_at_the_alpha_of_its_derivatives(name):
    aero, _, v_air, _ = trimmed(canopy(name))
    assert math.degrees(math.atan2(v_air[2], v_air[0]) + aero.rigging_angle_rad) == pytest.approx(
        TRIM_ALPHA_DEG[name], abs=0.05)


def test_open_inlet_glides_worse_than_the_closed_inlet():
    ratios = {}
    for name in TRIM_ALPHA_DEG:
        _, _, v_air, pitch = trimmed(canopy(name))
        ratios[name] = 1.0 / math.tan(math.atan2(v_air[2], v_air[0]) - pitch)
    assert ratios["ghoreyshi_open_inlet"] < 0.8 * ratios["ghoreyshi_closed_inlet"]


def wing_loads_about_the_quarter_chord(aero, alpha_rad, beta_rad, airspeed_mps=9.0):
    """(force [N], moment about the quarter chord [N m]) of the wing alone in steady flow, body FRD."""
    from parafoil_sim_ros.model.physics.stability_derivatives import derivative_canopy_loads, moment_reference_from_cg
    mu = aero.rigging_angle_rad
    v = airspeed_mps * np.array([math.cos(alpha_rad - mu) * math.cos(beta_rad), math.sin(beta_rad),
                                 math.sin(alpha_rad - mu) * math.cos(beta_rad)])
    r_centre = np.array([0.0, 0.0, -5.0])
    force, moment, *_ = derivative_canopy_loads(aero, r_centre, v, np.zeros(3), RHO, 0.0, 0.0, 0.0)
    return force, moment - np.cross(moment_reference_from_cg(aero, r_centre), force)


@pytest.mark.parametrize("name", sorted(TRIM_ALPHA_DEG))
def test_seed_001_both_wings_are_statically_stable_laterally(name):
    # Seed 001 (sideslip sweeps, Figs. 12 and 15): CY_beta < 0, C_Mx_beta < 0, C_Mz_beta > 0, "both wings
    # have positive static stability in the lateral direction". In the model's loads: a sideslip to the
    # right (wind from the right) pushes the wing downwind, rolls it away from the wind and yaws its
    # nose into the wind.
    aero = aero_parameters(canopy(name))
    alpha = math.radians(TRIM_ALPHA_DEG[name])
    force, moment = wing_loads_about_the_quarter_chord(aero, alpha, math.radians(3.0))
    straight_force, straight_moment = wing_loads_about_the_quarter_chord(aero, alpha, 0.0)
    side, roll, yaw = force[1] - straight_force[1], *(moment - straight_moment)[[0, 2]]
    assert side < 0.0 and roll < 0.0 and yaw > 0.0


def test_seed_001_closed_wings_are_near_neutral_in_pitch_and_open_wings_stable():
    # Seed 001: the closed wing's pitching moment about the quarter chord has "small positive or near
    # zero curve slopes" ("negative or neutral static stability"; Table 1 -0.04); the open wing's slope
    # is negative, "positive static stability in the longitudinal direction" (Table 1 -0.178).
    slopes = {}
    for name, alpha_deg in TRIM_ALPHA_DEG.items():
        aero = aero_parameters(canopy(name))
        q_s_c = 0.5 * RHO * 9.0 ** 2 * aero.area_m2 * aero.chord_m
        pitch = [wing_loads_about_the_quarter_chord(aero, math.radians(alpha_deg + d), 0.0)[1][1] / q_s_c
                 for d in (-1.0, 1.0)]
        slopes[name] = (pitch[1] - pitch[0]) / math.radians(2.0)
    assert abs(slopes["ghoreyshi_closed_inlet"]) < 0.05
    assert slopes["ghoreyshi_open_inlet"] < -0.15


def test_alpha_dot_lift_in_level_flight_is_heave_added_mass_of_a_quarter_rho_s_c_cl_alpha_dot():
    # Etkin & Reid (1996, sec. 4.9): at alpha = 0, alpha_dot = w_dot / u, so CL_alpha_dot lifts by
    # -1/4 rho S c CL_alpha_dot w_dot: a heave added mass. With the loads and the fluid centre at the
    # c.g., the derivative form with CL_alpha_dot must accelerate as the form without it whose heave
    # apparent mass is larger by exactly that.
    base = canopy("ghoreyshi_closed_inlet")
    aero = aero_parameters(base)._replace(rigging_angle_rad=0.0, quarter_chord_ahead_of_centre_m=0.0, Cm_alpha_dot=0.0,
                                          CL0=0.0, Cm0=0.0)
    props = system_mass_properties(mass_parameters(base), MASS_KG)._replace(r_canopy_from_cg_m=np.zeros(3),
                                                           r_payload_from_cg_m=np.zeros(3))
    x = make_state(np.zeros(3), np.array([1.0, 0, 0, 0]), np.array([9.0, 0.0, 0.0]), np.zeros(3))
    with_rate = state_derivative(x, 0.0, props, aero, step_inputs(props, RHO, np.zeros(3)))
    heavier = props.fluid_mass_per_rho_m3.copy()
    heavier[2, 2] += 0.25 * aero.area_m2 * aero.chord_m * aero.CL_alpha_dot
    props_heavier = props._replace(fluid_mass_per_rho_m3=heavier)
    without_rate = state_derivative(x, 0.0, props_heavier, aero._replace(CL_alpha_dot=0.0),
                                    step_inputs(props_heavier, RHO, np.zeros(3)))
    np.testing.assert_allclose(with_rate[7:13], without_rate[7:13], rtol=1e-12, atol=1e-12)
    assert abs(with_rate[9] - state_derivative(x, 0.0, props, aero._replace(CL_alpha_dot=0.0),
                                               step_inputs(props, RHO, np.zeros(3)))[9]) > 1e-3


def test_open_inlet_turns_steadily_toward_the_pulled_toggle_and_mirrors():
    rates = {}
    for side, command in (("right", (0.0, 0.5)), ("left", (0.5, 0.0))):
        sim = ParafoilSimulator(canopy("ghoreyshi_open_inlet"), MASS_KG, altitude_m=3000.0)
        yaw = [sim.step(*command).euler_ned_rad[2] for _ in range(15000)]
        rate = np.diff(np.unwrap(yaw)) / sim.dt_s
        # a lightly damped lateral oscillation (about 25 s to halve) settles into a steady turn
        assert np.ptp(rate[-1000:]) < 0.05 * np.ptp(rate[1000:2000])
        rates[side] = rate[-1000:].mean()
    assert rates["right"] > math.radians(1.0) and rates["left"] == pytest.approx(-rates["right"], rel=1e-9)


def test_closed_inlet_with_table_1s_yaw_damping_is_laterally_unstable_until_its_lines_would_be_slack():
    # Table 1's closed wing damps yaw a third as much as the open (Cn_r -0.010 against -0.032): from
    # a small steady asymmetry the lateral motion grows into a diving spiral that flings the jumper
    # out until the lines would have to push (their tension, the payload's m (a - g) - D along them,
    # below zero), the canopy by then near the jumper's horizon: a rigid body is no model of slack
    # lines, so the simulator stops there, keeps the last state with them taut, and says so. (The
    # open wing, which seed 001 finds statically stable laterally, settles into a turn: test above.)
    sim = ParafoilSimulator(canopy("ghoreyshi_closed_inlet"), MASS_KG, altitude_m=1500.0)
    flown = []
    with pytest.raises(LinesSlack, match="the lines' tension fell to -[0-9]+ N") as stop:
        for _ in range(30000):
            flown.append(sim.step(0.0, 0.05))
    rate = np.diff(np.unwrap([o.euler_ned_rad[2] for o in flown])) / sim.dt_s
    assert abs(rate[:1000].mean()) < math.radians(3.0)    # it starts as a gentle turn
    assert abs(rate[-100:].mean()) > math.radians(20.0)   # and ends turning fast
    props = sim.mass_props
    line_frd_m = props.r_canopy_from_cg_m - props.r_payload_from_cg_m
    elevations = [canopy_elevation_rad(dcm_rows(o.x[3:7]), line_frd_m) for o in flown]
    assert min(elevations) >= 0.0 and elevations[0] > math.radians(80.0) and elevations[-1] < math.radians(10.0)
    assert np.array_equal(sim.observation.x, flown[-1].x)  # the last state with the lines taut is kept
    with pytest.raises(LinesSlack) as again:
        sim.step(0.0, 0.0)
    assert again.value is stop.value


def test_closed_form_the_line_tension_of_a_steady_glide_carries_the_payloads_weight_less_its_drag():
    """In a steady glide the payload does not accelerate: the lines carry its weight less its drag,
    m g + D along the line, which hangs near vertical: within 1 % of m g cos(line's tilt) - D . line."""
    from parafoil_sim_ros.model.physics.aerodynamics import payload_loads
    from parafoil_sim_ros.model.executive.simulator import CARRY_LINE_TENSION_N
    sim = ParafoilSimulator(canopy("ghoreyshi_open_inlet"), MASS_KG, altitude_m=1500.0)
    for _ in range(3000):
        observation = sim.step(0.0, 0.0)
    props, x = sim.mass_props, observation.x
    c_b2n = dcm_rows(x[3:7])
    line_ned = np.array(c_b2n) @ (props.r_canopy_from_cg_m - props.r_payload_from_cg_m)
    line_ned /= np.linalg.norm(line_ned)
    r_canopy, r_payload = np.linalg.norm(props.r_canopy_from_cg_m), np.linalg.norm(props.r_payload_from_cg_m)
    payload_mass = props.mass_kg * r_canopy / (r_canopy + r_payload)   # the lever rule
    assert payload_mass == pytest.approx(MASS_KG, rel=1e-9)
    drag_frd, _ = payload_loads(sim.aero, props.r_payload_from_cg_m, observation.v_air_frd_mps, x[10:13],
                                observation.rho_kgpm3)
    expected = payload_mass * 9.80665 * -line_ned[2] - (np.array(c_b2n) @ np.array(drag_frd)) @ line_ned
    assert sim.carry[CARRY_LINE_TENSION_N] == pytest.approx(expected, rel=0.01)


def test_runner_flies_the_open_inlet_turn_scenario_to_the_ground(tmp_path):
    out = tmp_path / "open.csv"
    result = run(CONFIG / "scenarios" / "open_inlet_turn.yaml", "--out", out)
    assert result.returncode == 0, result.stderr
    cols = read_csv(out)
    assert cols["landed"][-1] == 1 and cols["stall_fraction"].max() == 0.0
    assert np.mean(cols["r_radps"][-200:]) < -0.01  # FLU: a right turn is negative


@pytest.mark.parametrize("change, message", [
    ("brake_mapping: mean", "brake_mapping: min"),
    ("form: stability_derivatives", "form: lingard"),
    ("Cm_q: -0.8085", "Cm_q: 0.8085"),
    ("trailing_edge_deflection_full_rad: 0.79", "trailing_edge_deflection_full_rad: 2.0"),
])
def test_derivative_canopy_file_errors_name_the_key(change, message):
    assert_edit_refused_naming_the_key("ghoreyshi_closed_inlet.yaml", change, message)


def test_the_runner_ends_a_flight_whose_lines_would_be_slack_with_its_reason_and_keeps_what_was_flown(tmp_path):
    out = tmp_path / "closed.csv"
    result = run(REPO / "test" / "data" / "closed_inlet_turn.yaml", "--out", out)
    assert result.returncode == 2
    assert "lines would be slack" in result.stderr and f"the flight up to then is in {out}" in result.stderr
    assert "Traceback" not in result.stderr
    with open(out, newline="") as stream:  # the standard reader
        rows = list(csv.DictReader(stream))
    assert 20.0 < float(rows[-1]["t_s"]) < 300.0 and float(rows[-1]["up_m"]) > 0.0
