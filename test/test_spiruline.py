"""Set C, the Spiruline L wing (config/canopies/spiruline.yaml), against Montalvo & Costello 2015's
published values: its own apparent masses, its brake actuator, and (a calibration) its glide."""
import math

import numpy as np
import pytest

from parafoil_sim_ros.common.paths import resolve_config_path
from parafoil_sim_ros.model.files.canopy import aero_parameters, load_canopy, mass_parameters
from parafoil_sim_ros.model.physics.mass_properties import system_mass_properties
from parafoil_sim_ros.model.executive.simulator import ParafoilSimulator, trim_glide
from parafoil_sim_ros.model.physics.toggles import TogglePositions, rate_limited


@pytest.fixture(scope="module")
def spiruline():
    return load_canopy(resolve_config_path("canopies/spiruline.yaml"))


def test_spiruline_flies_with_its_published_apparent_masses_not_lissaman_browns(spiruline):
    # published: A 0.984, B 0.0988, C 36.405 kg; I_A 194.21, I_B 7.53, I_C 6.91 kg m^2 (sea level)
    props = system_mass_properties(mass_parameters(spiruline), 80.0)
    np.testing.assert_allclose(1.225 * np.diag(props.fluid_mass_per_rho_m3), [0.984, 0.0988, 36.405], rtol=1e-12)
    np.testing.assert_allclose(1.225 * np.diag(props.fluid_inertia_per_rho_m5), [194.21, 7.53, 6.91], rtol=1e-12)


def test_brake_actuator_is_a_first_order_lag_of_2_s_held_to_16_cm_s_of_68_cm(spiruline):
    # Closed form for a step command: the lag's initial rate 1/T = 0.5/s exceeds the 0.235/s rate
    # limit, so the toggle first moves at the limit, then, once (1 - x)/T falls below it, as
    # 1 - (1 - x1) exp(-(t - t1)/T).
    controls = spiruline.controls
    rate, lag, dt = controls.toggle_rate_limit_per_s, controls.toggle_lag_s, 0.01
    assert (rate, lag) == (pytest.approx(0.16 / 0.68, rel=0.01), 2.0)
    positions, history = TogglePositions(0.0, 0.0), []
    for _ in range(1000):
        positions = rate_limited(positions, 1.0, 0.0, rate, dt, lag)
        history.append(positions.left)
    fraction = 1.0 - math.exp(-dt / lag)
    switch_at = 1.0 - rate * dt / fraction              # where the lag's step equals the limit's
    k1 = math.ceil(switch_at / (rate * dt))             # steps at the limit
    assert history[49] == pytest.approx(50 * rate * dt, rel=1e-12)
    x1 = history[k1 - 1]
    assert x1 == pytest.approx(k1 * rate * dt, rel=1e-12)
    assert history[k1 + 299] == pytest.approx(1.0 - (1.0 - x1) * (1.0 - fraction) ** 300, rel=1e-12)
    assert history[-1] < 1.0 and all(p == 0.0 for p in [positions.right])


def test_calibration_spiruline_at_80kg_glides_at_8_at_alpha_8_deg(spiruline):
    # published: glide 8 at alpha 8 deg with 80 kg; Cm0 and the payload drag were tuned to it
    props = system_mass_properties(mass_parameters(spiruline), 80.0)
    v_air, pitch = trim_glide(aero_parameters(spiruline), props, 1.225)
    alpha = math.atan2(v_air[2], v_air[0])
    assert math.degrees(alpha) == pytest.approx(8.0, abs=0.05)
    assert 1.0 / math.tan(alpha - pitch) == pytest.approx(8.0, rel=0.005)


def test_spiruline_turns_right_on_the_right_toggle_through_its_actuator(spiruline):
    sim = ParafoilSimulator(spiruline, 80.0, altitude_m=800.0)
    headings = [sim.step(0.0, 1.0).euler_ned_rad[2] for _ in range(3000)]
    assert sim.observation.toggles.right == pytest.approx(1.0, abs=0.01)  # reached through the lag
    assert np.mean(np.diff(np.unwrap(headings[-500:]))) > 0.0
