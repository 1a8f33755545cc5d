"""The whole jump: exit, freefall, deployment and opening, malfunctions, cutaway and the reserve, the
automatic activation device (a scenario's ``jump``).

Phases, as the Observation's ``phase``: freefall -> deploying -> flying (then landed); a cutaway
goes back to freefall, the reserve's deployment to deploying. ``canopy`` says which canopy
carries the jumper: none, main or reserve.

Exit and freefall. The jumper leaves the aircraft with its airspeed along the exit heading and falls
belly to earth, arched and stable: the jumper with the packed rig is a point mass m (payload and main
canopy; after a cutaway, payload and reserve) with drag D = 1/2 rho CdA |v_a| v_a on the air-relative
velocity v_a, CdA the belly-to-earth drag area. Its attitude (trailing.py) settles toward level at its heading, body
axes as under a canopy (x the way the jumper faces, z from head to feet), and, once a pilot chute pulls,
toward the lines along the relative wind; a cutaway leaves it at the canopy's. Its terminal speed is
sqrt(2 m g / (rho CdA)): the thinner air aloft makes it faster (about 56 m/s at sea level for 87 kg and
0.45 m^2, 68 m/s at 4000 m). Toggle commands do nothing: the toggles are stowed.

Deployment. At the pull (``deploy_altitude_m``, or a deploy action) the pilot chute extracts the
bag and the lines are stretched ``line_stretch_s`` later; until then the jumper falls on, with the
pilot chute's drag in the burble added as it inflates (its drag area growing as (t / t_fill)^2 over
PILOT_CHUTE_FILL_S, as a canopy's does, opening.py); it stays on the lines into the opening. The
reserve's spring-loaded pilot chute and free bag stretch its lines ``reserve_line_stretch_s`` after its pull.

Opening (opening.py). At line stretch the canopy inflates over ``inflation_s`` (the reserve over
``reserve_inflation_s``; the slider's reefing time) as a drag body above the jumper along the
relative wind, with the system's c.g. placed so that the payload is where the jumper was; once
inflated it surges into its glide in brakes and the canopy's wing model (simulator.ParafoilSimulator)
takes over, its brakes stowed at the canopy file's ``controls.stowed_brake`` until the jumper pulls
each toggle to that setting. The opening shock is not prescribed: it is the deceleration of the
inflation's loads, reported as the load factor |a - g| / g. A main's opening may malfunction
(malfunctions.py).

Cutaway. Releasing the main puts the jumper back in freefall from where the payload is, with the
payload's velocity (the c.g.'s plus omega x r), at the canopy's heading. A released main is gone.
It can be cut away while it opens (a slider hang-up never gets further).

Reserve. The reserve (``reserve_canopy``) opens like the main, always without a malfunction. It is
refused while the main is out or on its way to line stretch (two canopies out are not modelled);
with a pilot chute in tow it may be pulled without a cutaway, as the SIM allows.

Automatic activation device. Like a Cypres (Airtec, Cypres 2 user's guide, "Expert" mode), it fires
the reserve when the jumper is below ``aad_altitude_m`` above the ground (225 m by default) and
descends faster than AAD_DESCENT_MPS, with no canopy open over the jumper and the main not on its
way to line stretch.
"""
import math
from dataclasses import replace

import numpy as np

from ..compiled import compiled
from ..files.scenario import ACTIONS
from ..physics.atmosphere import G0_MPS2, air_values
from ..physics.integrator import ButcherTable, combined_stages_into, stage_input
from ..physics.malfunctions import MODELS, PILOT_CHUTE_IN_TOW_DRAG_AREA_M2, Malfunction
from ..physics.rotation import dcm_body_to_ned, euler_from_quaternion, quaternion_from_euler
from ..physics.state import OMEGA, QUATERNION, VELOCITY
from ..physics.toggles import TogglePositions, deflections
from ..physics.trailing import (ATTITUDE_PITCH, ATTITUDE_ROLL, TARGET_LEVEL, TARGET_LINES, attitude_at, body_rates_frd,
                                lines_along_relative_wind, settle)
from ..physics.wind import KEPT_WIND_WIDTH, WIND_TURBULENT, advance_wind, keep_wind_step, wind_at
from .observation import DEPLOYING, FREEFALL, ROW_AIRSPEED, ROW_WIDTH, StepBlock, Touchdown, point_mass_row
from .opening import Opening, WingTrim, advance_opening, opening_row
from .simulator import EVENT_DUE, NOISE_USED, RAN, TOUCHED_DOWN, ActionRefused, Simulator, load_factor

AAD_DESCENT_MPS = 35.0   # Cypres 2 Expert: fires below its altitude when descending faster than 35 m/s
# The pilot chute fills over about 8 of its diameters of travel (0.9 m at 50 m/s): an assumption, of
# the order of the filling distances of solid canopies in Knacke (1992, ch. 6).
PILOT_CHUTE_FILL_S = 0.15
# A canopy's stage: packed -> deploying -> open (-> released, the main after a cutaway).
PACKED, ON_ITS_WAY, OPEN, RELEASED = "packed", "deploying", "open", "released"


class JumpSimulator(Simulator):
    """A jump from the aircraft door: freefall, then the canopy model of ``main`` (a
    ParafoilSimulator) once its lines are stretched, or of ``reserve``; both fly in the jump's
    Environment (environment.py). A Simulator (simulator.py); ``act`` takes the jumper's actions
    between steps."""

    def __init__(self, main, settings, reserve=None):
        if reserve is not None and reserve.environment is not main.environment:
            raise ValueError("a jump's main and reserve fly in one environment")
        self.environment = main.environment
        self.main = main
        self.reserve = reserve
        if reserve is not None:
            reserve.role = "reserve"
        self.settings = settings
        self._trims = {}             # (canopy, stowed delta_s) -> opening.WingTrim, its glide in brakes
        self.mass_props = main.mass_props
        # The turbulence's gusts are averaged over the main's span (wind.span_averaged) until a
        # canopy flies: the point mass has no span of its own.
        self.gust_span_m = float(main.canopy.geometry.span_m)
        self._kept_wind = np.zeros(KEPT_WIND_WIDTH)  # the last freefall step's WindStep (a line stretch's)
        self.reset()

    def reset(self):
        """Back to the aircraft door."""
        self.main.reset()  # its wind and turbulence start again
        altitude_m, heading, north_m, east_m = self.main.initial
        self.heading_rad = heading
        self.step_index = 0
        self.stages = {"main": PACKED, "reserve": PACKED}
        self.line_stretch_at_s = {}  # canopy -> run time of its line stretch
        self.flying = None
        self.opening = None          # the canopy opening now (opening.Opening), until its wing flies
        self.malfunction = None      # the main's malfunction at line stretch (malfunctions.Malfunction)
        self.towed_drag_area_m2 = 0.0
        self.towed_since_s = 0.0     # when the towed drag area began to inflate
        self.touchdown = None
        self.events = []             # (kind, detail) since the session last took them
        self.position_ned_m = np.array([north_m, east_m, -altitude_m])
        self.attitude = attitude_at(0.0, 0.0)  # trailing.ATTITUDE_*: level, out of the door
        wind_ned = np.array(wind_at(self.wind.now(), altitude_m, 0.0, 0.0)[0])
        airspeed = self.settings.exit_airspeed_mps
        self.velocity_ned_mps = airspeed * np.array([math.cos(heading), math.sin(heading), 0.0]) + wind_ned
        self.observation = self._freefall_observation(self.wind.now(), 0.0, 1.0)
        return self.observation

    @property
    def t_s(self):
        return self.step_index * self.dt_s

    @property
    def freefall_mass_kg(self):
        """The falling jumper's mass: payload and main; after a cutaway, payload and the reserve still
        packed (the released main has gone), or the payload alone in a jump without a reserve."""
        if self.stages["main"] != RELEASED:
            return self.main.mass_props.mass_kg
        if self.reserve is not None:
            return self.reserve.mass_props.mass_kg
        return self.main.mass_props.mass_kg - self.main.canopy.mass.canopy_mass_kg

    # -- the jumper's actions (between steps) ----------------------------------------------------
    def act(self, action):
        """Take ``action`` (one of ACTIONS) now: a sentence saying what happened, or ActionRefused."""
        if self.touchdown is not None:
            raise ActionRefused(f"{action}: the jumper has landed")
        if action == "deploy":
            return self._pull("main")
        if action == "deploy_reserve":
            return self._pull("reserve")
        if action == "cutaway":
            return self._cut_away()
        raise ActionRefused(f"unknown action {action!r}; one of {', '.join(ACTIONS)}")

    def _pull(self, canopy):
        stages = self.stages
        if canopy == "reserve" and self.reserve is None:
            raise ActionRefused("deploy_reserve: this jump has no reserve_canopy")
        if stages[canopy] != PACKED:
            raise ActionRefused(f"deploy {canopy}: the {canopy} is already {stages[canopy]}")
        other = "reserve" if canopy == "main" else "main"
        if stages[other] == OPEN or (stages[other] == ON_ITS_WAY and not self._in_tow(other)):
            raise ActionRefused(f"deploy {canopy}: the {other} is out; "
                                + ("cut it away first" if other == "main" else "the main stays in its container")
                                + " (two canopies out are not modelled)")
        stages[canopy] = ON_ITS_WAY
        stretch_s = self.settings.line_stretch_s if canopy == "main" else self.settings.reserve_line_stretch_s
        malfunction = self.settings.malfunction
        if canopy == "main" and malfunction is not None and not MODELS[malfunction.kind].line_stretch:
            self.towed_drag_area_m2 = MODELS[malfunction.kind].towed_drag_area_m2
            self.towed_since_s = self.t_s
            self.events.append(("malfunction", f"{malfunction.kind}: the main does not leave its container"))
        else:
            if canopy == "main":  # the pilot chute extracting the bag (the reserve's free bag: not modelled)
                self.towed_drag_area_m2 = PILOT_CHUTE_IN_TOW_DRAG_AREA_M2
                self.towed_since_s = self.t_s
            self.line_stretch_at_s[canopy] = self.t_s + stretch_s
        return f"{canopy} pulled at {self.observation.height_m:.0f} m"

    def _in_tow(self, canopy):
        return canopy == "main" and canopy not in self.line_stretch_at_s and self.stages[canopy] == ON_ITS_WAY

    def _cut_away(self):
        if self.stages["main"] not in (ON_ITS_WAY, OPEN):
            raise ActionRefused(f"cutaway: the main is {self.stages['main']}")
        if self.flying is self.main:
            x = self.main.x
            c_b2n = dcm_body_to_ned(x[QUATERNION])
            r = self.mass_props.r_payload_from_cg_m
            self.position_ned_m = x[:3] + c_b2n @ r
            self.velocity_ned_mps = c_b2n @ (x[VELOCITY] + np.cross(x[OMEGA], r))
            roll, pitch, self.heading_rad = euler_from_quaternion(x[QUATERNION])
            self.attitude = attitude_at(pitch, roll)
            self.flying = None
        elif self.opening is not None and self.opening.simulator is self.main:
            opening = self.opening
            self.position_ned_m = opening.position_ned_m + opening.payload_offset_ned_m()
            self.velocity_ned_mps = opening.velocity_ned_mps.copy()
            self.attitude = opening.angles
            self.opening = None
        self.stages["main"] = RELEASED
        self.line_stretch_at_s.pop("main", None)
        self.towed_drag_area_m2 = 0.0
        return f"main released at {self.observation.height_m:.0f} m"

    # -- steps ---------------------------------------------------------------------------------
    def advance(self, commands):
        """Steps as Simulator.advance takes them, each phase's frame loop run for a block: the flying
        canopy's (simulator.advance_canopy); in freefall, before a block, the jumper's own logic at
        the present state (the pull altitude, the AAD), and a block (advance_freefall) up to the step
        at whose end a line stretch falls, which is a block of one after which the opening takes over;
        in the opening, a block (opening.advance_opening) up to the step after which the wing model
        takes over, likewise a block of one. The toggle commands act only once a canopy flies."""
        if self.flying is not None:
            block = self.flying.advance(commands)
            self._follow_flying()
            return block
        if self.touchdown is not None:
            self.step_index += 1
            self.observation = (self._opening_observation(self.wind.now(), 0.0, 1.0) if self.opening is not None
                                else self._freefall_observation(self.wind.now(), 0.0, 1.0))
            return StepBlock.of(self.observation, self.dt_s)
        if self.opening is not None:
            return self._opening_block(len(commands)) or self._opening_block(1, hand_over=True)
        self._jumper_logic()
        return self._freefall_block(len(commands)) or self._line_stretch_step()

    def _follow_flying(self):
        flying = self.flying
        self.observation, self.step_index, self.touchdown = flying.observation, flying.step_index, flying.touchdown
        self.events += flying.events
        flying.events.clear()

    def _jumper_logic(self):
        """What the falling jumper does before a step: pull at the deploy altitude, and the AAD's firing
        (the same rules the freefall loop stops for: _armed_below_m)."""
        height = -self.position_ned_m[2]
        if height <= self._armed_below_m()[0]:
            before = len(self.events)
            self.events.insert(before, ("jump_action", self.act("deploy")))  # before what the pull brings
        if height < self._armed_below_m()[1] and self.velocity_ned_mps[2] > AAD_DESCENT_MPS:
            self.events.append(("aad_fired", f"AAD fired at {height:.0f} m, descending at "
                                             f"{self.velocity_ned_mps[2]:.0f} m/s"))
            self._pull("reserve")

    def _armed_below_m(self):
        """(pull altitude, AAD altitude) [m] below which the jumper's logic acts, -inf for one not armed:
        the pull while main and reserve are packed; the AAD with a reserve packed and the main not on its
        way to line stretch."""
        settings, stages = self.settings, self.stages
        pull_m = (settings.deploy_altitude_m if settings.deploy_altitude_m is not None
                  and stages["main"] == PACKED and stages["reserve"] == PACKED else -math.inf)
        aad_m = (settings.aad_altitude_m if settings.aad_altitude_m is not None and self.reserve is not None
                 and stages["reserve"] == PACKED and "main" not in self.line_stretch_at_s else -math.inf)
        return pull_m, aad_m

    def _touch_down(self, velocity_ned_mps):
        """The jumper is on the ground now, arriving at velocity_ned_mps."""
        self.touchdown = Touchdown(self.t_s, float(velocity_ned_mps[2]),
                                   float(math.hypot(velocity_ned_mps[0], velocity_ned_mps[1])))

    def _line_stretch_step(self):
        """The freefall step at whose end a canopy's lines stretch, as a block of one; unless it
        touched down, the canopy's opening then takes over the jumper and the step's observation is
        the opening's, with the load factor of the step before (its row is the first of the opening)."""
        load = self.observation.load_factor
        block = self._freefall_block(1, line_stretch=False)
        due = [canopy for canopy, stretch_s in self.line_stretch_at_s.items() if self.t_s >= stretch_s - 1e-9]
        if self.touchdown is not None or not due:
            return block
        self._line_stretch(due[0], self.wind.kept_step(self._kept_wind), load)
        return StepBlock.of(self.observation, self.dt_s)

    def _line_stretch(self, canopy, wind, load):
        """The canopy's lines are stretched at the end of a step in the wind (wind.WindStep) of that step:
        its opening (opening.py) takes over the jumper, observed with the load factor load."""
        del self.line_stretch_at_s[canopy]
        self.stages[canopy] = OPEN
        # the main's pilot chute and bag stay on its lines while it fills (the reserve's: not modelled)
        towed_m2 = (towed_drag_area_m2(self.towed_drag_area_m2, self.towed_since_s, self.t_s)
                    if canopy == "main" else 0.0)
        self.towed_drag_area_m2 = 0.0
        if canopy == "reserve" and self.stages["main"] == ON_ITS_WAY:
            self.stages["main"] = RELEASED  # the main's pilot chute in tow: no longer modelled
        simulator = self.main if canopy == "main" else self.reserve
        settings = self.settings
        self.malfunction = None
        model = None
        if canopy == "main" and settings.malfunction is not None:
            self.malfunction = Malfunction.begin(settings.malfunction.kind, settings.malfunction.side,
                                                 settings.malfunction.seed)
            model = self.malfunction.model
            self.events.append(("malfunction", f"{self.malfunction.kind} ({self.malfunction.side}) at line stretch"))
        # the opening blends into the wing flying at the symmetric deflection its stowed brakes give,
        # as the wing model will fly it with the toggles up
        stowed_s = deflections(TogglePositions(*self._stowed_brakes(simulator)),
                               simulator.canopy.controls.brake_mapping)[0]
        rho = self.environment.air_at(-self.position_ned_m[2]).rho_kgpm3
        if (canopy, stowed_s) not in self._trims:
            self._trims[canopy, stowed_s] = WingTrim(simulator, stowed_s, rho)
        wind_ned = wind_at(wind, -self.position_ned_m[2], -self.velocity_ned_mps[2], self.dt_s)[0]
        self.opening = Opening(simulator, self.position_ned_m, self.velocity_ned_mps, self.attitude, wind_ned,
                               self.heading_rad,
                               settings.inflation_s if canopy == "main" else settings.reserve_inflation_s, stowed_s,
                               self._trims[canopy, stowed_s], 1.0 if model is None else model.area_fraction,
                               flies=model is None or not model.flow_separated, towed_drag_area_m2=towed_m2)
        self.observation = self._opening_observation(wind, 0.0, load)

    def _hand_over(self, load):
        """The opened canopy flies: its wing model takes over at the opening's attitude (by now the
        trim's angle of attack on the present path) with the impulse of body and carried air; the
        step's block of one, observed with the load factor load (the opening's step before)."""
        opening, simulator = self.opening, self.opening.simulator
        self.opening = None
        self.flying = simulator
        simulator.begin_flight(opening.position_ned_m, opening.attitude(), opening.impulse_ned, opening.wind_ned_mps,
                               self.step_index, self._stowed_brakes(simulator), self.malfunction)
        self.observation = replace(simulator.observation, load_factor=load)
        return StepBlock.of(self.observation, self.dt_s)

    def _stowed_brakes(self, simulator):
        """(left, right) brake settings a canopy opens with: its file's stowed setting on both sides,
        or what the main's malfunction leaves stowed (a brake fire releases one)."""
        stowed = simulator.canopy.controls.stowed_brake
        return (stowed, stowed) if self.malfunction is None else self.malfunction.stowed_brakes(stowed)

    # -- freefall -----------------------------------------------------------------------------

    def _trailing(self):
        """Whether the freefall attitude settles toward the lines along the relative wind (a canopy on
        its way) rather than level."""
        return ON_ITS_WAY in self.stages.values()

    def _freefall_labels(self):
        """(phase, malfunction) of a freefall observation: deploying while a canopy is on its way, and
        the main's malfunction while it is in tow."""
        malfunction = self.settings.malfunction
        towing = malfunction.kind if self._in_tow("main") and malfunction is not None else "none"
        return DEPLOYING if self._trailing() else FREEFALL, towing

    def _freefall_block(self, max_steps, line_stretch=True):
        """Up to max_steps freefall steps in one call of its frame loop (advance_freefall), stopping
        before a step at which the jumper's logic acts or (with line_stretch) at whose end a line
        stretch falls; None when that is the next step."""
        pull_below_m, aad_below_m = self._armed_below_m()
        stretch_at_s = min(self.line_stretch_at_s.values(), default=math.inf) if line_stretch else math.inf
        y = np.concatenate((self.position_ned_m, self.velocity_ned_mps))
        rows = np.empty((max_steps, ROW_WIDTH))
        wind_state, noise = self.wind.kernel_state()
        steps, status = advance_freefall(
            y, rows, wind_state, noise, self.environment.kernel_values,
            (self.settings.freefall_drag_area_m2, self.towed_drag_area_m2, self.towed_since_s),
            self.freefall_mass_kg, self.attitude, self._trailing(), self.heading_rad, self.gust_span_m,
            self.observation.airspeed_mps, (pull_below_m, aad_below_m, stretch_at_s), self.step_index,
            self._kept_wind)
        self.wind.used_noise(steps)
        self.position_ned_m, self.velocity_ned_mps = y[:3], y[3:]

        def block_of(first, landed_from):
            phase, towing = self._freefall_labels()
            return StepBlock(first, self.dt_s, rows[:steps], phase, "none", towing, landed_from, self.touchdown)
        return self._block_taken(steps, status, self.velocity_ned_mps, block_of)

    def _block_taken(self, steps, status, velocity_ned_mps, block_of):
        """The StepBlock of a compiled block's steps, from block_of(first step index, landed_from), or None
        when it took none: the step index moved on, a touchdown at velocity_ned_mps recorded, the
        observation its last row's."""
        if steps == 0:
            return None
        first = self.step_index + 1
        self.step_index += steps
        if status == TOUCHED_DOWN:
            self._touch_down(velocity_ned_mps)
        block = block_of(first, steps - 1 if status == TOUCHED_DOWN else steps)
        self.observation = block.observation(steps - 1)
        return block

    def _freefall_observation(self, wind, tau_s, load):
        row = np.empty(ROW_WIDTH)
        freefall_row(row, np.concatenate((self.position_ned_m, self.velocity_ned_mps)), self.attitude,
                     self.heading_rad, wind, self.environment.atmosphere_law, self.environment.ground_elevation_m, load,
                     tau_s)
        phase, towing = self._freefall_labels()
        block = StepBlock(self.step_index, self.dt_s, row[None, :], phase, "none", towing,
                          0 if self.touchdown is not None else 1, self.touchdown)
        return block.observation(0)

    def _opening_observation(self, wind, tau_s, load):
        opening, environment = self.opening, self.environment
        row = np.empty(ROW_WIDTH)
        opening_row(row, opening.state, opening.constants, wind, environment.atmosphere_law,
                    environment.ground_elevation_m, load, self.touchdown is not None, tau_s)
        block = self._opening_block_of(self.step_index, row[None, :], 0 if self.touchdown is not None else 1)
        return block.observation(0)

    def _opening_block_of(self, first_step_index, rows, landed_from):
        malfunction = "none" if self.malfunction is None else self.malfunction.kind
        return StepBlock(first_step_index, self.dt_s, rows, DEPLOYING, self.opening.simulator.role, malfunction,
                         landed_from, self.touchdown)

    def _opening_block(self, max_steps, hand_over=False):
        """Up to max_steps opening steps in one call of its frame loop (opening.advance_opening),
        stopping before the step after which the wing model takes over; None when that is the next
        step. With hand_over that step is taken and the wing model takes over (_hand_over)."""
        opening, simulator = self.opening, self.opening.simulator
        load = self.observation.load_factor
        rows = np.empty((max_steps, ROW_WIDTH))
        wind_state, noise = self.wind.kernel_state()
        steps, status = advance_opening(
            opening.state, tuple(opening.constants), rows, wind_state, noise, self.environment.kernel_values,
            float(simulator.canopy.geometry.span_m), self.observation.airspeed_mps, hand_over)
        self.wind.used_noise(steps)
        if hand_over and status == EVENT_DUE:
            self.step_index += steps
            return self._hand_over(load)
        return self._block_taken(steps, status, opening.velocity_ned_mps,
                                 lambda first, landed_from: self._opening_block_of(first, rows[:steps], landed_from))


@compiled
def freefall_rates(y, wind, drag_per_speed, tau_s):
    """d(position, velocity)/dt, NED, of the falling jumper (module docstring): a point mass with
    drag per unit speed drag_per_speed = rho CdA / 2m [1/m] on its velocity relative to the air."""
    wind_ned, _ = wind_at(wind, -y[2], -y[5], tau_s)
    v_air = (y[3] - wind_ned[0], y[4] - wind_ned[1], y[5] - wind_ned[2])
    drag = drag_per_speed * math.sqrt(v_air[0] * v_air[0] + v_air[1] * v_air[1] + v_air[2] * v_air[2])
    return np.array([y[3], y[4], y[5], -drag * v_air[0], -drag * v_air[1], G0_MPS2 - drag * v_air[2]])


@compiled
def freefall_step(y, wind, rho_kgpm3, drag_area_m2, mass_kg, table_values, dt_s):
    """(position, velocity) NED dt_s later, shape (6,): the Runge-Kutta method of the Butcher table's
    values (the canopy's, integrator.py), density held over the step."""
    table = ButcherTable(*table_values)
    drag_per_speed = 0.5 * rho_kgpm3 * drag_area_m2 / mass_kg
    stages = np.empty((table.b.shape[0], 6))
    y_stage = np.empty(6)
    for i in range(table.b.shape[0]):
        stage_input(y_stage, y, dt_s, table, stages, i)
        stages[i] = freefall_rates(y_stage, wind, drag_per_speed, table.c[i] * dt_s)
    y_next = np.empty(6)
    combined_stages_into(y_next, y, dt_s, table, stages)
    return y_next


@compiled
def freefall_attitude_step(attitude, y, wind, trailing, heading_rad, dt_s):
    """Settle the jumper's attitude (trailing.ATTITUDE_*) over a step that ended at (position,
    velocity) y: toward the lines along the relative wind when trailing (a canopy on its way), else
    toward level."""
    target_pitch = target_roll = 0.0
    if trailing:
        wind_ned, _ = wind_at(wind, -y[2], -y[5], dt_s)
        target_pitch, target_roll = lines_along_relative_wind(
            (y[3] - wind_ned[0], y[4] - wind_ned[1], y[5] - wind_ned[2]), heading_rad)
    settle(attitude, TARGET_LINES if trailing else TARGET_LEVEL, target_pitch, target_roll, dt_s)


@compiled
def freefall_row(row, y, attitude, heading_rad, wind, atmosphere_law, ground_elevation_m, load, tau_s):
    """Write the observation row (ROW_*) of the falling jumper at (position, velocity) y and attitude
    (trailing.ATTITUDE_*) at its heading: the jumper is the c.g., no canopy overhead, no stall."""
    point_mass_row(row, y[0:3], y[3:6],
                   quaternion_from_euler(attitude[ATTITUDE_ROLL], attitude[ATTITUDE_PITCH], heading_rad),
                   body_rates_frd(attitude), (0.0, 0.0, 0.0), wind, atmosphere_law, ground_elevation_m, load, 0.0,
                   1.0, tau_s)


@compiled
def towed_drag_area_m2(full_m2, since_s, t_s):
    """Drag area of what the jumper tows (a pilot chute) at run time t_s, inflating from since_s."""
    return full_m2 * min(1.0, max(0.0, (t_s - since_s) / PILOT_CHUTE_FILL_S) ** 2)


@compiled
def advance_freefall(y, rows, wind_state, noise, environment, drag_areas, mass_kg, attitude, trailing, heading_rad,
                     span_m, airspeed_mps, stops, step_index, kept_wind):
    """Up to len(rows) freefall steps of the jumper at (position, velocity) y and attitude (settled as
    freefall_attitude_step does), advanced in place with the wind state, writing row k of step k: the
    wind over the step, freefall_step, touchdown (the payload on the ground) and the step's
    observation row (freefall_row). Returns (steps taken, how it
    ended: RAN, NOISE_USED, TOUCHED_DOWN, or EVENT_DUE before a step at which the jumper's logic acts:
    at or below the pull altitude, below the AAD's while descending faster than AAD_DESCENT_MPS, or a
    line stretch at its end; stops are those (pull altitude, AAD altitude, line-stretch time), -inf or
    inf when none is armed). drag_areas are the jumper's, the full towed one and when it began to
    inflate (towed_drag_area_m2); environment is Environment.kernel_values (environment.py); the last
    step's WindStep is kept in kept_wind (wind.keep_wind_step)."""
    atmosphere_law, ground_elevation_m, table_values, dt_s = environment
    turbulent = wind_state[WIND_TURBULENT]
    pull_below_m, aad_below_m, stretch_at_s = stops
    jumper_m2, towed_m2, towed_since_s = drag_areas
    for k in range(rows.shape[0]):
        height = -y[2]
        if (height <= pull_below_m or (height < aad_below_m and y[5] > AAD_DESCENT_MPS)
                or (step_index + k + 1) * dt_s >= stretch_at_s - 1e-9):
            return k, EVENT_DUE
        if turbulent and k >= noise.shape[0]:
            return k, NOISE_USED
        rho = air_values(atmosphere_law, height + ground_elevation_m)[0]
        wind = advance_wind(wind_state, noise[k if turbulent else 0], height, airspeed_mps, heading_rad, span_m, dt_s)
        keep_wind_step(kept_wind, wind)
        drag_area_m2 = jumper_m2 + towed_drag_area_m2(towed_m2, towed_since_s, (step_index + k) * dt_s)
        y_next = freefall_step(y, wind, rho, drag_area_m2, mass_kg, table_values, dt_s)
        load = load_factor(y[3:6], y_next[3:6], dt_s)
        freefall_attitude_step(attitude, y_next, wind, trailing, heading_rad, dt_s)
        y[:] = y_next
        touched_down = y[2] >= 0.0
        if touched_down:
            y[2] = 0.0
        freefall_row(rows[k], y, attitude, heading_rad, wind, atmosphere_law, ground_elevation_m, load, dt_s)
        airspeed_mps = rows[k, ROW_AIRSPEED]
        if touched_down:
            return k + 1, TOUCHED_DOWN
    return rows.shape[0], RAN
