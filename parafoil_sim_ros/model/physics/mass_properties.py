"""Rigid mass properties and the air that moves with the canopy-payload system.

The system is one rigid body (seed assumption). Its reference point is the c.g. of the solid
masses; every vector here is in body axes FRD, measured from that c.g. Two kinds of air move with
the canopy and both act at its centre, so they enter the equations of motion in one place
(equations_of_motion.py) as the fluid mass and inertia:
- the apparent mass of the surrounding air (Lissaman & Brown 1993), and
- the air enclosed in the inflated cells: a real mass rho V that moves with the canopy, with its
  weight cancelled by buoyancy (gravity acts on the solid mass only). Being isotropic it adds no
  steady (Munk) moment, only mass and, at its offset from the c.g., inertia.
"""
import math
from typing import NamedTuple

import numpy as np



class MassProperties(NamedTuple):
    """Mass properties of canopy + payload about the system c.g.

    mass_kg : total rigid mass [kg]
    inertia_kgm2 : array (3, 3), about the c.g., FRD [kg m^2]
    r_canopy_from_cg_m : array (3,), c.g. -> canopy aerodynamic and apparent-mass centre [m]
    r_payload_from_cg_m : array (3,), c.g. -> payload c.g. [m]
    fluid_mass_per_rho_m3 : array (3, 3), apparent mass A, B, C plus the enclosed volume, per rho,
        in body axes [m^3]
    fluid_inertia_per_rho_m5 : array (3, 3), apparent inertia I_A, I_B, I_C plus the enclosed air's
        inertia about the canopy centre, per rho, in body axes [m^5]
    """

    mass_kg: float
    inertia_kgm2: np.ndarray
    r_canopy_from_cg_m: np.ndarray
    r_payload_from_cg_m: np.ndarray
    fluid_mass_per_rho_m3: np.ndarray
    fluid_inertia_per_rho_m5: np.ndarray


def point_mass_inertia(mass_kg, r_m):
    """Parallel-axis term m (|r|^2 1 - r r^T) of a point mass at r [kg m^2]."""
    r = np.asarray(r_m, dtype=float)
    return mass_kg * (np.dot(r, r) * np.eye(3) - np.outer(r, r))


def lissaman_brown_per_rho(span_m, chord_m, thickness_m, arc_height_m):
    """Apparent masses A, B, C [m^3] and inertias I_A, I_B, I_C [m^5] per unit air density.

    Lissaman & Brown 1993, AIAA-93-1236, as restated in docs/model.md section 3, with
    a* = a/b (arc height / span), t* = t/c and AR = b/c. The known bugs of public code are
    avoided: the relative values a*, t* are used where the formulas want them, a*^2 (not a^3),
    and 8/3 in floating point.
    """
    b, c, t, a = span_m, chord_m, thickness_m, arc_height_m
    a_rel, t_rel, aspect = a / b, t / c, b / c
    aspect_factor = aspect / (1.0 + aspect)
    mass = np.array([
        0.666 * (1.0 + (8.0 / 3.0) * a_rel ** 2) * t ** 2 * b,
        0.267 * (t ** 2 + 2.0 * a ** 2 * (1.0 - t_rel ** 2)) * c,
        0.785 * math.sqrt(1.0 + 2.0 * a_rel ** 2 * (1.0 - t_rel ** 2)) * aspect_factor * b * c ** 2,
    ])
    inertia = np.array([
        0.055 * aspect_factor * b ** 3 * c ** 2,
        0.0308 * aspect_factor * (1.0 + (math.pi / 6.0) * (1.0 + aspect) * aspect * a_rel ** 2 * t_rel ** 2)
        * b * c ** 4,
        0.0555 * (1.0 + 8.0 * a_rel ** 2) * t ** 2 * b ** 3,
    ])
    return mass, inertia


class CanopyMass(NamedTuple):
    """A canopy's own mass and the air it moves, as system_mass_properties takes them
    (files/canopy.py mass_parameters builds them from a canopy file).

    canopy_mass_kg : the canopy's solid mass [kg]
    canopy_centre_from_payload_m : array (3,), payload c.g. -> canopy centre, FRD [m]
    canopy_inertia_kgm2 : array (3, 3), the canopy's inertia about its own centre, FRD [kg m^2]
    apparent_mass_per_rho_m3, apparent_inertia_per_rho_m5 : arrays (3,), (A, B, C) and
        (I_A, I_B, I_C) per unit density, canopy axes (lissaman_brown_per_rho, round_canopy's, or
        a file's published values)
    enclosed_air_mass_per_rho_m3, enclosed_air_inertia_per_rho_m5 : arrays (3,), the air inside
        the canopy, per unit density, canopy axes (enclosed_air_per_rho, round_canopy's)
    rigging_angle_rad : mu, canopy axes from body axes (body_to_canopy)
    """

    canopy_mass_kg: float
    canopy_centre_from_payload_m: np.ndarray
    canopy_inertia_kgm2: np.ndarray
    apparent_mass_per_rho_m3: np.ndarray
    apparent_inertia_per_rho_m5: np.ndarray
    enclosed_air_mass_per_rho_m3: np.ndarray
    enclosed_air_inertia_per_rho_m5: np.ndarray
    rigging_angle_rad: float


def body_to_canopy(rigging_angle_rad):
    """T(mu), shape (3, 3): body FRD components to canopy axes (x along the chord, pitched nose-up
    by the rigging angle mu, so alpha_canopy = alpha + mu); v_canopy = T v_body."""
    c, s = math.cos(rigging_angle_rad), math.sin(rigging_angle_rad)
    return np.array([[c, 0.0, -s], [0.0, 1.0, 0.0], [s, 0.0, c]])


def enclosed_air_per_rho(span_m, chord_m, thickness_m, volume_m3):
    """Mass [m^3] and inertia about the canopy centre [m^5] of the enclosed air, per unit density.

    The mass acts equally along every axis; the inertia is that of a uniform cuboid span x chord x
    thickness of that mass (the inflated cells fill the canopy's planform to its thickness).
    """
    b, c, t = span_m, chord_m, thickness_m
    return (np.full(3, float(volume_m3)),
            volume_m3 / 12.0 * np.array([b * b + t * t, c * c + t * t, b * b + c * c]))


def system_mass_properties(canopy, payload_mass_kg, payload_inertia_kgm2=None):
    """Combine a canopy (CanopyMass) with a payload of the scenario's mass.

    The payload is a rigid body at the origin of the canopy's rigging vector (its inertia about its
    own c.g. defaults to zero, a point mass); the canopy is a rigid body of its inertia at
    ``canopy_centre_from_payload_m``. Parallel-axis theorem to the joint c.g.
    """
    if not (math.isfinite(payload_mass_kg) and payload_mass_kg > 0):
        raise ValueError(f"payload_mass_kg must be a finite number > 0, got {payload_mass_kg}")
    m_canopy = canopy.canopy_mass_kg
    r_canopy_from_payload = np.array(canopy.canopy_centre_from_payload_m)
    mass_kg = m_canopy + payload_mass_kg
    r_cg_from_payload = (m_canopy / mass_kg) * r_canopy_from_payload
    r_canopy = r_canopy_from_payload - r_cg_from_payload
    r_payload = -r_cg_from_payload
    payload_inertia = np.zeros((3, 3)) if payload_inertia_kgm2 is None else np.asarray(payload_inertia_kgm2, float)
    inertia = (np.array(canopy.canopy_inertia_kgm2) + point_mass_inertia(m_canopy, r_canopy)
               + payload_inertia + point_mass_inertia(payload_mass_kg, r_payload))
    # Lissaman & Brown's values and the enclosed air's cuboid are diagonal in canopy axes; in body
    # axes they are T^T diag T (as set B's own simulation rotates them, with its -12 deg rigging).
    t = body_to_canopy(canopy.rigging_angle_rad)
    fluid_mass = canopy.apparent_mass_per_rho_m3 + canopy.enclosed_air_mass_per_rho_m3
    fluid_inertia = canopy.apparent_inertia_per_rho_m5 + canopy.enclosed_air_inertia_per_rho_m5
    return MassProperties(mass_kg, inertia, r_canopy, r_payload, t.T @ np.diag(fluid_mass) @ t,
                          t.T @ np.diag(fluid_inertia) @ t)
