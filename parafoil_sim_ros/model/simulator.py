"""The stepper: one fixed-step frame runs the models in order (JSBSim's FGFDMExec picture).

    Toggles      command -> rate-limited positions -> delta_s, delta_a      (toggles.py)
    Stall        canopy angle of attack, brakes -> separated fraction       (aerodynamics.py)
    Atmosphere   altitude -> rho, p, T                                     (atmosphere.py)
    Wind         mean + shear + turbulence over the step, looked up at the  (wind.py)
                 canopy and the payload inside the derivative
    MassBalance  rho -> apparent mass, 6x6 generalized mass inverse        (equations_of_motion.py)
    Propagate    RK4 of the equations of motion with the loads above       (integrator.py,
                 aerodynamics.py, equations_of_motion.py)
    Checks       quaternion renormalised; NaN -> SimulationDiverged; ground contact

Inputs that come from the first four models are held over the step (zero-order hold), as a
100 Hz frame-based simulator does, except the gusts, which change linearly over it so that the
canopy feels their rate (the apparent-mass gust load). The physics depends only on the number of steps taken and
the commands given at each, never on wall-clock time.
"""
import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import fsolve

from .aerodynamics import ATTACHED, ROUND, StallState, advance_stall, aero_parameters
from .atmosphere import G0_MPS2, atmosphere_by_name
from .equations_of_motion import StepInputs, air_data, generalized_mass, state_derivative, step_inputs
from .integrator import CLASSIC_RK4, propagate
from .mass_properties import system_mass_properties
from .rotation import dcm_body_to_ned, euler_from_quaternion, heading_rad, point_down_m, quaternion_from_euler
from .state import OMEGA, QUATERNION, VELOCITY, make_state, normalized
from .toggles import TogglePositions, check_toggle, deflections, rate_limited
from .wind import WindField

DEFAULT_STEP_S = 0.01
# The phases of a run before it lands (jump.py has the first two).
FREEFALL, DEPLOYING, FLYING = "freefall", "deploying", "flying"
# The generalized mass is re-inverted when rho has changed by more than this fraction since the
# last inversion (about every metre of altitude in the ISA): apparent mass tracks rho to 1e-4.
RHO_REFACTOR_TOLERANCE = 1e-4
TRIM_TOLERANCE = 1e-9


class SimulationDiverged(RuntimeError):
    """The step that produced a non-finite state; the simulator keeps its last finite state."""

    def __init__(self, step_index, t_s, bad_entries):
        super().__init__(f"state became non-finite at step {step_index} (t = {t_s:.2f} s) in {bad_entries}; "
                         "the last finite state is kept")
        self.step_index = step_index
        self.t_s = t_s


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

    @property
    def height_m(self):
        return -self.x[2]

    @property
    def velocity_ned_mps(self):
        return dcm_body_to_ned(self.x[QUATERNION]) @ self.x[VELOCITY]

    @property
    def euler_ned_rad(self):
        return euler_from_quaternion(self.x[QUATERNION])


class ParafoilSimulator:
    """Canopy + payload over flat ground at height 0, stepped at a fixed dt_s.

    heading_rad is the NED yaw (compass bearing). Positions are NED metres of the c.g. with the
    ground at down = 0; north_m, east_m place the start. The run starts in the trimmed glide (a
    round canopy's trimmed descent) unless initial_velocity_ned_mps gives the c.g.'s velocity
    over the ground, then level at heading_rad with no rotation (a release from an aircraft).
    The flight ends when the payload reaches the ground; touchdown speeds are those of the c.g.
    at that instant.
    """

    def __init__(self, canopy, payload_mass_kg, *, altitude_m, heading_rad=0.0, north_m=0.0, east_m=0.0,
                 atmosphere="isa", wind=None, dt_s=DEFAULT_STEP_S, ground_elevation_m=0.0,
                 payload_inertia_kgm2=None, initial_velocity_ned_mps=None, table=CLASSIC_RK4):
        if not (math.isfinite(altitude_m) and altitude_m > 0):
            raise ValueError(f"initial altitude_m must be finite and > 0, got {altitude_m}")
        if not (math.isfinite(dt_s) and 0 < dt_s <= 0.1):
            raise ValueError(f"dt_s must be in (0, 0.1] s, got {dt_s}")
        for name, value in (("heading", heading_rad), ("north_m", north_m), ("east_m", east_m),
                            ("ground_elevation_m", ground_elevation_m)):
            if not math.isfinite(value):
                raise ValueError(f"{name} must be finite, got {value}")
        if initial_velocity_ned_mps is not None:
            initial_velocity_ned_mps = np.array(initial_velocity_ned_mps, dtype=float)
            if initial_velocity_ned_mps.shape != (3,) or not np.all(np.isfinite(initial_velocity_ned_mps)):
                raise ValueError(f"initial velocity must be 3 finite numbers, got {initial_velocity_ned_mps}")
        self.canopy = canopy
        self.aero = aero_parameters(canopy)
        self.mass_props = system_mass_properties(canopy, payload_mass_kg, payload_inertia_kgm2)
        self.atmosphere = atmosphere_by_name(atmosphere)
        self.wind = wind if wind is not None else WindField(np.zeros(3))
        self.dt_s = dt_s
        self.table = table
        self.ground_elevation_m = ground_elevation_m
        self.initial = (altitude_m, heading_rad, north_m, east_m)
        self.initial_velocity_ned_mps = initial_velocity_ned_mps
        # A round canopy's flow is separated by design: no stall model, the flow state stays ATTACHED.
        self.stall_model = canopy.stall
        self.role = "main"  # or "reserve" (jump.py): what the observations call this canopy
        self.reset()

    # -- an opening canopy (jump.py) --------------------------------------------------------------
    def begin_opening(self, x, step_index, inflation_s, malfunction=None):
        """Take over a jump at line stretch: state x (its c.g.), the canopy still to inflate over
        inflation_s, its flow separated (it has not flown yet), toggles up; with a malfunction
        (malfunctions.Malfunction) until it clears."""
        self.x = normalized(np.array(x, dtype=float))
        self.step_index = step_index
        self.touchdown = None
        self.toggles = TogglePositions(0.0, 0.0)
        self.stall = StallState(True, 1.0) if self.stall_model is not None else ATTACHED
        self.inflation_s, self.opening_elapsed_s = float(inflation_s), 0.0
        self.malfunction = malfunction
        air = self.atmosphere(-self.x[2] + self.ground_elevation_m)
        self.observation = self._observe(air, self.wind.now(), 0.0)
        return self.observation

    @property
    def inflated_fraction(self):
        """Area of the canopy over its inflated area: (t / t_inflation)^2 while it opens (jump.py),
        up to what a malfunction lets it reach."""
        limit = 1.0 if self.malfunction is None else self.malfunction.model.area_fraction
        if self.inflation_s <= 0.0:
            return limit
        return min(limit, (self.opening_elapsed_s / self.inflation_s) ** 2)

    def _opening(self, rho_kgpm3):
        """(aerodynamic parameters, generalized mass) of the canopy as far as it has inflated: area
        times the inflated fraction f, the air moving with it times f^(3/2) (a volume)."""
        fraction = self.inflated_fraction
        props = self.mass_props._replace(fluid_mass_per_rho_m3=self.mass_props.fluid_mass_per_rho_m3 * fraction ** 1.5,
                                         fluid_inertia_per_rho_m5=self.mass_props.fluid_inertia_per_rho_m5 * fraction ** 1.5)
        return self.aero._replace(area_m2=self.aero.area_m2 * fraction), generalized_mass(props, rho_kgpm3)

    # -- set-up ---------------------------------------------------------------------------
    def reset(self):
        """Back to the trimmed initial glide, hands up."""
        altitude_m, heading_rad, north_m, east_m = self.initial
        self.step_index = 0
        self.toggles = TogglePositions(0.0, 0.0)
        self.stall = ATTACHED
        self.touchdown = None
        self.inflation_s, self.opening_elapsed_s = 0.0, 0.0
        self.malfunction = None
        air = self.atmosphere(altitude_m + self.ground_elevation_m)
        self._mass_rho = air.rho_kgpm3
        self._mass = generalized_mass(self.mass_props, air.rho_kgpm3)
        self.wind.reset(altitude_m)
        position = np.array([north_m, east_m, -altitude_m])
        if self.initial_velocity_ned_mps is None:
            v_air, pitch = trim_glide(self.aero, self.mass_props, air.rho_kgpm3)
            q_b2n = quaternion_from_euler(0.0, pitch, heading_rad)
            x = make_state(position, q_b2n, v_air, np.zeros(3))
            x[VELOCITY] += dcm_body_to_ned(q_b2n).T @ air_data(x, self.mass_props, self.wind.now(), 0.0)[0]
        else:
            q_b2n = quaternion_from_euler(0.0, 0.0, heading_rad)
            x = make_state(position, q_b2n, dcm_body_to_ned(q_b2n).T @ self.initial_velocity_ned_mps, np.zeros(3))
        self.x = x
        self.observation = self._observe(air, self.wind.now(), 0.0)
        return self.observation

    # -- one frame ------------------------------------------------------------------------
    def step(self, left_command, right_command):
        """Advance one dt_s with the given toggle commands in [0, 1]; return the Observation."""
        left_command = check_toggle("left", left_command)
        right_command = check_toggle("right", right_command)
        if self.touchdown is not None:
            self.step_index += 1
            self.observation = self._landed_observation()
            return self.observation

        dt = self.dt_s
        controls = self.canopy.controls
        self.toggles = rate_limited(self.toggles, left_command, right_command, controls.toggle_rate_limit_per_s, dt,
                                    controls.toggle_lag_s)
        height = -self.x[2]
        air = self.atmosphere(height + self.ground_elevation_m)
        wind = self.wind.step(height, self.observation.airspeed_mps, heading_rad(self.x[QUATERNION]),
                              self.canopy.geometry.span_m, dt)
        if abs(air.rho_kgpm3 / self._mass_rho - 1.0) > RHO_REFACTOR_TOLERANCE:
            self._mass_rho = air.rho_kgpm3
            self._mass = generalized_mass(self.mass_props, air.rho_kgpm3)
        edges = self.toggles if self.malfunction is None else self.malfunction.trailing_edges(self.toggles)
        delta_s, delta_a = deflections(edges, controls.brake_mapping)
        if self.malfunction is not None and self.malfunction.model.flow_separated:
            self.stall = StallState(True, 1.0)
        elif self.stall_model is not None:
            self.stall = advance_stall(self.stall_model, self.stall, self._canopy_alpha_rad + self.aero.rigging_angle_rad,
                                       delta_s, self._canopy_airspeed_mps, self.aero.chord_m, dt)
        aero, mass = (self.aero, self._mass) if self.inflated_fraction >= 1.0 else self._opening(air.rho_kgpm3)
        inputs = StepInputs(wind, air.rho_kgpm3, delta_s, delta_a, self.stall.fraction, *mass)
        x_next = propagate(self.x, dt, self.table, self.mass_props, aero, inputs)
        self.opening_elapsed_s += dt
        if self.malfunction is not None:
            self.malfunction = self.malfunction.after(self.toggles, dt)
        if not math.isfinite(x_next.sum()):  # a sum is finite only when every entry is
            names = ["north", "east", "down", "qw", "qx", "qy", "qz", "u", "v", "w", "p", "q", "r"]
            raise SimulationDiverged(self.step_index + 1, (self.step_index + 1) * dt,
                                     [n for n, ok in zip(names, np.isfinite(x_next)) if not ok])
        self.step_index += 1
        load = load_factor(self.observation.velocity_ned_mps, dcm_body_to_ned(x_next[QUATERNION]) @ x_next[VELOCITY],
                           dt)
        if self._payload_down_m(x_next) >= 0.0:
            self._touch_down(x_next)
        else:
            self.x = x_next
        self.observation = self._observe(air, wind, dt, load)
        return self.observation

    def _payload_down_m(self, x):
        """NED down coordinate of the payload (the jumper's feet touch the ground first)."""
        return point_down_m(x, self.mass_props.r_payload_from_cg_m)

    def _touch_down(self, x_next):
        """Interpolate to the payload's ground crossing; the system then rests there until reset."""
        down_before, down_after = self._payload_down_m(self.x), self._payload_down_m(x_next)
        fraction = down_before / (down_before - down_after)
        x_contact = normalized(self.x + fraction * (x_next - self.x))
        v_ned = dcm_body_to_ned(x_contact[QUATERNION]) @ x_contact[VELOCITY]
        self.touchdown = Touchdown((self.step_index - 1 + fraction) * self.dt_s, float(v_ned[2]),
                                   float(math.hypot(v_ned[0], v_ned[1])))
        x_contact[VELOCITY] = 0.0
        x_contact[OMEGA] = 0.0
        self.x = x_contact

    def _observe(self, air, wind, tau_s, load=1.0):
        """The Observation of the present state, with the wind at the canopy tau_s into the step."""
        wind_ned, v_air, (airspeed, alpha, beta), (self._canopy_airspeed_mps, self._canopy_alpha_rad) = air_data(
            self.x, self.mass_props, wind, tau_s)
        return Observation(self.step_index, self.step_index * self.dt_s, self.x.copy(), self.toggles,
                           airspeed, alpha, beta, self.stall.fraction, v_air, wind_ned,
                           air.rho_kgpm3, air.pressure_pa, air.temperature_k,
                           self.touchdown is not None, self.touchdown,
                           phase=DEPLOYING if self.opening_elapsed_s < self.inflation_s else FLYING, canopy=self.role,
                           load_factor=load, malfunction="none" if self.malfunction is None else self.malfunction.kind)

    def _landed_observation(self):
        previous = self.observation
        return Observation(self.step_index, self.step_index * self.dt_s, previous.x, previous.toggles,
                           0.0, 0.0, 0.0, 0.0, np.zeros(3), previous.wind_ned_mps, previous.rho_kgpm3,
                           previous.pressure_pa, previous.temperature_k, True, self.touchdown, canopy=self.role)


def load_factor(v_before_ned_mps, v_after_ned_mps, dt_s, gravity_mps2=G0_MPS2):
    """|a - g| / g over a step: the specific force the payload feels, in g (1 in steady flight)."""
    accel = (np.asarray(v_after_ned_mps) - np.asarray(v_before_ned_mps)) / dt_s
    accel[2] -= gravity_mps2
    return float(np.linalg.norm(accel) / gravity_mps2)


def trim_glide(aero, mass_props, rho_kgpm3, delta_s=0.0):
    """Steady straight glide in still air: (v_air_frd [m/s], pitch [rad]).

    Solves du/dt = dw/dt = dq/dt = 0 for body u, w and pitch with wings level and no rates
    (scipy fsolve), starting from the lift-equals-weight speed at CL 0.5 for a wing, and from
    the drag-equals-weight vertical descent for a round canopy.
    """
    weight = mass_props.mass_kg * G0_MPS2
    inputs = step_inputs(mass_props, rho_kgpm3, np.zeros(3), delta_s)

    def residual(unknowns):
        u, w, pitch = unknowns
        x = make_state(np.zeros(3), quaternion_from_euler(0.0, pitch, 0.0), np.array([u, 0.0, w]), np.zeros(3))
        x_dot = state_derivative(x, 0.0, mass_props, aero, inputs)
        return [x_dot[7], x_dot[9], x_dot[11]]

    if aero.form == ROUND:
        guess = [0.0, math.sqrt(2.0 * weight / (rho_kgpm3 * aero.area_m2 * aero.CT0)), 0.0]
    else:
        speed = math.sqrt(2.0 * weight / (rho_kgpm3 * aero.area_m2 * 0.5))
        guess = [speed, 0.1 * speed, -0.15]
    solution, info, status, message = fsolve(residual, guess, full_output=True, xtol=1e-12)
    if status != 1 or max(abs(r) for r in info["fvec"]) > TRIM_TOLERANCE * max(1.0, weight):
        raise RuntimeError(f"no steady glide found (delta_s {delta_s}): {message}")
    u, w, pitch = solution
    return np.array([u, 0.0, w]), float(pitch)
