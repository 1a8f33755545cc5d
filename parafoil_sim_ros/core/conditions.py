"""The day's conditions an instructor sets while trainees fly: the node's parameters
``wind_enu_mps``, ``turbulence`` and ``malfunction`` (no ROS here; session.py applies them).

Each defaults to the scenario's own value and may be changed live: the mean wind is reached over
``wind.MEAN_CHANGE_S`` (the canopy feels the change as a gust, never a jump in the air), new
turbulence starts stationary where the jumper is, and a malfunction applies to the main's next
opening (a jump scenario). A change is recorded as a parameter event and re-simulation applies it
between the same two steps.
"""
from dataclasses import dataclass
from typing import Optional

from ..model import KINDS, SIDES, W20_KT, WIND_LIMIT_MPS, MalfunctionSettings

CONDITION_PARAMETERS = ("wind_enu_mps", "turbulence", "malfunction")
NO_TURBULENCE = "none"
NO_MALFUNCTION = "none"


@dataclass(frozen=True)
class Conditions:
    wind_enu_mps: tuple                            # the mean wind [east, north, up] at the reference height
    turbulence: str                                # none, light, moderate or severe
    malfunction: Optional[MalfunctionSettings]     # of the main's next opening; None: a clean opening

    @classmethod
    def from_parameters(cls, parameters):
        """From the node's parameter values; ValueError naming the parameter."""
        wind = list(parameters["wind_enu_mps"])
        if len(wind) != 3 or not all(isinstance(v, (int, float)) and abs(v) <= WIND_LIMIT_MPS for v in wind):
            raise ValueError(f"wind_enu_mps must be [east, north, up], three numbers within +-{WIND_LIMIT_MPS:g} "
                             f"m/s, got {wind}")
        turbulence = parameters["turbulence"]
        if turbulence != NO_TURBULENCE and turbulence not in W20_KT:
            raise ValueError(f"turbulence must be one of {NO_TURBULENCE}, {', '.join(W20_KT)}; got {turbulence!r}")
        return cls(tuple(float(v) for v in wind), turbulence, parse_malfunction(parameters["malfunction"]))


def parse_malfunction(text):
    """'none', 'KIND', 'KIND:SIDE' or 'KIND:SIDE:SEED' as MalfunctionSettings (None for none);
    ValueError naming it."""
    if text == NO_MALFUNCTION:
        return None
    kind, _, rest = text.partition(":")
    side, _, seed = rest.partition(":")
    if (kind not in KINDS or side not in ("", *SIDES)
            or (seed and not (seed.isdigit() and seed.isascii() and int(seed) < 2 ** 32))):
        raise ValueError(f"malfunction must be {NO_MALFUNCTION}, KIND, KIND:SIDE or KIND:SIDE:SEED with KIND one of "
                         f"{', '.join(KINDS)}, SIDE left or right and SEED an integer 0 .. 2^32 - 1; got {text!r}")
    return MalfunctionSettings(kind, side or "right", int(seed) if seed else 0)


def scenario_conditions(scenario):
    """The parameter values that mean the scenario's own conditions (the parameters' defaults)."""
    malfunction = scenario.jump.malfunction if scenario.jump is not None else None
    return {"wind_enu_mps": [float(v) for v in scenario.wind_enu_mps],
            "turbulence": scenario.turbulence["intensity"] if scenario.turbulence else NO_TURBULENCE,
            "malfunction": (f"{malfunction.kind}:{malfunction.side}:{malfunction.seed}" if malfunction
                            else NO_MALFUNCTION)}
