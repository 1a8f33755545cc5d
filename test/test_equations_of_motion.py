"""The equations of motion and RK4 against results from outside the code (docs/model.md section 2)."""
import math

import numpy as np
import pytest

from parafoil_sim_ros.model.files.canopy import aero_parameters, mass_parameters
from parafoil_sim_ros.model.physics.equations_of_motion import fluid_kinetic_energy_j, state_derivative, step_inputs
from parafoil_sim_ros.model.physics.integrator import CLASSIC_RK4, propagate
from parafoil_sim_ros.model.physics.mass_properties import MassProperties, system_mass_properties
from parafoil_sim_ros.model.physics.rotation import (dcm_body_to_ned, euler_from_quaternion, quaternion_from_euler,
                                                     quaternion_multiply)
from parafoil_sim_ros.model.physics.state import make_state

H = 0.01


def fly(x, mass_props, aero, inputs, duration_s, h=H):
    for _ in range(int(round(duration_s / h))):
        x = propagate(x, h, CLASSIC_RK4, mass_props, aero, inputs)
    return x


def rigid(ra1, rho=0.0, **loads):
    """RA-1 mass properties, aerodynamics off, all of Kirchhoff's fluid terms (a body in an ideal
    fluid); rho 0 removes the apparent mass."""
    props = system_mass_properties(mass_parameters(ra1), 80.0)
    inputs = step_inputs(props, rho, np.zeros(3), aerodynamics_on=False, gravity_mps2=0.0, **loads)
    return props, aero_parameters(ra1)._replace(coefficients_hold_steady_munk_moment=False), inputs


def test_butcher_table_invariants_of_classic_rk4():
    # Hairer, Norsett & Wanner II.1: weights sum to 1, row sums equal the nodes, explicit.
    assert CLASSIC_RK4.b.sum() == pytest.approx(1.0)
    np.testing.assert_allclose(CLASSIC_RK4.a.sum(axis=1), CLASSIC_RK4.c)
    assert np.all(np.triu(CLASSIC_RK4.a) == 0.0)


def test_closed_form_constant_moment_from_rest_gives_quadratic_yaw(ra1):
    # Seed 003's method: prescribed moment M about the principal z axis from rest,
    # psi(t) = M t^2 / (2 I_zz) exactly; position does not move.
    props, aero, inputs = rigid(ra1, prescribed_moment_frd=np.array([0.0, 0.0, 20.0]))
    assert props.inertia_kgm2[0, 2] == 0.0 and props.inertia_kgm2[1, 2] == 0.0
    x0 = make_state(np.zeros(3), np.array([1.0, 0, 0, 0]), np.zeros(3), np.zeros(3))
    t = 3.0
    x = fly(x0, props, aero, inputs, t)
    expected_yaw = 20.0 * t ** 2 / (2.0 * props.inertia_kgm2[2, 2])
    roll, pitch, yaw = euler_from_quaternion(x[3:7])
    assert yaw == pytest.approx(expected_yaw, abs=1e-9)
    assert abs(roll) < 1e-12 and abs(pitch) < 1e-12
    np.testing.assert_allclose(x[0:3], 0.0, atol=1e-12)


def test_closed_form_spinning_body_under_body_fixed_force_draws_a_cycloid(ra1):
    # Constant body-x force F on a body spinning at Omega about z: in the earth frame the force
    # rotates, so v_n = F/(m Omega) sin(Omega t), v_e = F/(m Omega) (1 - cos(Omega t)),
    # n = F/(m Omega^2)(1 - cos(Omega t)), e = F/(m Omega)(t - sin(Omega t)/Omega).
    force, omega = 50.0, 0.4
    props, aero, inputs = rigid(ra1, prescribed_force_frd=np.array([force, 0.0, 0.0]))
    x0 = make_state(np.zeros(3), np.array([1.0, 0, 0, 0]), np.zeros(3), np.array([0.0, 0.0, omega]))
    t = 10.0
    x = fly(x0, props, aero, inputs, t)
    k = force / props.mass_kg
    v_ned = dcm_body_to_ned(x[3:7]) @ x[7:10]
    np.testing.assert_allclose(v_ned, [k / omega * math.sin(omega * t), k / omega * (1 - math.cos(omega * t)), 0],
                               atol=1e-9)
    np.testing.assert_allclose(x[0:3], [k / omega ** 2 * (1 - math.cos(omega * t)),
                                        k / omega * (t - math.sin(omega * t) / omega), 0], atol=1e-8)
    assert euler_from_quaternion(x[3:7])[2] == pytest.approx(math.remainder(omega * t, 2 * math.pi), abs=1e-10)


def test_closed_form_free_fall_is_a_parabola(ra1):
    props = system_mass_properties(mass_parameters(ra1), 80.0)
    inputs = step_inputs(props, 0.0, np.zeros(3), aerodynamics_on=False)
    v0 = np.array([5.0, -2.0, 1.0])
    x = fly(make_state(np.zeros(3), np.array([1.0, 0, 0, 0]), v0, np.zeros(3)), props, aero_parameters(ra1),
            inputs, 4.0)
    np.testing.assert_allclose(x[0:3], v0 * 4.0 + [0, 0, 0.5 * 9.80665 * 16.0], atol=1e-9)


def test_heave_from_rest_accelerates_at_weight_over_mass_plus_normal_apparent_mass(ra1):
    # docs/model.md section 2: with apparent mass only in heave (r_am = 0), dw/dt = m g / (m + rho C).
    base = system_mass_properties(mass_parameters(ra1), 80.0)
    props = MassProperties(base.mass_kg, base.inertia_kgm2, np.zeros(3), np.zeros(3),
                           base.fluid_mass_per_rho_m3, base.fluid_inertia_per_rho_m5)
    rho = 1.225
    inputs = step_inputs(props, rho, np.zeros(3), aerodynamics_on=False)
    x0 = make_state(np.zeros(3), np.array([1.0, 0, 0, 0]), np.zeros(3), np.zeros(3))
    x_dot = state_derivative(x0, 0.0, props, aero_parameters(ra1), inputs)
    c = props.fluid_mass_per_rho_m3[2, 2]  # Lissaman & Brown's C plus the enclosed volume
    assert x_dot[9] == pytest.approx(props.mass_kg * 9.80665 / (props.mass_kg + rho * c), rel=1e-12)
    assert x_dot[9] < 0.6 * 9.80665  # the RA-1's normal apparent mass is about the system mass


def test_enclosed_air_adds_its_mass_at_the_canopy_to_the_inertia_about_the_cg(ra1):
    # Parallel-axis theorem: the air inside the cells (rho V at the canopy centre r) adds
    # rho V (|r|^2 1 - r r^T) plus its own cuboid inertia to the rotational block of the generalized
    # mass, and rho V to the translational one; its weight is cancelled by buoyancy.
    from parafoil_sim_ros.model.physics.equations_of_motion import generalized_mass
    empty = ra1.model_copy(update={"mass": ra1.mass.model_copy(update={"enclosed_air_volume_m3": 0.0})})
    rho, volume = 1.225, ra1.mass.enclosed_air_volume_m3
    with_air, without = (system_mass_properties(mass_parameters(canopy), 80.0) for canopy in (ra1, empty))
    difference = np.linalg.inv(generalized_mass(with_air, rho)[2]) - np.linalg.inv(generalized_mass(without, rho)[2])
    r = with_air.r_canopy_from_cg_m
    g = ra1.geometry
    b, c, t = g.span_m, g.chord_m, g.thickness_m
    own = rho * volume / 12.0 * np.diag([b * b + t * t, c * c + t * t, b * b + c * c])
    np.testing.assert_allclose(difference[:3, :3], rho * volume * np.eye(3), atol=1e-9)
    np.testing.assert_allclose(difference[3:, 3:], rho * volume * (r @ r * np.eye(3) - np.outer(r, r)) + own, atol=1e-7)
    assert rho * volume == pytest.approx(16.5, rel=0.01)  # 0.68 t c b of air, 2.4 times the fabric
    assert with_air.mass_kg == without.mass_kg  # no weight: buoyancy cancels it


def test_enclosed_air_being_isotropic_leaves_the_steady_glide_unchanged(ra1):
    # v x (rho V v) = 0: an isotropic added mass has no Munk moment, so the trim cannot move.
    empty = ra1.model_copy(update={"mass": ra1.mass.model_copy(update={"enclosed_air_volume_m3": 0.0})})
    from parafoil_sim_ros.model.executive.simulator import trim_glide
    trims = [trim_glide(aero_parameters(canopy), system_mass_properties(mass_parameters(canopy), 80.0), 1.225)
             for canopy in (ra1, empty)]
    np.testing.assert_allclose(trims[0][0], trims[1][0], atol=1e-8)
    assert trims[0][1] == pytest.approx(trims[1][1], abs=1e-9)


def test_the_generalized_mass_and_its_inverse_match_the_block_formula_inverted_by_lapack(ra1):
    # The module docstring's left-hand matrix written as numpy blocks, inverted by numpy's LAPACK,
    # against the stepper's own assembly and Gauss-Jordan inverse, for a canopy centre off every axis.
    from parafoil_sim_ros.model.physics.equations_of_motion import generalized_mass
    props = system_mass_properties(mass_parameters(ra1), 80.0)._replace(r_canopy_from_cg_m=np.array([0.4, -0.3, -6.5]))
    rho = 1.07
    m_a, i_a, inverse = generalized_mass(props, rho)
    s_r = np.array([[0.0, -props.r_canopy_from_cg_m[2], props.r_canopy_from_cg_m[1]],
                    [props.r_canopy_from_cg_m[2], 0.0, -props.r_canopy_from_cg_m[0]],
                    [-props.r_canopy_from_cg_m[1], props.r_canopy_from_cg_m[0], 0.0]])
    m_a_expected = rho * props.fluid_mass_per_rho_m3
    matrix = np.block([[props.mass_kg * np.eye(3) + m_a_expected, -m_a_expected @ s_r],
                       [s_r @ m_a_expected, props.inertia_kgm2 + rho * props.fluid_inertia_per_rho_m5
                        - s_r @ m_a_expected @ s_r]])
    np.testing.assert_array_equal(m_a, m_a_expected)
    np.testing.assert_array_equal(i_a, rho * props.fluid_inertia_per_rho_m5)
    np.testing.assert_allclose(inverse, np.linalg.inv(matrix), rtol=1e-12, atol=1e-12 * np.abs(inverse).max())
    np.testing.assert_allclose(inverse @ matrix, np.eye(6), atol=1e-12)


def test_the_steady_state_solver_finds_a_closed_form_root_to_round_off_and_names_a_missing_one():
    # Closed form: x^2 = 2, x y = 3, z = x + y has the root (sqrt 2, 3 / sqrt 2, sqrt 2 + 3 / sqrt 2);
    # x^2 + 1 = 0 has none, which the solver must say rather than return.
    from parafoil_sim_ros.model.executive.simulator import solve_steady
    root = solve_steady(lambda u: np.array([u[0] ** 2 - 2.0, u[0] * u[1] - 3.0, u[2] - u[0] - u[1]]), [1.0, 1.0, 0.0],
                        1e-12)
    np.testing.assert_allclose(root, [math.sqrt(2.0), 3.0 / math.sqrt(2.0), math.sqrt(2.0) + 3.0 / math.sqrt(2.0)],
                               rtol=1e-15)
    with pytest.raises(ArithmeticError, match="residual of 1"):
        solve_steady(lambda u: np.array([u[0] ** 2 + 1.0]), [0.3], 1e-9)


def body_and_fluid_invariants(x, props, inputs):
    """Kinetic energy and earth-frame impulse (linear, angular about the origin) of body + fluid."""
    c_b2n = dcm_body_to_ned(x[3:7])
    v, omega = x[7:10], x[10:13]
    r_am = props.r_canopy_from_cg_m
    impulse_p = inputs.fluid_mass_kg @ (v + np.cross(omega, r_am))
    impulse_h = inputs.fluid_inertia_kgm2 @ omega + np.cross(r_am, impulse_p)
    energy = 0.5 * props.mass_kg * v @ v + 0.5 * omega @ props.inertia_kgm2 @ omega + fluid_kinetic_energy_j(
        x, props, inputs)
    linear = c_b2n @ (props.mass_kg * v + impulse_p)
    angular = np.cross(x[0:3], linear) + c_b2n @ (props.inertia_kgm2 @ omega + impulse_h)
    return energy, linear, angular


@pytest.mark.parametrize("rho", [0.0, 1.225])
def test_torque_free_tumbling_conserves_energy_and_impulse(ra1, rho):
    # Euler's torque-free rigid body (rho 0) and Kirchhoff's body in an ideal fluid (rho 1.225,
    # Lamb art. 124): kinetic energy and total impulse are constants of the motion. What drift
    # remains is RK4 truncation: it must shrink about 16x (at least 12x) when the step halves.
    props, aero, inputs = rigid(ra1, rho)
    x0 = make_state(np.array([3.0, -2.0, -100.0]), quaternion_from_euler(0.3, -0.2, 1.0),
                    np.array([6.0, 1.0, 2.0]), np.array([0.4, -0.7, 0.9]))
    e0, p0, h0 = body_and_fluid_invariants(x0, props, inputs)
    drifts = []
    for h in (0.01, 0.005):
        x = fly(x0, props, aero, inputs, 20.0, h)
        e1, p1, h1 = body_and_fluid_invariants(x, props, inputs)
        drifts.append(max(abs(e1 / e0 - 1), np.linalg.norm(p1 - p0) / np.linalg.norm(p0),
                          np.linalg.norm(h1 - h0) / np.linalg.norm(h0)))
    assert drifts[0] < 1e-6
    assert drifts[1] < drifts[0] / 12 or drifts[1] < 1e-12
    assert np.linalg.norm(x[10:13] - x0[10:13]) > 0.1  # it really tumbled


def test_rk4_error_falls_sixteen_fold_when_the_step_halves(ra1):
    # Convergence order 4 on the full aerodynamic model in a descending turn, inputs held.
    props = system_mass_properties(mass_parameters(ra1), 80.0)
    aero = aero_parameters(ra1)
    inputs = step_inputs(props, 1.1, np.array([2.0, -3.0, 0.0]), delta_s=0.2, delta_a=0.4)
    x0 = make_state(np.array([0, 0, -500.0]), quaternion_from_euler(0.1, -0.05, 0.3),
                    np.array([8.5, 0.3, 1.5]), np.array([0.05, 0.02, 0.1]))
    reference = fly(x0, props, aero, inputs, 4.0, h=0.04 / 64)
    errors = [np.linalg.norm(fly(x0, props, aero, inputs, 4.0, h=h) - reference) for h in (0.04, 0.02, 0.01)]
    ratios = [errors[0] / errors[1], errors[1] / errors[2]]
    assert all(12.0 < r < 20.0 for r in ratios), (errors, ratios)


def test_closed_form_steady_spin_about_a_principal_axis_gives_the_exponential_attitude(ra1):
    # Torque free, about a principal axis (the RA-1 system inertia is diagonal): omega stays constant
    # and the attitude is q(t) = q0 (x) (cos(w t / 2), 0, 0, sin(w t / 2)), exactly.
    props, aero, inputs = rigid(ra1)
    assert np.count_nonzero(props.inertia_kgm2 - np.diag(np.diag(props.inertia_kgm2))) == 0
    rate, t = 0.7, 30.0
    q0 = quaternion_from_euler(0.4, -0.3, 1.2)
    x = fly(make_state(np.zeros(3), q0, np.zeros(3), np.array([0.0, 0.0, rate])), props, aero, inputs, t)
    expected = quaternion_multiply(q0, np.array([math.cos(rate * t / 2), 0.0, 0.0, math.sin(rate * t / 2)]))
    np.testing.assert_allclose(x[3:7] * np.sign(x[3] * expected[0]), expected, atol=1e-9)
    np.testing.assert_allclose(x[10:13], [0.0, 0.0, rate], atol=1e-12)


def scaled_canopy(canopy, length_ratio):
    """The canopy Froude-scaled: lengths x L, areas x L^2, volumes and masses x L^3, inertias x L^5."""
    g, m, p = canopy.geometry, canopy.mass, canopy.payload
    L = length_ratio
    return canopy.model_copy(update={
        "geometry": g.model_copy(update={"area_m2": g.area_m2 * L ** 2, "span_m": g.span_m * L,
                                         "chord_m": g.chord_m * L, "thickness_m": g.thickness_m * L,
                                         "arc_height_m": g.arc_height_m * L}),
        "mass": m.model_copy(update={"canopy_mass_kg": m.canopy_mass_kg * L ** 3,
                                     "canopy_inertia_kgm2": (np.array(m.canopy_inertia_kgm2) * L ** 5).tolist(),
                                     "canopy_centre_from_payload_m":
                                         (np.array(m.canopy_centre_from_payload_m) * L).tolist(),
                                     "enclosed_air_volume_m3": m.enclosed_air_volume_m3 * L ** 3}),
        "payload": p.model_copy(update={"drag_area_m2": p.drag_area_m2 * L ** 2})})


@pytest.mark.parametrize("length_ratio", [0.25, 3.0])
def test_froude_scaling_at_constant_density_scales_every_derivative(ra1, length_ratio):
    # Froude similarity (the DLR paper's scaling of its cargo model): at the same density and g,
    # lengths x L, masses x L^3, inertias x L^5 and time x sqrt(L) give the same motion, so at the
    # scaled state (position x L, velocity x sqrt(L), rate / sqrt(L)) every derivative scales:
    # dp/dt x sqrt(L), dq/dt / sqrt(L), dv/dt x 1, dw/dt / L. Aerodynamics, payload drag, apparent
    # mass and inertia, wind (x sqrt(L)) and brakes all take part.
    L = length_ratio
    wind = np.array([2.0, -1.5, 0.3])
    x = make_state(np.array([10.0, -4.0, -300.0]), quaternion_from_euler(0.2, -0.15, 0.7),
                   np.array([8.0, 0.6, 2.1]), np.array([0.08, -0.05, 0.12]))
    derivatives = []
    for ratio, canopy in ((1.0, ra1), (L, scaled_canopy(ra1, L))):
        props = system_mass_properties(mass_parameters(canopy), 80.0 * ratio ** 3)
        inputs = step_inputs(props, 1.1, wind * math.sqrt(ratio), delta_s=0.3, delta_a=0.4)
        state = x.copy()
        state[0:3] *= ratio
        state[7:10] *= math.sqrt(ratio)
        state[10:13] /= math.sqrt(ratio)
        derivatives.append(state_derivative(state, 0.0, props, aero_parameters(canopy), inputs))
    base, scaled = derivatives
    np.testing.assert_allclose(scaled[0:3], base[0:3] * math.sqrt(L), rtol=1e-10)
    np.testing.assert_allclose(scaled[3:7], base[3:7] / math.sqrt(L), rtol=1e-10, atol=1e-15)
    np.testing.assert_allclose(scaled[7:10], base[7:10], rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(scaled[10:13], base[10:13] / L, rtol=1e-9, atol=1e-12)


def rigged(canopy, rigging_angle_rad):
    geometry = canopy.geometry.model_copy(update={"rigging_angle_rad": rigging_angle_rad})
    return canopy.model_copy(update={"geometry": geometry})


def test_a_rigged_canopy_resists_most_along_its_own_normal_not_the_bodys(ra1):
    # Lissaman & Brown's masses belong to the canopy's axes: chord x_c = (cos mu, 0, -sin mu) and
    # normal z_c = (sin mu, 0, cos mu) in body axes for a chord pitched nose-up by mu. Along each the
    # body-axis fluid mass must give back that axis's value; across them, nothing.
    mu = -0.21  # set B's -12 deg
    props, level = (system_mass_properties(mass_parameters(canopy), 80.0) for canopy in (rigged(ra1, mu), ra1))
    x_c, y_c = np.array([math.cos(mu), 0, -math.sin(mu)]), np.array([0, 1.0, 0])
    z_c = np.array([math.sin(mu), 0, math.cos(mu)])
    m, m0 = props.fluid_mass_per_rho_m3, level.fluid_mass_per_rho_m3
    assert x_c @ m @ x_c == pytest.approx(m0[0, 0]) and y_c @ m @ y_c == pytest.approx(m0[1, 1])
    assert z_c @ m @ z_c == pytest.approx(m0[2, 2]) and x_c @ m @ z_c == pytest.approx(0.0, abs=1e-12)
    assert abs(m[0, 2]) > 0.1 * m0[2, 2]  # in body axes surge and heave couple
    i = props.fluid_inertia_per_rho_m5
    assert x_c @ i @ x_c == pytest.approx(level.fluid_inertia_per_rho_m5[0, 0])


def test_heave_from_rest_of_a_rigged_canopy_follows_the_full_fluid_mass_matrix(ra1):
    # From rest, gravity only, fluid centre at the c.g.: (m 1 + rho M) a = m g e_z, so a rigged canopy
    # slides along its chord as it sinks (a = solve(...), with M from the canopy's own axes).
    mu, rho = -0.21, 1.225
    base = system_mass_properties(mass_parameters(rigged(ra1, mu)), 80.0)
    props = MassProperties(base.mass_kg, base.inertia_kgm2, np.zeros(3), np.zeros(3),
                           base.fluid_mass_per_rho_m3, base.fluid_inertia_per_rho_m5)
    inputs = step_inputs(props, rho, np.zeros(3), aerodynamics_on=False)
    x_dot = state_derivative(make_state(np.zeros(3), np.array([1.0, 0, 0, 0]), np.zeros(3), np.zeros(3)), 0.0,
                             props, aero_parameters(ra1), inputs)
    expected = np.linalg.solve(props.mass_kg * np.eye(3) + rho * props.fluid_mass_per_rho_m3,
                               [0.0, 0.0, props.mass_kg * 9.80665])
    np.testing.assert_allclose(x_dot[7:10], expected, rtol=1e-12)
    assert expected[0] > 0.05  # mu < 0: the chord points forward and down, so it slides forward along it as it sinks


@pytest.mark.parametrize("source", ["kirchhoff_model", "steady_flow"])
def test_munk_moment_in_steady_translation_is_lambs_c_minus_a_u_w_unless_the_coefficients_hold_it(ra1, source):
    # Lamb art. 124: a body translating steadily at (u, 0, w) in an ideal fluid feels the pitching
    # moment (C - A) u w with A, C its apparent masses along x and z. Coefficients from steady flow
    # already hold it (Barrows 2002), so then no moment is added.
    props, aero, inputs = rigid(ra1, 1.225)
    aero = aero._replace(coefficients_hold_steady_munk_moment=source == "steady_flow")
    u, w = 8.0, 1.5
    x = make_state(np.zeros(3), np.array([1.0, 0, 0, 0]), np.array([u, 0.0, w]), np.zeros(3))
    accel = state_derivative(x, 0.0, props, aero, inputs)[7:13]
    a_x, c_z = inputs.fluid_mass_kg[0, 0], inputs.fluid_mass_kg[2, 2]
    expected_moment = (c_z - a_x) * u * w if source == "kirchhoff_model" else 0.0
    generalized = np.linalg.inv(inputs.mass_matrix_inverse)
    np.testing.assert_allclose(generalized @ accel, [0, 0, 0, 0, expected_moment, 0], atol=1e-9)


def test_a_body_in_a_uniformly_accelerating_stream_is_dragged_at_its_fluid_mass_fraction(ra1):
    # Closed form (Lamb; Auton, Hunt & Prud'homme 1988): a body of mass m at rest in a stream whose
    # velocity grows at a has (m + M_f) dv/dt = M_f a along each principal axis of its fluid mass
    # M_f (apparent mass plus enclosed air). Apparent mass at the c.g., aerodynamics and gravity off.
    from parafoil_sim_ros.model.physics.wind import WindStep
    base = system_mass_properties(mass_parameters(ra1), 80.0)
    props = MassProperties(base.mass_kg, base.inertia_kgm2, np.zeros(3), np.zeros(3),
                           base.fluid_mass_per_rho_m3, base.fluid_inertia_per_rho_m5)
    stream_accel = np.array([0.3, -0.2, 1.5])
    h, steps = 0.01, 200
    x = make_state(np.zeros(3), np.array([1.0, 0, 0, 0]), np.zeros(3), np.zeros(3))
    aero = aero_parameters(ra1)
    for k in range(steps):
        wind = WindStep(np.zeros(3), 0.0, 0.0, stream_accel * k * h, stream_accel, np.zeros(3))
        x = propagate(x, h, CLASSIC_RK4, props, aero,
                      step_inputs(props, 1.225, wind, aerodynamics_on=False, gravity_mps2=0.0))
    fluid = 1.225 * np.diag(props.fluid_mass_per_rho_m3)
    expected = fluid / (props.mass_kg + fluid) * stream_accel * steps * h
    np.testing.assert_allclose(x[7:10], expected, rtol=1e-9)
    assert expected[2] > 0.4 * stream_accel[2] * steps * h  # the normal fluid mass is large for a canopy


def test_wind_is_looked_up_at_the_canopys_and_the_payloads_own_heights(ra1):
    # Log law at each point's height (Stull 1988 eq. 9.7.5b), and its rate along each point's path.
    from parafoil_sim_ros.model.physics.equations_of_motion import point_wind
    from parafoil_sim_ros.model.physics.wind import WindField, WindShear
    props = system_mass_properties(mass_parameters(ra1), 80.0)
    field = WindField([5.0, 2.0, 0.0], WindShear(0.03, 100.0)).now()
    x = make_state(np.array([0.0, 0.0, -20.0]), quaternion_from_euler(0.0, 0.0, 0.7), np.array([8.0, 0.0, 2.0]),
                   np.array([0.0, 0.1, 0.0]))
    c_b2n = dcm_body_to_ned(x[3:7])
    v_ned = c_b2n @ x[7:10]
    for r in (props.r_canopy_from_cg_m, props.r_payload_from_cg_m):
        height = 20.0 - (c_b2n @ r)[2]
        climb = -(v_ned + c_b2n @ np.cross(x[10:13], r))[2]
        wind, rate = point_wind(x, c_b2n, v_ned, x[10:13], r, field, 0.0)
        law = math.log(height / 0.03) / math.log(100.0 / 0.03)
        np.testing.assert_allclose(wind, [5.0 * law, 2.0 * law, 0.0], rtol=1e-12)
        np.testing.assert_allclose(rate, [5.0, 2.0, 0.0] * np.array(climb / (height * math.log(100 / 0.03))),
                                   rtol=1e-12)
