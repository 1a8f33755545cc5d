"""The G-12 round cargo parachute (config/canopies/g12.yaml) and its riser control, against closed
forms of its own loads (round_canopy.py), Lamb's added masses and seed 002's figures."""
import math

import numpy as np
import pytest

from conftest import CONFIG, assert_edit_refused_naming_the_key
from parafoil_sim_ros.core.flight_log import read_csv
from parafoil_sim_ros.model.files.canopy import (CanopyFileError, aero_parameters, load_canopy, mass_parameters,
                                                 parse_canopy)
from parafoil_sim_ros.model.physics.atmosphere import isa_1976
from parafoil_sim_ros.model.physics.equations_of_motion import state_derivative, step_inputs
from parafoil_sim_ros.model.physics.mass_properties import system_mass_properties
from parafoil_sim_ros.model.executive.simulator import ParafoilSimulator, trim_glide
from parafoil_sim_ros.model.physics.state import make_state
from test_scenario_runner import run

G = 9.80665
RHO = 1.225
LOAD_KG = 997.9  # 2200 lb, seed 002


@pytest.fixture(scope="module")
def g12():
    return load_canopy(CONFIG / "canopies" / "g12.yaml")


def without_payload_drag(canopy):
    return canopy.model_copy(update={"payload": canopy.payload.model_copy(update={"drag_area_m2": 0.0})})


def speeds(observation):
    v = observation.velocity_ned_mps
    return math.hypot(v[0], v[1]), v[2]


@pytest.mark.parametrize("altitude_m", [0.0, 3000.0])
def test_round_canopy_descends_at_the_closed_form_balance_of_drag_and_weight(g12, altitude_m):
    props, aero = system_mass_properties(mass_parameters(g12), LOAD_KG), aero_parameters(g12)
    rho = isa_1976(altitude_m).rho_kgpm3
    v_air, pitch = trim_glide(aero, props, rho)
    drag_area = aero.CT0 * aero.area_m2 + aero.payload_drag_coefficient * aero.payload_drag_area_m2
    expected = math.sqrt(props.mass_kg * G / (0.5 * rho * drag_area))
    np.testing.assert_allclose(v_air, [0.0, 0.0, expected], atol=1e-6 * expected)
    assert pitch == pytest.approx(0.0, abs=1e-9)


def test_calibration_g12_at_2200_lb_descends_at_28_ft_s_at_sea_level(g12):
    v_air, _ = trim_glide(aero_parameters(g12), system_mass_properties(mass_parameters(g12), LOAD_KG), 1.225)
    assert v_air[2] == pytest.approx(28 * 0.3048, rel=0.005)


def test_round_canopy_heaves_from_rest_with_lambs_disc_added_mass_and_its_enclosed_air(g12):
    # Lamb art. 108: a disc of radius R moving broadside carries (8/3) rho R^3; the air inside the
    # canopy moves with it. From rest with the fluid centre at the c.g. and no aerodynamics, a
    # force F along the axis gives a = F / (m + rho ((8/3) R^3 + V_enclosed)).
    rho, force = 1.225, 5000.0
    props = system_mass_properties(mass_parameters(g12), LOAD_KG)._replace(r_canopy_from_cg_m=np.zeros(3))
    radius = 0.5 * g12.geometry.projected_diameter_m
    inputs = step_inputs(props, rho, np.zeros(3), aerodynamics_on=False, gravity_mps2=0.0,
                         prescribed_force_frd=np.array([0.0, 0.0, force]))
    x = make_state(np.zeros(3), np.array([1.0, 0, 0, 0]), np.zeros(3), np.zeros(3))
    accel = state_derivative(x, 0.0, props, aero_parameters(g12), inputs)[7:10]
    fluid_kg = rho * (8.0 / 3.0 * radius ** 3 + g12.mass.enclosed_air_volume_m3)
    np.testing.assert_allclose(accel, [0.0, 0.0, force / (props.mass_kg + fluid_kg)], rtol=1e-12, atol=1e-15)


def test_round_canopy_apparent_mass_across_its_axis_is_half_a_spheres_and_none_about_it(g12):
    props = system_mass_properties(mass_parameters(g12), LOAD_KG)
    radius, volume = 0.5 * g12.geometry.projected_diameter_m, g12.mass.enclosed_air_volume_m3
    np.testing.assert_allclose(np.diag(props.fluid_mass_per_rho_m3),
                               [math.pi / 3 * radius ** 3 + volume] * 2 + [8 / 3 * radius ** 3 + volume], rtol=1e-12)
    # about the axis: only the enclosed air's solid-hemisphere inertia, 2/5 V R^2 (ideal flow adds none)
    assert props.fluid_inertia_per_rho_m5[2, 2] == pytest.approx(0.4 * volume * radius ** 2, rel=1e-12)


def test_round_canopy_with_the_toggles_up_descends_with_no_glide(g12):
    sim = ParafoilSimulator(g12, LOAD_KG, altitude_m=800.0)
    for _ in range(3000):
        observation = sim.step(0.0, 0.0)
    horizontal, vertical = speeds(observation)
    assert horizontal < 1e-9 and vertical > 8.0


def test_g12_normal_force_is_unstable_at_zero_with_stable_angles_either_side(g12):
    # Knacke 1992 ch. 5: a flat-circular canopy's moment curve has an unstable zero and stable angles
    # either side. The normal force across the axis, in closed form CN_alpha sin a cos a + CN_crossflow
    # sin^2 a, pushes the canopy away from the wind below the stable angle atan(-CN_alpha / CN_crossflow)
    # and into it above; the loads reproduce it.
    from parafoil_sim_ros.model.physics.round_canopy import round_canopy_loads
    aero = aero_parameters(g12)
    stable_rad = math.atan(-aero.CN_alpha / aero.CN_crossflow)
    assert math.radians(10.0) < stable_rad < math.radians(40.0)
    for alpha_t, sign in ((0.5 * stable_rad, 1.0), (1.5 * stable_rad, -1.0)):
        # the canopy moving down its axis and forward: the flow comes from below and ahead
        v = 8.5 * np.array([math.sin(alpha_t), 0.0, math.cos(alpha_t)])
        force, _ = round_canopy_loads(aero, np.zeros(3), v, np.zeros(3), RHO, 0.0)
        normal = 0.5 * RHO * aero.area_m2 * 8.5 ** 2 * (aero.CN_alpha * math.sin(alpha_t) * math.cos(alpha_t)
                                                         + aero.CN_crossflow * math.sin(alpha_t) ** 2)
        assert force[0] == pytest.approx(-normal, rel=1e-12)
        assert math.copysign(1.0, force[0]) == sign  # forward (away from the wind) below, back above


def test_calibration_g12_kicked_from_its_descent_keeps_swinging_within_knackes_10_to_40_deg(g12):
    # Knacke 1992, Table 5-1: flat-circular canopies oscillate +-10-40 deg. Kicked by 0.1 rad/s in pitch,
    # the system swings across the vertical (no steady glide: the mean stays near 0) and the swing
    # neither dies out nor grows past 40 deg (Cm_q tuned to it); its period is the pendulum's,
    # 2 pi sqrt(L / g) of the canopy centre's 25 m above the load, within 15 %.
    from parafoil_sim_ros.model.physics.state import OMEGA
    sim = ParafoilSimulator(g12, LOAD_KG, altitude_m=3000.0)
    sim.x[OMEGA.start + 1] = 0.1
    pitch_deg = np.degrees([sim.step(0.0, 0.0).euler_ned_rad[1] for _ in range(20000)])
    windows = pitch_deg[6000:].reshape(-1, 2000)  # from 60 s on, 20 s at a time
    half_swing = np.ptp(windows, axis=1) / 2.0
    assert np.all((10.0 < half_swing) & (half_swing < 40.0)), half_swing
    assert np.all(np.abs(windows.mean(axis=1)) < 3.0)
    crossings = np.flatnonzero(np.diff(np.sign(pitch_deg[6000:])) != 0)
    period_s = 2.0 * np.mean(np.diff(crossings)) * sim.dt_s
    assert period_s == pytest.approx(2.0 * math.pi * math.sqrt(25.0 / G), rel=0.15)


def pitch_deg_of(rows):
    """The pitch [deg] of each row of a StepBlock (NED, from the quaternion)."""
    q = rows[:, 3:7]
    return np.degrees(np.arcsin(np.clip(2.0 * (q[:, 0] * q[:, 2] - q[:, 3] * q[:, 1]), -1.0, 1.0)))


def test_calibration_g12_swings_up_by_itself_from_a_small_disturbance_into_knackes_10_to_40_deg(g12):
    # Knacke 1992, Table 5-1: flat-circular canopies are unstable about zero and oscillate +-10-40 deg.
    # A pitch rate of 0.003 rad/s (a swing of half a degree) grows by itself into the band within 160 s
    # and no further than 40 deg (Cm_q tuned to it), at the pendulum's period.
    from parafoil_sim_ros.model.physics.state import OMEGA
    sim = ParafoilSimulator(g12, LOAD_KG, altitude_m=3500.0)
    sim.x[OMEGA.start + 1] = 0.003
    pitch_deg = pitch_deg_of(sim.advance(np.zeros((30000, 2))).rows)
    half_swing = np.ptp(pitch_deg.reshape(-1, 2000), axis=1) / 2.0  # 20 s at a time
    assert half_swing[0] < 1.0
    assert np.all(np.diff(half_swing[:6]) > 0.0)  # it grows by itself
    assert np.all((10.0 < half_swing[8:]) & (half_swing[8:] < 40.0)), half_swing
    crossings = np.flatnonzero(np.diff(np.sign(pitch_deg[16000:])) != 0)
    assert 2.0 * np.mean(np.diff(crossings)) * sim.dt_s == pytest.approx(2.0 * math.pi * math.sqrt(25.0 / G), rel=0.15)


def test_g12_in_light_turbulence_swings_within_knackes_10_to_40_deg(g12):
    # The air's gusts are disturbance enough: descending from rest in light turbulence, the swing builds
    # into the band and stays there.
    from parafoil_sim_ros.model.executive.environment import Environment
    from parafoil_sim_ros.model.physics.wind import DrydenTurbulence, WindField
    sim = ParafoilSimulator(g12, LOAD_KG, altitude_m=3000.0,
                            environment=Environment(wind=WindField(np.zeros(3), None, DrydenTurbulence("light", 4))))
    rows, taken = [], 0
    while taken < 26000:
        block = sim.advance(np.zeros((26000 - taken, 2)))
        rows.append(block.rows)
        taken += len(block)
    half_swing = np.ptp(pitch_deg_of(np.concatenate(rows)).reshape(-1, 2000), axis=1) / 2.0
    assert np.all((10.0 < half_swing[7:]) & (half_swing[7:] < 40.0)), half_swing


def test_held_riser_retraction_glides_at_the_closed_form_balance_of_its_loads(g12):
    # Steady glide with the axis tilted by e: the canopy's force must pass through the c.g. and
    # balance the weight, so it lies along the body axis, vertical, and the normal force over the
    # tangential one is tan e: (CN_alpha t + CN_crossflow t^2) / CT0 = tan e with t = tan alpha_t,
    # and the flight path is alpha_t - e from the vertical (payload drag off: it would add a load
    # off the canopy's line).
    canopy = without_payload_drag(g12)
    aero = aero_parameters(canopy)
    tilt = aero.riser_tilt_full_rad
    t = max(np.roots([aero.CN_crossflow, aero.CN_alpha, -aero.CT0 * math.tan(tilt)]).real)
    expected_glide_rad = math.atan(t) - tilt
    sim = ParafoilSimulator(canopy, LOAD_KG, altitude_m=3000.0)
    for _ in range(12000):
        observation = sim.step(0.0, 1.0)
    horizontal, vertical = speeds(observation)
    assert math.atan2(horizontal, vertical) == pytest.approx(expected_glide_rad, abs=1e-3)
    assert observation.euler_ned_rad[0] == pytest.approx(0.0, abs=1e-3)  # the body axis vertical
    assert expected_glide_rad > math.radians(15.0)


def test_riser_glide_builds_toward_the_retracted_side_over_about_5_s_and_mirrors(g12):
    # Seed 002: after two risers are retracted the canopy pitches toward them and a glide builds
    # over about 5 s until the glide speed is of the order of the descent speed.
    tracks = {}
    for side, command in (("right", (0.0, 1.0)), ("left", (1.0, 0.0))):
        sim = ParafoilSimulator(g12, LOAD_KG, altitude_m=800.0)  # heading north: right is east
        history = [speeds(sim.step(*command)) + (sim.observation.x[1],) for _ in range(1000)]
        tracks[side] = np.array(history)
    right, left = tracks["right"], tracks["left"]
    assert right[-1, 2] > 15.0 and left[-1, 2] == pytest.approx(-right[-1, 2], rel=1e-9)
    glide_ratio = right[:, 0] / right[:, 1]
    assert glide_ratio[99] < 0.1 < 0.3 < glide_ratio[499] < 1.0  # not at once, but within 5 s
    assert glide_ratio[999] == pytest.approx(glide_ratio[499], rel=0.3)


def test_runner_flies_the_g12_riser_glide_scenario_east_and_lands(tmp_path):
    out = tmp_path / "g12.csv"
    result = run(CONFIG / "scenarios" / "g12_riser_glide.yaml", "--out", out)
    assert result.returncode == 0, result.stderr
    cols = read_csv(out)
    assert cols["landed"][-1] == 1
    before, held = cols["t_s"] < 10.0, (cols["t_s"] > 20.0) & (cols["t_s"] < 40.0)
    assert np.all(np.abs(cols["vel_east_mps"][before]) < 1e-9)
    assert np.all(cols["vel_east_mps"][held] > 2.0) and np.all(np.abs(cols["north_m"]) < 1e-6)


@pytest.mark.parametrize("change, key", [
    ("projected_diameter_m: 13.10", "projected_diameter_m: 25.0"),
    ("riser_tilt_full_rad: 0.30", "riser_tilt_full_rad: 1.2"),
    ("Cm_q: -0.14", "Cm_q: 0.3"),
    ("CT0: 0.7725", "CL0: 0.7725"),
])
def test_round_canopy_file_errors_name_the_key(change, key):
    assert_edit_refused_naming_the_key("g12.yaml", change, key)


def test_unknown_canopy_type_is_refused_by_name():
    with pytest.raises(CanopyFileError, match="canopy_type"):
        parse_canopy("name: x\ncanopy_type: delta\n", "x.yaml")
