"""What every phase of a run flies in and is stepped with: the atmosphere, the wind field, the ground
and the fixed step with its Runge-Kutta method (JSBSim's FGAtmosphere, FGWinds and the executive's
step, in one place). The freefall, the opening and the wing (jump.py, opening.py, simulator.py) share
one Environment, so a jump's phases fly the same air and the same gusts, stepped alike."""
import math

import numpy as np

from ..files.scenario import DEFAULT_STEP_S
from ..physics.atmosphere import AirState, air_values, atmosphere_law
from ..physics.integrator import CLASSIC_RK4
from ..physics.wind import WindField

MAX_STEP_S = 0.1


class Environment:
    """atmosphere: a law's name (atmosphere.LAWS); wind: a WindField, calm if None; ground_elevation_m:
    the ground's altitude [m] (heights are above it); dt_s: the fixed step [s]; table: the Runge-Kutta
    method's Butcher table (integrator.py)."""

    def __init__(self, atmosphere="isa", wind=None, ground_elevation_m=0.0, dt_s=DEFAULT_STEP_S, table=CLASSIC_RK4):
        if not (math.isfinite(dt_s) and 0 < dt_s <= MAX_STEP_S):
            raise ValueError(f"dt_s must be in (0, {MAX_STEP_S}] s, got {dt_s}")
        if not math.isfinite(ground_elevation_m):
            raise ValueError(f"ground_elevation_m must be finite, got {ground_elevation_m}")
        self.atmosphere_law = atmosphere_law(atmosphere)
        self.wind = wind if wind is not None else WindField(np.zeros(3))
        self.ground_elevation_m = ground_elevation_m
        self.dt_s = dt_s
        self.table = table

    def air_at(self, height_m):
        """The AirState height_m above the ground."""
        return AirState(*air_values(self.atmosphere_law, height_m + self.ground_elevation_m))

    @property
    def kernel_values(self):
        """(atmosphere law, ground elevation [m], Butcher table values, dt [s]) as every compiled frame
        loop takes them (simulator.advance_canopy, jump.advance_freefall, opening.advance_opening)."""
        return self.atmosphere_law, float(self.ground_elevation_m), tuple(self.table), float(self.dt_s)
