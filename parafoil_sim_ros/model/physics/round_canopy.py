"""A round (axisymmetric) canopy steered by its risers: aerodynamic loads and apparent mass.

The canopy's symmetry axis is body z with the apex up (-z), as a round canopy hangs over its
payload. Its loads follow the total angle of attack alpha_t between that axis and the canopy's
motion through the air (Knacke 1992, Parachute Recovery Systems Design Manual, ch. 5; Dobrokhodov,
Yakimenko & Junge 2003, J. Aircraft 40(3)). With a the apex direction, v the canopy centre's
velocity through the air, v_ax = -v.a its speed mouth first and v_perp = v + v_ax a its motion
across the axis, on the nominal area S0 = pi D0^2 / 4::

    F = 1/2 rho S0 [ CT0 v_ax |v_ax| a  -  (CN_alpha v_ax + CN_crossflow |v_perp|) v_perp ]

The first term is the tangential force (CT = CT0 cos^2 alpha_t, the drag of a canopy descending
mouth first, reversed when it moves apex first); the second the normal force, CN_alpha sin alpha_t
cos alpha_t plus the crossflow drag CN_crossflow sin^2 alpha_t of a canopy moving sideways (Hoerner
1965, ch. 3). CN_alpha > 0 turns a canopy hung over its payload into the wind; CN_alpha < 0 pushes it
away at small alpha_t, with the stable angle atan(-CN_alpha / CN_crossflow) where the normal force
changes sign: a flat-circular canopy's moment curve, unstable at zero (Knacke 1992, ch. 5).
Both act at the canopy centre; rotation about a lateral axis is damped by
M = 1/4 rho S0 D0^2 |v| Cm_q omega_lateral (Cm_q times q S0 D0 (omega D0 / 2V)).

Riser control (Stein, Tezduyar et al. 2004: a G-12 glides toward the side whose two risers are
retracted). A retracted riser pair pulls its half of the skirt down, which tilts the canopy's axis
toward that side by riser_tilt_full_rad at full retraction: a = (0, sin e, -cos e) with
e = riser_tilt_full_rad delta_a, delta_a = right - left (toggles.py). The tangential force then leans
toward the retracted side, the canopy moves off over the payload, the system pitches toward that
side and a glide builds as the rigid body and its pendulum respond; how far it goes follows from
the normal-force slope. Both toggles pulled shorten all four risers alike and leave the shape,
so delta_s does nothing.

Apparent mass (mass_properties.py adds it at the canopy centre, in these axes): a round canopy of
projected radius R = Dp / 2 moving along its axis carries the added mass of a disc broadside,
(8/3) rho R^3, and turning about a diameter the disc's (16/45) rho R^5 (Lamb, Hydrodynamics, 1932,
art. 108); across its axis the cup carries half the added mass of a sphere of radius R, (pi/3) rho
R^3 (Lamb art. 92); about its own axis nothing (ideal flow). The air inside the canopy (the file's
enclosed_air_volume_m3) moves with it as a solid hemisphere of that volume would.
"""
import math

import numpy as np

from ..compiled import compiled
from .aerodynamics import MIN_AIRSPEED_MPS
from .rotation import add, cross, scale, sub


def apparent_mass_per_rho(projected_diameter_m):
    """(A, B, C) [m^3], (I_A, I_B, I_C) [m^5] per unit density, body axes (module docstring)."""
    radius = 0.5 * projected_diameter_m
    across = math.pi / 3.0 * radius ** 3
    rotation = 16.0 / 45.0 * radius ** 5
    return np.array([across, across, 8.0 / 3.0 * radius ** 3]), np.array([rotation, rotation, 0.0])


def enclosed_air_per_rho(projected_diameter_m, volume_m3):
    """Mass [m^3] and inertia about the canopy centre [m^5] of the air inside, per unit density:
    a solid hemisphere of radius Dp / 2 about its centroid (83/320 V R^2 across, 2/5 V R^2 axial)."""
    radius = 0.5 * projected_diameter_m
    across = 83.0 / 320.0 * volume_m3 * radius ** 2
    return np.full(3, float(volume_m3)), np.array([across, across, 0.4 * volume_m3 * radius ** 2])


@compiled
def apex_direction(riser_tilt_full_rad, delta_a):
    """Unit vector a of the canopy's axis toward the apex, FRD (module docstring), a tuple."""
    tilt = riser_tilt_full_rad * delta_a
    return (0.0, math.sin(tilt), -math.cos(tilt))


@compiled
def round_canopy_loads(aero, r_canopy_from_cg_m, v_air_cg_frd, omega_frd, rho_kgpm3, delta_a):
    """Round canopy force [N] and moment [N m] about the c.g., FRD, tuples (module docstring).

    v_air_cg_frd : array (3,), c.g. velocity relative to the air at the canopy [m/s]
    omega_frd : array (3,), body rate relative to the air [rad/s]
    """
    v = add(v_air_cg_frd, cross(omega_frd, r_canopy_from_cg_m))
    speed = math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])
    if speed < MIN_AIRSPEED_MPS:
        return (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)
    apex = apex_direction(aero.riser_tilt_full_rad, delta_a)
    v_axial = -(v[0] * apex[0] + v[1] * apex[1] + v[2] * apex[2])
    v_across = add(v, scale(v_axial, apex))
    across_speed = math.sqrt(v_across[0] ** 2 + v_across[1] ** 2 + v_across[2] ** 2)
    half_rho_s = 0.5 * rho_kgpm3 * aero.area_m2
    force = scale(half_rho_s, sub(scale(aero.CT0 * v_axial * abs(v_axial), apex),
                                  scale(aero.CN_alpha * v_axial + aero.CN_crossflow * across_speed, v_across)))
    omega_along = omega_frd[0] * apex[0] + omega_frd[1] * apex[1] + omega_frd[2] * apex[2]
    damping = 0.25 * rho_kgpm3 * aero.area_m2 * aero.nominal_diameter_m ** 2 * speed * aero.Cm_q
    moment = scale(damping, sub(omega_frd, scale(omega_along, apex)))
    return force, add(moment, cross(r_canopy_from_cg_m, force))
