"""Set B, the heavy cargo parafoil (config/canopies/heavy_1555kg.yaml), against its source,
Ceaser626/Parafoil_sim (src/six_dof_parafoil.cpp), with the source's numbers as it publishes them."""
import math

import numpy as np
import pytest

from parafoil_sim_ros.model import build_simulator
from parafoil_sim_ros.common.paths import resolve_config_path
from parafoil_sim_ros.model.physics.mass_properties import body_to_canopy
from parafoil_sim_ros.model.files.scenario import load_scenario
from parafoil_sim_ros.model.executive.simulator import trim_glide

RHO, G = 1.225, 9.80665
# The source's parameters, in its own form: its polar is against the body angle of attack.
SOURCE = dict(m=1555.0, J=np.diag([5660.0, 2560.0, 4520.0]), S=100.0, S_s=20.0, C_Ds=0.4, mu=math.radians(-12.0),
              m_a=np.diag([9.39, 18.75, 336.64]), J_a=np.diag([4720.0, 440.0, 180.0]),
              CL0=0.091, CLa=0.9, CD0=0.25, CDa2=0.12, Cm0=0.35, Cma=-0.72)


@pytest.fixture(scope="module")
def heavy():
    return build_simulator(load_scenario(resolve_config_path("scenarios/heavy_cargo.yaml")))


def test_heavy_parafoil_has_its_sources_system_mass_and_inertia_about_the_cg(heavy):
    assert heavy.mass_props.mass_kg == pytest.approx(SOURCE["m"])
    np.testing.assert_allclose(heavy.mass_props.inertia_kgm2, SOURCE["J"], atol=1e-9)
    np.testing.assert_allclose(heavy.mass_props.r_canopy_from_cg_m, [0.5, 0.0, -12.0], atol=1e-12)


def test_heavy_parafoil_fluid_mass_is_the_sources_published_values_rotated_by_its_rigging(heavy):
    # the source: m_am = C_B2P' m_a C_B2P with C_B2P its rigging rotation (mu = -12 deg)
    c_b2p = body_to_canopy(SOURCE["mu"])
    np.testing.assert_allclose(c_b2p, [[math.cos(SOURCE["mu"]), 0, -math.sin(SOURCE["mu"])], [0, 1, 0],
                                       [math.sin(SOURCE["mu"]), 0, math.cos(SOURCE["mu"])]], atol=1e-15)
    np.testing.assert_allclose(RHO * heavy.mass_props.fluid_mass_per_rho_m3, c_b2p.T @ SOURCE["m_a"] @ c_b2p,
                               rtol=0.005, atol=0.005 * 336.64)
    np.testing.assert_allclose(RHO * heavy.mass_props.fluid_inertia_per_rho_m5, c_b2p.T @ SOURCE["J_a"] @ c_b2p,
                               rtol=0.015, atol=0.015 * 4720)


def test_heavy_parafoil_glides_as_its_source_simulations_steady_state(heavy):
    # The source's steady glide in closed form from its own equations: loads at the c.g., so the
    # pitching moment alone sets alpha (Cm0 + Cm_alpha alpha = 0), and lift, drag and the payload's
    # drag balance the weight. This model puts the loads where they act (a canopy 12 m above the
    # c.g.), so it must come out close to, not equal to, the source.
    s = SOURCE
    alpha = -s["Cm0"] / s["Cma"]
    cl, cd = s["CL0"] + s["CLa"] * alpha, s["CD0"] + s["CDa2"] * alpha ** 2 + s["C_Ds"] * s["S_s"] / s["S"]
    gamma = math.atan2(cd, cl)
    airspeed = math.sqrt(s["m"] * G / (0.5 * RHO * s["S"] * math.hypot(cl, cd)))
    v_air, pitch = trim_glide(heavy.aero, heavy.mass_props, RHO)
    model_alpha = math.atan2(v_air[2], v_air[0])
    model_gamma = model_alpha - pitch
    model_airspeed = float(np.linalg.norm(v_air))
    assert model_alpha == pytest.approx(alpha, abs=math.radians(2.0))
    assert model_airspeed == pytest.approx(airspeed, rel=0.03)
    assert 1.0 / math.tan(model_gamma) == pytest.approx(cl / cd, rel=0.05)
    assert model_airspeed * math.sin(model_gamma) == pytest.approx(airspeed * math.sin(gamma), rel=0.05)
