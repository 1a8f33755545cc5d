"""Scenario files: the canopy, payload, start, air and toggle schedule of one jump.

Keys (YAML; every vector in REP-103 ENU, every angle as named):

    canopy: ../canopies/ra1.yaml        # relative to the scenario file
    payload_mass_kg: 80
    initial: {altitude_m: 1000, east_m: 0, north_m: 0, heading_deg: 0}   # compass bearing
    wind_enu_mps: [0, 0, 0]
    atmosphere: isa                     # or seed_linear
    turbulence: {intensity: light, seed: 1}              # optional (MIL-F-8785C Dryden)
    wind_shear: {roughness_length_m: 0.03, reference_height_m: 100}   # optional log law
    ground_elevation_m: 0               # optional, density altitude of the ground
    dt_s: 0.01                          # optional, model step
    duration_s: 120
    toggles: [[0, 0, 0], [10, 0.5, 0.5]]   # [t_s, left, right], piecewise linear, held after
"""
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .canopy import CanopyFileError, load_canopy
from .simulator import DEFAULT_STEP_S, ParafoilSimulator
from .wind import DrydenTurbulence, WindField, WindShear
from .yaml_files import finite_number, read_text, yaml_mapping


class ScenarioFileError(ValueError):
    """A scenario file that cannot be used; the message names the file and the key."""


@dataclass(frozen=True)
class ToggleSchedule:
    """Piecewise-linear toggle commands, held before the first and after the last point."""

    t_s: np.ndarray
    left: np.ndarray
    right: np.ndarray

    def at(self, t_s):
        return (float(np.interp(t_s, self.t_s, self.left)), float(np.interp(t_s, self.t_s, self.right)))


@dataclass(frozen=True)
class Scenario:
    path: str
    source_text: str
    canopy: object
    payload_mass_kg: float
    altitude_m: float
    east_m: float
    north_m: float
    heading_deg: float
    wind_enu_mps: tuple
    atmosphere: str
    turbulence: dict
    wind_shear: dict
    ground_elevation_m: float
    dt_s: float
    duration_s: float
    toggles: ToggleSchedule

    def build_simulator(self):
        """A fresh ParafoilSimulator in the scenario's initial state (turbulence re-seeded)."""
        e, n, u = self.wind_enu_mps
        shear = WindShear(**self.wind_shear) if self.wind_shear else None
        turbulence = (DrydenTurbulence(self.turbulence["intensity"], self.turbulence.get("seed", 0))
                      if self.turbulence else None)
        return ParafoilSimulator(
            self.canopy, self.payload_mass_kg, altitude_m=self.altitude_m,
            heading_rad=math.radians(self.heading_deg), north_m=self.north_m, east_m=self.east_m,
            atmosphere=self.atmosphere, wind=WindField([n, e, -u], shear, turbulence), dt_s=self.dt_s,
            ground_elevation_m=self.ground_elevation_m)


KEYS = {"canopy", "payload_mass_kg", "initial", "wind_enu_mps", "atmosphere", "turbulence", "wind_shear",
        "ground_elevation_m", "dt_s", "duration_s", "toggles"}


def _finite(path, key, value, low=-math.inf, high=math.inf):
    return finite_number(path, key, value, ScenarioFileError, low, high)


def _toggles(path, raw):
    if not isinstance(raw, list) or not raw:
        raise ScenarioFileError(f"{path}: toggles must be a non-empty list of [t_s, left, right]")
    rows = []
    for i, row in enumerate(raw):
        if not isinstance(row, list) or len(row) != 3:
            raise ScenarioFileError(f"{path}: toggles[{i}] must be [t_s, left, right], got {row!r}")
        rows.append([_finite(path, f"toggles[{i}][0] (t_s)", row[0], 0.0),
                     _finite(path, f"toggles[{i}][1] (left)", row[1], 0.0, 1.0),
                     _finite(path, f"toggles[{i}][2] (right)", row[2], 0.0, 1.0)])
    table = np.array(rows)
    if np.any(np.diff(table[:, 0]) < 0):
        raise ScenarioFileError(f"{path}: toggles times must not decrease")
    return ToggleSchedule(table[:, 0], table[:, 1], table[:, 2])


def parse_scenario(text, path="<scenario>", base_dir=".", canopy=None):
    """Build a Scenario from YAML text; relative canopy paths resolve against base_dir.

    canopy, if given, is used instead of reading the file the scenario names (re-simulating a
    recording uses the canopy stored in the bag).
    """
    raw = yaml_mapping(text, path, ScenarioFileError)
    for key in raw:
        if key not in KEYS:
            raise ScenarioFileError(f"{path}: unknown key {key} (expected one of {sorted(KEYS)})")
    for key in ("canopy", "payload_mass_kg", "initial", "duration_s", "toggles"):
        if key not in raw:
            raise ScenarioFileError(f"{path}: missing key {key}")
    try:
        canopy = canopy or load_canopy(Path(base_dir) / str(raw["canopy"]))
    except CanopyFileError as error:
        raise ScenarioFileError(f"{path}: canopy: {error}") from None
    initial = raw["initial"]
    if not isinstance(initial, dict):
        raise ScenarioFileError(f"{path}: initial must be a mapping")
    for key in initial:
        if key not in ("altitude_m", "east_m", "north_m", "heading_deg"):
            raise ScenarioFileError(f"{path}: unknown key initial.{key}")
    if "altitude_m" not in initial:
        raise ScenarioFileError(f"{path}: missing key initial.altitude_m")
    wind = raw.get("wind_enu_mps", [0.0, 0.0, 0.0])
    if not isinstance(wind, list) or len(wind) != 3:
        raise ScenarioFileError(f"{path}: wind_enu_mps must be [east, north, up] in m/s, got {wind!r}")
    atmosphere = raw.get("atmosphere", "isa")
    if atmosphere not in ("isa", "seed_linear"):
        raise ScenarioFileError(f"{path}: atmosphere must be isa or seed_linear, got {atmosphere!r}")
    turbulence = raw.get("turbulence")
    if turbulence is not None and (not isinstance(turbulence, dict) or "intensity" not in turbulence
                                   or set(turbulence) - {"intensity", "seed"}):
        raise ScenarioFileError(f"{path}: turbulence must be {{intensity: light|moderate|severe, seed: N}}")
    shear = raw.get("wind_shear")
    if shear is not None:
        if not isinstance(shear, dict) or set(shear) != {"roughness_length_m", "reference_height_m"}:
            raise ScenarioFileError(f"{path}: wind_shear must be {{roughness_length_m, reference_height_m}}")
        z0 = _finite(path, "wind_shear.roughness_length_m", shear["roughness_length_m"], 1e-5)
        _finite(path, "wind_shear.reference_height_m", shear["reference_height_m"], 2 * z0)
    payload_mass = _finite(path, "payload_mass_kg", raw["payload_mass_kg"], 1e-3)
    if payload_mass > canopy.payload.max_suspended_mass_kg:
        raise ScenarioFileError(f"{path}: payload_mass_kg {payload_mass} exceeds the canopy's "
                                f"max_suspended_mass_kg {canopy.payload.max_suspended_mass_kg}")
    return Scenario(
        path=str(path), source_text=text, canopy=canopy, payload_mass_kg=payload_mass,
        altitude_m=_finite(path, "initial.altitude_m", initial["altitude_m"], 1e-3, 20000.0),
        east_m=_finite(path, "initial.east_m", initial.get("east_m", 0.0)),
        north_m=_finite(path, "initial.north_m", initial.get("north_m", 0.0)),
        heading_deg=_finite(path, "initial.heading_deg", initial.get("heading_deg", 0.0)),
        wind_enu_mps=tuple(_finite(path, f"wind_enu_mps[{i}]", w, -60.0, 60.0) for i, w in enumerate(wind)),
        atmosphere=atmosphere, turbulence=turbulence, wind_shear=shear,
        ground_elevation_m=_finite(path, "ground_elevation_m", raw.get("ground_elevation_m", 0.0), -500.0, 8000.0),
        dt_s=_finite(path, "dt_s", raw.get("dt_s", DEFAULT_STEP_S), 1e-4, 0.1),
        duration_s=_finite(path, "duration_s", raw["duration_s"], 0.0, 86400.0),
        toggles=_toggles(path, raw["toggles"]),
    )


def load_scenario(path):
    """Read and validate a scenario file."""
    path = Path(path)
    return parse_scenario(read_text(path, "scenario file", ScenarioFileError), str(path), path.parent)

