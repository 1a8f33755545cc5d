"""A ram-air canopy's opening, from line stretch to the flying wing (jump.py runs it).

After line stretch the canopy is not yet a wing: it inflates as a drag body trailing above the
jumper along the relative wind while the slider, reefing its mouth, is blown down the lines; once
inflated it surges forward and begins to fly, in brakes, and the gliding-wing model
(simulator.ParafoilSimulator) takes over. Knacke (1992, Parachute Recovery Systems Design Manual,
ch. 5-6) computes opening loads this way, as a point mass whose drag area grows over the filling
time, and Potvin's studies of slider-reefed ram-air openings describe the same sequence: line stretch,
inflation under the slider, the slider's descent and the surge (docs/model.md section 10).

Inflation. The system (jumper, rig, canopy) is a point mass m at its c.g. The canopy's inflated share
of its area grows as f = (t / t_inflation)^2 from line stretch (the mouth's diameter growing in time,
Knacke ch. 5) and eases into what it can reach (1, or a malfunction's share) with no slope left
(area_fraction): a fill that stopped at a finite rate would end the carried air's growth, and the
load it gives, from one step to the next. As a drag body its flow is separated: drag
coefficient CD_post_stall + CD_post_stall_delta_s delta_stowed on the area f S, the canopy file's
separated-flow drag at the stowed brake setting, plus the jumper's own drag area and, fading as
(1 - f), the pilot chute's and bag's drag area on the lines (jump.py), so the load is continuous
at line stretch.

The air carried along. The canopy carries the fluid mass of the wing model (apparent mass and enclosed
air, mass_properties.py) times f^(3/2), a volume's growth with area, as the tensor M of its attitude.
The state is the impulse of jumper, canopy and that air together, Pi = m v + M (v - w), which changes
only by the external forces: dPi/dt = m g + F_aero. The velocity follows from it,
v = w + (m 1 + M)^-1 (Pi - m w). This is the classical inflation force: written for v it reads
(m + M) dv/dt = F - (dM/dt)(v - w), the fluid's momentum d(m_a V)/dt that the canopy must give the air
it takes up, so no momentum is created when the fluid mass grows.

The surge. Once inflated (f at its limit) the flow attaches as the separated fraction relaxes in the
stall model's lag (aerodynamics.stall_step: reattachment_lag_chords chord transit times, Goman &
Khrabrov 1994): the attached share a blends the drag body into the wing at its trimmed glide with the
brakes stowed (the lift and drag of the whole system in that glide, so the blend's equilibrium is the
wing model's trim), lift acting normal to the relative wind toward the heading. The path turns from
the fall toward the glide and the canopy turns from above the jumper along the relative wind (in 3-D:
rolled toward a relative wind across the heading, as after a cutaway from a spin) to its trimmed angle,
level. That attitude is the target the opening's follows (trailing.py), from the jumper's at line
stretch. At a = HANDOVER_ATTACHED the wing model takes over: same c.g. and attitude (by then the
trim angle of attack on the present path), no rotation, the toggles up and the brakes stowed; its
velocity is solved so that the impulse of body and carried air is unchanged.

The attitude is held over a step (zero-order hold, as the stepper holds its inputs), and so is the
air density: the fluid mass changes with density between steps as the wing model's does.

The step is compiled (opening_step) and carried in one array (Opening.state, OPENING_*); the jump
takes the opening in blocks of its frame loop (advance_opening) that end before the step after which
the wing model takes over; that step is a block of one, after which the jump hands over. So a jump
gives the same floats however its steps are taken, one at a time (the live node) or thousands.
"""
import math
from typing import NamedTuple

import numpy as np

from ..compiled import compiled
from ..physics.atmosphere import G0_MPS2, air_values
from ..physics.integrator import ButcherTable, combined_stages_into, stage_input
from ..physics.layout import Field, Layout
from ..physics.rotation import cross, dcm_rows, dot, matvec, matvec_transposed, quaternion_from_euler, scale, sub
from ..physics.trailing import (ATTITUDE_PITCH, ATTITUDE_ROLL, ATTITUDE_TARGET, ATTITUDE_WIDTH, TARGET_NONE,
                                TARGET_OPENING, body_rates_frd, settle, trailing_angles)
from ..physics.wind import WIND_SNAPSHOT, WIND_TURBULENT, advance_wind, restore_wind, save_wind, wind_at
from .observation import ROW_AIRSPEED, point_mass_row
from .simulator import EVENT_DUE, NOISE_USED, RAN, TOUCHED_DOWN, load_factor, trim_glide

HANDOVER_ATTACHED = 0.95   # attached share of the flow at which the wing model takes over
# The fill follows x^2 up to this x, then eases (a choice): the last 0.19 of the area fills over 0.21
# of t_inflation where the x^2 law took 0.1, so a full canopy is reached at 1.11 t_inflation.
FILL_EASED_FROM = 0.9
MIN_LAG_AIRSPEED_MPS = 0.5  # the lag's c / V at no less than this, as the stall model's

# What an opening carries from step to step (Opening.state): the c.g. and the impulse of body and
# carried air, NED; the c.g.'s velocity and the wind at it as the last step ended; the time since line
# stretch, the attached share of the flow and the attitude held over the next step (trailing.ATTITUDE_*).
OPENING = Layout(
    Field("position", 3, "m", "NED", "the c.g."),
    Field("impulse", 3, "N s", "NED", "of body and carried air"),
    Field("velocity", 3, "m/s", "NED", "the c.g.'s over the ground"),
    Field("wind", 3, "m/s", "NED", "at the c.g."),
    Field("elapsed", 1, "s", "", "since line stretch"),
    Field("attached", 1, "-", "", "the attached share of the flow"),
    Field("attitude", ATTITUDE_WIDTH, "", "", "trailing.ATTITUDE"),
)
OPENING_POSITION, OPENING_IMPULSE, OPENING_VELOCITY = OPENING["position"], OPENING["impulse"], OPENING["velocity"]
OPENING_WIND, OPENING_ELAPSED, OPENING_ATTACHED = OPENING["wind"], OPENING["elapsed"], OPENING["attached"]
OPENING_ATTITUDE = OPENING["attitude"]
OPENING_INTEGRATED = OPENING.span("position", "impulse")  # what the Runge-Kutta method steps
OPENING_WIDTH = OPENING.width


class WingTrim:
    """The wing's trimmed glide with the brakes stowed, as the surge blends toward it: the whole
    system's lift and drag coefficients on the canopy area and the c.g.'s angle of attack."""

    def __init__(self, simulator, stowed_brake, rho_kgpm3):
        props = simulator.mass_props
        v_air_frd, pitch_rad = trim_glide(simulator.aero, props, rho_kgpm3, delta_s=stowed_brake)
        self.alpha_rad = math.atan2(v_air_frd[2], v_air_frd[0])
        gamma = pitch_rad - self.alpha_rad            # the glide's flight-path angle (negative: descending)
        airspeed = float(np.linalg.norm(v_air_frd))
        q_s = 0.5 * rho_kgpm3 * airspeed ** 2 * simulator.aero.area_m2
        weight = props.mass_kg * G0_MPS2              # the aerodynamic force carries it, straight up
        self.CD = weight * -math.sin(gamma) / q_s     # along the relative wind's reverse
        self.CL = weight * math.cos(gamma) / q_s      # normal to it


class OpeningConstants(NamedTuple):
    """What stays fixed through one opening, for the compiled step (its values cross the call as a
    plain tuple, as the canopy's do: simulator.advance_canopy)."""

    mass_kg: float
    fluid_mass_per_rho_m3: np.ndarray   # (3, 3), body axes: the wing's apparent mass and enclosed air
    r_payload_from_cg_m: np.ndarray     # (3,), FRD
    heading_rad: float
    inflation_s: float
    area_limit: float                   # the share of the area the canopy can inflate to
    flies: bool                         # False when the flow never attaches (a slider hang-up)
    drag_body_cd: float                 # separated-flow drag at the stowed brake setting
    payload_drag_area_m2: float         # CD S of the jumper
    towed_drag_area_m2: float           # CD S of the pilot chute and bag at line stretch
    lag_chords: float                   # reattachment lag, in chord transit times
    chord_m: float
    area_m2: float
    trim_alpha_rad: float               # WingTrim's
    trim_cd: float
    trim_cl: float


@compiled
def area_fraction(constants, elapsed_s):
    """Inflated share f of the canopy's area elapsed_s after line stretch: x^2 with x = t / t_inflation
    until FILL_EASED_FROM of the share it can reach, f_max, then the parabola that meets it with the same
    slope and reaches f_max with none, at x = sqrt(f_max) / FILL_EASED_FROM."""
    limit = constants.area_limit
    if constants.inflation_s <= 0.0:
        return limit
    x = elapsed_s / (constants.inflation_s * math.sqrt(limit))  # x^2 f_max is the unbounded x^2 law
    if x <= FILL_EASED_FROM:
        return limit * x * x
    full_x = 1.0 / FILL_EASED_FROM
    if x >= full_x:
        return limit
    return limit * (1.0 - FILL_EASED_FROM / (full_x - FILL_EASED_FROM) * (full_x - x) ** 2)


@compiled
def held_attitude(constants, state):
    """q body FRD -> NED of an opening's state (OPENING_*): the attitude held over its next step."""
    attitude = state[OPENING_ATTITUDE]
    return quaternion_from_euler(attitude[ATTITUDE_ROLL], attitude[ATTITUDE_PITCH], constants.heading_rad)


@compiled
def lift_direction_ned(v_air_ned, heading_rad):
    """Unit normal to the relative wind in the heading's vertical plane, toward the heading when falling
    and up when gliding: the lift of a wing flying that way (a tuple)."""
    speed = math.sqrt(dot(v_air_ned, v_air_ned))
    if speed <= 1e-9:
        return (0.0, 0.0, 0.0)
    along = (v_air_ned[0] * math.cos(heading_rad) + v_air_ned[1] * math.sin(heading_rad)) / speed
    down = v_air_ned[2] / speed
    return (down * math.cos(heading_rad), down * math.sin(heading_rad), -along)


@compiled
def attitude_target(constants, attached, v_air_ned):
    """(pitch, roll) [rad] at the heading the opening's attitude settles toward: with the flow
    separated, the lines (body z) along the relative wind in 3-D; as the flow attaches the roll goes to
    zero and the pitch to the wing's trim angle of attack on the path in the heading's vertical plane."""
    blend = min(1.0, attached / HANDOVER_ATTACHED)
    alpha = constants.trim_alpha_rad + (1.0 - blend) * (0.5 * math.pi - constants.trim_alpha_rad)
    return trailing_angles(v_air_ned, constants.heading_rad, alpha, 1.0 - blend)


@compiled
def fluid_mass_ned(constants, q_b2n, rho_kgpm3, fraction):
    """The carried air's mass tensor in NED, rho f^(3/2) C M C' (rows of a tuple)."""
    c_b2n = dcm_rows(q_b2n)
    per_rho = constants.fluid_mass_per_rho_m3
    s = rho_kgpm3 * fraction ** 1.5
    return (scale(s, matvec(c_b2n, matvec_transposed(per_rho, c_b2n[0]))),
            scale(s, matvec(c_b2n, matvec_transposed(per_rho, c_b2n[1]))),
            scale(s, matvec(c_b2n, matvec_transposed(per_rho, c_b2n[2]))))


@compiled
def impulse_of(constants, q_b2n, velocity_ned, wind_ned, rho_kgpm3, fraction):
    """Pi = m v + M (v - w) [N s], NED."""
    carried = matvec(fluid_mass_ned(constants, q_b2n, rho_kgpm3, fraction), sub(velocity_ned, wind_ned))
    m = constants.mass_kg
    return (m * velocity_ned[0] + carried[0], m * velocity_ned[1] + carried[1], m * velocity_ned[2] + carried[2])


@compiled
def velocity_of(constants, q_b2n, impulse_ned, wind_ned, rho_kgpm3, fraction):
    """v = w + (m 1 + M)^-1 (Pi - m w), NED: the 3x3 system solved by Cramer's rule (its inverse's
    columns are the cross products of its rows over the determinant)."""
    m = constants.mass_kg
    fluid = fluid_mass_ned(constants, q_b2n, rho_kgpm3, fraction)
    r0 = (m + fluid[0][0], fluid[0][1], fluid[0][2])
    r1 = (fluid[1][0], m + fluid[1][1], fluid[1][2])
    r2 = (fluid[2][0], fluid[2][1], m + fluid[2][2])
    b = sub(impulse_ned, scale(m, wind_ned))
    c12, c20, c01 = cross(r1, r2), cross(r2, r0), cross(r0, r1)
    det = dot(r0, c12)
    return (wind_ned[0] + (b[0] * c12[0] + b[1] * c20[0] + b[2] * c01[0]) / det,
            wind_ned[1] + (b[0] * c12[1] + b[1] * c20[1] + b[2] * c01[1]) / det,
            wind_ned[2] + (b[0] * c12[2] + b[1] * c20[2] + b[2] * c01[2]) / det)


@compiled
def aerodynamic_force_ned(constants, attached, v_air_ned, rho_kgpm3, fraction):
    """Drag body blended into the flying wing by the attached share a (module docstring) [N]; both act
    on the inflated area f S, so a canopy that can fill only part of itself (a malfunction's) flies on
    that part, as the wing model does with it."""
    speed = math.sqrt(dot(v_air_ned, v_air_ned))
    inflated_m2, a = fraction * constants.area_m2, attached
    drag_area = ((1.0 - a) * (inflated_m2 * constants.drag_body_cd + constants.payload_drag_area_m2
                              + (1.0 - fraction) * constants.towed_drag_area_m2)
                 + a * inflated_m2 * constants.trim_cd)
    half_rho_v = 0.5 * rho_kgpm3 * speed
    lift = scale(a * half_rho_v * speed * inflated_m2 * constants.trim_cl,
                 lift_direction_ned(v_air_ned, constants.heading_rad))
    return (-half_rho_v * drag_area * v_air_ned[0] + lift[0], -half_rho_v * drag_area * v_air_ned[1] + lift[1],
            -half_rho_v * drag_area * v_air_ned[2] + lift[2])


@compiled
def opening_rates(y, constants, q_b2n, attached, wind, rho_kgpm3, fraction, climb_rate_mps, tau_s):
    """d(position, impulse)/dt, NED: the c.g.'s velocity, and the weight and aerodynamic force; the
    climb rate in the wind's shear term is the c.g.'s as the step began (held)."""
    wind_ned, _ = wind_at(wind, -y[2], climb_rate_mps, tau_s)
    velocity = velocity_of(constants, q_b2n, y[3:6], wind_ned, rho_kgpm3, fraction)
    force = aerodynamic_force_ned(constants, attached, sub(velocity, wind_ned), rho_kgpm3, fraction)
    return np.array([velocity[0], velocity[1], velocity[2], force[0], force[1],
                     constants.mass_kg * G0_MPS2 + force[2]])


@compiled
def opening_step(state, constants, wind, rho_kgpm3, table, dt_s):
    """Advance an opening's state (OPENING_*) in place by dt_s in the wind of the step at density
    rho_kgpm3, attitude held (the Runge-Kutta method of a ButcherTable); returns the step's load
    factor. After the step the flow attaches in its lag once the canopy is inflated, the attitude
    settles toward its target on the new relative wind and the velocity is that of the impulse at the
    new attitude."""
    start_s = state[OPENING_ELAPSED]
    attached = state[OPENING_ATTACHED]
    q_held = held_attitude(constants, state)
    velocity_before = state[OPENING_VELOCITY]
    climb_rate_mps = -velocity_before[2]
    v_before = (velocity_before[0], velocity_before[1], velocity_before[2])
    y = state[OPENING_INTEGRATED].copy()
    stages = np.empty((table.b.shape[0], y.shape[0]))
    y_stage = np.empty(y.shape[0])
    for i in range(table.b.shape[0]):
        stage_input(y_stage, y, dt_s, table, stages, i)
        tau_s = table.c[i] * dt_s
        stages[i] = opening_rates(y_stage, constants, q_held, attached, wind, rho_kgpm3,
                                  area_fraction(constants, start_s + tau_s), climb_rate_mps, tau_s)
    combined_stages_into(state[OPENING_INTEGRATED], y, dt_s, table, stages)
    elapsed_s = start_s + dt_s
    state[OPENING_ELAPSED] = elapsed_s
    fraction = area_fraction(constants, elapsed_s)
    wind_ned, _ = wind_at(wind, -state[OPENING_POSITION][2], climb_rate_mps, dt_s)
    state[OPENING_WIND] = wind_ned
    v_air = sub(velocity_of(constants, q_held, state[OPENING_IMPULSE], wind_ned, rho_kgpm3, fraction), wind_ned)
    if constants.flies and fraction >= constants.area_limit:
        speed = max(math.sqrt(dot(v_air, v_air)), MIN_LAG_AIRSPEED_MPS)
        time_constant_s = constants.lag_chords * constants.chord_m / speed
        state[OPENING_ATTACHED] = 1.0 - (1.0 - attached) * math.exp(-dt_s / time_constant_s)
    target_pitch, target_roll = attitude_target(constants, state[OPENING_ATTACHED], v_air)
    settle(state[OPENING_ATTITUDE], TARGET_OPENING, target_pitch, target_roll, dt_s)
    velocity = velocity_of(constants, held_attitude(constants, state), state[OPENING_IMPULSE], wind_ned, rho_kgpm3,
                           fraction)
    state[OPENING_VELOCITY] = velocity
    return load_factor(v_before, velocity, dt_s)


@compiled
def payload_down_m(state, constants):
    """NED down coordinate of the jumper under an opening canopy [m]."""
    c_b2n = dcm_rows(held_attitude(constants, state))
    return state[OPENING_POSITION][2] + dot(c_b2n[2], constants.r_payload_from_cg_m)


@compiled
def opening_row(row, state, constants, wind, atmosphere_law, ground_elevation_m, load, landed, tau_s):
    """Write an opening's observation row (ROW_*): its attitude, the separated share of its flow as the
    stall fraction, its inflated share; at rest once landed."""
    moving = state[OPENING_VELOCITY]
    velocity = (0.0, 0.0, 0.0) if landed else (moving[0], moving[1], moving[2])
    rates = (0.0, 0.0, 0.0) if landed else body_rates_frd(state[OPENING_ATTITUDE])
    point_mass_row(row, state[OPENING_POSITION], velocity, held_attitude(constants, state), rates,
                   constants.r_payload_from_cg_m, wind, atmosphere_law, ground_elevation_m, load,
                   1.0 - state[OPENING_ATTACHED], area_fraction(constants, state[OPENING_ELAPSED]), tau_s)


@compiled
def advance_opening(state, constant_values, rows, wind_state, noise, environment, span_m, airspeed_mps, hand_over):
    """Up to len(rows) steps of an opening, its state (OPENING_*) and the wind state advanced in place,
    writing row k of step k: the wind over the step, opening_step, touchdown (the jumper on the
    ground) and the step's row. Returns (steps taken, how it ended: RAN, NOISE_USED, TOUCHED_DOWN, or
    EVENT_DUE at the step after which the flow is attached enough for the wing model to take over:
    with hand_over that step is taken and ends the call (its row unwritten: the wing's is the step's
    observation), the caller to hand over; without, it is taken
    back, the wind's with it, to be taken as a block of its own). environment is
    Environment.kernel_values (environment.py)."""
    atmosphere_law, ground_elevation_m, table_values, dt_s = environment
    turbulent = wind_state[WIND_TURBULENT]
    constants, table = OpeningConstants(*constant_values), ButcherTable(*table_values)
    saved_state, saved_wind = np.empty(OPENING_WIDTH), np.empty(WIND_SNAPSHOT)
    for k in range(rows.shape[0]):
        if turbulent and k >= noise.shape[0]:
            return k, NOISE_USED
        saved_state[:] = state
        save_wind(wind_state, saved_wind)
        height = -state[OPENING_POSITION][2]
        rho = air_values(atmosphere_law, height + ground_elevation_m)[0]
        wind = advance_wind(wind_state, noise[k if turbulent else 0], height, airspeed_mps, constants.heading_rad,
                            span_m, dt_s)
        load = opening_step(state, constants, wind, rho, table, dt_s)
        if payload_down_m(state, constants) >= 0.0:
            opening_row(rows[k], state, constants, wind, atmosphere_law, ground_elevation_m, load, True, dt_s)
            return k + 1, TOUCHED_DOWN
        if state[OPENING_ATTACHED] >= HANDOVER_ATTACHED:
            if hand_over:
                return k + 1, EVENT_DUE
            state[:] = saved_state
            restore_wind(wind_state, saved_wind)
            return k, EVENT_DUE
        opening_row(rows[k], state, constants, wind, atmosphere_law, ground_elevation_m, load, False, dt_s)
        airspeed_mps = rows[k, ROW_AIRSPEED]
    return rows.shape[0], RAN


class Opening:
    """One canopy's opening (module docstring), stepped like the freefall in jump.py.

    simulator : the canopy's ParafoilSimulator (its canopy, mass properties and atmosphere)
    payload_ned_m, velocity_ned_mps : the jumper at line stretch and the velocity of every point
    attitude : the jumper's at line stretch (trailing.ATTITUDE_*), the opening's first
    wind_ned_mps : the wind at the jumper at line stretch
    area_limit : the share of the area the canopy can inflate to (1, or a malfunction's)
    flies : False when the flow never attaches (a slider hang-up)
    towed_drag_area_m2 : the pilot chute's and bag's drag area on the lines at line stretch
    """

    def __init__(self, simulator, payload_ned_m, velocity_ned_mps, attitude, wind_ned_mps, heading_rad, inflation_s,
                 stowed_brake, wing_trim, area_limit=1.0, flies=True, towed_drag_area_m2=0.0):
        self.simulator = simulator
        aero, props = simulator.aero, simulator.mass_props
        self.constants = OpeningConstants(
            props.mass_kg, props.fluid_mass_per_rho_m3, props.r_payload_from_cg_m, float(heading_rad),
            float(inflation_s), float(area_limit), bool(flies),
            aero.CD_post_stall + aero.CD_post_stall_delta_s * stowed_brake,
            aero.payload_drag_area_m2 * aero.payload_drag_coefficient, float(towed_drag_area_m2),
            aero.reattachment_lag_chords, aero.chord_m,
            aero.area_m2, wing_trim.alpha_rad, wing_trim.CD, wing_trim.CL)
        velocity = np.asarray(velocity_ned_mps, dtype=float)
        state = self.state = np.zeros(OPENING_WIDTH)
        wind_ned = np.asarray(wind_ned_mps, dtype=float)
        state[OPENING_VELOCITY] = velocity
        state[OPENING_WIND] = wind_ned
        state[OPENING_ATTITUDE] = attitude
        state[OPENING_ATTITUDE][ATTITUDE_TARGET] = TARGET_NONE  # offsets from the opening's target: formed next
        state[OPENING_POSITION] = np.asarray(payload_ned_m, dtype=float) - self.payload_offset_ned_m()
        rho = simulator.environment.air_at(self.height_m).rho_kgpm3
        state[OPENING_IMPULSE] = impulse_of(self.constants, self.attitude(), velocity, wind_ned, rho,
                                            area_fraction(self.constants, 0.0))

    # -- what the opening has reached --------------------------------------------------------
    @property
    def position_ned_m(self):
        return self.state[OPENING_POSITION].copy()

    @property
    def impulse_ned(self):
        return self.state[OPENING_IMPULSE].copy()

    @property
    def velocity_ned_mps(self):
        return self.state[OPENING_VELOCITY].copy()

    @property
    def wind_ned_mps(self):
        """At the c.g. as the last step ended."""
        return self.state[OPENING_WIND].copy()

    @property
    def height_m(self):
        return -float(self.state[OPENING_POSITION][2])

    @property
    def angles(self):
        """The attitude as trailing.ATTITUDE_* (pitch, roll, their rates and offsets), a copy."""
        return self.state[OPENING_ATTITUDE].copy()

    def attitude(self):
        """q body FRD -> NED: at the heading, settling toward the lines along the relative wind while the
        flow is separated and toward the wing's trim angle as it attaches."""
        return held_attitude(self.constants, self.state)

    def payload_offset_ned_m(self):
        """From the c.g. to the jumper, NED [m]."""
        return np.array(matvec(dcm_rows(self.attitude()), self.constants.r_payload_from_cg_m))

    # -- a step ----------------------------------------------------------------------------------
    def step(self, wind, rho_kgpm3, dt_s):
        """Advance dt_s in the wind of the step (wind.WindStep) at density rho_kgpm3 (held over the
        step); returns the load factor of the step."""
        return opening_step(self.state, self.constants, wind, rho_kgpm3, self.simulator.environment.table, dt_s)
