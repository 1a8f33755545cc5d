"""Aerodynamic forces and moments of the canopy and the payload, about the system c.g., FRD.

Canopy (Lingard 1995 style, as used by Gunasinghe et al. 2017 and the coefficient sets of
docs/model.md section 4)::

    alpha_c = alpha + mu + dmu delta_s         (mu: rigging angle, body x to canopy chord;
                                                dmu: brake_incidence_full_rad)
    CL = CL0 + CL_alpha alpha_c + CL_delta_s delta_s
    CD = CD0 + CD_alpha alpha_c + CD_alpha2 alpha_c^2 + CD_delta_s delta_s
    CY = CY_beta beta
    Cl = Cl_beta beta + Cl_p p b/2V + Cl_r r b/2V + Cl_delta_a delta_a      (times q S b)
    Cm = Cm0 + Cm_alpha alpha_c + Cm_q q c/2V + Cm_delta_s delta_s         (times q S c)
    Cn = Cn_beta beta + Cn_p p b/2V + Cn_r r b/2V + Cn_delta_a delta_a      (times q S b)

Lift is normal to the canopy's air-relative velocity in the body x-z plane, drag opposite to it,
side force along body y. The moment coefficients are the canopy's, in canopy axes (x along the
chord, pitched nose-up by mu from body x): the rates enter as omega_c = T(mu) omega and the
moment returns to body axes as T(mu)^T M_c (mass_properties.body_to_canopy); at mu = 0, T = 1.
The canopy's angles come from the air velocity at the canopy's own aerodynamic centre (c.g.
velocity + omega x r), so the pendulum motion of a canopy several metres above the c.g. changes
its angle of attack, as it does on a real canopy; the rotary derivatives then stand for the
canopy's own damping about its centre.

Brake incidence: pulling the brakes pulls the trailing edge down and turns the chord nose-up against
the lines, and a canopy hung far above its c.g. trims at an angle its rigging sets (Lingard 1995), so
the brakes raise the trim angle by about dmu delta_s; the moment axes keep mu (docs/model.md section 4).

Stall (beyond the seed, which has none). The flow separates when the canopy's angle of attack
passes the attached-flow limit, lowered by the brakes as a flap lowers a wing's
(Abbott & von Doenhoff 1959, ch. 8; seed 001: closed-inlet wings stall sharply at 16-17 deg):
    alpha_stall(delta_s) = alpha_stall - alpha_stall_drop_full_brake delta_s
and reattaches only below alpha_stall(delta_s) - reattachment_hysteresis (the hysteresis seed 001
reports). The separated fraction sigma follows its target (1 separated, 0 attached) as a first-order
lag with a time constant of n chord transit times c/V, the relaxation form of Goman & Khrabrov
(1994, J. Aircraft 31(5)); separation and reattachment have their own n. It is a state of the
flow, advanced once a step by the stepper (advance_stall) and held over the step. sigma blends the
attached polar into the separated one of Viterna & Corrigan (1982, "Fixed pitch rotor performance
of large horizontal axis wind turbines", NASA CP-2230), the post-stall extrapolation of wind-turbine
codes::

    CD = CD_max sin^2(alpha_c) + B2 cos(alpha_c)
    CL = CD_max sin(alpha_c) cos(alpha_c) + A2 cos^2(alpha_c) / sin(alpha_c)

whose first terms are a plate's normal force CD_max sin(alpha_c), and whose A2, B2 meet the attached
polar at alpha_stall(delta_s). CD_max = CD_post_stall + CD_post_stall_delta_s delta_s is the
broadside drag (more with the trailing edge pulled down). A plate's force is normal to it, so the
separated canopy hangs over its jumper with no pendulum moment of its own and the pitching moment
Cm_post_stall + Cm_post_stall_delta_s delta_s decides: a canopy held in the stall stays there, and
when the toggles come up the released trailing edge pitches it forward, which lowers alpha until
the flow reattaches (the recovery a trainer teaches).

Payload: a bluff body, drag only, F = -1/2 rho CD S |v| v at the payload's own velocity.
"""
import math
from typing import NamedTuple

from ..compiled import compiled
from .rotation import add, cross, scale

# Below this airspeed no aerodynamic force is formed: angles are undefined at zero airspeed.
MIN_AIRSPEED_MPS = 1e-6
# The stall lag's c / V is taken at no less than this airspeed, so it stays finite at rest.
MIN_STALL_AIRSPEED_MPS = 0.5


# Which loads a canopy's AeroParameters (files/canopy.py) select (equations_of_motion.py).
RAM_AIR, ROUND, DERIVATIVES = 0, 1, 2
FORMS = {"ram_air": RAM_AIR, "round": ROUND, "stability_derivatives": DERIVATIVES}


class StallState(NamedTuple):
    """The canopy's flow: separated (the hysteresis branch it is on) and the separated fraction."""

    separated: bool
    fraction: float


ATTACHED = StallState(False, 0.0)


def stall_law(aero):
    """A canopy's stall (its AeroParameters' stall fields) as stall_step takes it, a tuple of floats."""
    return (aero.alpha_stall_rad, aero.alpha_stall_drop_full_brake_rad, aero.reattachment_hysteresis_rad,
            aero.separation_lag_chords, aero.reattachment_lag_chords)


@compiled
def stall_angle(alpha_stall_rad, drop_full_brake_rad, delta_s):
    """alpha_stall(delta_s) [rad], the canopy angle where the attached flow separates (module docstring)."""
    return alpha_stall_rad - drop_full_brake_rad * delta_s


@compiled
def stall_step(law, separated, fraction, alpha_c_rad, delta_s, airspeed_mps, chord_m, dt_s):
    """(separated, separated fraction) after dt_s at canopy angle of attack alpha_c_rad (module
    docstring), from (separated, fraction) now; law is stall_law's."""
    alpha_stall_rad, drop_full_brake_rad, hysteresis_rad, separation_lag_chords, reattachment_lag_chords = law
    alpha_stall = stall_angle(alpha_stall_rad, drop_full_brake_rad, delta_s)
    if alpha_c_rad > alpha_stall:
        separated = True
    elif alpha_c_rad < alpha_stall - hysteresis_rad:
        separated = False
    lag_chords = separation_lag_chords if separated else reattachment_lag_chords
    time_constant_s = lag_chords * chord_m / max(airspeed_mps, MIN_STALL_AIRSPEED_MPS)
    target = 1.0 if separated else 0.0
    return separated, target + (fraction - target) * math.exp(-dt_s / time_constant_s)


def advance_stall(aero, state, alpha_c_rad, delta_s, airspeed_mps, chord_m, dt_s):
    """StallState after dt_s (stall_step) of a canopy with AeroParameters aero."""
    return StallState(*stall_step(stall_law(aero), state.separated, state.fraction, alpha_c_rad, delta_s,
                                  airspeed_mps, chord_m, dt_s))


@compiled
def air_angles(v_air_frd):
    """(airspeed [m/s], alpha [rad], beta [rad]) of an air-relative velocity in body axes."""
    u, v, w = v_air_frd[0], v_air_frd[1], v_air_frd[2]
    airspeed = math.sqrt(u * u + v * v + w * w)
    if airspeed < MIN_AIRSPEED_MPS:
        return airspeed, 0.0, 0.0
    return airspeed, math.atan2(w, u), math.asin(max(-1.0, min(1.0, v / airspeed)))


@compiled
def canopy_angle_of_attack(aero, alpha_rad, delta_s):
    """The canopy chord's angle of attack alpha_c [rad] at body angle alpha_rad: the rigging angle mu
    plus the brakes' incidence (module docstring), mu + brake_incidence_full_rad delta_s."""
    return alpha_rad + aero.rigging_angle_rad + aero.brake_incidence_full_rad * delta_s


@compiled
def canopy_air_velocity(r_canopy_from_cg_m, v_air_cg_frd, omega_frd):
    """Air-relative velocity of the canopy's aerodynamic centre (its angles drive the polar and the
    stall), a tuple."""
    return add(v_air_cg_frd, cross(omega_frd, r_canopy_from_cg_m))


@compiled
def separated_polar(cd_max, alpha_c, alpha_stall, cl_stall, cd_stall):
    """(CL, CD) of the separated flow at canopy angle alpha_c, Viterna & Corrigan (1982): the plate's
    normal force cd_max sin(alpha) plus the terms (A2, B2) that meet the attached polar's (cl_stall,
    cd_stall) at the stall angle. Below the stall angle it holds the stall angle's values; past
    90 deg (the canopy flown backwards) only the normal force remains."""
    a = max(abs(alpha_c), alpha_stall)
    sin_a, cos_a = math.sin(a), math.cos(a)
    sin_s, cos_s = math.sin(alpha_stall), math.cos(alpha_stall)
    a2 = (cl_stall - cd_max * sin_s * cos_s) * sin_s / (cos_s * cos_s)
    b2 = (cd_stall - cd_max * sin_s * sin_s) / cos_s
    forward = max(cos_a, 0.0)
    return (math.copysign(cd_max * sin_a * cos_a + a2 * forward * forward / sin_a, alpha_c),
            cd_max * sin_a * sin_a + b2 * forward)


@compiled
def separated_blend(aero, alpha_c, delta_s, sigma, attached, at_stall):
    """(CL, CD, Cm) of the attached polar blended by the separated fraction sigma into the separated
    flow's (module docstring). attached is the attached polar's (CL, CD, Cm) at alpha_c, at_stall
    (alpha_stall(delta_s), CL, CD) the attached polar at the stall angle."""
    cl_attached, cd_attached, cm_attached = attached
    alpha_stall, cl_stall, cd_stall = at_stall
    cl_separated, cd_separated = separated_polar(aero.CD_post_stall + aero.CD_post_stall_delta_s * delta_s,
                                                 alpha_c, alpha_stall, cl_stall, cd_stall)
    return ((1.0 - sigma) * cl_attached + sigma * cl_separated,
            (1.0 - sigma) * cd_attached + sigma * cd_separated,
            (1.0 - sigma) * cm_attached + sigma * (aero.Cm_post_stall + aero.Cm_post_stall_delta_s * delta_s))


@compiled
def lift_drag(aero, alpha_c, delta_s):
    """(CL, CD) of the attached Lingard polar (module docstring) at canopy angle alpha_c."""
    return (aero.CL0 + aero.CL_alpha * alpha_c + aero.CL_delta_s * delta_s,
            aero.CD0 + aero.CD_alpha * alpha_c + aero.CD_alpha2 * alpha_c ** 2 + aero.CD_delta_s * delta_s)


@compiled
def lift_direction(v_canopy):
    """Unit lift direction, normal to the air velocity in the body x-z plane (zero when edge-on), a tuple."""
    u, w = v_canopy[0], v_canopy[2]
    uw = math.hypot(u, w)
    if uw <= MIN_AIRSPEED_MPS:
        return (0.0, 0.0, 0.0)
    return (w / uw, 0.0, -u / uw)


@compiled
def wind_axes_force(v_canopy, airspeed, q_s, cl, cd, cy):
    """Force [N], FRD: lift q_s CL normal to the air velocity in the body x-z plane, drag q_s CD
    opposite to it, side force q_s CY along body y (a tuple)."""
    drag, lift = scale(-(q_s * cd / airspeed), v_canopy), scale(q_s * cl, lift_direction(v_canopy))
    return (drag[0] + lift[0], drag[1] + lift[1] + q_s * cy, drag[2] + lift[2])


@compiled
def canopy_axis_rates(rigging_angle_rad, omega_frd):
    """(p, q, r) [rad/s] in canopy axes, T(mu) omega."""
    cos_mu, sin_mu = math.cos(rigging_angle_rad), math.sin(rigging_angle_rad)
    return (cos_mu * omega_frd[0] - sin_mu * omega_frd[2], omega_frd[1],
            sin_mu * omega_frd[0] + cos_mu * omega_frd[2])


@compiled
def canopy_moment_to_body(rigging_angle_rad, roll, pitch, yaw):
    """T(mu)^T of a canopy-axis moment (roll, pitch, yaw) [N m]: its body components, a tuple."""
    cos_mu, sin_mu = math.cos(rigging_angle_rad), math.sin(rigging_angle_rad)
    return (cos_mu * roll + sin_mu * yaw, pitch, -sin_mu * roll + cos_mu * yaw)


@compiled
def canopy_loads(aero, r_canopy_from_cg_m, v_air_cg_frd, omega_frd, rho_kgpm3, delta_s, delta_a, sigma):
    """Canopy force [N] and moment [N m] about the c.g., FRD, tuples.

    v_air_cg_frd : array (3,), c.g. velocity relative to the air at the canopy [m/s]
    omega_frd : array (3,), body rate relative to the air [rad/s]
    sigma : separated fraction of the flow (StallState.fraction)
    """
    v_canopy = canopy_air_velocity(r_canopy_from_cg_m, v_air_cg_frd, omega_frd)
    airspeed, alpha, beta = air_angles(v_canopy)
    if airspeed < MIN_AIRSPEED_MPS:
        return (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)
    alpha_c = canopy_angle_of_attack(aero, alpha, delta_s)
    cl, cd = lift_drag(aero, alpha_c, delta_s)
    cm = aero.Cm0 + aero.Cm_alpha * alpha_c + aero.Cm_delta_s * delta_s
    if sigma != 0.0:  # attached flow alone is the blend at sigma 0, without the separated polar's trigonometry
        alpha_stall = stall_angle(aero.alpha_stall_rad, aero.alpha_stall_drop_full_brake_rad, delta_s)
        cl_stall, cd_stall = lift_drag(aero, alpha_stall, delta_s)
        cl, cd, cm = separated_blend(aero, alpha_c, delta_s, sigma, (cl, cd, cm), (alpha_stall, cl_stall, cd_stall))
    q_s = 0.5 * rho_kgpm3 * airspeed * airspeed * aero.area_m2
    force = wind_axes_force(v_canopy, airspeed, q_s, cl, cd, aero.CY_beta * beta)

    b, c = aero.span_m, aero.chord_m
    p, q, r = canopy_axis_rates(aero.rigging_angle_rad, omega_frd)
    # Rate terms: q S b C_p (p b / 2V) = 1/2 rho S b^2 V C_p p / 2, finite as V -> 0.
    rate_scale = 0.25 * rho_kgpm3 * aero.area_m2 * airspeed
    roll = (q_s * b * (aero.Cl_beta * beta + aero.Cl_delta_a * delta_a)
            + rate_scale * b * b * (aero.Cl_p * p + aero.Cl_r * r))
    pitch = q_s * c * cm + rate_scale * c * c * aero.Cm_q * q
    yaw = (q_s * b * (aero.Cn_beta * beta + aero.Cn_delta_a * delta_a)
           + rate_scale * b * b * (aero.Cn_p * p + aero.Cn_r * r))
    moment = canopy_moment_to_body(aero.rigging_angle_rad, roll, pitch, yaw)
    return force, add(moment, cross(r_canopy_from_cg_m, force))


@compiled
def payload_loads(aero, r_payload_from_cg_m, v_air_cg_frd, omega_frd, rho_kgpm3):
    """Payload drag force [N] and its moment about the c.g. [N m], FRD, tuples; v_air_cg_frd is the
    c.g. velocity relative to the air at the payload."""
    v_payload = add(v_air_cg_frd, cross(omega_frd, r_payload_from_cg_m))
    drag_scale = 0.5 * rho_kgpm3 * aero.payload_drag_coefficient * aero.payload_drag_area_m2
    force = scale(-drag_scale * math.sqrt(v_payload[0] ** 2 + v_payload[1] ** 2 + v_payload[2] ** 2), v_payload)
    return force, cross(r_payload_from_cg_m, force)
