"""Canopy files: the parameters of one canopy-and-rigging system, loaded and validated.

A canopy file is YAML with the sections below; every key carries its unit in its name, and
every vector is in the body frame (FRD: x forward, y right, z down). ``assumptions`` maps a
dotted key to the rule used to choose it, for every value that is not published; the loader
checks that each named key exists. Validation is sections.py's: unknown keys, missing keys,
non-finite or non-numeric values and the physical rules below are refused naming the key.

``canopy_type`` selects the kind of canopy and with it the geometry and aerodynamics sections:
``ram_air`` (the default, as files from before the key flew), a gliding wing with a stall section,
whose aerodynamics are the Lingard polar or, with ``aerodynamics.form: stability_derivatives``,
Ghoreyshi et al.'s eq. (1) (stability_derivatives.py); ``round``, an axisymmetric canopy steered by
retracting risers (round_canopy.py), with no stall.
"""
import math
from collections import namedtuple
from pathlib import Path
from typing import ClassVar, Literal, Optional

import numpy as np
from pydantic import PrivateAttr, field_validator, model_validator

from ..physics import froude, round_canopy
from ..physics.aerodynamics import FORMS
from ..physics.mass_properties import CanopyMass, enclosed_air_per_rho, lissaman_brown_per_rho
from .sections import FileSection, Number, Vector3, bounded, read_text, rule, validate, yaml_mapping

POSITIVE = rule(lambda v: v > 0, "must be > 0")
NON_NEGATIVE = rule(lambda v: v >= 0, "must be >= 0")
RIGGING_ANGLE = rule(lambda v: abs(v) < 0.6, "must be a few degrees, given in rad (|value| < 0.6)")
LIFT_SLOPE = rule(lambda v: v > 0, "lift slope must be > 0")
SIDE_FORCE_SLOPE = rule(lambda v: v <= 0, "side force must oppose sideslip (<= 0, beta > 0 is wind from the right)")
ROLL_DAMPING = rule(lambda v: v < 0, "roll damping must be < 0")
PITCH_DAMPING = rule(lambda v: v < 0, "pitch damping must be < 0")
YAW_DAMPING = rule(lambda v: v < 0, "yaw damping must be < 0")


class CanopyFileError(ValueError):
    """A canopy file that cannot be used; the message names the file and the key."""


class Geometry(FileSection):
    area_m2: POSITIVE
    span_m: POSITIVE
    chord_m: POSITIVE
    thickness_m: POSITIVE
    arc_height_m: NON_NEGATIVE
    rigging_angle_rad: RIGGING_ANGLE

    @model_validator(mode="after")
    def _a_wing_thinner_than_its_chord(self):
        # Lissaman & Brown's apparent masses (mass_properties) hold for t/c < 1 (their 1 - (t/c)^2 terms)
        if self.thickness_m >= self.chord_m:
            raise ValueError(f"thickness_m ({self.thickness_m:g}) must be less than chord_m ({self.chord_m:g})")
        return self


class RoundGeometry(FileSection):
    """An axisymmetric canopy: its symmetry axis is body z, the apex up (-z)."""

    nominal_diameter_m: POSITIVE          # D0, of the flat canopy: reference area S0 = pi D0^2 / 4
    projected_diameter_m: POSITIVE        # Dp, of the inflated canopy's mouth

    @property
    def area_m2(self):
        return math.pi * self.nominal_diameter_m ** 2 / 4.0

    @property
    def span_m(self):
        """The lateral extent, Dp (the turbulence's rotational gusts and the markers scale on it)."""
        return self.projected_diameter_m

    @property
    def rigging_angle_rad(self):
        """0: the canopy's axes are the body's."""
        return 0.0

    @model_validator(mode="after")
    def _inflated_smaller_than_flat(self):
        if self.projected_diameter_m >= self.nominal_diameter_m:
            raise ValueError("projected_diameter_m must be less than nominal_diameter_m (an inflated canopy "
                             "is smaller than its flat cloth)")
        return self


def symmetric_positive_semidefinite(rows):
    """A 3x3 inertia as given, or ValueError: symmetric with no negative principal moment."""
    inertia = np.array(rows, dtype=float)
    if inertia.shape != (3, 3):
        raise ValueError("must be a 3x3 matrix")
    if not np.allclose(inertia, inertia.T) or np.any(np.linalg.eigvalsh(inertia) < 0):
        raise ValueError("must be symmetric with no negative principal moment")
    return rows


class MassDistribution(FileSection):
    # 0 for a set whose source lumps the canopy into the system mass at the c.g. (set B); the
    # scenario then carries that mass and inertia as the payload's.
    canopy_mass_kg: NON_NEGATIVE
    canopy_inertia_kgm2: list[Vector3]           # 3x3 about the canopy centre, FRD
    canopy_centre_from_payload_m: Vector3        # vector payload c.g. -> canopy aerodynamic centre, FRD
    # Air inside the inflated cells (mass_properties.py); 0 for files from before the key, as they flew.
    enclosed_air_volume_m3: NON_NEGATIVE = 0.0
    # Apparent mass (A, B, C) [kg] and inertia (I_A, I_B, I_C) [kg m^2] at sea level (rho 1.225), in
    # canopy axes, for a set that publishes its own; without them, Lissaman & Brown from the geometry.
    apparent_mass_sea_level_kg: Optional[Vector3] = None
    apparent_inertia_sea_level_kgm2: Optional[Vector3] = None

    _inertia = field_validator("canopy_inertia_kgm2")(symmetric_positive_semidefinite)

    @model_validator(mode="after")
    def _published_apparent_mass_complete(self):
        given = (self.apparent_mass_sea_level_kg is None, self.apparent_inertia_sea_level_kgm2 is None)
        if given[0] != given[1]:
            raise ValueError("apparent_mass_sea_level_kg and apparent_inertia_sea_level_kgm2 go together")
        for values in (self.apparent_mass_sea_level_kg, self.apparent_inertia_sea_level_kgm2):
            if values is not None and min(values) < 0:
                raise ValueError("published apparent masses and inertias must be >= 0")
        return self


class PayloadDrag(FileSection):
    drag_area_m2: NON_NEGATIVE
    drag_coefficient: NON_NEGATIVE
    max_suspended_mass_kg: POSITIVE


class Aerodynamics(FileSection):
    """Lingard-style coefficients (per rad; roll and yaw normalised by span, pitch by chord)."""

    # Where the coefficients come from, which decides the steady apparent-mass (Munk) moment
    # (equations_of_motion.py): "steady_flow" (wind tunnel, CFD or flight-test trim) already holds
    # it; "kirchhoff_model" coefficients are meant to have the full fluid terms added, as set A's
    # own simulation does.
    coefficient_source: Literal["steady_flow", "kirchhoff_model"] = "kirchhoff_model"
    CL0: Number
    CL_alpha: LIFT_SLOPE
    CL_delta_s: Number
    CD0: POSITIVE
    CD_alpha: Number = 0.0      # linear drag term; 0 for polars without one, as files before it flew
    CD_alpha2: NON_NEGATIVE
    CD_delta_s: Number
    CY_beta: SIDE_FORCE_SLOPE
    Cl_beta: Number
    Cl_p: ROLL_DAMPING
    Cl_r: Number
    Cl_delta_a: Number
    Cm0: Number
    Cm_alpha: Number
    Cm_q: PITCH_DAMPING
    # Brake (trailing-edge) pitching moment per unit delta_s. Defaults to 0, as files (and recorded
    # runs) from before it existed flew, so they still re-simulate exactly.
    Cm_delta_s: Number = 0.0
    # The brakes pull the trailing edge down and turn the chord nose-up against the lines: the canopy's
    # angle of attack rises by this much at full brakes (aerodynamics.canopy_angle_of_attack). 0, as
    # files from before it flew.
    brake_incidence_full_rad: bounded(ge=0.0, lt=0.6) = 0.0
    Cn_beta: Number
    Cn_p: Number
    Cn_r: YAW_DAMPING
    Cn_delta_a: Number


class StabilityDerivatives(FileSection):
    """Ghoreyshi et al.'s eq. (1) (seed 001): coefficients linear in the angles, their rates, the body
    rates and the trailing-edge deflections, moments about the quarter chord (stability_derivatives.py).
    Per rad; roll and yaw normalised by b, pitch by c; p, r, beta_dot by b/2V and q, alpha_dot by c/2V.
    delta is one trailing edge's deflection [rad]; the lateral derivatives are the left edge's."""

    form: Literal["stability_derivatives"]
    coefficient_source: Literal["steady_flow", "kirchhoff_model"] = "steady_flow"
    trailing_edge_deflection_full_rad: bounded(gt=0.0, lt=1.6)   # one edge, at a full toggle
    quarter_chord_ahead_of_centre_m: Number   # moment reference, along the chord from the canopy centre
    CL0: Number
    CL_alpha: LIFT_SLOPE
    CL_alpha_dot: Number = 0.0
    CL_q: Number
    CL_delta: Number
    CD0: POSITIVE
    CD_alpha: Number = 0.0
    CD_alpha2: NON_NEGATIVE = 0.0
    CD_delta: Number
    CY_beta: SIDE_FORCE_SLOPE
    CY_beta_dot: Number = 0.0
    CY_p: Number
    CY_r: Number
    CY_delta: Number
    Cl_beta: Number
    Cl_beta_dot: Number = 0.0
    Cl_p: ROLL_DAMPING
    Cl_r: Number
    Cl_delta: Number
    Cm0: Number
    Cm_alpha: Number
    Cm_alpha_dot: Number = 0.0
    Cm_q: PITCH_DAMPING
    Cm_delta: Number
    Cn_beta: Number
    Cn_beta_dot: Number = 0.0
    Cn_p: Number
    Cn_r: YAW_DAMPING
    Cn_delta: Number


class RoundAerodynamics(FileSection):
    """Round-canopy coefficients on S0 against the total angle of attack (round_canopy.py)."""

    CT0: POSITIVE                  # tangential (axial) force at zero total angle of attack
    CN_alpha: Number               # normal-force slope, per rad: > 0 turns the canopy into the wind, < 0 away
    CN_crossflow: NON_NEGATIVE     # drag of the flow across the axis (a canopy moving sideways)
    Cm_q: PITCH_DAMPING            # damping of rotation about a lateral axis, times q S0 D0 (omega D0 / 2V)
    riser_tilt_full_rad: bounded(ge=0.0, lt=0.8)   # the canopy's axis tilts this far at full retraction


class Stall(FileSection):
    """Flow separation: the attached-flow limit per brake setting, hysteresis, a lag and the
    separated flow's coefficients (aerodynamics.py, docs/model.md section 4)."""

    alpha_stall_rad: bounded(gt=0, lt=1.5)                  # canopy angle of attack where flow separates, hands up
    alpha_stall_drop_full_brake_rad: NON_NEGATIVE           # brakes lower it, like a flap
    reattachment_hysteresis_rad: NON_NEGATIVE               # flow reattaches this far below the stall angle
    separation_lag_chords: POSITIVE                         # time constants in chord transit times c / V
    reattachment_lag_chords: POSITIVE
    CD_post_stall: POSITIVE
    CD_post_stall_delta_s: NON_NEGATIVE = 0.0               # deep-stall drag of the deflected trailing edge
    Cm_post_stall: Number = 0.0                             # separated flow's pitching moment, hands up
    Cm_post_stall_delta_s: Number = 0.0                     # and its change at full brakes

    @model_validator(mode="after")
    def _stall_above_zero_at_full_brakes(self):
        if self.alpha_stall_drop_full_brake_rad >= self.alpha_stall_rad:
            raise ValueError("alpha_stall_drop_full_brake_rad must be less than alpha_stall_rad")
        return self


class Controls(FileSection):
    toggle_rate_limit_per_s: POSITIVE
    # First-order lag of a toggle behind its command (an actuator's; 0, none: a human hand)
    toggle_lag_s: NON_NEGATIVE = 0.0
    # delta_s from the toggles, as the coefficients' source defines it (toggles.py); "min", the
    # default, takes the lesser toggle.
    brake_mapping: Literal["min", "mean"] = "min"
    # The toggles' setting at which the brakes are stowed when the canopy is packed: it opens and flies
    # at this setting until each toggle is pulled to it (jump.py); none: not packed to be jumped.
    stowed_brake: Optional[bounded(gt=0.0, le=1.0)] = None


class CanopyFile(FileSection):
    """What every kind of canopy file has; the kinds add their geometry and aerodynamics."""

    name: str
    description: Optional[str] = None
    sources: Optional[list[str]] = None
    mass: MassDistribution
    payload: PayloadDrag
    controls: Controls
    assumptions: dict[str, str] = {}
    _source_text: str = PrivateAttr(default="")

    @property
    def source_text(self):
        """The file as loaded, kept so a recording can reproduce the run."""
        return self._source_text

    @model_validator(mode="after")
    def _assumptions_name_real_keys(self):
        for dotted_key in self.assumptions:
            section, _, key = dotted_key.partition(".")
            part = getattr(self, section, None) if section in type(self).model_fields else None
            if not isinstance(part, FileSection) or key not in type(part).model_fields:
                raise ValueError(f"assumptions names unknown key {dotted_key}")
        return self


class Canopy(CanopyFile):
    """A ram-air canopy (``canopy_type: ram_air``)."""

    canopy_type: Literal["ram_air"] = "ram_air"
    geometry: Geometry
    aerodynamics: Aerodynamics
    stall: Stall


class DerivativeCanopy(Canopy):
    """A ram-air canopy whose aerodynamics are stability derivatives (``aerodynamics.form:
    stability_derivatives``)."""

    aerodynamics: StabilityDerivatives

    @model_validator(mode="after")
    def _edges_follow_their_toggles(self):
        if self.controls.brake_mapping != "mean":
            raise ValueError("controls.brake_mapping must be mean for stability derivatives: each trailing "
                             "edge follows its own toggle, delta_left + delta_right = 2 delta_s")
        return self


class RoundCanopy(CanopyFile):
    """A round canopy steered by its risers (``canopy_type: round``)."""

    canopy_type: Literal["round"]
    geometry: RoundGeometry
    aerodynamics: RoundAerodynamics
    # No stall model: a round canopy's flow is separated by design.
    stall: ClassVar[None] = None


CANOPY_TYPES = {"ram_air": Canopy, "stability_derivatives": DerivativeCanopy, "round": RoundCanopy}


def parse_canopy(text, path="<canopy>", base_dir=None):
    """Build a Canopy or RoundCanopy from YAML text; raise CanopyFileError naming the offending key.

    A Froude-scaled file (froude.py) finds its model relative to base_dir.
    """
    raw = yaml_mapping(text, path, CanopyFileError)
    if "froude" in raw:
        raw, text = _froude_expanded(raw, path, base_dir)
    kind = raw.get("canopy_type", "ram_air")
    if kind not in CANOPY_TYPES:
        raise CanopyFileError(f"{path}: canopy_type: must be one of {sorted(CANOPY_TYPES)}, got {kind!r}")
    aerodynamics = raw.get("aerodynamics")
    if kind == "ram_air" and isinstance(aerodynamics, dict) and "form" in aerodynamics:
        if aerodynamics["form"] != "stability_derivatives":
            raise CanopyFileError(f"{path}: aerodynamics.form: must be stability_derivatives (or absent, "
                                  f"the Lingard polar), got {aerodynamics['form']!r}")
        kind = "stability_derivatives"
    canopy = validate(CANOPY_TYPES[kind], raw, path, CanopyFileError)
    canopy._source_text = text
    return canopy


def _froude_expanded(raw, path, base_dir):
    def read_model(name):
        if base_dir is None:
            raise ValueError("froude.model: a scaled file is read from a file, its model relative to it")
        model_path = Path(base_dir) / str(name)
        return yaml_mapping(read_text(model_path, "canopy file", CanopyFileError), str(model_path), CanopyFileError)

    try:
        return froude.expand(raw, read_model)
    except CanopyFileError:
        raise
    except ValueError as error:
        raise CanopyFileError(f"{path}: {error}") from None


def load_canopy(path):
    """Read and validate a canopy file."""
    path = Path(path)
    return parse_canopy(read_text(path, "canopy file", CanopyFileError), str(path), path.parent)


# The canopy file's aerodynamic values as the physics takes them, flattened into one namedtuple for the
# compiled derivative: the geometry it needs, every coefficient of every canopy type under its own name
# (a type's absent ones are 0), the stall and the payload drag. Built from the file sections' fields,
# so a coefficient is named in one place; `form` says which loads apply (physics/aerodynamics.FORMS).
GEOMETRY_FIELDS = ("area_m2", "span_m", "chord_m", "rigging_angle_rad", "nominal_diameter_m")
STALL_FIELDS = {"alpha_stall_rad": "alpha_stall_rad",
                "alpha_stall_drop_full_brake_rad": "alpha_stall_drop_full_brake_rad",
                "CD_post_stall": "CD_post_stall", "CD_post_stall_delta_s": "CD_post_stall_delta_s",
                "Cm_post_stall": "Cm_post_stall", "Cm_post_stall_delta_s": "Cm_post_stall_delta_s",
                "reattachment_hysteresis_rad": "reattachment_hysteresis_rad",
                "separation_lag_chords": "separation_lag_chords", "reattachment_lag_chords": "reattachment_lag_chords"}
PAYLOAD_FIELDS = {"payload_drag_area_m2": "drag_area_m2", "payload_drag_coefficient": "drag_coefficient"}
COEFFICIENTS = tuple(dict.fromkeys(name for section in (Aerodynamics, StabilityDerivatives, RoundAerodynamics)
                                   for name in section.model_fields if name not in ("coefficient_source", "form")))
AeroParameters = namedtuple("AeroParameters", ["form", *GEOMETRY_FIELDS, *COEFFICIENTS,
                                               "coefficients_hold_steady_munk_moment", *STALL_FIELDS, *PAYLOAD_FIELDS])


def aero_parameters(canopy):
    """AeroParameters of a loaded canopy file (any canopy_type)."""
    values = {name: float(getattr(canopy.geometry, name, 0.0)) for name in GEOMETRY_FIELDS}
    values.update({name: float(getattr(canopy.aerodynamics, name, 0.0)) for name in COEFFICIENTS})
    values["form"] = FORMS[getattr(canopy.aerodynamics, "form", canopy.canopy_type)]
    # A round canopy's coefficients come from steady descent and wind tunnels: steady flow.
    values["coefficients_hold_steady_munk_moment"] = (
        getattr(canopy.aerodynamics, "coefficient_source", "steady_flow") == "steady_flow")
    values.update({name: float(getattr(canopy.stall, key, 0.0)) for name, key in STALL_FIELDS.items()})
    values.update({name: float(getattr(canopy.payload, key)) for name, key in PAYLOAD_FIELDS.items()})
    return AeroParameters(**values)


# Published apparent masses and inertias are given at sea level; the model takes them per unit density.
SEA_LEVEL_RHO_KGPM3 = 1.225


def mass_parameters(canopy):
    """CanopyMass of a loaded canopy file: its mass section, and the air it moves: the file's
    published apparent masses when it has them, else Lissaman & Brown's for a ram-air wing and
    round_canopy's for a round canopy; the enclosed air of either kind's shape."""
    mass, geometry, is_round = canopy.mass, canopy.geometry, canopy.canopy_type == "round"
    if mass.apparent_mass_sea_level_kg is not None:
        apparent = (np.array(mass.apparent_mass_sea_level_kg) / SEA_LEVEL_RHO_KGPM3,
                    np.array(mass.apparent_inertia_sea_level_kgm2) / SEA_LEVEL_RHO_KGPM3)
    elif is_round:
        apparent = round_canopy.apparent_mass_per_rho(geometry.projected_diameter_m)
    else:
        apparent = lissaman_brown_per_rho(geometry.span_m, geometry.chord_m, geometry.thickness_m,
                                          geometry.arc_height_m)
    volume_m3 = mass.enclosed_air_volume_m3
    enclosed = (round_canopy.enclosed_air_per_rho(geometry.projected_diameter_m, volume_m3) if is_round else
                enclosed_air_per_rho(geometry.span_m, geometry.chord_m, geometry.thickness_m, volume_m3))
    return CanopyMass(mass.canopy_mass_kg, np.array(mass.canopy_centre_from_payload_m),
                      np.array(mass.canopy_inertia_kgm2), *apparent, *enclosed, geometry.rigging_angle_rad)
