"""Air density, pressure and temperature against altitude.

Two laws, chosen by name (scenario key ``atmosphere``):

* ``isa``: the U.S. Standard Atmosphere 1976 troposphere and lower stratosphere
  (NOAA/NASA/USAF 1976, eqs. 23, 33a, 33b; constants in docs/model.md section 5).
* ``seed_linear``: the seed's law rho = 1.2 - h/17500 (Gunasinghe et al. 2017). It gives only
  density; pressure and temperature are reported from the ISA so air-data topics stay defined.
"""
import math
from dataclasses import dataclass

from ..compiled import compiled

T0_K = 288.15
P0_PA = 101325.0
RHO0_KGPM3 = 1.2250
LAPSE_KPM = 0.0065
G0_MPS2 = 9.80665
R_AIR_JPKGK = 287.05287
EARTH_RADIUS_M = 6356766.0
TROPOPAUSE_H_M = 11000.0
T_TROPOPAUSE_K = 216.65
# Exponent g0 / (R L) of the troposphere pressure law (ISA 1976 eq. 33a).
PRESSURE_EXPONENT = G0_MPS2 / (R_AIR_JPKGK * LAPSE_KPM)
P_TROPOPAUSE_PA = P0_PA * (T_TROPOPAUSE_K / T0_K) ** PRESSURE_EXPONENT


@dataclass(frozen=True)
class AirState:
    """Air properties at one altitude."""

    rho_kgpm3: float
    pressure_pa: float
    temperature_k: float


@compiled
def geopotential_altitude_m(altitude_m):
    """H = r0 h / (r0 + h) (ISA 1976 eq. 18)."""
    return EARTH_RADIUS_M * altitude_m / (EARTH_RADIUS_M + altitude_m)


# The laws, by number for the compiled stepper. UNIFORM_SEA_LEVEL, the ISA's sea-level air at every
# height, is not offered to scenario files: it is for checks against closed forms in air of one density.
ISA, SEED_LINEAR, UNIFORM_SEA_LEVEL = 0, 1, 2
LAWS = {"isa": ISA, "seed_linear": SEED_LINEAR, "uniform_sea_level": UNIFORM_SEA_LEVEL}


@compiled
def air_values(law, altitude_m):
    """(rho [kg/m^3], pressure [Pa], temperature [K]) of a law at altitude_m.

    ISA 1976 up to 20 km geometric altitude; the seed's law replaces only the density.
    """
    h_geo = geopotential_altitude_m(altitude_m) if law != UNIFORM_SEA_LEVEL else 0.0
    if h_geo <= TROPOPAUSE_H_M:
        temperature_k = T0_K - LAPSE_KPM * h_geo
        pressure_pa = P0_PA * (temperature_k / T0_K) ** PRESSURE_EXPONENT
    else:  # isothermal layer 11-20 km (ISA 1976 eq. 33b)
        temperature_k = T_TROPOPAUSE_K
        pressure_pa = P_TROPOPAUSE_PA * math.exp(
            -G0_MPS2 * (h_geo - TROPOPAUSE_H_M) / (R_AIR_JPKGK * T_TROPOPAUSE_K))
    rho_kgpm3 = 1.2 - altitude_m / 17500.0 if law == SEED_LINEAR else pressure_pa / (R_AIR_JPKGK * temperature_k)
    return rho_kgpm3, pressure_pa, temperature_k


def atmosphere_law(name):
    """The law number of a scenario's ``atmosphere`` key."""
    try:
        return LAWS[name]
    except KeyError:
        raise ValueError(f"atmosphere: unknown law {name!r}; choose one of {sorted(LAWS)}") from None


def atmosphere_by_name(name):
    """The air-state function (altitude [m] -> AirState) of a scenario's ``atmosphere`` key."""
    law = atmosphere_law(name)
    return lambda altitude_m: AirState(*air_values(law, altitude_m))


def isa_1976(altitude_m):
    """ISA 1976 air state up to 20 km geometric altitude."""
    return AirState(*air_values(ISA, altitude_m))


def seed_linear(altitude_m):
    """The seed's density law rho = 1.2 - h/17500 with ISA pressure and temperature."""
    return AirState(*air_values(SEED_LINEAR, altitude_m))
