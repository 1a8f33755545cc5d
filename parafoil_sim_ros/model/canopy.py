"""Canopy files: the parameters of one canopy-and-rigging system, loaded and validated.

A canopy file is YAML with the sections below; every key carries its unit in its name, and
every vector is in the body frame (FRD: x forward, y right, z down). Unknown keys are refused,
so a value in the wrong unit (``rigging_angle_deg``) or a typo cannot be silently ignored.
``assumptions`` maps a dotted key to the rule used to choose it, for every value that is not
published; the loader checks that each named key exists.
"""
from dataclasses import dataclass, fields

import numpy as np

from .yaml_files import finite_number, read_text, yaml_mapping


class CanopyFileError(ValueError):
    """A canopy file that cannot be used; the message names the file and the key."""


@dataclass(frozen=True)
class Geometry:
    area_m2: float
    span_m: float
    chord_m: float
    thickness_m: float
    arc_height_m: float
    rigging_angle_rad: float


@dataclass(frozen=True)
class MassDistribution:
    canopy_mass_kg: float
    canopy_inertia_kgm2: tuple          # 3x3 about the canopy centre, FRD
    canopy_centre_from_payload_m: tuple  # vector payload c.g. -> canopy aerodynamic centre, FRD


@dataclass(frozen=True)
class PayloadDrag:
    drag_area_m2: float
    drag_coefficient: float
    max_suspended_mass_kg: float


@dataclass(frozen=True)
class Aerodynamics:
    """Lingard-style coefficients (per rad; roll and yaw normalised by span, pitch by chord)."""

    CL0: float
    CL_alpha: float
    CL_delta_s: float
    CD0: float
    CD_alpha2: float
    CD_delta_s: float
    CY_beta: float
    Cl_beta: float
    Cl_p: float
    Cl_r: float
    Cl_delta_a: float
    Cm0: float
    Cm_alpha: float
    Cm_q: float
    Cn_beta: float
    Cn_p: float
    Cn_r: float
    Cn_delta_a: float


@dataclass(frozen=True)
class Stall:
    """Stall angle, lowered by the brakes (see aerodynamics.stall_fraction)."""

    alpha_stall_rad: float
    alpha_stall_drop_full_brake_rad: float
    blend_width_rad: float
    CD_post_stall: float


@dataclass(frozen=True)
class Controls:
    toggle_rate_limit_per_s: float


@dataclass(frozen=True)
class Canopy:
    name: str
    geometry: Geometry
    mass: MassDistribution
    payload: PayloadDrag
    aerodynamics: Aerodynamics
    stall: Stall
    controls: Controls
    assumptions: dict
    source_text: str  # the file as loaded, kept so a recording can reproduce the run


SECTIONS = {
    "geometry": Geometry,
    "mass": MassDistribution,
    "payload": PayloadDrag,
    "aerodynamics": Aerodynamics,
    "stall": Stall,
    "controls": Controls,
}

# (key, test, what the test demands); checked after types, so values are numbers here.
RULES = [
    ("geometry.area_m2", lambda v: v > 0, "must be > 0"),
    ("geometry.span_m", lambda v: v > 0, "must be > 0"),
    ("geometry.chord_m", lambda v: v > 0, "must be > 0"),
    ("geometry.thickness_m", lambda v: v > 0, "must be > 0"),
    ("geometry.arc_height_m", lambda v: v >= 0, "must be >= 0"),
    ("geometry.rigging_angle_rad", lambda v: abs(v) < 0.6, "must be a few degrees, given in rad (|value| < 0.6)"),
    ("mass.canopy_mass_kg", lambda v: v > 0, "must be > 0"),
    ("payload.drag_area_m2", lambda v: v >= 0, "must be >= 0"),
    ("payload.drag_coefficient", lambda v: v >= 0, "must be >= 0"),
    ("payload.max_suspended_mass_kg", lambda v: v > 0, "must be > 0"),
    ("aerodynamics.CL_alpha", lambda v: v > 0, "lift slope must be > 0"),
    ("aerodynamics.CD0", lambda v: v > 0, "must be > 0"),
    ("aerodynamics.CD_alpha2", lambda v: v >= 0, "must be >= 0"),
    ("aerodynamics.CY_beta", lambda v: v <= 0, "side force must oppose sideslip (<= 0, beta > 0 is wind from the right)"),
    ("aerodynamics.Cl_p", lambda v: v < 0, "roll damping must be < 0"),
    ("aerodynamics.Cm_q", lambda v: v < 0, "pitch damping must be < 0"),
    ("aerodynamics.Cn_r", lambda v: v < 0, "yaw damping must be < 0"),
    ("stall.alpha_stall_rad", lambda v: 0 < v < 1.5, "must be in (0, 1.5) rad"),
    ("stall.alpha_stall_drop_full_brake_rad", lambda v: v >= 0, "must be >= 0"),
    ("stall.blend_width_rad", lambda v: v > 0, "must be > 0"),
    ("stall.CD_post_stall", lambda v: v > 0, "must be > 0"),
    ("controls.toggle_rate_limit_per_s", lambda v: v > 0, "must be > 0"),
]


def _array(path, key, value, shape):
    try:
        array = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise CanopyFileError(f"{path}: {key} must be a numeric array of shape {shape}") from None
    if array.shape != shape or not np.all(np.isfinite(array)):
        raise CanopyFileError(f"{path}: {key} must be a finite array of shape {shape}, got {value!r}")
    return tuple(map(tuple, array)) if array.ndim == 2 else tuple(array)


def _section(path, name, cls, raw):
    if not isinstance(raw, dict):
        raise CanopyFileError(f"{path}: section {name} is missing or not a mapping")
    wanted = {f.name for f in fields(cls)}
    for key in raw:
        if key not in wanted:
            raise CanopyFileError(f"{path}: unknown key {name}.{key} (expected one of {sorted(wanted)})")
    values = {}
    for key in sorted(wanted):
        if key not in raw:
            raise CanopyFileError(f"{path}: missing key {name}.{key}")
        dotted = f"{name}.{key}"
        if key == "canopy_inertia_kgm2":
            values[key] = _array(path, dotted, raw[key], (3, 3))
        elif key == "canopy_centre_from_payload_m":
            values[key] = _array(path, dotted, raw[key], (3,))
        else:
            values[key] = finite_number(path, dotted, raw[key], CanopyFileError)
    return cls(**values)


def parse_canopy(text, path="<canopy>"):
    """Build a Canopy from YAML text; raise CanopyFileError naming the offending key."""
    raw = yaml_mapping(text, path, CanopyFileError)
    allowed = set(SECTIONS) | {"name", "description", "sources", "assumptions"}
    for key in raw:
        if key not in allowed:
            raise CanopyFileError(f"{path}: unknown top-level key {key}")
    if not isinstance(raw.get("name"), str):
        raise CanopyFileError(f"{path}: missing key name (a string)")
    sections = {name: _section(path, name, cls, raw.get(name)) for name, cls in SECTIONS.items()}
    for dotted, test, demand in RULES:
        section, key = dotted.split(".")
        if not test(getattr(sections[section], key)):
            raise CanopyFileError(f"{path}: {dotted} {demand}, got {getattr(sections[section], key)}")
    inertia = np.array(sections["mass"].canopy_inertia_kgm2)
    if not np.allclose(inertia, inertia.T) or np.any(np.linalg.eigvalsh(inertia) <= 0):
        raise CanopyFileError(f"{path}: mass.canopy_inertia_kgm2 must be symmetric positive definite")
    assumptions = raw.get("assumptions") or {}
    if not isinstance(assumptions, dict):
        raise CanopyFileError(f"{path}: assumptions must map a dotted key to the rule used")
    for dotted in assumptions:
        section, _, key = str(dotted).partition(".")
        if section not in sections or not hasattr(sections[section], key):
            raise CanopyFileError(f"{path}: assumptions names unknown key {dotted}")
    return Canopy(name=raw["name"], assumptions=dict(assumptions), source_text=text, **sections)


def load_canopy(path):
    """Read and validate a canopy file."""
    return parse_canopy(read_text(path, "canopy file", CanopyFileError), str(path))
