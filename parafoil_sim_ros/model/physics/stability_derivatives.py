"""A ram-air canopy described by stability and control derivatives (Ghoreyshi et al., seed 001, eq. 1).

Each coefficient is linear in the canopy's angle of attack alpha (its chord's: alpha_body + mu) and
sideslip beta, their rates, the body rates in canopy axes and the two trailing-edge deflections::

    C_j = C_j0 + C_j,alpha alpha + C_j,beta beta + C_j,alpha_dot alpha_dot c/2V + C_j,beta_dot beta_dot b/2V
          + C_j,p p b/2V + C_j,q q c/2V + C_j,r r b/2V + C_j,delta delta

with only the terms the canopy file names (the rest are zero for a symmetric wing): lift, drag and
pitching moment take alpha, alpha_dot, q and the sum of the edges' deflections; side force, roll
and yaw take beta, beta_dot, p, r and the left edge's deflection less the right's (the file's
lateral control derivatives are the left edge's, seed 001 Table 1). Each edge follows its toggle,
delta = toggle x trailing_edge_deflection_full_rad, so with delta_s = (left + right)/2 and
delta_a = right - left: delta_left + delta_right = 2 delta_s delta_full and
delta_left - delta_right = -delta_a delta_full. Drag may add CD_alpha2 alpha^2 (an induced-drag
polar; eq. (1) is its linearisation about the trim). The forces act at the moment reference, the
quarter chord (seed 001: "the moment reference point and rotation points are at the wing quarter
chord"), quarter_chord_ahead_of_centre_m along the chord from the canopy centre; the angles come
from the air velocity there and the moments move to the c.g. as M + r_ref x F. The stall section
blends the attached coefficients into the separated flow as aerodynamics.py does.

The rate-of-angle terms are loads proportional to an acceleration: alpha_dot = n_alpha . dv_ref/dt
with n_alpha = (-w, 0, u) / (u^2 + w^2), and beta_dot = n_beta . dv_ref/dt with
n_beta = (-u v, u^2 + w^2, -v w) / (V^2 sqrt(u^2 + w^2)), where dv_ref/dt = dv/dt + domega/dt x r_ref
+ g_w (equations_of_motion.py). So they belong on the left of the equations of motion, beside the
mass (as an aircraft's C_L,alpha_dot and C_m,alpha_dot do, Etkin & Reid 1996, sec. 4.9): this module
returns, for each of alpha_dot and beta_dot, the generalized load per unit rate G (6,) and the row
h (6,) with rate = h . [dv/dt, domega/dt] + n . g_w, and equations_of_motion solves
(M - G_alpha h_alpha' - G_beta h_beta') a = rhs + G_alpha n_alpha.g_w + G_beta n_beta.g_w by the
Woodbury identity with the inverse M it already has.
"""
import math

import numpy as np

from ..compiled import compiled
from .aerodynamics import (MIN_AIRSPEED_MPS, air_angles, canopy_axis_rates, canopy_moment_to_body, lift_direction,
                           separated_blend, stall_angle, wind_axes_force)
from .rotation import add, cross, dot, matvec_into, scale


@compiled
def moment_reference_from_cg(aero, r_canopy_from_cg_m):
    """c.g. -> quarter chord [m], FRD: the canopy centre plus the offset along the chord, whose body
    direction is T(mu)' e_x = (cos mu, 0, -sin mu)."""
    d = aero.quarter_chord_ahead_of_centre_m
    mu = aero.rigging_angle_rad
    return r_canopy_from_cg_m + np.array([d * math.cos(mu), 0.0, -d * math.sin(mu)])


@compiled
def angle_rate_rows(v_ref):
    """(n_alpha, n_beta), arrays (3,): alpha_dot = n_alpha . dv/dt, beta_dot = n_beta . dv/dt of the
    body components of an air velocity v_ref (module docstring)."""
    u, v, w = v_ref[0], v_ref[1], v_ref[2]
    uw2 = u * u + w * w
    if uw2 < MIN_AIRSPEED_MPS * MIN_AIRSPEED_MPS:
        return np.zeros(3), np.zeros(3)
    uw = math.sqrt(uw2)
    speed2 = uw2 + v * v
    return (np.array([-w / uw2, 0.0, u / uw2]),
            np.array([-u * v, uw2, -v * w]) / (speed2 * uw))


@compiled
def attached_lift_drag(aero, alpha, q_hat, edges_sum):
    """(CL, CD) of the attached flow, eq. (1)'s longitudinal rows (module docstring)."""
    return (aero.CL0 + aero.CL_alpha * alpha + aero.CL_q * q_hat + aero.CL_delta * edges_sum,
            aero.CD0 + aero.CD_alpha * alpha + aero.CD_alpha2 * alpha * alpha + aero.CD_delta * edges_sum)


@compiled
def derivative_canopy_loads(aero, r_canopy_from_cg_m, v_air_cg_frd, omega_frd, rho_kgpm3, delta_s, delta_a, sigma):
    """(force [N], moment [N m]) about the c.g. with the angle rates at zero, FRD, tuples, and the rate terms:
    (g_alpha_dot, g_beta_dot) the generalized loads [force; moment] per unit alpha_dot and beta_dot
    [N s, N m s], and (n_alpha, n_beta, r_ref) to form the rates (module docstring)."""
    r_ref = moment_reference_from_cg(aero, r_canopy_from_cg_m)
    v_ref = add(v_air_cg_frd, cross(omega_frd, r_ref))
    airspeed, alpha_body, beta = air_angles(v_ref)
    g_alpha, g_beta = np.zeros(6), np.zeros(6)
    n_alpha, n_beta = angle_rate_rows(v_ref)
    if airspeed < MIN_AIRSPEED_MPS:
        return (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), g_alpha, g_beta, n_alpha, n_beta, r_ref
    alpha = alpha_body + aero.rigging_angle_rad
    b, c = aero.span_m, aero.chord_m
    p, q, r = canopy_axis_rates(aero.rigging_angle_rad, omega_frd)
    p_hat, q_hat, r_hat = p * b / (2.0 * airspeed), q * c / (2.0 * airspeed), r * b / (2.0 * airspeed)
    edges_sum = 2.0 * delta_s * aero.trailing_edge_deflection_full_rad
    edges_difference = -delta_a * aero.trailing_edge_deflection_full_rad
    cl, cd = attached_lift_drag(aero, alpha, q_hat, edges_sum)
    cm = aero.Cm0 + aero.Cm_alpha * alpha + aero.Cm_q * q_hat + aero.Cm_delta * edges_sum
    if sigma != 0.0:  # as aerodynamics.canopy_loads: the blend at sigma 0 is the attached flow
        alpha_stall = stall_angle(aero.alpha_stall_rad, aero.alpha_stall_drop_full_brake_rad, delta_s)
        cl_stall, cd_stall = attached_lift_drag(aero, alpha_stall, q_hat, edges_sum)
        cl, cd, cm = separated_blend(aero, alpha, delta_s, sigma, (cl, cd, cm), (alpha_stall, cl_stall, cd_stall))
    cy = aero.CY_beta * beta + aero.CY_p * p_hat + aero.CY_r * r_hat + aero.CY_delta * edges_difference
    cl_roll = aero.Cl_beta * beta + aero.Cl_p * p_hat + aero.Cl_r * r_hat + aero.Cl_delta * edges_difference
    cn = aero.Cn_beta * beta + aero.Cn_p * p_hat + aero.Cn_r * r_hat + aero.Cn_delta * edges_difference
    q_s = 0.5 * rho_kgpm3 * airspeed * airspeed * aero.area_m2
    force = wind_axes_force(v_ref, airspeed, q_s, cl, cd, cy)
    moment = canopy_moment_to_body(aero.rigging_angle_rad, q_s * b * cl_roll, q_s * c * cm, q_s * b * cn)

    # Per unit alpha_dot: lift and pitching moment of the attached flow, q S C (c / 2V).
    attached = 1.0 - sigma
    per_alpha_dot = attached * q_s * c / (2.0 * airspeed)
    f_alpha = scale(per_alpha_dot * aero.CL_alpha_dot, lift_direction(v_ref))
    m_alpha = canopy_moment_to_body(aero.rigging_angle_rad, 0.0, per_alpha_dot * c * aero.Cm_alpha_dot, 0.0)
    g_alpha[:3] = f_alpha
    g_alpha[3:] = add(m_alpha, cross(r_ref, f_alpha))
    # Per unit beta_dot: side force, roll and yaw, q S C (b / 2V).
    per_beta_dot = q_s * b / (2.0 * airspeed)
    f_beta = (0.0, per_beta_dot * aero.CY_beta_dot, 0.0)
    m_beta = canopy_moment_to_body(aero.rigging_angle_rad, per_beta_dot * b * aero.Cl_beta_dot, 0.0,
                                   per_beta_dot * b * aero.Cn_beta_dot)
    g_beta[:3] = f_beta
    g_beta[3:] = add(m_beta, cross(r_ref, f_beta))
    return force, add(moment, cross(r_ref, force)), g_alpha, g_beta, n_alpha, n_beta, r_ref


@compiled
def solve_with_angle_rates(mass_matrix_inverse, rhs, g_alpha, g_beta, h_alpha, h_beta):
    """a of (M - g_alpha h_alpha' - g_beta h_beta') a = rhs by the Woodbury identity, from M^-1."""
    n = rhs.shape[0]
    y, z_alpha, z_beta = np.empty(n), np.empty(n), np.empty(n)
    matvec_into(y, 0, mass_matrix_inverse, rhs)
    matvec_into(z_alpha, 0, mass_matrix_inverse, g_alpha)
    matvec_into(z_beta, 0, mass_matrix_inverse, g_beta)
    # (I - V' Z) t = V' y with V = [h_alpha h_beta], Z = [z_alpha z_beta]; then a = y + Z t
    a11, a12 = 1.0 - dot(h_alpha, z_alpha), -dot(h_alpha, z_beta)
    a21, a22 = -dot(h_beta, z_alpha), 1.0 - dot(h_beta, z_beta)
    b1, b2 = dot(h_alpha, y), dot(h_beta, y)
    determinant = a11 * a22 - a12 * a21
    t1 = (b1 * a22 - a12 * b2) / determinant
    t2 = (a11 * b2 - a21 * b1) / determinant
    return y + t1 * z_alpha + t2 * z_beta


@compiled
def angle_rate_row(n, r_ref):
    """h (6,) with rate = h . [dv/dt, domega/dt] (+ n . g_w): [n, r_ref x n]."""
    h = np.empty(6)
    h[:3] = n
    h[3:] = cross(r_ref, n)
    return h
