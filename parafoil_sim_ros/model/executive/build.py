"""A scenario's simulator, built from its file (files/scenario.py): the Environment its phases share,
its canopies' wing models, and the jump around them when it starts at the aircraft door."""
import math

from ..physics.wind import DrydenTurbulence, WindField, WindShear
from .environment import Environment
from .jump import JumpSimulator
from .simulator import ParafoilSimulator


def build_simulator(scenario):
    """A fresh ParafoilSimulator in the scenario's initial state (turbulence re-seeded), or a
    JumpSimulator of its main and reserve canopies in one Environment."""
    e, n, u = scenario.wind_enu_mps
    release = scenario.initial_velocity_enu_mps
    shear = WindShear(**scenario.wind_shear) if scenario.wind_shear else None
    turbulence = (DrydenTurbulence(scenario.turbulence["intensity"], scenario.turbulence.get("seed", 0))
                  if scenario.turbulence else None)
    environment = Environment(scenario.atmosphere, WindField([n, e, -u], shear, turbulence),
                              scenario.ground_elevation_m, scenario.dt_s)

    def canopy_simulator(canopy):
        return ParafoilSimulator(
            canopy, scenario.payload_mass_kg, payload_inertia_kgm2=scenario.payload_inertia_kgm2,
            altitude_m=scenario.altitude_m,
            heading_rad=math.radians(scenario.heading_deg), north_m=scenario.north_m, east_m=scenario.east_m,
            environment=environment,
            initial_velocity_ned_mps=None if release is None else [release[1], release[0], -release[2]])

    if scenario.jump is None:
        return canopy_simulator(scenario.canopy)
    reserve = None if scenario.reserve_canopy is None else canopy_simulator(scenario.reserve_canopy)
    return JumpSimulator(canopy_simulator(scenario.canopy), scenario.jump, reserve)
