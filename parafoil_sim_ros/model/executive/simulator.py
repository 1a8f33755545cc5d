"""The stepper: one fixed-step frame runs the models in order (JSBSim's FGFDMExec picture).

    Toggles      command -> rate-limited positions -> delta_s, delta_a      (toggles.py)
    Stall        canopy angle of attack, brakes -> separated fraction       (aerodynamics.py)
    Atmosphere   altitude -> rho, p, T                                     (atmosphere.py)
    Wind         mean + shear + turbulence over the step, looked up at the  (wind.py)
                 canopy and the payload inside the derivative
    MassBalance  rho -> apparent mass, 6x6 generalized mass inverse        (equations_of_motion.py)
    Propagate    RK4 of the equations of motion with the loads above       (integrator.py,
                 aerodynamics.py, equations_of_motion.py)
    Checks       quaternion renormalised; NaN -> SimulationDiverged; a ram-air canopy below its
                 jumper's horizon -> LinesSlack; ground contact

Inputs that come from the first four models are held over the step (zero-order hold), as a
100 Hz frame-based simulator does, except the gusts, which change linearly over it so that the
canopy feels their rate (the apparent-mass gust load). The physics depends only on the number of steps taken and
the commands given at each, never on wall-clock time.

The frame is one compiled function (advance_canopy) that takes many steps in a call, so a headless
run or a batch pays Python's cost once per block of steps, not per step; the live node calls it for
one step at a time. Either way every step runs the same compiled code and gives the same floats.
The generalized mass is re-formed inside it whenever rho has moved by RHO_REFACTOR_TOLERANCE.
"""
import math

import numpy as np

from ..compiled import compiled
from ..files.canopy import AeroParameters, aero_parameters, mass_parameters
from ..physics.aerodynamics import (ATTACHED, ROUND, StallState, canopy_angle_of_attack, payload_loads, stall_law,
                                    stall_step)
from ..physics.atmosphere import G0_MPS2, air_values
from ..physics.equations_of_motion import (StepInputs, air_data, form_generalized_mass, generalized_mass, point_wind,
                                           state_derivative, step_inputs)
from ..physics.integrator import ButcherTable, propagate_into
from ..physics.layout import Field, Layout
from ..physics.mass_properties import MassProperties, system_mass_properties
from ..physics.rotation import (add, cross, dcm_body_to_ned, dcm_rows, dot, heading_of, matvec, matvec_transposed,
                                point_down_m, quaternion_from_euler, sub)
from ..physics.state import MOTION, OMEGA, QUATERNION, VELOCITY, make_state
from ..physics.toggles import BRAKE_MAPPINGS, TogglePositions, check_toggle, deflection_values, follow_commands
from ..physics.wind import WIND_TURBULENT, advance_wind
from .environment import Environment
from .observation import (FLYING, ROW_AIRSPEED, ROW_ALPHA, ROW_BETA, ROW_INFLATED_SHARE, ROW_JUMPER_FROM_CG,
                          ROW_LOAD_FACTOR, ROW_PRESSURE, ROW_RHO, ROW_STALL_FRACTION, ROW_TEMPERATURE, ROW_TOGGLE_LEFT,
                          ROW_TOGGLE_RIGHT, ROW_V_AIR, ROW_VELOCITY_NED, ROW_WIDTH, ROW_WIND, ROW_X, Observation,
                          StepBlock, Touchdown)

# The generalized mass is re-inverted when rho has changed by more than this fraction since the
# last inversion (about every metre of altitude in the ISA): apparent mass tracks rho to 1e-4.
RHO_REFACTOR_TOLERANCE = 1e-4
TRIM_TOLERANCE = 1e-9


class NoSteadyGlide(ValueError):
    """A canopy and payload with no steady glide to start from (their coefficients or geometry give
    none): a bad canopy file, refused like one."""


class SimulationStopped(RuntimeError):
    """A step the model cannot take; the simulator keeps its last state and takes no more. kind names
    why, as the run's event does."""

    kind = "stopped"

    def __init__(self, step_index, t_s, message):
        super().__init__(message)
        self.step_index = step_index
        self.t_s = t_s


class SimulationDiverged(SimulationStopped):
    """The step that produced a non-finite state; the simulator keeps its last finite state."""

    kind = "diverged"

    def __init__(self, step_index, t_s, bad_entries):
        super().__init__(step_index, t_s, f"state became non-finite at step {step_index} (t = {t_s:.2f} s) in "
                                          f"{bad_entries}; the last finite state is kept")


class LinesSlack(SimulationStopped):
    """The step after which a ram-air canopy's lines would be slack: the canopy below its jumper's
    horizon, or the lines asked to push rather than pull (line_tension_n). A rigid body of canopy and
    jumper is no model of that (a tumble). The last state, with the lines taut, is kept."""

    kind = "lines_slack"

    def __init__(self, step_index, t_s, elevation_rad, tension_n):
        what = (f"the canopy fell {math.degrees(-elevation_rad):.0f} deg below the jumper's horizon"
                if elevation_rad < 0.0 else f"the lines' tension fell to {tension_n:.0f} N")
        super().__init__(step_index, t_s, f"{what} at step {step_index} (t = {t_s:.2f} s): the lines would be "
                                          "slack, which this rigid-body model cannot fly; the last state with "
                                          "them taut is kept")


class ActionRefused(ValueError):
    """A jump action that cannot be taken now; the message says why."""


class Simulator:
    """What the run core steps (core/session.py): a start under canopy (ParafoilSimulator) or a whole
    jump (jump.JumpSimulator), in an Environment (environment.py). A simulator keeps

        observation    the Observation of the present state (observation.py)
        step_index     the steps taken since reset; touchdown, a Touchdown once landed
        events         (kind, detail) pairs since the run core last took them (it clears them)

    and takes
        reset()            back to the run's start, its Observation
        advance(commands)  up to len(commands) steps, the StepBlock of those taken: each phase's
                           frame loop, compiled, runs for a block; a live step is a block of one
        act(action)        a jump action between steps, a sentence, or ActionRefused
    """

    environment: Environment

    @property
    def dt_s(self):
        return self.environment.dt_s

    @property
    def wind(self):
        return self.environment.wind

    def step(self, left_command, right_command):
        """Advance one dt_s with the given toggle commands in [0, 1]; return the Observation."""
        self.advance(np.array([[check_toggle("left", left_command), check_toggle("right", right_command)]]))
        return self.observation

    def act(self, action):
        raise ActionRefused(f"{action}: this scenario starts under canopy (it has no jump section)")


class ParafoilSimulator(Simulator):
    """Canopy + payload over flat ground at height 0, a Simulator in an Environment (environment.py:
    the air, the wind, the ground and the step; ISA, calm, 0.01 s by default).

    heading_rad is the NED yaw (compass bearing). Positions are NED metres of the c.g. with the
    ground at down = 0; altitude_m, north_m, east_m place the jumper (the payload's c.g.) at the
    start. The run starts in the trimmed glide (a round canopy's trimmed descent) unless
    initial_velocity_ned_mps gives the c.g.'s velocity over the ground, then level at heading_rad
    with no rotation (a release from an aircraft).
    The flight ends when the payload reaches the ground; touchdown speeds are the payload's
    (the c.g.'s plus omega x r) at that instant.
    """

    def __init__(self, canopy, payload_mass_kg, *, altitude_m, heading_rad=0.0, north_m=0.0, east_m=0.0,
                 environment=None, payload_inertia_kgm2=None, initial_velocity_ned_mps=None):
        if not (math.isfinite(altitude_m) and altitude_m > 0):
            raise ValueError(f"initial altitude_m must be finite and > 0, got {altitude_m}")
        for name, value in (("heading", heading_rad), ("north_m", north_m), ("east_m", east_m)):
            if not math.isfinite(value):
                raise ValueError(f"{name} must be finite, got {value}")
        if initial_velocity_ned_mps is not None:
            initial_velocity_ned_mps = np.array(initial_velocity_ned_mps, dtype=float)
            if initial_velocity_ned_mps.shape != (3,) or not np.all(np.isfinite(initial_velocity_ned_mps)):
                raise ValueError(f"initial velocity must be 3 finite numbers, got {initial_velocity_ned_mps}")
        self.canopy = canopy
        self.aero = aero_parameters(canopy)
        self.mass_props = system_mass_properties(mass_parameters(canopy), payload_mass_kg, payload_inertia_kgm2)
        self.environment = environment if environment is not None else Environment()
        self.initial = (altitude_m, heading_rad, north_m, east_m)
        self.initial_velocity_ned_mps = initial_velocity_ned_mps
        # The toggles' and the stall's values as advance_canopy takes them, plain tuples made once.
        # A round canopy's flow is separated by design: no stall model, the flow state stays ATTACHED.
        controls = canopy.controls
        self.control_values = (float(controls.toggle_rate_limit_per_s), float(controls.toggle_lag_s),
                               BRAKE_MAPPINGS[controls.brake_mapping], float(canopy.geometry.span_m))
        self.stall_values = ((True, stall_law(self.aero)) if canopy.stall is not None
                             else (False, (0.0,) * 5))
        self.carry = np.zeros(CARRY.width)
        self.role = "main"  # or "reserve" (jump.py): what the observations call this canopy
        self.reset()

    # -- a canopy that has opened (jump.py) ---------------------------------------------------------
    def begin_flight(self, cg_ned_m, q_b2n, impulse_ned, wind_ned_mps, step_index, stowed_brakes, malfunction=None):
        """Take over a jump from its opening (opening.py) as a flying wing: c.g. cg_ned_m, attitude
        q_b2n, no rotation, attached flow, toggles up and the brakes stowed at stowed_brakes (left,
        right; 0 for a released brake), with a malfunction (malfunctions.Malfunction) until it clears.
        The velocity is the one whose impulse of body and carried air is impulse_ned [N s], NED."""
        self.step_index = step_index
        self.touchdown = self.stopped = None
        self.toggles = TogglePositions(0.0, 0.0)
        self.stall = ATTACHED
        self.carry[CARRY_STOWED_LEFT], self.carry[CARRY_STOWED_RIGHT] = stowed_brakes
        self.malfunction = malfunction
        self._set_area_fraction(1.0 if malfunction is None else malfunction.model.area_fraction)
        air = self.environment.air_at(-float(cg_ned_m[2]))
        self._refresh_mass(air.rho_kgpm3)
        c_b2n = dcm_body_to_ned(q_b2n)
        wind_frd = c_b2n.T @ np.asarray(wind_ned_mps, dtype=float)
        fluid_mass = self._mass[0]
        m = self.mass_props.mass_kg
        v_frd = wind_frd + np.linalg.solve(m * np.eye(3) + fluid_mass, c_b2n.T @ impulse_ned - m * wind_frd)
        self.x = make_state(np.asarray(cg_ned_m, dtype=float), q_b2n, v_frd, np.zeros(3))
        self.observation = self._observe(air, self.wind.now(), 0.0)
        return self.observation

    def _set_area_fraction(self, fraction):
        """Fly with this share of the canopy's area (a malfunction's): the area times it, the air
        moving with the canopy times its 3/2 power (a volume)."""
        self.area_fraction = fraction
        props = self.mass_props
        self.flown_aero = self.aero._replace(area_m2=self.aero.area_m2 * fraction)
        fluid_share = fraction ** 1.5
        self.flown_mass_props = props._replace(fluid_mass_per_rho_m3=props.fluid_mass_per_rho_m3 * fluid_share,
                                               fluid_inertia_per_rho_m5=props.fluid_inertia_per_rho_m5 * fluid_share)
        # (mass properties, aerodynamic parameters) flown, as advance_canopy takes them: plain tuples made
        # once, not at each live step.
        self.body_values = tuple(self.flown_mass_props), tuple(self.flown_aero)

    def _refresh_mass(self, rho_kgpm3):
        self.carry[CARRY_MASS_RHO] = rho_kgpm3
        self._mass = generalized_mass(self.flown_mass_props, rho_kgpm3)

    def _change_area_fraction(self, fraction):
        """A malfunction's area change in flight: the generalized momentum of body and carried air
        (the generalized mass times [v_air, omega], equations_of_motion.py) is kept."""
        _, _, inverse_before = self._mass
        matrix_before = np.linalg.inv(inverse_before)
        self._set_area_fraction(fraction)
        self._refresh_mass(self.carry[CARRY_MASS_RHO])
        x = self.x
        wind_frd = dcm_body_to_ned(x[QUATERNION]).T @ self.observation.wind_ned_mps
        relative = np.concatenate((x[VELOCITY] - wind_frd, x[OMEGA]))
        relative = self._mass[2] @ (matrix_before @ relative)
        x[VELOCITY], x[OMEGA] = relative[:3] + wind_frd, relative[3:]

    # -- set-up ---------------------------------------------------------------------------
    def reset(self):
        """Back to the trimmed initial glide, hands up."""
        altitude_m, heading_rad, north_m, east_m = self.initial
        self.step_index = 0
        self.toggles = TogglePositions(0.0, 0.0)
        self.stall = ATTACHED
        self.touchdown = self.stopped = None
        self.malfunction = None
        self.events = []   # (kind, detail) since the session last took them: a brake released
        self.carry[CARRY_STOWED_LEFT] = self.carry[CARRY_STOWED_RIGHT] = 0.0
        self._set_area_fraction(1.0)
        air = self.environment.air_at(altitude_m)
        self._refresh_mass(air.rho_kgpm3)
        if self.initial_velocity_ned_mps is None:
            v_air, pitch = trim_glide(self.aero, self.mass_props, air.rho_kgpm3)
            q_b2n = quaternion_from_euler(0.0, pitch, heading_rad)
        else:
            q_b2n = quaternion_from_euler(0.0, 0.0, heading_rad)
        # the initial place is the jumper's (the payload's c.g.), the point every output reports
        jumper_from_cg_ned = dcm_body_to_ned(q_b2n) @ self.mass_props.r_payload_from_cg_m
        position = np.array([north_m, east_m, -altitude_m]) - jumper_from_cg_ned
        self.wind.reset(-position[2])
        if self.initial_velocity_ned_mps is None:
            x = make_state(position, q_b2n, v_air, np.zeros(3))
            x[VELOCITY] += dcm_body_to_ned(q_b2n).T @ air_data(x, self.mass_props, self.wind.now(), 0.0)[0]
        else:
            x = make_state(position, q_b2n, dcm_body_to_ned(q_b2n).T @ self.initial_velocity_ned_mps, np.zeros(3))
        self.x = x
        self.observation = self._observe(air, self.wind.now(), 0.0)
        return self.observation

    # -- steps ----------------------------------------------------------------------------
    @property
    def toggles(self):
        return TogglePositions(float(self.carry[CARRY_TOGGLE_LEFT]), float(self.carry[CARRY_TOGGLE_RIGHT]))

    @toggles.setter
    def toggles(self, positions):
        self.carry[CARRY_TOGGLE_LEFT], self.carry[CARRY_TOGGLE_RIGHT] = positions.left, positions.right

    @property
    def stall(self):
        return StallState(bool(self.carry[CARRY_SEPARATED]), float(self.carry[CARRY_STALL_FRACTION]))

    @stall.setter
    def stall(self, state):
        self.carry[CARRY_SEPARATED], self.carry[CARRY_STALL_FRACTION] = float(state.separated), state.fraction

    def advance(self, commands):
        """Take up to len(commands) steps, step i with the toggle commands commands[i] (an (n, 2)
        array of numbers in [0, 1], checked by the caller); the StepBlock of those taken. At least
        one is taken; fewer than asked when the payload touches down (the touchdown's is the last
        row) and while the canopy opens or malfunctions, when each step is taken on its own.
        Raises SimulationDiverged at a step that would make the state non-finite, LinesSlack at one
        that would take a ram-air canopy below its jumper's horizon (the steps before it are returned
        first)."""
        if self.stopped is not None:
            raise self.stopped
        if self.touchdown is not None:
            self.step_index += 1
            self.observation = self._landed_observation()
            return StepBlock.of(self.observation, self.dt_s)
        steady = self.malfunction is None
        wanted = len(commands) if steady else 1
        rows = np.empty((wanted, ROW_WIDTH))
        first, taken, status = self.step_index + 1, 0, RAN
        stowed_before = (self.carry[CARRY_STOWED_LEFT], self.carry[CARRY_STOWED_RIGHT])
        while taken < wanted and status == RAN:
            wind_state, noise = self.wind.kernel_state()
            steps, status = advance_canopy(
                self.x, self.carry, commands[taken:wanted], rows[taken:], wind_state, noise,
                self.environment.kernel_values, *self.body_values, self._mass, self.control_values,
                self.stall_values, self._held_edge_values())
            self.wind.used_noise(steps)
            taken += steps
            if status == NOISE_USED:
                status = RAN
        if status == DIVERGED:
            names = ["north", "east", "down", "qw", "qx", "qy", "qz", "u", "v", "w", "p", "q", "r"]
            self.stopped = SimulationDiverged(first + taken, (first + taken) * self.dt_s,
                                              [n for n, ok in zip(names, np.isfinite(rows[taken, ROW_X])) if not ok])
        elif status == LINES_SLACK:
            props = self.mass_props
            self.stopped = LinesSlack(first + taken, (first + taken) * self.dt_s,
                                      canopy_elevation_rad(dcm_rows(rows[taken][QUATERNION]),
                                                           sub(props.r_canopy_from_cg_m, props.r_payload_from_cg_m)),
                                      self.carry[CARRY_LINE_TENSION_N])
        if self.stopped is not None and taken == 0:
            raise self.stopped
        self.step_index += taken
        for side, before, now in zip(("left", "right"), stowed_before,
                                     (self.carry[CARRY_STOWED_LEFT], self.carry[CARRY_STOWED_RIGHT])):
            if before > 0.0 and now == 0.0:
                self.events.append(("brake_released", f"{side} brake released at {-self.x[2]:.0f} m"))
        if status == TOUCHED_DOWN:
            c = self.carry
            self.touchdown = Touchdown((self.step_index - 1 + c[CARRY_TOUCHDOWN_FRACTION]) * self.dt_s,
                                       float(c[CARRY_TOUCHDOWN_DOWN_MPS]), float(c[CARRY_TOUCHDOWN_HORIZONTAL_MPS]))
        rows[:taken, ROW_INFLATED_SHARE] = self.area_fraction
        block = StepBlock(first, self.dt_s, rows[:taken], FLYING, self.role,
                          "none" if self.malfunction is None else self.malfunction.kind,
                          taken - 1 if status == TOUCHED_DOWN else taken, self.touchdown)
        self.observation = block.observation(taken - 1)
        if self.malfunction is not None:
            self._malfunction_after(self.malfunction.after(self.toggles, self.dt_s, self.brakes_stowed))
        return block

    @property
    def brakes_stowed(self):
        """(left, right): a brake still stowed (held at its setting until its toggle is pulled to it)."""
        return self.carry[CARRY_STOWED_LEFT] > 0.0, self.carry[CARRY_STOWED_RIGHT] > 0.0

    def _malfunction_after(self, malfunction):
        if malfunction is None and self.area_fraction != 1.0:
            self._change_area_fraction(1.0)
        self.malfunction = malfunction

    def _held_edge_values(self):
        """(left, right trailing-edge deflection a malfunction holds down, whether the toggles act) as
        advance_canopy takes them: none held and the toggles acting without a malfunction."""
        if self.malfunction is None:
            return NO_MALFUNCTION
        malfunction = self.malfunction
        held = (malfunction.held_edge, 0.0) if malfunction.side == "left" else (0.0, malfunction.held_edge)
        return (*held, malfunction.model.toggles_act)

    def _observe(self, air, wind, tau_s):
        """The Observation of the present state, with the wind at the canopy tau_s into the step."""
        wind_ned, v_air, (airspeed, alpha, beta), canopy = air_data(self.x, self.mass_props, wind, tau_s)
        self.carry[CARRY_AIRSPEED] = airspeed
        self.carry[CARRY_CANOPY_AIRSPEED], self.carry[CARRY_CANOPY_ALPHA] = canopy
        return Observation(self.step_index, self.step_index * self.dt_s, self.x.copy(), self.toggles,
                           airspeed, alpha, beta, self.stall.fraction, np.array(v_air), np.array(wind_ned),
                           air.rho_kgpm3, air.pressure_pa, air.temperature_k, False, None,
                           phase=FLYING, canopy=self.role,
                           malfunction="none" if self.malfunction is None else self.malfunction.kind,
                           inflated_share=self.area_fraction,
                           jumper_from_cg_frd_m=tuple(self.mass_props.r_payload_from_cg_m.tolist()))

    def _landed_observation(self):
        previous = self.observation
        return Observation(self.step_index, self.step_index * self.dt_s, previous.x, previous.toggles,
                           0.0, 0.0, 0.0, 0.0, np.zeros(3), previous.wind_ned_mps, previous.rho_kgpm3,
                           previous.pressure_pa, previous.temperature_k, True, self.touchdown, canopy=self.role,
                           inflated_share=previous.inflated_share, jumper_from_cg_frd_m=previous.jumper_from_cg_frd_m)


# What one step carries to the next besides the state x and the wind (ParafoilSimulator.carry):
# the toggle positions, the stall state, the airspeeds and canopy angle of attack of the step's end
# (the next step's turbulence and stall are judged by them), a touchdown's interpolation, and the
# density at which the generalized mass was last formed.
# A stowed brake's setting (0 once released) is carried too: it holds that trailing edge down until
# the toggle is pulled to it, which releases it (docs/model.md section 10). So is the lines' tension
# over the last step (line_tension_n), which a LinesSlack reports.
CARRY = Layout(
    Field("toggle_left", 1, "-"), Field("toggle_right", 1, "-"),
    Field("separated", 1, "-", "", "1 while the flow is separated (aerodynamics.StallState)"),
    Field("stall_fraction", 1, "-"),
    Field("airspeed", 1, "m/s", "", "at the c.g., as the step ended"),
    Field("canopy_airspeed", 1, "m/s", "", "at the canopy, as the step ended"),
    Field("canopy_alpha", 1, "rad", "FRD", "the canopy's angle of attack, as the step ended"),
    Field("touchdown_fraction", 1, "-", "", "of the last step, to the payload's ground crossing"),
    Field("touchdown_down", 1, "m/s", "NED", "the payload's at touchdown"),
    Field("touchdown_horizontal", 1, "m/s", "", "the payload's at touchdown"),
    Field("stowed_left", 1, "-", "", "a stowed brake's setting, 0 once released"),
    Field("stowed_right", 1, "-"),
    Field("mass_rho", 1, "kg/m^3", "", "the density the generalized mass was last formed at"),
    Field("line_tension", 1, "N", "", "the lines' pull over the last step (line_tension_n)"),
)
CARRY_TOGGLE_LEFT, CARRY_TOGGLE_RIGHT = CARRY["toggle_left"], CARRY["toggle_right"]
CARRY_SEPARATED, CARRY_STALL_FRACTION = CARRY["separated"], CARRY["stall_fraction"]
CARRY_AIRSPEED, CARRY_CANOPY_AIRSPEED, CARRY_CANOPY_ALPHA = (CARRY["airspeed"], CARRY["canopy_airspeed"],
                                                             CARRY["canopy_alpha"])
CARRY_TOUCHDOWN_FRACTION, CARRY_TOUCHDOWN_DOWN_MPS = CARRY["touchdown_fraction"], CARRY["touchdown_down"]
CARRY_TOUCHDOWN_HORIZONTAL_MPS = CARRY["touchdown_horizontal"]
CARRY_STOWED_LEFT, CARRY_STOWED_RIGHT = CARRY["stowed_left"], CARRY["stowed_right"]
CARRY_MASS_RHO, CARRY_LINE_TENSION_N = CARRY["mass_rho"], CARRY["line_tension"]
# How a call of advance_canopy ended: every step taken; stopped before a step because the drawn
# noise is used up; the last step touched down; the step after the last would make the state non-finite (it is
# written to the next row, the state keeps the last finite one); the last step released a stowed
# brake (the block ends there, so its event is stamped with that step however the steps are taken);
# the jump's blocks (jump.advance_freefall, opening.advance_opening) stop before a step at which the
# jumper's own logic acts, which the jump then takes as a block of one (EVENT_DUE).
# A ram-air canopy's step that would take it below its jumper's horizon, or leave its lines pushing,
# ends the call like a diverged one, keeping the state before it (LINES_SLACK; canopy_elevation_rad,
# line_tension_n).
RAN, NOISE_USED, TOUCHED_DOWN, DIVERGED, BRAKE_RELEASED, EVENT_DUE, LINES_SLACK = range(7)
NO_MALFUNCTION = (0.0, 0.0, True)
ZERO_3 = np.zeros(3)


@compiled
def canopy_elevation_rad(c_b2n, canopy_from_payload_frd_m):
    """The angle [rad] of the canopy's centre above the payload's horizon (the line from the payload to
    the canopy against the horizontal plane), the body's attitude the rows c_b2n of its DCM."""
    line_ned = matvec(c_b2n, canopy_from_payload_frd_m)
    length = math.sqrt(line_ned[0] ** 2 + line_ned[1] ** 2 + line_ned[2] ** 2)
    return math.asin(max(-1.0, min(1.0, -line_ned[2] / length)))


@compiled
def payload_velocity_ned(x, c_b2n, r_payload_from_cg_m):
    """The payload's velocity over the ground, NED: C (v + omega x r) (a tuple)."""
    return matvec(c_b2n, add(x[VELOCITY], cross(x[OMEGA], r_payload_from_cg_m)))


@compiled
def line_tension_n(mass_props, aero, x_before, c_before, x_after, c_after, wind, rho_kgpm3, dt_s):
    """The lines' pull on the payload along them [N] over a step from x_before to x_after (c_before and
    c_after the rows of their DCMs): what the payload's motion asks of them beyond its weight and its own
    drag, m_p (a_p - g) - D_p, on the line from the payload to the canopy. Negative, the lines would
    have to push: they are slack. a_p is the payload's acceleration over the step; m_p its share of
    the rigid mass by the lever rule, M |r_canopy| / |r_canopy - r_payload| (canopy and payload on
    either side of the c.g., mass_properties.py); D_p its drag in the wind at it (aerodynamics.payload_loads)."""
    r_payload, r_canopy = mass_props.r_payload_from_cg_m, mass_props.r_canopy_from_cg_m
    line_frd = sub(r_canopy, r_payload)
    line_length = math.sqrt(dot(line_frd, line_frd))
    payload_mass = mass_props.mass_kg * math.sqrt(dot(r_canopy, r_canopy)) / line_length
    v_before = payload_velocity_ned(x_before, c_before, r_payload)
    v_after = payload_velocity_ned(x_after, c_after, r_payload)
    wind_payload, _ = point_wind(x_after, c_after, matvec(c_after, x_after[7:10]), x_after[10:13], r_payload, wind,
                                 dt_s)
    drag_frd, _ = payload_loads(aero, r_payload, sub(x_after[7:10], matvec_transposed(c_after, wind_payload)),
                                x_after[10:13], rho_kgpm3)
    drag_ned = matvec(c_after, drag_frd)
    line_ned = matvec(c_after, line_frd)
    pull = 0.0
    for i in range(3):
        gravity = G0_MPS2 if i == 2 else 0.0
        pull += (payload_mass * ((v_after[i] - v_before[i]) / dt_s - gravity) - drag_ned[i]) * line_ned[i]
    return pull / line_length


@compiled
def load_factor(v_before_ned_mps, v_after_ned_mps, dt_s):
    """|a - g| / g over a step: the specific force the payload feels, in g (1 in steady flight)."""
    north, east = (v_after_ned_mps[0] - v_before_ned_mps[0]) / dt_s, (v_after_ned_mps[1] - v_before_ned_mps[1]) / dt_s
    down = (v_after_ned_mps[2] - v_before_ned_mps[2]) / dt_s - G0_MPS2
    return math.sqrt(north ** 2 + east ** 2 + down ** 2) / G0_MPS2


@compiled
def advance_canopy(x, carry, commands, rows, wind_state, noise, environment, mass_values, aero_values, mass,
                   controls, stall, edges):
    """The frame, compiled: up to len(commands) steps of the models in order (module docstring),
    advancing x, carry (CARRY) and the wind state in place and writing row k (ROW_*) of step k; returns
    (steps taken, how it ended: RAN, NOISE_USED, TOUCHED_DOWN, DIVERGED, BRAKE_RELEASED or LINES_SLACK).

    environment is Environment.kernel_values (environment.py); wind_state and noise a WindField's
    kernel_state. mass_values and aero_values are the MassProperties and AeroParameters, and the
    environment's Butcher table, as plain tuples: numba types a namedtuple argument in Python, field
    by field (5 us a call for the canopy's 70), a plain tuple in C, and the kernel names the fields
    again at no cost.
    mass is the generalized mass (M_a, I_a, inverse) formed at carry[CARRY_MASS_RHO], re-formed in
    place when the density has moved RHO_REFACTOR_TOLERANCE from it; controls are (toggle
    rate limit [1/s], toggle lag [s], brake mapping, span [m]); stall is (has a stall model,
    aerodynamics.stall_law); edges are a malfunction's (_held_edge_values).
    """
    atmosphere_law, ground_elevation_m, table_values, dt_s = environment
    turbulent = wind_state[WIND_TURBULENT]
    mass_props, aero, table = MassProperties(*mass_values), AeroParameters(*aero_values), ButcherTable(*table_values)
    rate_limit_per_s, lag_s, brake_mapping, span_m = controls
    has_stall, law = stall
    held_left, held_right, toggles_act = edges
    fluid_mass, fluid_inertia, mass_matrix_inverse = mass
    r_payload = mass_props.r_payload_from_cg_m
    canopy_from_payload = sub(mass_props.r_canopy_from_cg_m, r_payload)
    x_next, stages, x_stage = np.empty(13), np.empty((table.b.shape[0], 13)), np.empty(13)  # the step's work
    for k in range(commands.shape[0]):
        if turbulent and k >= noise.shape[0]:
            return k, NOISE_USED
        height = -x[2]
        rho, pressure, temperature = air_values(atmosphere_law, height + ground_elevation_m)
        if abs(rho / carry[CARRY_MASS_RHO] - 1.0) > RHO_REFACTOR_TOLERANCE:
            form_generalized_mass(mass_props, rho, fluid_mass, fluid_inertia, mass_matrix_inverse)
            carry[CARRY_MASS_RHO] = rho
        left, right = follow_commands(carry[CARRY_TOGGLE_LEFT], carry[CARRY_TOGGLE_RIGHT], commands[k, 0],
                                      commands[k, 1], rate_limit_per_s, dt_s, lag_s)
        carry[CARRY_TOGGLE_LEFT], carry[CARRY_TOGGLE_RIGHT] = left, right
        released = False
        if toggles_act:
            if carry[CARRY_STOWED_LEFT] > 0.0 and left >= carry[CARRY_STOWED_LEFT]:
                carry[CARRY_STOWED_LEFT], released = 0.0, True
            if carry[CARRY_STOWED_RIGHT] > 0.0 and right >= carry[CARRY_STOWED_RIGHT]:
                carry[CARRY_STOWED_RIGHT], released = 0.0, True
        wind = advance_wind(wind_state, noise[k if turbulent else 0], height, carry[CARRY_AIRSPEED],
                            heading_of(x[QUATERNION]), span_m, dt_s)
        edge_left = max(left if toggles_act else 0.0, held_left, carry[CARRY_STOWED_LEFT])
        edge_right = max(right if toggles_act else 0.0, held_right, carry[CARRY_STOWED_RIGHT])
        delta_s, delta_a = deflection_values(edge_left, edge_right, brake_mapping)
        if has_stall:
            alpha_c = canopy_angle_of_attack(aero, carry[CARRY_CANOPY_ALPHA], delta_s)
            separated, fraction = stall_step(law, carry[CARRY_SEPARATED] != 0.0, carry[CARRY_STALL_FRACTION],
                                             alpha_c, delta_s, carry[CARRY_CANOPY_AIRSPEED], aero.chord_m, dt_s)
            carry[CARRY_SEPARATED], carry[CARRY_STALL_FRACTION] = 1.0 if separated else 0.0, fraction
        inputs = StepInputs(wind, rho, delta_s, delta_a, carry[CARRY_STALL_FRACTION], fluid_mass, fluid_inertia,
                            mass_matrix_inverse, True, ZERO_3, ZERO_3, G0_MPS2)
        propagate_into(x_next, stages, x_stage, x, dt_s, table, mass_props, aero, inputs)
        if not np.isfinite(np.sum(x_next)):  # a sum is finite only when every entry is
            rows[k][ROW_X] = x_next
            return k, DIVERGED
        c_now, c_next = dcm_rows(x[QUATERNION]), dcm_rows(x_next[QUATERNION])
        if aero.form != ROUND:
            carry[CARRY_LINE_TENSION_N] = line_tension_n(mass_props, aero, x, c_now, x_next, c_next, wind, rho,
                                                           dt_s)
            if canopy_elevation_rad(c_next, canopy_from_payload) < 0.0 or carry[CARRY_LINE_TENSION_N] < 0.0:
                rows[k][ROW_X] = x_next
                return k, LINES_SLACK
        v_after_ned = matvec(c_next, x_next[VELOCITY])
        load = load_factor(matvec(c_now, x[VELOCITY]), v_after_ned, dt_s)
        down_before, down_after = point_down_m(x, r_payload), point_down_m(x_next, r_payload)
        touched_down = down_after >= 0.0
        if touched_down:
            # Interpolated to the payload's ground crossing; the system then rests there until reset.
            fraction = down_before / (down_before - down_after)
            x[:] = x + fraction * (x_next - x)
            x[QUATERNION] /= np.sqrt(np.sum(x[QUATERNION] ** 2))
            v_ned = payload_velocity_ned(x, dcm_rows(x[QUATERNION]), r_payload)
            carry[CARRY_TOUCHDOWN_FRACTION] = fraction
            carry[CARRY_TOUCHDOWN_DOWN_MPS] = v_ned[2]
            carry[CARRY_TOUCHDOWN_HORIZONTAL_MPS] = math.hypot(v_ned[0], v_ned[1])
            x[MOTION] = 0.0
            v_after_ned = (0.0, 0.0, 0.0)
        else:
            x[:] = x_next
        wind_ned, v_air, angles, canopy = air_data(x, mass_props, wind, dt_s)
        carry[CARRY_AIRSPEED] = angles[0]
        carry[CARRY_CANOPY_AIRSPEED], carry[CARRY_CANOPY_ALPHA] = canopy
        row = rows[k]
        row[ROW_X] = x
        row[ROW_TOGGLE_LEFT], row[ROW_TOGGLE_RIGHT] = left, right
        row[ROW_AIRSPEED], row[ROW_ALPHA], row[ROW_BETA] = angles
        row[ROW_STALL_FRACTION] = carry[CARRY_STALL_FRACTION]
        row[ROW_V_AIR] = v_air
        row[ROW_WIND] = wind_ned
        row[ROW_RHO], row[ROW_PRESSURE], row[ROW_TEMPERATURE] = rho, pressure, temperature
        row[ROW_LOAD_FACTOR] = load
        row[ROW_VELOCITY_NED] = v_after_ned
        row[ROW_JUMPER_FROM_CG] = r_payload
        if touched_down:
            return k + 1, TOUCHED_DOWN
        if released:
            return k + 1, BRAKE_RELEASED
    return commands.shape[0], RAN


def trim_glide(aero, mass_props, rho_kgpm3, delta_s=0.0):
    """Steady straight glide in still air: (v_air_frd [m/s], pitch [rad]).

    Solves du/dt = dw/dt = dq/dt = 0 for body u, w and pitch with wings level and no rates
    (solve_steady), starting from the lift-equals-weight speed at CL 0.5 for a wing, and from
    the drag-equals-weight vertical descent for a round canopy.
    """
    weight = mass_props.mass_kg * G0_MPS2
    inputs = step_inputs(mass_props, rho_kgpm3, np.zeros(3), delta_s)

    def residual(unknowns):
        u, w, pitch = unknowns
        x = make_state(np.zeros(3), quaternion_from_euler(0.0, pitch, 0.0), np.array([u, 0.0, w]), np.zeros(3))
        x_dot = state_derivative(x, 0.0, mass_props, aero, inputs)
        return np.array([x_dot[7], x_dot[9], x_dot[11]])

    if aero.form == ROUND:
        guess = [0.0, math.sqrt(2.0 * weight / (rho_kgpm3 * aero.area_m2 * aero.CT0)), 0.0]
    else:
        speed = math.sqrt(2.0 * weight / (rho_kgpm3 * aero.area_m2 * 0.5))
        guess = [speed, 0.1 * speed, -0.15]
    try:
        u, w, pitch = solve_steady(residual, guess, TRIM_TOLERANCE * max(1.0, weight))
    except ArithmeticError as error:
        raise NoSteadyGlide(f"no steady glide found (delta_s {delta_s}): {error}") from None
    return np.array([u, 0.0, w]), float(pitch)


TRIM_ITERATIONS = 60


def solve_steady(residual, guess, tolerance):
    """The root of residual (a few unknowns) near guess, by Newton's method with a forward-difference
    Jacobian and a step halved until |residual| falls (Dennis & Schnabel, *Numerical Methods for
    Unconstrained Optimization and Nonlinear Equations*, 1983, algorithms 5.4.1 and 6.3.5): iterated
    until the step no longer changes the unknowns. ArithmeticError, saying why, when no root within
    tolerance is found. A solver of its own rather than scipy's: importing scipy.optimize was 0.3 s
    of every tool's start-up, for this one solve."""
    unknowns = np.array(guess, dtype=float)
    value = residual(unknowns)
    for _ in range(TRIM_ITERATIONS):
        jacobian = np.empty((len(unknowns), len(unknowns)))
        for i in range(len(unknowns)):
            nudged = unknowns.copy()
            nudged[i] += 1e-7 * max(abs(unknowns[i]), 1.0)
            jacobian[:, i] = (residual(nudged) - value) / (nudged[i] - unknowns[i])
        try:
            step = np.linalg.solve(jacobian, -value)
        except np.linalg.LinAlgError:
            raise ArithmeticError("the steady-state equations are singular there") from None
        fraction = 1.0
        while True:
            trial = unknowns + fraction * step
            trial_value = residual(trial)
            if np.all(np.isfinite(trial_value)) and np.sum(trial_value ** 2) < np.sum(value ** 2):
                break
            fraction *= 0.5
            if fraction < 1e-6:
                break
        if fraction < 1e-6 or np.array_equal(trial, unknowns):  # no step lowers |residual| any more
            break
        unknowns, value = trial, trial_value
    if not np.max(np.abs(value)) <= tolerance:
        raise ArithmeticError(f"Newton's method ended at a residual of {np.max(np.abs(value)):.3g}, above "
                              f"{tolerance:.3g}")
    return unknowns
