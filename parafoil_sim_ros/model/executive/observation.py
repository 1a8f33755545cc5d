"""What the stepper produces: one step's Observation, the rows of steps taken together (a StepBlock)
and a whole flight of them (a Flight).

The compiled stepper writes each step's outputs as one row of floats (ROW_*), so many steps can be
taken in one call; an Observation is made from a row when one is wanted (a live step, a landing).
Vectors are NED / FRD, as in the model.
"""
from dataclasses import dataclass, fields
from typing import Optional

import numpy as np

from ..compiled import compiled
from ..physics.aerodynamics import air_angles
from ..physics.atmosphere import air_values
from ..physics.layout import Field, Layout
from ..physics.rotation import dcm_rows, dot, euler_from_quaternion, matvec, matvec_transposed, sub
from ..physics.state import OMEGA, POSITION, QUATERNION, STATE, VELOCITY
from ..physics.toggles import TogglePositions
from ..physics.wind import wind_at

# The phases of a run before it lands (jump.py has the first two).
FREEFALL, DEPLOYING, FLYING = "freefall", "deploying", "flying"

# One step's row (layout.py): the state x, then what an Observation reports of the step.
ROW = Layout(
    *STATE.fields,
    Field("toggle_left", 1, "-", "", "toggle position, 0 up to 1 full"),
    Field("toggle_right", 1, "-"),
    Field("airspeed", 1, "m/s", "", "at the c.g."),
    Field("alpha", 1, "rad", "FRD", "angle of attack at the c.g."),
    Field("beta", 1, "rad", "FRD", "sideslip at the c.g."),
    Field("stall_fraction", 1, "-", "", "separated share of the flow"),
    Field("v_air", 3, "m/s", "FRD", "the c.g.'s velocity relative to the air"),
    Field("wind", 3, "m/s", "NED", "at the jumper, or the canopy under a wing"),
    Field("rho", 1, "kg/m^3"),
    Field("pressure", 1, "Pa"),
    Field("temperature", 1, "K"),
    Field("load_factor", 1, "-", "", "|a - g| / g over the step"),
    Field("velocity_ned", 3, "m/s", "NED", "the c.g.'s over the ground (of x, for outputs)"),
    Field("inflated_share", 1, "-", "", "Observation.inflated_share"),
    Field("jumper_from_cg", 3, "m", "FRD", "Observation.jumper_from_cg_frd_m"),
)
ROW_X = ROW.span("p_cg_ned", "omega_frd")
ROW_TOGGLE_LEFT, ROW_TOGGLE_RIGHT = ROW["toggle_left"], ROW["toggle_right"]
ROW_AIRSPEED, ROW_ALPHA, ROW_BETA = ROW["airspeed"], ROW["alpha"], ROW["beta"]
ROW_STALL_FRACTION, ROW_V_AIR, ROW_WIND = ROW["stall_fraction"], ROW["v_air"], ROW["wind"]
ROW_RHO, ROW_PRESSURE, ROW_TEMPERATURE = ROW["rho"], ROW["pressure"], ROW["temperature"]
ROW_LOAD_FACTOR, ROW_VELOCITY_NED = ROW["load_factor"], ROW["velocity_ned"]
ROW_INFLATED_SHARE, ROW_JUMPER_FROM_CG = ROW["inflated_share"], ROW["jumper_from_cg"]
ROW_WIDTH = ROW.width


@dataclass(frozen=True)
class Touchdown:
    t_s: float
    vertical_speed_mps: float
    horizontal_speed_mps: float


@dataclass(frozen=True)
class Observation:
    """Everything an output needs after one step; vectors in NED / FRD as in the model."""

    step_index: int
    t_s: float
    x: np.ndarray
    toggles: TogglePositions
    airspeed_mps: float
    alpha_rad: float
    beta_rad: float
    stall_fraction: float
    v_air_frd_mps: np.ndarray
    wind_ned_mps: np.ndarray
    rho_kgpm3: float
    pressure_pa: float
    temperature_k: float
    landed: bool
    touchdown: Touchdown = None
    phase: str = FLYING            # FREEFALL, DEPLOYING (jump.py) or FLYING; landed is `landed`
    canopy: str = "main"           # the canopy overhead: none (freefall), main or reserve
    load_factor: float = 1.0       # |a - g| / g of the c.g. over the last step
    malfunction: str = "none"      # the malfunction in force (malfunctions.py), or none
    inflated_share: float = 1.0    # the canopy's inflated share of its area: grows over the opening (opening.py)
    # From the c.g. to the jumper (the payload's c.g.), body FRD [m]: zero in freefall, where the jumper
    # is the c.g. Outputs report the jumper, the one point that exists in every phase (frames.py).
    jumper_from_cg_frd_m: tuple = (0.0, 0.0, 0.0)

    @property
    def height_m(self):
        """The jumper's height above the ground."""
        return -float(self.jumper_ned_m[2])

    @property
    def velocity_ned_mps(self):
        """The c.g.'s velocity over the ground, NED, as the compiled stepper forms it (ROW_VELOCITY_NED)."""
        return np.array(matvec(dcm_rows(self.x[QUATERNION]), self.x[VELOCITY]))

    @property
    def jumper_ned_m(self):
        """The jumper's (the payload's c.g.'s) position, NED."""
        return self.x[POSITION] + matvec(dcm_rows(self.x[QUATERNION]), self.jumper_from_cg_frd_m)

    @property
    def euler_ned_rad(self):
        return euler_from_quaternion(self.x[QUATERNION])

    def row(self):
        """This observation as a row of floats (ROW_*)."""
        row = np.empty(ROW_WIDTH)
        row[ROW_X] = self.x
        row[ROW_TOGGLE_LEFT], row[ROW_TOGGLE_RIGHT] = self.toggles.left, self.toggles.right
        row[ROW_AIRSPEED], row[ROW_ALPHA], row[ROW_BETA] = self.airspeed_mps, self.alpha_rad, self.beta_rad
        row[ROW_STALL_FRACTION] = self.stall_fraction
        row[ROW_V_AIR], row[ROW_WIND] = self.v_air_frd_mps, self.wind_ned_mps
        row[ROW_RHO], row[ROW_PRESSURE], row[ROW_TEMPERATURE] = self.rho_kgpm3, self.pressure_pa, self.temperature_k
        row[ROW_LOAD_FACTOR], row[ROW_VELOCITY_NED] = self.load_factor, self.velocity_ned_mps
        row[ROW_INFLATED_SHARE], row[ROW_JUMPER_FROM_CG] = self.inflated_share, self.jumper_from_cg_frd_m
        return row


OBSERVATION_FIELDS = tuple(field.name for field in fields(Observation))


def observation_of(values):
    """Observation(*values), every field given in order, without the frozen dataclass's __init__,
    which sets each field through object.__setattr__ (1.8 us of a live step's 16): the same object,
    as frozen to its users."""
    observation = object.__new__(Observation)
    observation.__dict__.update(zip(OBSERVATION_FIELDS, values))
    return observation


@dataclass(frozen=True)
class StepBlock:
    """Steps taken in one call of a simulator's advance: one row each (ROW_*), the first at step
    first_step_index; rows from landed_from on are landed (the touchdown's is the first of them)."""

    first_step_index: int
    dt_s: float
    rows: np.ndarray
    phase: str
    canopy: str
    malfunction: str
    landed_from: int
    touchdown: Optional[Touchdown] = None

    @classmethod
    def of(cls, observation, dt_s):
        """The one-step block of an Observation."""
        return cls(observation.step_index, dt_s, observation.row()[None, :], observation.phase, observation.canopy,
                   observation.malfunction, 0 if observation.landed else 1, observation.touchdown)

    def __len__(self):
        return len(self.rows)

    @property
    def t_s(self):
        return (self.first_step_index + np.arange(len(self.rows))) * self.dt_s

    def observation(self, i):
        """The Observation of row i."""
        row = self.rows[i]
        values = row.tolist()  # Python floats at once: a live step makes one of these each (simulator.step)
        step_index = self.first_step_index + i
        landed = i >= self.landed_from
        return observation_of((
            step_index, step_index * self.dt_s, row[ROW_X].copy(),
            TogglePositions(values[ROW_TOGGLE_LEFT], values[ROW_TOGGLE_RIGHT]),
            values[ROW_AIRSPEED], values[ROW_ALPHA], values[ROW_BETA],
            values[ROW_STALL_FRACTION], row[ROW_V_AIR].copy(), row[ROW_WIND].copy(),
            values[ROW_RHO], values[ROW_PRESSURE], values[ROW_TEMPERATURE], landed,
            self.touchdown if landed else None, self.phase, self.canopy,
            values[ROW_LOAD_FACTOR], self.malfunction, values[ROW_INFLATED_SHARE], tuple(values[ROW_JUMPER_FROM_CG])))


class Flight:
    """A run's steps in order, from its first state: a sequence of Observations, kept as the
    blocks' rows (``rows``, ``phase``, ``canopy``, ``malfunction``, ``inflated_share``, ``landed``, ``t_s``
    as arrays).
    ``landing`` is the run's LandingReport (landing.py) once it has landed."""

    def __init__(self, blocks, landing=None):
        self.blocks = list(blocks)
        self.landing = landing
        self.rows = np.concatenate([block.rows for block in self.blocks])
        self.t_s = np.concatenate([block.t_s for block in self.blocks])
        self._starts = np.cumsum([0] + [len(block) for block in self.blocks])
        self.landed = np.concatenate([np.arange(len(block)) >= block.landed_from for block in self.blocks])
        self.inflated_share = self.rows[:, ROW_INFLATED_SHARE]
        for name in ("phase", "canopy", "malfunction"):
            setattr(self, name, np.concatenate([np.full(len(block), getattr(block, name)) for block in self.blocks]))

    @classmethod
    def of(cls, observations, dt_s):
        """The Flight of a sequence of Observations stepped at dt_s."""
        return cls([StepBlock.of(observation, dt_s) for observation in observations])

    def __len__(self):
        return len(self.rows)

    def __getitem__(self, i):
        """The Observation of step i, or a list of them for a slice."""
        if isinstance(i, slice):
            return [self[j] for j in range(len(self))[i]]
        i = range(len(self))[i]
        b = int(np.searchsorted(self._starts, i, side="right")) - 1
        return self.blocks[b].observation(i - self._starts[b])

    def __iter__(self):
        for block in self.blocks:
            for i in range(len(block)):
                yield block.observation(i)


@compiled
def jumper_heights_m(rows):
    """The jumper's height above the ground of each of steps' rows (ROW_*), shape (n,)."""
    heights = np.empty(rows.shape[0])
    for i in range(rows.shape[0]):
        row = rows[i]
        heights[i] = -(row[2] + dot(dcm_rows(row[QUATERNION])[2], row[ROW_JUMPER_FROM_CG]))
    return heights


@compiled
def point_mass_row(row, position_ned_m, velocity_ned_mps, q_b2n, omega_frd, jumper_from_cg_frd_m, wind,
                   atmosphere_law, ground_elevation_m, load, stall_fraction, inflated_share, tau_s):
    """Write the row (ROW_*) of a body moving as a point mass (the jumper in freefall, a canopy opening:
    toggles up) at attitude q_b2n turning at omega_frd (trailing.py), the jumper jumper_from_cg_frd_m
    from its c.g., with the wind tau_s into the step and the air at its height."""
    height = -position_ned_m[2]
    rho, pressure, temperature = air_values(atmosphere_law, height + ground_elevation_m)
    wind_ned, _ = wind_at(wind, height, -velocity_ned_mps[2], tau_s)
    c_b2n = dcm_rows(q_b2n)
    v_air = matvec_transposed(c_b2n, sub(velocity_ned_mps, wind_ned))
    v_frd = matvec_transposed(c_b2n, velocity_ned_mps)
    row[POSITION] = position_ned_m
    row[QUATERNION] = q_b2n
    row[VELOCITY] = v_frd
    row[OMEGA] = omega_frd
    row[ROW_TOGGLE_LEFT], row[ROW_TOGGLE_RIGHT] = 0.0, 0.0
    row[ROW_AIRSPEED], row[ROW_ALPHA], row[ROW_BETA] = air_angles(v_air)
    row[ROW_STALL_FRACTION] = stall_fraction
    row[ROW_V_AIR] = v_air
    row[ROW_WIND] = wind_ned
    row[ROW_RHO], row[ROW_PRESSURE], row[ROW_TEMPERATURE] = rho, pressure, temperature
    row[ROW_LOAD_FACTOR] = load
    row[ROW_VELOCITY_NED] = matvec(c_b2n, v_frd)
    row[ROW_INFLATED_SHARE] = inflated_share
    row[ROW_JUMPER_FROM_CG] = jumper_from_cg_frd_m
