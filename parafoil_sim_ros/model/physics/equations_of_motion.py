"""Equations of motion of one rigid body (canopy + payload) with apparent mass and inertia.

State vector x, shape (13,) (see ``state.py`` for the slices):
    p_cg_ned      position of the c.g., earth frame NED [m]
    q_b2n         unit quaternion body FRD -> NED [-]
    v_cg_frd      velocity of the c.g. relative to the earth, body axes [m/s]
    omega_frd     body rate relative to the earth, body axes [rad/s]

Published form followed: Kirchhoff's equations for a rigid body moving in an ideal fluid
(Lamb, *Hydrodynamics*, 6th ed., 1932, art. 124), the basis Lissaman & Brown (1993,
AIAA-93-1236) and Barrows (2002) give for parafoil apparent mass. The fluid's kinetic energy
is T_f = 1/2 u_am' M_a u_am + 1/2 omega' I_a omega, with u_am = v_a + omega x r_am the air
velocity of the apparent-mass centre r_am (taken at the canopy centre), M_a = rho diag(A, B, C)
and I_a = rho diag(I_A, I_B, I_C) (mass_properties.lissaman_brown_per_rho). The fluid impulse is

    P = M_a u_am,      H = I_a omega + r_am x P        (about the c.g.)

and the fluid acts on the body with  -(dP/dt + omega x P)  and  -(dH/dt + omega x H + v_a x P)
(the last term is the Munk moment). Here v_a = v - C' W_c is the c.g. velocity relative to the air
at the canopy, and W_c the wind there, changing at dW_c/dt along the canopy's path (turbulence and
descent through shear, wind.wind_at), so dv_a/dt = dv/dt + omega x w_frd - C' dW_c/dt. Moving the
acceleration terms to the left gives

    [ m 1 + M_a     -M_a S(r)               ] [dv/dt    ]   [ F - omega x (m v + P) - M_a g_w                 ]
    [ S(r) M_a      I + I_a - S(r) M_a S(r) ] [domega/dt] = [ M - omega x (I omega + H) - munk - r x M_a g_w  ]

with g_w = omega x w_frd - C' dW_c/dt: the fluid's reaction to the body turning in a steady wind
and its push by a changing one (-M_a C' dW/dt, the apparent-mass gust load; with the enclosed
air in M_a it includes that air's rho V dW/dt). The Munk term is v_a x P for coefficients that
exclude the fluid's steady reaction; coefficients measured or computed in steady flow already
hold its steady part, the moment u_am x P about the canopy centre (Barrows 2002 drops his
steady-state term for this reason), so for them munk = (v_a - u_am) x P, what remains of it about
the c.g. when the canopy rotates (docs/model.md section 3). F, M are the other external loads
about the c.g.: gravity, canopy aerodynamics at the canopy's own air velocity (a ram-air wing's, aerodynamics.py,
or a round canopy's, round_canopy.py, by the file's canopy_type), payload drag at the
payload's (aerodynamics.py) and, for verification, prescribed constant body-axis loads. The
left-hand matrix depends only on rho, so it is inverted only when rho has moved (generalized_mass).
Kinematics: dp/dt = C_b2n v;  dq/dt = 1/2 q (x) [0, omega].

The derivative is a pure function compiled with numba: the RK4 kernel calls it four times a
step, and the compiled form is what makes the model run hundreds of times faster than real time.
Verification (test/test_equations_of_motion.py): closed-form motion under prescribed loads,
conservation of body + fluid energy and impulse in torque-free motion, and F/(m + rho C) for
heave from rest (docs/model.md section 2).
"""
from typing import NamedTuple

import numpy as np

from ..compiled import compiled
from .aerodynamics import DERIVATIVES, ROUND, air_angles, canopy_air_velocity, canopy_loads, payload_loads
from .atmosphere import G0_MPS2
from .rotation import (add, cross, dcm_body_to_ned, dcm_rows, dot, matvec, matvec_into, matvec_transposed,
                       quaternion_rate, scale, sub)
from .round_canopy import round_canopy_loads
from .stability_derivatives import angle_rate_row, derivative_canopy_loads, solve_with_angle_rates
from .wind import steady_wind, wind_at


class StepInputs(NamedTuple):
    """What the stepper holds constant over one integration step.

    wind : wind.WindStep, the wind field over the step
    rho_kgpm3 : air density [kg/m^3]
    delta_s, delta_a : symmetric and asymmetric toggle deflection [-]
    stall_fraction : separated fraction of the canopy's flow (aerodynamics.advance_stall) [-]
    fluid_mass_kg, fluid_inertia_kgm2 : arrays (3, 3), M_a and I_a at rho in body axes (apparent mass
        and enclosed air, mass_properties.py)
    mass_matrix_inverse : array (6, 6), inverse of the left-hand matrix at rho
    aerodynamics_on : False switches canopy and payload aerodynamics off (verification)
    prescribed_force_frd, prescribed_moment_frd : arrays (3,), constant extra loads [N], [N m]
    gravity_mps2 : [m/s^2]
    """

    wind: tuple
    rho_kgpm3: float
    delta_s: float
    delta_a: float
    stall_fraction: float
    fluid_mass_kg: np.ndarray
    fluid_inertia_kgm2: np.ndarray
    mass_matrix_inverse: np.ndarray
    aerodynamics_on: bool = True
    prescribed_force_frd: np.ndarray = np.zeros(3)
    prescribed_moment_frd: np.ndarray = np.zeros(3)
    gravity_mps2: float = G0_MPS2


@compiled
def form_generalized_mass(mass_props, rho_kgpm3, fluid_mass, fluid_inertia, inverse):
    """M_a (3, 3), I_a (3, 3) and the inverse (6, 6) of the module docstring's left-hand matrix at
    density rho, body axes, written into the arrays given (the stepper re-forms them in place as rho
    changes with height)."""
    r = mass_props.r_canopy_from_cg_m
    s_r = ((0.0, -r[2], r[1]), (r[2], 0.0, -r[0]), (-r[1], r[0], 0.0))  # S(r), S(r) v = r x v
    matrix = np.empty((6, 6))
    for i in range(3):
        for j in range(3):
            fluid_mass[i, j] = rho_kgpm3 * mass_props.fluid_mass_per_rho_m3[i, j]
            fluid_inertia[i, j] = rho_kgpm3 * mass_props.fluid_inertia_per_rho_m5[i, j]
    for i in range(3):
        for j in range(3):
            m_a_s = 0.0  # (M_a S)[i, j]
            s_m_a = 0.0  # (S M_a)[i, j]
            for k in range(3):
                m_a_s += fluid_mass[i, k] * s_r[k][j]
                s_m_a += s_r[i][k] * fluid_mass[k, j]
            matrix[i, j] = (mass_props.mass_kg if i == j else 0.0) + fluid_mass[i, j]
            matrix[i, 3 + j] = -m_a_s
            matrix[3 + i, j] = s_m_a
    for i in range(3):
        for j in range(3):
            s_m_a_s = 0.0  # (S M_a S)[i, j] = sum_k (S M_a)[i, k] S[k, j], (S M_a)[i, k] = matrix[3 + i, k]
            for k in range(3):
                s_m_a_s += matrix[3 + i, k] * s_r[k][j]
            matrix[3 + i, 3 + j] = mass_props.inertia_kgm2[i, j] + fluid_inertia[i, j] - s_m_a_s
    invert_into(matrix, inverse)


@compiled
def invert_into(matrix, inverse):
    """inverse = matrix^-1 (n, n) by Gauss-Jordan elimination with partial pivoting (Golub & Van Loan,
    *Matrix Computations*, 4th ed., 2013, section 3.4); matrix is overwritten. A singular matrix gives
    non-finite entries, which the stepper's finiteness check reports as a diverged step."""
    n = matrix.shape[0]
    inverse[:, :] = 0.0
    for i in range(n):
        inverse[i, i] = 1.0
    for column in range(n):
        pivot = column
        for row in range(column + 1, n):
            if abs(matrix[row, column]) > abs(matrix[pivot, column]):
                pivot = row
        if pivot != column:
            for j in range(n):
                matrix[column, j], matrix[pivot, j] = matrix[pivot, j], matrix[column, j]
                inverse[column, j], inverse[pivot, j] = inverse[pivot, j], inverse[column, j]
        scale_by = 1.0 / matrix[column, column]
        for j in range(n):
            matrix[column, j] *= scale_by
            inverse[column, j] *= scale_by
        for row in range(n):
            factor = matrix[row, column]
            if row != column and factor != 0.0:
                for j in range(n):
                    matrix[row, j] -= factor * matrix[column, j]
                    inverse[row, j] -= factor * inverse[column, j]


def generalized_mass(mass_props, rho_kgpm3):
    """(M_a (3, 3), I_a (3, 3), inverse (6, 6)) of the module docstring at density rho, body axes."""
    mass = np.empty((3, 3)), np.empty((3, 3)), np.empty((6, 6))
    form_generalized_mass(mass_props, float(rho_kgpm3), *mass)
    return mass


def step_inputs(mass_props, rho_kgpm3, wind, delta_s=0.0, delta_a=0.0, stall_fraction=0.0, **verification):
    """StepInputs with the generalized mass formed at rho (convenience for tests and trim);
    wind is a WindStep or a constant, uniform NED vector [m/s]."""
    m_a, i_a, inverse = generalized_mass(mass_props, rho_kgpm3)
    wind = wind if hasattr(wind, "gust_ned_mps") else steady_wind(wind)
    return StepInputs(wind, float(rho_kgpm3), float(delta_s), float(delta_a), float(stall_fraction), m_a, i_a,
                      inverse, **verification)


@compiled
def point_wind(x, c_b2n, v_ned, omega, r_from_cg_m, wind, tau_s):
    """(wind NED, its rate along the path) at the body point r_from_cg_m (FRD) of state x, tuples."""
    offset_ned = matvec(c_b2n, r_from_cg_m)
    point_velocity_ned = add(v_ned, matvec(c_b2n, cross(omega, r_from_cg_m)))
    return wind_at(wind, -(x[2] + offset_ned[2]), -point_velocity_ned[2], tau_s)


@compiled
def air_data(x, mass_props, wind, tau_s):
    """What an observation reports of the air, in one compiled call: (wind at the canopy NED [m/s],
    c.g. velocity relative to it FRD [m/s], (airspeed, alpha, beta) there, and the canopy's own
    (airspeed, alpha), by which the stall is judged); the vectors are tuples."""
    c_b2n = dcm_rows(x[3:7])
    omega = x[10:13]
    r_am = mass_props.r_canopy_from_cg_m
    wind_canopy, _ = point_wind(x, c_b2n, matvec(c_b2n, x[7:10]), omega, r_am, wind, tau_s)
    v_air = sub(x[7:10], matvec_transposed(c_b2n, wind_canopy))
    canopy_airspeed, canopy_alpha, _ = air_angles(canopy_air_velocity(r_am, v_air, omega))
    return wind_canopy, v_air, air_angles(v_air), (canopy_airspeed, canopy_alpha)


@compiled
def wing_or_round_loads(aero, r_am, v_air, omega_air, rho_kgpm3, delta_s, delta_a, stall_fraction):
    """A ram-air wing's or a round canopy's (force [N], moment [N m]) about the c.g., FRD, tuples."""
    if aero.form == ROUND:
        return round_canopy_loads(aero, r_am, v_air, omega_air, rho_kgpm3, delta_a)
    return canopy_loads(aero, r_am, v_air, omega_air, rho_kgpm3, delta_s, delta_a, stall_fraction)


@compiled
def canopy_generalized_loads(aero, r_am, v_air, omega_air, rho_kgpm3, delta_s, delta_a, stall_fraction):
    """Any canopy type's (force [N], moment [N m]) about the c.g., FRD, tuples, and a derivative
    canopy's angle-rate terms (g_alpha, g_beta, n_alpha, n_beta, r_ref; empty arrays for the other
    types), as identification reads them; the stepper calls the two kinds apart (state_derivative_into)."""
    if aero.form == DERIVATIVES:
        return derivative_canopy_loads(aero, r_am, v_air, omega_air, rho_kgpm3, delta_s, delta_a, stall_fraction)
    none = np.empty(0)
    force, moment = wing_or_round_loads(aero, r_am, v_air, omega_air, rho_kgpm3, delta_s, delta_a, stall_fraction)
    return force, moment, none, none, none, none, none


@compiled
def state_derivative(x, tau_s, mass_props, aero, inputs):
    """dx/dt, shape (13,), of the module docstring, tau_s into the step; pure: no caches, no
    mutation of x (state_derivative_into, into a new array)."""
    x_dot = np.empty(13)
    state_derivative_into(x_dot, x, tau_s, mass_props, aero, inputs)
    return x_dot


@compiled
def state_derivative_into(x_dot, x, tau_s, mass_props, aero, inputs):
    """x_dot[:] = dx/dt of state x, tau_s into the step: the stepper's form, which writes each stage
    of a step into its row of one array allocated once a block. The slices are state.py's layout,
    written out because compiled code takes literal slices. Its vectors are tuples (rotation.py):
    only a derivative canopy's angle-rate terms are arrays.
    """
    q_b2n = x[3:7]
    v = x[7:10]
    omega = x[10:13]
    c_b2n = dcm_rows(q_b2n)
    v_ned = matvec(c_b2n, v)
    r_am = mass_props.r_canopy_from_cg_m
    r_payload = mass_props.r_payload_from_cg_m
    wind_canopy, wind_rate_canopy = point_wind(x, c_b2n, v_ned, omega, r_am, inputs.wind, tau_s)
    wind_payload, _ = point_wind(x, c_b2n, v_ned, omega, r_payload, inputs.wind, tau_s)
    wind_frd = matvec_transposed(c_b2n, wind_canopy)
    v_air = sub(v, wind_frd)

    m = mass_props.mass_kg
    force = add(scale(m * inputs.gravity_mps2, c_b2n[2]), inputs.prescribed_force_frd)  # C_b2n' [0,0,g]
    moment = (inputs.prescribed_moment_frd[0], inputs.prescribed_moment_frd[1], inputs.prescribed_moment_frd[2])
    # g_w: the rate of the canopy's wind in body axes, less: dv_a/dt = dv/dt + g_w (module docstring)
    g_w = sub(cross(omega, wind_frd), matvec_transposed(c_b2n, wind_rate_canopy))
    angle_rates = inputs.aerodynamics_on and aero.form == DERIVATIVES
    if inputs.aerodynamics_on:
        omega_air = sub(omega, inputs.wind.gust_rotation_frd_radps)
        if angle_rates:
            force_c, moment_c, g_alpha, g_beta, n_alpha, n_beta, r_ref = derivative_canopy_loads(
                aero, r_am, v_air, omega_air, inputs.rho_kgpm3, inputs.delta_s, inputs.delta_a,
                inputs.stall_fraction)
        else:
            force_c, moment_c = wing_or_round_loads(aero, r_am, v_air, omega_air, inputs.rho_kgpm3, inputs.delta_s,
                                                    inputs.delta_a, inputs.stall_fraction)
        force_p, moment_p = payload_loads(aero, r_payload, sub(v, matvec_transposed(c_b2n, wind_payload)),
                                          omega_air, inputs.rho_kgpm3)
        force = add(force, add(force_c, force_p))
        moment = add(moment, add(moment_c, moment_p))

    u_am = add(v_air, cross(omega, r_am))
    impulse_p = matvec(inputs.fluid_mass_kg, u_am)
    impulse_h = add(matvec(inputs.fluid_inertia_kgm2, omega), cross(r_am, impulse_p))
    wind_term = matvec(inputs.fluid_mass_kg, g_w)
    munk_arm = sub(v_air, u_am) if aero.coefficients_hold_steady_munk_moment else v_air
    rhs_force = sub(sub(force, cross(omega, add(scale(m, v), impulse_p))), wind_term)
    rhs_moment = sub(sub(sub(moment, cross(omega, add(matvec(mass_props.inertia_kgm2, omega), impulse_h))),
                         cross(munk_arm, impulse_p)), cross(r_am, wind_term))
    rhs = (rhs_force[0], rhs_force[1], rhs_force[2], rhs_moment[0], rhs_moment[1], rhs_moment[2])

    x_dot[0], x_dot[1], x_dot[2] = v_ned
    x_dot[3], x_dot[4], x_dot[5], x_dot[6] = quaternion_rate(q_b2n, omega)
    if angle_rates:  # a derivative canopy's alpha_dot and beta_dot loads, on the left (stability_derivatives.py)
        x_dot[7:13] = solve_with_angle_rates(
            inputs.mass_matrix_inverse, np.array(rhs) + (g_alpha * dot(n_alpha, g_w) + g_beta * dot(n_beta, g_w)),
            g_alpha, g_beta, angle_rate_row(n_alpha, r_ref), angle_rate_row(n_beta, r_ref))
    else:
        matvec_into(x_dot, 7, inputs.mass_matrix_inverse, rhs)


def fluid_kinetic_energy_j(x, mass_props, inputs):
    """T_f of the module docstring [J], used by the conservation tests."""
    c_b2n = dcm_body_to_ned(x[3:7])
    omega = x[10:13]
    wind_canopy, _ = point_wind(x, c_b2n, c_b2n @ x[7:10], omega, mass_props.r_canopy_from_cg_m, inputs.wind, 0.0)
    u_am = x[7:10] - c_b2n.T @ wind_canopy + cross(omega, mass_props.r_canopy_from_cg_m)
    return 0.5 * (u_am @ inputs.fluid_mass_kg @ u_am + omega @ inputs.fluid_inertia_kgm2 @ omega)
